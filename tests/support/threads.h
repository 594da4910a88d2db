#pragma once
// OpenMP's thread count set for one call, for the tests that cald's results are the same bits
// for any thread count.

#include <omp.h>

namespace cald::test {

/// Runs f with OpenMP's thread count set to `threads`, and gives the count back however f ends.
template <class F>
auto with_threads(int threads, F f) {
    struct Restore {
        int saved = omp_get_max_threads();
        ~Restore() { omp_set_num_threads(saved); }
    } restore;
    omp_set_num_threads(threads);
    return f();
}

}  // namespace cald::test
