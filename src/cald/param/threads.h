#pragma once
// Whether the map may hand work to a thread of its own beside the caller's (authalic.h,
// AuthalicOptions::work_ahead; progressive_map.h, prepare_levels_ahead).

#include <omp.h>

#include <chrono>
#include <future>
#if defined(__GLIBC__)
#include <malloc.h>  // malloc_trim
#endif

namespace cald::param_detail {

/// Whether OpenMP's thread count for a parallel region started here is above one: not with one
/// thread set (`cald --threads 1`, OMP_NUM_THREADS=1), nor inside a parallel region whose
/// nested regions are inactive (OpenMP's default), where a caller mapping many meshes in a
/// parallel loop has given each map one thread. (The count, not what the runtime may grant
/// under OMP_DYNAMIC or OMP_THREAD_LIMIT; a caller on threads of its own, std::thread or a task
/// pool, is not seen here, and sets AuthalicOptions::work_ahead false.)
inline bool threads_to_spare() {
    return omp_get_max_threads() > 1 && omp_get_active_level() < omp_get_max_active_levels();
}

/// The std::async policy of work made ahead where `ahead` (async | deferred: where no thread
/// can be made, it runs in get() too), else in get(), on the caller's thread.
inline std::launch ahead_or_in_turn(bool ahead) {
    return ahead ? std::launch::async | std::launch::deferred : std::launch::deferred;
}

/// Whether the work of `f`, not yet got, runs on a thread of its own: what happened, not what
/// was asked (a deferred future runs in get()).
template <class T>
bool runs_ahead(const std::future<T>& f) {
    return f.wait_for(std::chrono::seconds(0)) != std::future_status::deferred;
}

/// Hands the free pages of every malloc arena back to the system (glibc's malloc_trim), for work
/// that ran on a thread of its own: its temporaries were freed in that thread's arena, which the
/// caller's thread does not draw on, and would otherwise be counted twice (1M vertices: peak RSS
/// 2188 -> 1942 MiB). Nothing elsewhere, nor under AddressSanitizer, whose allocator stands in
/// for glibc's: there glibc's arenas are set up by the first malloc_trim, and two threads' first
/// calls at once race in that set-up (a SEGV in glibc's mtrim, seen in CI in session 19).
inline void trim_free_memory() {
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
    malloc_trim(0);
#endif
}

}  // namespace cald::param_detail
