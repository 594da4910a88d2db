#pragma once
// surface_nets: a smooth isosurface of a binary object that keeps the voxel surface's topology.
//
// Based on: S. F. F. Gibson, "Constrained elastic surface nets: generating smooth surfaces from
// binary segmented data", MICCAI 1998, LNCS 1496, 888-898. The voxel-face surface is the dual of
// the surface net: each of its vertices stands for one cell of the grid of voxel centres that
// the object's boundary crosses. Gibson relaxes every vertex towards the mean of its neighbours
// and keeps it inside its cell (a cube of one voxel centred on the voxel corner), so the surface
// gets smooth while it can never move more than half a voxel from the segmentation's boundary
// (here a quarter by default, see cell_extent),
// and, because the connectivity is that of the (6,26) voxel surface, its topology is exactly the
// repaired mask's (unlike marching cubes, whose ambiguous cases decide topology on their own).
// Vertex copies where parts of the object touch also stay on their own side of the corner, so
// the parts do not run into each other.

#include "cald/core/trimesh.h"
#include "cald/volume/label_map.h"
#include "cald/volume/voxel_surface.h"

namespace cald {

struct SurfaceNetsOptions {
    int iterations = 30;      ///< relaxation sweeps (Gibson uses tens)
    /// How far a vertex may move from its lattice point along each axis, in voxels. Gibson's
    /// cell is 0.5 (the whole cube between voxel centres); there a part one voxel thin can
    /// collapse onto its voxel centres (a single voxel becomes a point). 0.25 keeps every part
    /// at least half a voxel thick and still turns the staircase into slopes.
    double cell_extent = 0.25;
    double relaxation = 0.5;  ///< fraction of the way to the neighbours' mean per sweep, (0, 1]
    /// Copies at split corners and edges keep at least this far (voxels) on their own side.
    double separation = 0.05;
};

/// Relaxes the vertices of `surface` (made by voxel_surface on a mask of `grid`) and returns the
/// mesh in physical coordinates; connectivity and orientation are the voxel surface's.
/// \throw InvalidArgumentError for options out of range or a surface whose arrays disagree
[[nodiscard]] TriMesh surface_nets(const VoxelSurface& surface, const VoxelGrid& grid,
                                   const SurfaceNetsOptions& options = {});

}  // namespace cald
