#pragma once
// The energy the authalic map minimises: area distortion with a conformal (angle) term.
//
//   E = sum_t [ (A_t + a_t) / 2 log^2(a_t / A_t) + mu A_t (Q_t / S_t - 2) + barrier_t ]
//
// (barrier_t keeps a face's corners off one great circle, and is zero on any map of more than a
// handful of vertices that is not far from it: authalic_face.h.)
//
// A_t is the object triangle's area (the object scaled to total area 4 pi), a_t the exact area of
// its spherical triangle (the solid angle, Van Oosterom & Strackee 1983), S_t the area of its chord
// triangle, and Q_t = 1/2 sum_e cot(theta_e) |e|^2 over the chord edges, with theta_e the object's
// angle opposite e, so that Q_t / S_t = |J|^2 / det J = G / g + g / G for the singular values
// G >= g of the linear map from the object triangle to the chord triangle: the MIPS energy of
// Hormann & Greiner 2000, 2 for a similarity. The first term vanishes only for an area-preserving
// map (Ca = 1, eq. 3 of Shen & Makedon 2006) and the second only for a conformal one; both grow
// without bound as a triangle collapses, so a descent that keeps the energy finite cannot fold a
// triangle through zero area. The first term is scale-free in log a_t, which keeps regions that a
// conformal start squeezes by 1e-10 within reach of a line search; it is weighted by the mean of
// object and sphere area, so that a region the map inflates costs as much as one it squeezes
// (Ca weights by sphere area, Ca_obj by object area: the energy answers to both).

#include <Eigen/Core>

#include "cald/core/trimesh.h"

namespace cald {

class AuthalicEnergy {
  public:
    /// \pre object has positive-area faces (check_mesh refuses zero-area ones)
    AuthalicEnergy(const TriMesh& object, double shape_weight);

    /// E at the map `points` (unit vectors, one per vertex); +infinity if a face is not
    /// positively oriented with its chord plane at least 1e-9 from the centre (authalic_face.h)
    /// or the faces do not cover the sphere exactly once.
    [[nodiscard]] double value(const Vertices& points) const;

    /// E and its gradient, projected onto the tangent plane of each point (where E is +infinity,
    /// the gradient's values mean nothing).
    double value_and_gradient(const Vertices& points, Vertices& gradient) const;

    /// E with shape weight 0: the area term and the barrier (a stop test's measure of area
    /// distortion).
    [[nodiscard]] double area_value(const Vertices& points) const;

    [[nodiscard]] const Faces& faces() const { return faces_; }

    /// Object triangle areas, scaled to total 4 pi.
    [[nodiscard]] const Eigen::VectorXd& object_areas() const { return area_; }

  private:
    template <bool WithGradient>
    double evaluate(const Vertices& points, Vertices* gradient, double shape_weight) const;

    Faces faces_;
    Eigen::VectorXd area_;
    Eigen::Matrix<double, Eigen::Dynamic, 3> cot_;  ///< object angle cotangent at each corner
    double shape_weight_;
    Eigen::Index vertices_;
};

}  // namespace cald
