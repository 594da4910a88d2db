#pragma once
// A tree of mesh vertices through the surface's extremities, whose star (the faces that touch
// it) is a disk and whose complement is a disk too: the sphere cut into two disks along the
// tree's link.
//
// Why: a harmonic (Tutte) map of a disk crowds every protrusion that points away from the
// disk's boundary exponentially in its length over its girth (the conformal modulus); the legs
// of a camel come out 1e-15 of their share, below double precision. Running the boundary along
// a tree that reaches the tip of every protrusion leaves no protrusion far from the boundary.
// The extremities are found by farthest-point sampling in graph-geodesic distance (edge
// lengths, Dijkstra), each new branch the shortest path from the farthest vertex to the tree.

#include <vector>

#include "cald/core/genus_zero_mesh.h"

namespace cald::param_detail {

struct CutTree {
    std::vector<char> in_tree;  ///< per vertex: on the tree (inside the star)
    /// The link of the tree: the common boundary of the two disks, ordered so that the faces
    /// off the tree lie on its left (counter-clockwise seen from outside).
    std::vector<int> loop;
    int branches = 0;  ///< tips beyond the root
};

struct CutTreeOptions {
    int root = 0;
    int max_branches = 16;
    /// Stop adding branches when the farthest vertex is nearer the tree than this fraction of
    /// the farthest distance from the root.
    double reach = 0.25;
};

/// \pre options.root is a vertex of the mesh
[[nodiscard]] CutTree cut_tree(const GenusZeroMesh& mesh, const CutTreeOptions& options);

}  // namespace cald::param_detail
