#pragma once
// LabelMap and BinaryMask: segmentations on a regular voxel grid, with the affine that places
// each voxel centre in physical space (millimetres, as the image's sform/qform says).
//
// Voxel (i, j, k) is stored at i + size[0] * (j + size[1] * k) (i fastest, as NIfTI stores it)
// and covers the cube of half-width 0.5 around its centre in index space; the affine maps that
// cube to a parallelepiped, so anisotropic spacing, shear and a left-handed (radiological)
// orientation all come from the one matrix.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace cald {

/// The grid shared by label maps and masks.
struct VoxelGrid {
    std::array<int, 3> size{0, 0, 0};  ///< voxels along i, j, k
    /// Homogeneous map from voxel index (i, j, k, 1) to physical (x, y, z, 1).
    Eigen::Matrix4d index_to_world = Eigen::Matrix4d::Identity();

    [[nodiscard]] std::int64_t num_voxels() const {
        return std::int64_t{size[0]} * size[1] * size[2];
    }
    [[nodiscard]] std::int64_t index(int i, int j, int k) const {
        return i + std::int64_t{size[0]} * (j + std::int64_t{size[1]} * k);
    }
    [[nodiscard]] bool contains(int i, int j, int k) const {
        return i >= 0 && j >= 0 && k >= 0 && i < size[0] && j < size[1] && k < size[2];
    }
    /// Physical position of a point given in (fractional) index coordinates.
    [[nodiscard]] Eigen::Vector3d to_world(const Eigen::Vector3d& index_point) const {
        return index_to_world.topLeftCorner<3, 3>() * index_point +
               index_to_world.topRightCorner<3, 1>();
    }
};

/// An integer label per voxel (0 is background by convention).
struct LabelMap {
    VoxelGrid grid;
    std::vector<std::int32_t> labels;  ///< grid.num_voxels() entries
};

/// One object: inside[v] != 0 for the voxels that belong to it.
struct BinaryMask {
    VoxelGrid grid;
    std::vector<std::uint8_t> inside;  ///< grid.num_voxels() entries, 0 or 1
};

}  // namespace cald
