#pragma once
// Least-squares spherical-harmonic expansion of values sampled on the sphere.
//
// Based on: Shen & Makedon 2006, Section 3.1, eq. 17 (SPHARM expansion by least squares, as in
// Brechbuehler et al. 1995) and Algorithm 3, line 4 (expansion of the area scaling ratio).

#include <Eigen/Core>

#include "cald/core/trimesh.h"

namespace cald {

/// Coefficients C (#basis by #columns of values) minimising |basis * C - values|^2
/// (+ regularization * |C|^2), solved through the normal equations with a Cholesky (LDLT)
/// factorization: basis is tall and thin here (points by (degree + 1)^2).
/// \throw InvalidArgumentError if the row counts differ
/// \throw NumericalError if the system is singular (too few or clustered points for the degree)
[[nodiscard]] Eigen::MatrixXd sh_fit(const Eigen::MatrixXd& basis, const Eigen::MatrixXd& values,
                                     double regularization = 0.0);

/// The result of sh_least_squares.
struct ShLeastSquares {
    Eigen::MatrixXd coefficients;  ///< (degree + 1)^2 by #columns of values
    /// Estimate of the 2-norm condition number of the weighted basis, sqrt(lambda_max /
    /// lambda_min) of the normal matrix, both by 40 power steps (the smallest through the
    /// Cholesky factor): a lower bound of the true value that is close to it in practice.
    double condition = 0.0;
};

/// Weighted least squares min sum_i w_i |sum_k Y_k(p_i) c_k - values_i|^2 over the points p_i
/// (unit vectors, one per row). The basis is never stored whole: the normal equations are
/// accumulated over blocks of points, so memory is O(#basis^2) whatever the number of points, and
/// solved with a Cholesky factorization, which also gives the condition estimate.
/// \param weights empty for unit weights, else one positive finite weight per point
/// \throw InvalidArgumentError if sizes differ, a weight is not positive, or there are fewer
///        points than coefficients ("degree 20 needs at least 441 points, got 300")
/// \throw NumericalError if the condition estimate exceeds max_condition (clustered points)
[[nodiscard]] ShLeastSquares sh_least_squares(const Vertices& points, const Eigen::MatrixXd& values,
                                              int degree,
                                              const Eigen::VectorXd& weights = Eigen::VectorXd(),
                                              double max_condition = 1e8);

}  // namespace cald
