#pragma once
// The area scaling ratio function (ASRF) of a spherical map and its spherical-harmonic
// expansion, shared by global smoothing (which flattens it) and the stop test (which watches it).
//
// Based on: Shen & Makedon 2006, eq. 7 (ASRF per vertex), Algorithm 3 line 4 (its expansion in
// spherical harmonics, degree 6) and eq. 16 (C_F on an n by n equal-area grid).

#include <Eigen/Core>

#include "cald/core/topology.h"
#include "cald/core/trimesh.h"

namespace cald {

/// Eq. 7: for each vertex, the sphere area of its incident triangles over their object area,
/// with the object scaled to total area 4 pi (so 1 everywhere for an area-preserving map).
/// Signed sphere areas are floored at a tiny positive value, so a folded region reads as
/// "shrunk to nothing" rather than negative.
[[nodiscard]] Eigen::VectorXd area_scaling_ratio(const TriMesh& object, const Topology& topology,
                                                 const Vertices& sphere);

/// Least-squares expansion of the ASRF sampled at the vertices: coefficients up to `degree`.
[[nodiscard]] Eigen::VectorXd area_ratio_expansion(const Vertices& sphere,
                                                   const Eigen::VectorXd& ratio, int degree);

/// Eq. 16: mean of max(F, 1/F) of the expansion over the centres of an n by n equal-area grid
/// (n bands of equal height in cos theta, n equal sectors in phi). Values of the expansion
/// below 1e-6 are read as 1e-6. The grid's basis is computed once, for repeated use.
class EqualAreaGrid {
  public:
    /// \throw InvalidArgumentError if n < 1 or degree outside [0, 200]
    EqualAreaGrid(int degree, int n);
    [[nodiscard]] double average_distortion(const Eigen::VectorXd& coefficients) const;
    /// The same mean for F = exp(expansion), given the expansion of log F.
    [[nodiscard]] double average_log_distortion(const Eigen::VectorXd& log_coefficients) const;

  private:
    Eigen::MatrixXd basis_;
};

/// EqualAreaGrid(degree of the coefficients, grid).average_distortion(coefficients).
[[nodiscard]] double average_expansion_distortion(const Eigen::VectorXd& coefficients, int grid);

}  // namespace cald
