#pragma once
// Exact Euclidean distance transform of a voxel grid.
//
// Based on: P. F. Felzenszwalb & D. P. Huttenlocher, "Distance transforms of sampled functions",
// Theory of Computing 8 (2012) 415-428: the lower envelope of parabolas, one pass per axis, so
// the cost is linear in the number of voxels. Spacing enters as a weight per axis, so
// anisotropic voxels get physical distances.

#include <array>
#include <cstdint>
#include <vector>

#include "cald/volume/label_map.h"

namespace cald {

/// Squared distance from each voxel centre to the nearest voxel centre with sites[v] != 0, with
/// spacing[a] the length of a step along axis a. Where there is no site at all, +infinity.
/// \throw InvalidArgumentError if sites does not match the grid or a spacing is not positive
[[nodiscard]] std::vector<float> squared_distance_transform(const VoxelGrid& grid,
                                                            const std::vector<std::uint8_t>& sites,
                                                            const std::array<double, 3>& spacing);

/// Length of the grid's three index axes in physical units (the columns of the affine).
[[nodiscard]] std::array<double, 3> voxel_spacing(const VoxelGrid& grid);

}  // namespace cald
