#pragma once
// Combinatorial structure of a triangle mesh: unique edges, edge-face and vertex-face incidence,
// vertex neighbours, and (for manifold vertices) one-rings ordered around the vertex.
// Built for any index-valid mesh, manifold or not, so that check_mesh can use it to find problems.

#include <span>
#include <vector>

#include "cald/core/trimesh.h"

namespace cald {

/// Compressed rows: the items of row i are items[offsets[i] .. offsets[i+1]).
struct Adjacency {
    std::vector<int> offsets{0};
    std::vector<int> items;

    [[nodiscard]] std::size_t rows() const { return offsets.size() - 1; }
    [[nodiscard]] std::span<const int> operator[](std::size_t i) const {
        return {items.data() + offsets[i], items.data() + offsets[i + 1]};
    }
    [[nodiscard]] std::size_t size(std::size_t i) const { return offsets[i + 1] - offsets[i]; }
};

/// Undirected edges with the faces that use them.
class Topology {
  public:
    /// \pre every index in mesh.F is in [0, #V) (the readers guarantee it)
    /// \throw InvalidArgumentError if an index is out of range
    explicit Topology(const TriMesh& mesh);

    /// #E by 2, each row (a, b) with a < b, sorted lexicographically.
    [[nodiscard]] const Eigen::Matrix<int, Eigen::Dynamic, 2>& edges() const { return edges_; }
    [[nodiscard]] Eigen::Index num_edges() const { return edges_.rows(); }
    /// #F by 3: entry (f, k) is the edge from corner k to corner (k + 1) % 3 of face f.
    [[nodiscard]] const Faces& face_edges() const { return face_edges_; }
    /// Faces incident to each edge (2 for an interior manifold edge, 1 on a boundary).
    [[nodiscard]] const Adjacency& edge_faces() const { return edge_faces_; }
    /// Faces incident to each vertex, in increasing face order.
    [[nodiscard]] const Adjacency& vertex_faces() const { return vertex_faces_; }
    /// Neighbouring vertices of each vertex, in increasing index order.
    [[nodiscard]] const Adjacency& vertex_neighbors() const { return vertex_neighbors_; }
    /// Index of edge {a, b}, or -1 if there is none.
    [[nodiscard]] int find_edge(int a, int b) const;

  private:
    Eigen::Matrix<int, Eigen::Dynamic, 2> edges_;
    Faces face_edges_;
    Adjacency edge_faces_;
    Adjacency vertex_faces_;
    Adjacency vertex_neighbors_;
};

/// For each vertex of a closed, manifold, consistently oriented mesh, its neighbours in
/// counter-clockwise order (seen from the side the face normals point to), and the faces between
/// them: face k of row v lies between neighbours k and k + 1 (cyclically).
struct OrderedOneRings {
    Adjacency neighbors;
    Adjacency faces;
};

/// \throw InvalidMeshError naming the first vertex whose faces do not form one closed fan
[[nodiscard]] OrderedOneRings ordered_one_rings(const TriMesh& mesh, const Topology& topology);

}  // namespace cald
