#pragma once
// voxel_surface: the boundary of a voxel object as a closed, manifold, outward triangle mesh in
// physical coordinates: the "voxel surface" of Shen & Makedon 2006, Section 1.2 and Figure 1
// (every face between an object voxel and a background voxel, as two triangles).
//
// Where parts of the object touch only along an edge or at a corner, the plain face set is not a
// manifold. It is made one by reading the object as (6,26) (components.h): parts that touch
// only there are separate, and the background passes between them.
//   - At a corner, the faces around it are grouped into the cycles that the (6,26) reading
//     links; each cycle gets its own copy of the vertex, moved `split_offset` voxels into its
//     own part so that the copies do not coincide.
//   - At an edge with four faces (two object voxels diagonal across it), each object voxel's
//     pair of faces gets its own midpoint vertex, and those faces are fanned from their centre,
//     so that no two triangles share an edge they should not.
//   - At a corner whose only background voxels are two opposite ones, the background passes
//     through the corner point: the surface there is a short tube (six triangles) between them.
// The surface then has the topology of the object: one sphere per (component, cavity) pair
// boundary, with genus equal to the handles (its Euler characteristic is twice the object's).
//
// Besides the mesh, every vertex keeps the lattice point it stands for (a voxel corner, an edge
// midpoint or a face centre) and, for split copies, the direction into its own part: enough for
// surface_nets.h to relax the positions without leaving the voxel boundary's cells.

#include <cstdint>

#include <Eigen/Core>

#include "cald/core/trimesh.h"
#include "cald/volume/label_map.h"

namespace cald {

struct VoxelSurfaceOptions {
    /// How far (in voxels) the copies of a split corner or edge are moved into their own part.
    double split_offset = 0.1;
};

struct VoxelSurface {
    TriMesh mesh;  ///< physical coordinates (the grid's affine), outward facing
    /// The same vertices in index coordinates (voxel centres at integers).
    Eigen::Matrix<double, Eigen::Dynamic, 3> index_points;
    /// The lattice point each vertex stands for, in index coordinates.
    Eigen::Matrix<double, Eigen::Dynamic, 3> anchors;
    /// Unit direction into the vertex's own part of the object for the copies at split corners
    /// and edges; zero elsewhere.
    Eigen::Matrix<double, Eigen::Dynamic, 3> separations;
    std::int64_t voxel_faces = 0;    ///< faces between object and background
    std::int64_t split_corners = 0;  ///< voxel corners with more than one vertex copy
    std::int64_t split_edges = 0;    ///< voxel edges with four faces
    std::int64_t tube_corners = 0;   ///< corners the background passes through (see .cpp)
};

/// \throw InvalidMeshError if the mask is empty
/// \throw InvalidArgumentError if the mask does not match its grid or split_offset is not in
///        [0, 0.25]
[[nodiscard]] VoxelSurface voxel_surface(const BinaryMask& mask,
                                         const VoxelSurfaceOptions& options = {});

}  // namespace cald
