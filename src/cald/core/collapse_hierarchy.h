#pragma once
// A progressive-mesh hierarchy of a closed genus-zero mesh: half-edge collapses that take it
// down to a tetrahedron, recorded so that they can be undone one at a time (vertex splits).
//
// Based on: Hoppe 1996 ("Progressive meshes") for the record of collapses and their splits;
// Garland & Heckbert 1997 for the quadric error that orders them; Dey, Edelsbrunner, Guha &
// Nekhayev 1999 for the link condition, which keeps every intermediate mesh a closed 2-manifold
// of genus zero; Steinitz (every triangulated sphere other than the tetrahedron has an edge that
// satisfies it) for the guarantee that the collapses reach four vertices.
//
// The collapses come in epochs of 64: within an epoch none removes a vertex next to one an
// earlier collapse of the epoch removed (a candidate that would waits for the next epoch). So the
// epoch's splits, undone in reverse, have rings that hold none of each other's vertices, and the
// coarse-to-fine map places them at once (progressive_map.h). Without epochs, consecutive
// collapses were mostly neighbours (the kept vertex's edges are queued again with new costs):
// runs of independent splits averaged under 3 on a subdivided hippocampus.
//
// A half-edge collapse (v -> u) removes v and the two faces on edge uv and puts u in v's place
// in v's other faces; u does not move, so every intermediate mesh uses a subset of the original
// vertices at their original positions. That is what a coarse-to-fine spherical map needs
// (progressive_map.h): a split puts back one vertex and changes only the faces around it.

#include <array>
#include <vector>

#include "cald/core/genus_zero_mesh.h"

namespace cald {

struct HalfEdgeCollapse {
    int removed = -1;  ///< v, the vertex that disappears
    int kept = -1;     ///< u, the vertex it is merged into (it keeps its position)
    /// The two faces on edge uv, deleted by the collapse.
    std::array<int, 2> removed_faces{-1, -1};
    /// Range into CollapseHierarchy::changed_corners: the corners (3 face + slot) where the
    /// collapse wrote u over v.
    int first_corner = 0, corner_count = 0;
};

struct CollapseHierarchy {
    /// The collapses in the order they were made; undo them in reverse.
    std::vector<HalfEdgeCollapse> collapses;
    std::vector<int> changed_corners;
    /// The faces after the last collapse. Rows of deleted faces keep what they were when deleted,
    /// which is what undoing that collapse puts back.
    Faces faces;
    /// face_alive[f] after the last collapse (the base mesh's faces).
    std::vector<char> face_alive;
    /// vertex_alive[v] after the last collapse (the base mesh's vertices).
    std::vector<char> vertex_alive;
    /// Collapses made without the geometric test, because none that passed it was left.
    int forced_collapses = 0;
};

struct CollapseOptions {
    /// Stop at this many vertices (at least 4, the tetrahedron).
    Eigen::Index target_vertices = 4;
};

/// \throw InvalidArgumentError if target_vertices < 4
[[nodiscard]] CollapseHierarchy build_collapse_hierarchy(const GenusZeroMesh& mesh,
                                                         const CollapseOptions& options = {});

/// The collapses of `hierarchy` undone in reverse order, one at a time: the state of the face
/// array as the coarse-to-fine refinement sees it.
class VertexSplitter {
  public:
    /// \pre hierarchy outlives the splitter (it is referred to, not copied)
    explicit VertexSplitter(const CollapseHierarchy& hierarchy);
    VertexSplitter(CollapseHierarchy&&) = delete;

    /// Splits left to undo.
    [[nodiscard]] std::size_t remaining() const { return next_; }
    /// Undoes the next collapse and returns it.
    /// \pre remaining() > 0
    const HalfEdgeCollapse& split();
    /// Makes the last split's collapse again: the state before that split.
    /// \pre a split has been made
    void unsplit();

    [[nodiscard]] const Faces& faces() const { return faces_; }
    [[nodiscard]] const std::vector<char>& face_alive() const { return face_alive_; }
    [[nodiscard]] const std::vector<char>& vertex_alive() const { return vertex_alive_; }
    [[nodiscard]] Eigen::Index alive_vertices() const { return alive_vertices_; }

  private:
    const CollapseHierarchy* hierarchy_;
    std::size_t next_;
    Faces faces_;
    std::vector<char> face_alive_, vertex_alive_;
    Eigen::Index alive_vertices_ = 0;
};

}  // namespace cald
