#include "cald/param/area_ratio.h"

#include <algorithm>
#include <cmath>
#include <numbers>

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

double average_expansion_distortion(const Eigen::VectorXd& coefficients, int grid) {
    const int degree = static_cast<int>(std::lround(std::sqrt(coefficients.size()))) - 1;
    Eigen::VectorXd theta(grid * grid), phi(grid * grid);
    for (int i = 0; i < grid; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / grid;  // band centres, equal area
        for (int j = 0; j < grid; ++j) {
            theta(i * grid + j) = std::acos(z);
            phi(i * grid + j) = 2.0 * std::numbers::pi * (j + 0.5) / grid;
        }
    }
    const Eigen::VectorXd f = sh_basis(theta, phi, degree) * coefficients;
    double sum = 0.0;
    for (Eigen::Index k = 0; k < f.size(); ++k) {
        const double value = std::max(f(k), 1e-6);
        sum += std::max(value, 1.0 / value);
    }
    return sum / static_cast<double>(f.size());
}

}  // namespace cald
