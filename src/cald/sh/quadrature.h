#pragma once
// Quadrature on the unit sphere that integrates spherical harmonics exactly.
//
// Based on: the Gauss-Legendre product rule (Gauss-Legendre nodes in cos(theta), equally spaced
// longitudes), exact for every polynomial on the sphere up to the requested degree: n Gauss nodes
// integrate polynomials of degree 2n - 1 in cos(theta), and 2n equally spaced longitudes
// integrate trigonometric polynomials of order up to 2n - 1 in phi.

#include <Eigen/Core>

#include "cald/core/trimesh.h"

namespace cald {

/// Points on the unit sphere (one per row) and weights that sum to 4 pi.
struct SphereQuadrature {
    Vertices points;
    Eigen::VectorXd weights;
};

/// A rule that integrates every spherical polynomial of degree <= `exactness` exactly (to
/// rounding): ceil((exactness + 1) / 2) colatitudes by exactness + 1 longitudes.
/// \throw InvalidArgumentError if exactness is outside [0, 2000]
[[nodiscard]] SphereQuadrature gauss_legendre_sphere(int exactness);

/// Gauss-Legendre nodes and weights on [-1, 1] (n >= 1), nodes increasing.
void gauss_legendre(int n, Eigen::VectorXd& nodes, Eigen::VectorXd& weights);

}  // namespace cald
