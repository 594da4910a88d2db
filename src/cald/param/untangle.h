#pragma once
// Removing folded triangles from a spherical map, region by region.
//
// Based on: Tutte's barycentric embedding (Tutte 1963, "How to draw a graph"): a disk whose
// boundary is held on a convex polygon, every interior vertex at the average of its neighbours,
// is embedded without folds. A small region of the sphere around the folds is carried to a
// plane by the gnomonic projection (which maps great-circle arcs to straight segments, so
// orientation is kept both ways), re-embedded there with its boundary fixed, and carried back.
// A region is kept only if it leaves fewer folded triangles; otherwise it is grown and tried
// again.

#include <cstddef>

#include "cald/core/genus_zero_mesh.h"

namespace cald {

struct UntangleStats {
    std::size_t regions = 0;        ///< regions re-embedded and kept
    std::size_t folded_before = 0;  ///< folded triangles at the start
    std::size_t folded_after = 0;   ///< folded triangles left
};

/// Re-embeds regions around folded triangles until none is left or no region helps.
/// \pre points has one unit vector per vertex of mesh
UntangleStats untangle(const GenusZeroMesh& mesh, Vertices& points);

}  // namespace cald
