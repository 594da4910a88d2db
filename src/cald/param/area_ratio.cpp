#include "cald/param/area_ratio.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/core/sphere.h"
#include "cald/sh/basis.h"
#include "cald/sh/fit.h"

namespace cald {

Eigen::VectorXd area_scaling_ratio(const TriMesh& object, const Topology& topology,
                                   const Vertices& sphere) {
    const Eigen::VectorXd object_area = face_areas(object);
    const double scale = 4.0 * std::numbers::pi / object_area.sum();
    const Eigen::VectorXd sphere_area = spherical_face_areas(sphere, object.F);
    Eigen::VectorXd ratio(object.num_vertices());
    const Adjacency& vf = topology.vertex_faces();
    for (Eigen::Index v = 0; v < ratio.size(); ++v) {
        double on_sphere = 0.0, on_object = 0.0;
        for (const int f : vf[static_cast<std::size_t>(v)]) {
            on_sphere += sphere_area(f);
            on_object += object_area(f) * scale;
        }
        ratio(v) = std::max(on_sphere, 1e-12 * on_object) / on_object;
    }
    return ratio;
}

Eigen::VectorXd area_ratio_expansion(const Vertices& sphere, const Eigen::VectorXd& ratio,
                                     int degree) {
    return sh_fit(sh_basis(sphere, degree), ratio);
}

EqualAreaGrid::EqualAreaGrid(int degree, int n) {
    if (n < 1) throw InvalidArgumentError("EqualAreaGrid: n must be positive");
    Eigen::VectorXd theta(n * n), phi(n * n);
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / n;  // band centres, equal area
        for (int j = 0; j < n; ++j) {
            theta(i * n + j) = std::acos(z);
            phi(i * n + j) = 2.0 * std::numbers::pi * (j + 0.5) / n;
        }
    }
    basis_ = sh_basis(theta, phi, degree);
}

double EqualAreaGrid::average_distortion(const Eigen::VectorXd& coefficients) const {
    if (coefficients.size() != basis_.cols()) {
        throw InvalidArgumentError("EqualAreaGrid: " + std::to_string(coefficients.size()) +
                                   " coefficients for a basis of " + std::to_string(basis_.cols()));
    }
    const Eigen::VectorXd f = basis_ * coefficients;
    double sum = 0.0;
    for (Eigen::Index k = 0; k < f.size(); ++k) {
        const double value = std::max(f(k), 1e-6);
        sum += std::max(value, 1.0 / value);
    }
    return sum / static_cast<double>(f.size());
}

double EqualAreaGrid::average_log_distortion(const Eigen::VectorXd& log_coefficients) const {
    if (log_coefficients.size() != basis_.cols()) {
        throw InvalidArgumentError("EqualAreaGrid: " + std::to_string(log_coefficients.size()) +
                                   " coefficients for a basis of " + std::to_string(basis_.cols()));
    }
    // max(F, 1/F) = exp(|log F|).
    return (basis_ * log_coefficients).array().abs().exp().mean();
}

double average_expansion_distortion(const Eigen::VectorXd& coefficients, int grid) {
    const int degree = static_cast<int>(std::lround(std::sqrt(coefficients.size()))) - 1;
    return EqualAreaGrid(degree, grid).average_distortion(coefficients);
}

}  // namespace cald
