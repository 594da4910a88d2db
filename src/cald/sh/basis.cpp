#include "cald/sh/basis.h"

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/sphere.h"

namespace cald {

Eigen::MatrixXd sh_basis(const Eigen::VectorXd& theta, const Eigen::VectorXd& phi, int degree) {
    if (degree < 0 || degree > 200) {
        throw InvalidArgumentError("sh_basis: degree must be in [0, 200], got " +
                                   std::to_string(degree));
    }
    if (theta.size() != phi.size()) {
        throw InvalidArgumentError("sh_basis: " + std::to_string(theta.size()) +
                                   " colatitudes but " + std::to_string(phi.size()) +
                                   " longitudes");
    }
    const int L = degree;
    Eigen::MatrixXd Y(theta.size(), sh_count(L));
    std::vector<double> P(static_cast<std::size_t>((L + 1) * (L + 1)));  // Pbar(l, m) at l*(L+1)+m
    const auto at = [&](int l, int m) -> double& {
        return P[static_cast<std::size_t>(l * (L + 1) + m)];
    };
    const double sqrt2 = std::numbers::sqrt2;
    std::vector<double> cos_m(static_cast<std::size_t>(L + 1)),
        sin_m(static_cast<std::size_t>(L + 1));
    for (Eigen::Index i = 0; i < theta.size(); ++i) {
        const double x = std::cos(theta(i)), s = std::sin(theta(i));
        at(0, 0) = 1.0 / std::sqrt(4.0 * std::numbers::pi);
        for (int m = 1; m <= L; ++m) {
            at(m, m) = std::sqrt((2.0 * m + 1.0) / (2.0 * m)) * s * at(m - 1, m - 1);
        }
        for (int m = 0; m < L; ++m) at(m + 1, m) = std::sqrt(2.0 * m + 3.0) * x * at(m, m);
        for (int m = 0; m <= L; ++m) {
            for (int l = m + 2; l <= L; ++l) {
                const double ll = l, mm = m;
                const double a = std::sqrt((4.0 * ll * ll - 1.0) / (ll * ll - mm * mm));
                const double b = std::sqrt(((ll - 1.0) * (ll - 1.0) - mm * mm) /
                                           (4.0 * (ll - 1.0) * (ll - 1.0) - 1.0));
                at(l, m) = a * (x * at(l - 1, m) - b * at(l - 2, m));
            }
        }
        // cos(m phi) and sin(m phi) by the angle-addition recurrence: two libm calls per point.
        const double c1 = std::cos(phi(i)), s1 = std::sin(phi(i));
        cos_m[0] = 1.0;
        sin_m[0] = 0.0;
        for (int m = 1; m <= L; ++m) {
            cos_m[m] = cos_m[m - 1] * c1 - sin_m[m - 1] * s1;
            sin_m[m] = sin_m[m - 1] * c1 + cos_m[m - 1] * s1;
        }
        for (int l = 0; l <= L; ++l) {
            Y(i, sh_index(l, 0)) = at(l, 0);
            for (int m = 1; m <= l; ++m) {
                Y(i, sh_index(l, m)) = sqrt2 * at(l, m) * cos_m[m];
                Y(i, sh_index(l, -m)) = sqrt2 * at(l, m) * sin_m[m];
            }
        }
    }
    return Y;
}

Eigen::MatrixXd sh_basis(const Vertices& points, int degree) {
    Eigen::VectorXd theta(points.rows()), phi(points.rows());
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
        const Eigen::Vector2d s = to_spherical(points.row(i).transpose());
        theta(i) = s(0);
        phi(i) = s(1);
    }
    return sh_basis(theta, phi, degree);
}

}  // namespace cald
