#include "cald/sh/fit.h"

#include <Eigen/Cholesky>
#include <string>

#include "cald/core/errors.h"

namespace cald {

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

}  // namespace cald
