#pragma once
// Uniform refinement of a triangle mesh, for maps that need a fine sampling of the surface.
//
// Based on: Shen & Makedon 2006, Section 2.1 ("an input mesh is always subdivided so that the
// length of its longest edge does not exceed some threshold"). Each pass splits every edge at
// its midpoint and every triangle into four; the original vertices keep their indices 0..#V-1
// and the new midpoints follow, so a map of the refined mesh restricts to the original one.

#include "cald/core/trimesh.h"

namespace cald {

/// One pass of 1-to-4 midpoint subdivision (orientation kept).
[[nodiscard]] TriMesh subdivide_midpoint(const TriMesh& mesh);

/// Passes of subdivide_midpoint until the longest edge is at most `max_edge` (in the mesh's
/// units) and the mesh has at least `min_vertices` vertices, at most `max_passes` passes.
/// Returns the mesh unchanged if it already satisfies both.
/// \throw InvalidArgumentError if max_edge is not positive
[[nodiscard]] TriMesh refine_mesh(const TriMesh& mesh, double max_edge, Eigen::Index min_vertices,
                                  int max_passes = 8);

}  // namespace cald
