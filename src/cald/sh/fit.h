#pragma once
// Least-squares spherical-harmonic expansion of values sampled on the sphere.
//
// Based on: Shen & Makedon 2006, Section 3 (SPHARM expansion by least squares, as in
// Brechbuehler et al. 1995) and Algorithm 3, line 4 (expansion of the area scaling ratio).

#include <Eigen/Core>

namespace cald {

/// Coefficients C (#basis by #columns of values) minimising |basis * C - values|^2
/// (+ regularization * |C|^2), solved through the normal equations with a Cholesky (LDLT)
/// factorization: basis is tall and thin here (points by (degree + 1)^2).
/// \throw InvalidArgumentError if the row counts differ
/// \throw NumericalError if the system is singular (too few or clustered points for the degree)
[[nodiscard]] Eigen::MatrixXd sh_fit(const Eigen::MatrixXd& basis, const Eigen::MatrixXd& values,
                                     double regularization = 0.0);

}  // namespace cald
