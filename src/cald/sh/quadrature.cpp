#include "cald/sh/quadrature.h"

#include <cmath>
#include <numbers>
#include <string>

#include "cald/core/errors.h"

namespace cald {

void gauss_legendre(int n, Eigen::VectorXd& nodes, Eigen::VectorXd& weights) {
    if (n < 1) throw InvalidArgumentError("gauss_legendre: need n >= 1, got " + std::to_string(n));
    nodes.resize(n);
    weights.resize(n);
    // Newton on P_n from the Tricomi estimate of each root; the roots are symmetric, so only the
    // positive half is iterated and mirrored, which keeps the rule exactly symmetric.
    for (int i = 0; i < (n + 1) / 2; ++i) {
        double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
        double dp = 1.0;
        for (int iteration = 0; iteration < 100; ++iteration) {
            double p0 = 1.0, p1 = x;
            for (int k = 2; k <= n; ++k) {
                const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (x * p1 - p0) / (x * x - 1.0);
            const double step = p1 / dp;
            x -= step;
            if (std::abs(step) < 1e-16) break;
        }
        // Recompute the derivative at the converged root for the weight.
        double p0 = 1.0, p1 = x;
        for (int k = 2; k <= n; ++k) {
            const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
            p0 = p1;
            p1 = p2;
        }
        dp = n == 1 ? 1.0 : n * (x * p1 - p0) / (x * x - 1.0);
        const double w = 2.0 / ((1.0 - x * x) * dp * dp);
        nodes(n - 1 - i) = x;
        nodes(i) = -x;
        weights(i) = weights(n - 1 - i) = w;
    }
    if (n % 2 == 1) nodes(n / 2) = 0.0;
}

SphereQuadrature gauss_legendre_sphere(int exactness) {
    if (exactness < 0 || exactness > 2000) {
        throw InvalidArgumentError("gauss_legendre_sphere: exactness must be in [0, 2000], got " +
                                   std::to_string(exactness));
    }
    const int n_theta = (exactness + 2) / 2;
    const int n_phi = exactness + 1;
    Eigen::VectorXd x, w;
    gauss_legendre(n_theta, x, w);
    SphereQuadrature q;
    q.points.resize(static_cast<Eigen::Index>(n_theta) * n_phi, 3);
    q.weights.resize(q.points.rows());
    const double dphi = 2.0 * std::numbers::pi / n_phi;
    Eigen::Index row = 0;
    for (int i = 0; i < n_theta; ++i) {
        const double s = std::sqrt(std::max(0.0, 1.0 - x(i) * x(i)));
        for (int j = 0; j < n_phi; ++j, ++row) {
            const double phi = (j + 0.5) * dphi;
            q.points.row(row) << s * std::cos(phi), s * std::sin(phi), x(i);
            q.weights(row) = w(i) * dphi;
        }
    }
    return q;
}

}  // namespace cald
