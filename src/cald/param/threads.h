#pragma once
// Whether the map may hand work to a thread of its own beside the caller's (authalic.h,
// AuthalicOptions::work_ahead; progressive_map.h, prepare_levels_ahead).

#include <omp.h>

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

}  // namespace cald::param_detail
