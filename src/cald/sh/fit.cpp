#include "cald/sh/fit.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>

#include "cald/core/errors.h"
#include "cald/sh/basis.h"

namespace cald {
namespace {

// The 2-norm condition number of the weighted basis B is sqrt(lambda_max / lambda_min) of the
// normal matrix B^T W B. Both extremes by a fixed number of power steps (on the matrix, and on
// its inverse through the Cholesky factor): O(k^2) each, nothing next to the O(n k^2)
// accumulation, and far closer than the ratio of Cholesky pivots, which stays near 1 while the
// true condition grows with the degree. From a fixed start, so the estimate is deterministic.
double condition_estimate(const Eigen::MatrixXd& normal,
                          const Eigen::LLT<Eigen::MatrixXd, Eigen::Lower>& llt) {
    const Eigen::Index k = normal.rows();
    Eigen::VectorXd start(k);
    for (Eigen::Index i = 0; i < k; ++i)
        start(i) = 1.0 + 0.5 * std::sin(1.0 + 2.0 * static_cast<double>(i));
    start.normalize();
    Eigen::VectorXd x = start;
    double largest = 0.0;
    for (int step = 0; step < 40; ++step) {
        const Eigen::VectorXd y = normal.selfadjointView<Eigen::Lower>() * x;
        largest = y.norm();
        if (!(largest > 0.0)) return INFINITY;
        x = y / largest;
    }
    x = start;
    double inverse_largest = 0.0;
    for (int step = 0; step < 40; ++step) {
        const Eigen::VectorXd y = llt.solve(x);
        inverse_largest = y.norm();
        if (!std::isfinite(inverse_largest)) return INFINITY;
        x = y / inverse_largest;
    }
    return std::sqrt(largest * inverse_largest);
}

}  // namespace

Eigen::MatrixXd sh_fit(const Eigen::MatrixXd& basis, const Eigen::MatrixXd& values,
                       double regularization) {
    if (basis.rows() != values.rows()) {
        throw InvalidArgumentError("sh_fit: " + std::to_string(basis.rows()) + " basis rows but " +
                                   std::to_string(values.rows()) + " value rows");
    }
    Eigen::MatrixXd normal = basis.transpose() * basis;
    normal.diagonal().array() += regularization;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(normal);
    const double largest = normal.diagonal().maxCoeff();
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * largest)) {
        throw NumericalError(
            "sh_fit: the least-squares system is singular: " + std::to_string(basis.rows()) +
            " samples cannot fix " + std::to_string(basis.cols()) + " coefficients");
    }
    return ldlt.solve(basis.transpose() * values);
}

ShLeastSquares sh_least_squares(const Vertices& points, const Eigen::MatrixXd& values, int degree,
                                const Eigen::VectorXd& weights, double max_condition) {
    const Eigen::Index n = points.rows();
    if (values.rows() != n) {
        throw InvalidArgumentError("sh_least_squares: " + std::to_string(n) + " points but " +
                                   std::to_string(values.rows()) + " value rows");
    }
    if (weights.size() != 0 && weights.size() != n) {
        throw InvalidArgumentError("sh_least_squares: " + std::to_string(n) + " points but " +
                                   std::to_string(weights.size()) + " weights");
    }
    for (Eigen::Index i = 0; i < weights.size(); ++i) {
        if (!(weights(i) > 0.0) || !std::isfinite(weights(i))) {
            throw InvalidArgumentError("sh_least_squares: weight of point " + std::to_string(i) +
                                       " is " + std::to_string(weights(i)) +
                                       "; weights must be positive and finite");
        }
    }
    if (degree < 0 || degree > 200) {
        throw InvalidArgumentError("sh_least_squares: degree must be in [0, 200], got " +
                                   std::to_string(degree));
    }
    const Eigen::Index k = sh_count(degree);
    if (n < k) {
        throw InvalidArgumentError("sh_least_squares: degree " + std::to_string(degree) + " has " +
                                   std::to_string(k) +
                                   " coefficients and needs at least as many points, got " +
                                   std::to_string(n) + "; lower the degree or refine the mesh");
    }
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(k, k);
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(k, values.cols());
    // Blocks of about 8 MB of basis values: big enough for the rank update to run at matrix-
    // product speed, small enough that degree 60 on a million points stays in memory.
    const Eigen::Index block = std::max<Eigen::Index>(64, (1 << 20) / std::max<Eigen::Index>(k, 1));
    for (Eigen::Index first = 0; first < n; first += block) {
        const Eigen::Index rows = std::min(block, n - first);
        Eigen::MatrixXd basis = sh_basis(Vertices(points.middleRows(first, rows)), degree);
        Eigen::MatrixXd weighted_values = values.middleRows(first, rows);
        if (weights.size() != 0) {
            const Eigen::ArrayXd root = weights.segment(first, rows).array().sqrt();
            basis.array().colwise() *= root;
            weighted_values.array().colwise() *= root;
        }
        normal.selfadjointView<Eigen::Lower>().rankUpdate(basis.transpose());
        rhs.noalias() += basis.transpose() * weighted_values;
    }
    const Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(normal.selfadjointView<Eigen::Lower>());
    ShLeastSquares result;
    result.condition = llt.info() == Eigen::Success ? condition_estimate(normal, llt) : INFINITY;
    if (!(result.condition <= max_condition)) {
        throw NumericalError(
            "sh_least_squares: the degree-" + std::to_string(degree) +
            " fit is ill-conditioned (condition estimate " + std::to_string(result.condition) +
            " > " + std::to_string(max_condition) + "): " + std::to_string(n) +
            " points do not cover the sphere well enough for " + std::to_string(k) +
            " coefficients; lower the degree or use a map with less area distortion");
    }
    result.coefficients = llt.solve(rhs);
    return result;
}

}  // namespace cald
