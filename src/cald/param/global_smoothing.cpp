// Based on: Shen & Makedon 2006, Algorithm 3, eq. 12 (and the integration described in
// ../shared/notes: the expansion on a regular (theta, phi) grid, G accumulated along theta,
// normalised to G(pi) = 4 pi, each vertex mapped through the table by interpolation).

#include "cald/param/global_smoothing.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "cald/core/errors.h"
#include "cald/core/sphere.h"
#include "cald/param/area_ratio.h"
#include "cald/sh/basis.h"

namespace cald {

namespace {
constexpr double pi = std::numbers::pi;
}  // namespace

GlobalSmoother::GlobalSmoother(const GlobalSmoothingOptions& options) : options_(options) {
    if (options.degree < 0 || options.degree > 30 || !(options.clamp >= 1.0) || options.grid < 4 ||
        options.grid > 2000) {
        throw InvalidArgumentError(
            "global_smoothing: need degree in [0, 30], clamp >= 1 and grid in [4, 2000]");
    }
    const int n = options.grid;
    Eigen::VectorXd theta(n * n), phi(n * n);
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            theta(i * n + j) = (i + 0.5) * pi / n;
            phi(i * n + j) = (j + 0.5) * 2.0 * pi / n;
        }
    }
    grid_basis_ = sh_basis(theta, phi, options.degree);
}

Vertices global_smoothing(const TriMesh& object, const Topology& topology, const Vertices& sphere,
                          const GlobalSmoothingOptions& options) {
    return GlobalSmoother(options).step(object, topology, sphere);
}

Vertices GlobalSmoother::step(const TriMesh& object, const Topology& topology,
                              const Vertices& sphere) const {
    const GlobalSmoothingOptions& options = options_;
    const Eigen::VectorXd ratio = area_scaling_ratio(object, topology, sphere);

    // Line 3: turn the most distorted vertex (largest |log F|) to the north pole.
    Eigen::Index worst = 0;
    ratio.array().log().abs().maxCoeff(&worst);
    const Eigen::Matrix3d rotation = rotation_to_north_pole(sphere.row(worst).transpose());
    const Vertices turned = sphere * rotation.transpose();

    // Line 4: the expansion, in the turned frame.
    const Eigen::VectorXd coefficients = area_ratio_expansion(turned, ratio, options.degree);

    // Line 5 and eq. 12: clamp F on the grid and accumulate G over theta bands. Within a band
    // the integral of sin theta is exact (cos theta_k - cos theta_k+1); 1/F is taken at the
    // band's mid colatitude and averaged over the grid's longitudes.
    const int n = options.grid;
    const Eigen::VectorXd f = grid_basis_ * coefficients;
    const double lo = 1.0 / std::sqrt(options.clamp), hi = std::sqrt(options.clamp);
    Eigen::VectorXd g(n + 1);  // G at theta_k = k pi / n
    g(0) = 0.0;
    for (int i = 0; i < n; ++i) {
        double mean_inverse = 0.0;
        for (int j = 0; j < n; ++j) mean_inverse += 1.0 / std::clamp(f(i * n + j), lo, hi);
        mean_inverse /= n;
        const double band = std::cos(i * pi / n) - std::cos((i + 1) * pi / n);
        g(i + 1) = g(i) + 2.0 * pi * band * mean_inverse;
    }
    // The scale s of line 5 is exactly the factor that makes G(pi) = 4 pi.
    g *= 4.0 * pi / g(n);

    Vertices out(sphere.rows(), 3);
    for (Eigen::Index v = 0; v < sphere.rows(); ++v) {
        const Eigen::Vector2d s = to_spherical(turned.row(v).transpose());
        const double position = std::clamp(s(0) / pi * n, 0.0, static_cast<double>(n));
        const int k = std::min(static_cast<int>(position), n - 1);
        const double t = position - k;
        const double gv = (1.0 - t) * g(k) + t * g(k + 1);
        const double new_theta = std::acos(std::clamp(1.0 - gv / (2.0 * pi), -1.0, 1.0));
        out.row(v) = from_spherical(new_theta, s(1)).transpose();
    }
    return out * rotation;
}

}  // namespace cald
