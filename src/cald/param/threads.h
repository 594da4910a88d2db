#pragma once
// Whether the map may hand work to a thread of its own beside the caller's (authalic.h,
// AuthalicOptions::work_ahead; progressive_map.h, prepare_levels_ahead).

#include <omp.h>

namespace cald::param_detail {

/// Whether an OpenMP parallel region started here would run on more than one thread: not with
/// one thread set (`cald --threads 1`, OMP_NUM_THREADS=1), nor inside a parallel region whose
/// nested regions are inactive (OpenMP's default), where a caller mapping many meshes in a
/// parallel loop has given each map one thread.
inline bool threads_to_spare() {
    return omp_get_max_threads() > 1 && omp_get_active_level() < omp_get_max_active_levels();
}

}  // namespace cald::param_detail
