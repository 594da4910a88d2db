#pragma once
// One sweep of CALD's local smoothing over every vertex.
//
// Based on: Shen & Makedon 2006, Section 2.2, Algorithm 2 and eq. 6: each vertex's one-ring on
// the sphere is projected to the vertex's tangent plane; the centre that gives every incident
// triangle its ideal relative area (signed areas, so folded triangles unfold) is found by least
// squares; of the four points w v + (1 - w) c, w in {0, 1/3, 2/3, 1}, put back on the sphere,
// the one with the least worst length distortion Cws (eq. 5) on the one-ring is kept.
//
// Departures, each the smallest that keeps the map bijective or the step well defined:
//   - the tangent plane is given an orthonormal frame with e1 x e2 = v, instead of dropping the
//     largest coordinate of v, so the projection never flips orientation;
//   - a candidate that would fold more of the one-ring's triangles than the current position
//     folds is rejected (LocalSmoothingStats::guard_rejections counts when this changed the
//     choice), so smoothing never creates a flip and only removes them;
//   - a vertex whose one-ring stays folded after the four candidates also tries the spherical
//     centroid of its ring (the classic untangling move), then a point of its ring's kernel.

#include <cstddef>
#include <vector>

#include "cald/core/genus_zero_mesh.h"
#include "cald/core/trimesh.h"

namespace cald {

struct LocalSmoothingStats {
    std::size_t moved = 0;  ///< vertices that moved
    /// Vertex visits at which the guard refused at least one candidate because it folds more of
    /// the one-ring's triangles than the current position does.
    std::size_t guard_rejections = 0;
    /// Folded vertices moved into the kernel of their ring (where every incident triangle is
    /// positively oriented) after the four candidates and the ring's centroid all stayed folded.
    std::size_t kernel_moves = 0;
};

/// Precomputed object-side data of the local step (scaled object areas and triangle frames).
class LocalSmoother {
  public:
    explicit LocalSmoother(const GenusZeroMesh& mesh);

    /// One Gauss-Seidel sweep over the vertices in index order, in place.
    LocalSmoothingStats sweep(Vertices& sphere) const;
    /// What a run of sweeps remembers between them: a vertex that did not move at its last
    /// visit, and whose one-ring has not moved since, would not move again (the step is a
    /// function of its own and its ring's positions), so it is skipped.
    class Memory {
      public:
        /// Forget everything, after the points were changed by something other than sweeps.
        void invalidate() { stale_.clear(); }

      private:
        friend class LocalSmoother;
        std::vector<char> stale_;    ///< must be visited
        std::vector<char> refused_;  ///< its last visit refused a folding candidate
    };
    /// The same sweep as sweep(sphere), skipping vertices that `memory` knows would not move;
    /// the points and the stats are those of the full sweep.
    /// \pre sphere was changed only by sweeps with this memory since its last invalidate()
    LocalSmoothingStats sweep(Vertices& sphere, Memory& memory) const;
    /// A sweep over the given vertices only (used to untangle around folded triangles).
    LocalSmoothingStats sweep(Vertices& sphere, const std::vector<int>& vertices) const;

  private:
    struct Candidate {
        int folded;
        double worst_stretch;
        double worst_squared;
        double area_sum;  ///< signed spherical area of the one-ring's triangles
    };
    /// Per-sweep buffers, so that the per-vertex kernel does not allocate.
    struct Scratch {
        std::vector<Eigen::Vector3d> corners;  ///< 3 per incident face, in face order
        std::vector<int> slot;                 ///< which corner of the face is the vertex
        std::vector<double> area;              ///< spherical area per incident face
        std::vector<Eigen::Vector2d> projected;
        /// Signed spherical area of the whole map (4 pi when it covers the sphere once), found
        /// when first needed and kept up to date by each move after that.
        bool total_known = false;
        double total_area = 0.0;
    };
    bool relocate(Vertices& sphere, int v, LocalSmoothingStats& stats, Scratch& scratch,
                  bool* refused_out = nullptr) const;
    /// Loads the corners of v's incident faces into `scratch`.
    void gather(const Vertices& sphere, int v, Scratch& scratch) const;
    /// Folds and worst stretch of v's faces with v at `position`; the stretch loop stops early
    /// once its running maximum (squared) reaches `bound`.
    Candidate evaluate(int v, const Eigen::Vector3d& position, double bound,
                       Scratch& scratch) const;

    const GenusZeroMesh& mesh_;
    Eigen::VectorXd object_area_;  ///< scaled to total 4 pi
    /// Per face, the inverse of its object triangle's 2-D frame (see triangle_stretch).
    std::vector<Eigen::Matrix2d> inverse_frame_;
};

}  // namespace cald
