#include "cald/sh/normalize.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/sh/basis.h"
#include "cald/sh/quadrature.h"
#include "cald/sh/rotation.h"
#include "cald/sh/spharm.h"

namespace cald {
namespace {

// "%.6g" without pulling a formatting library into the core.
std::string g(double value, const char* format = "%.6g") {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, format, value);
    return buffer;
}

const double k_degree1 = std::sqrt(3.0 / (4.0 * std::numbers::pi));  // Y_1m = k u_(x|y|z)

Eigen::Matrix3d degree1_matrix(const Eigen::MatrixXd& c) {
    Eigen::Matrix3d a;
    a.col(0) = c.row(sh_index(1, 1)).transpose();
    a.col(1) = c.row(sh_index(1, -1)).transpose();
    a.col(2) = c.row(sh_index(1, 0)).transpose();
    return k_degree1 * a;
}

// Rows r0, r1, r2 as a rotation: the sign of the first row is flipped when they form a
// left-handed frame. The first row is the shortest axis, whose direction is the least telling.
Eigen::Matrix3d frame(const Eigen::Vector3d& r0, const Eigen::Vector3d& r1,
                      const Eigen::Vector3d& r2) {
    Eigen::Matrix3d r;
    r.row(0) = r0.transpose();
    r.row(1) = r1.transpose();
    r.row(2) = r2.transpose();
    if (r.determinant() < 0.0) r.row(0) *= -1.0;
    return r;
}

// Third moments along x, y, z of the surface over parameter space, (1 / 4 pi) int v^3 dOmega,
// exactly by a product rule of degree 3L (the integrand is a polynomial of that degree).
Eigen::Vector3d third_moments(const SpharmModel& model) {
    const SphereQuadrature q = gauss_legendre_sphere(3 * model.degree);
    Vertices v = spharm_evaluate(model, q.points);
    // About the centroid (c_0^0 / sqrt(4 pi)), so that the choice depends on the shape only,
    // also when translation is not removed.
    const Eigen::RowVector3d centroid =
        model.coefficients.row(0) / std::sqrt(4.0 * std::numbers::pi);
    v.rowwise() -= centroid;
    Eigen::Vector3d m3 = Eigen::Vector3d::Zero();
    double m2 = 0.0;
    for (Eigen::Index i = 0; i < v.rows(); ++i) {
        m3 += q.weights(i) * v.row(i).transpose().array().cube().matrix();
        m2 += q.weights(i) * v.row(i).squaredNorm();
    }
    const double rms = std::sqrt(m2 / (4.0 * std::numbers::pi));
    return rms > 0.0 ? Eigen::Vector3d(m3 / (4.0 * std::numbers::pi) / (rms * rms * rms))
                     : Eigen::Vector3d::Zero();
}

// Applies the same rotation to parameter space and object space.
void rotate_both(SpharmModel& model, const Eigen::Matrix3d& parameter,
                 const Eigen::Matrix3d& object) {
    model.coefficients = rotate_sh_coefficients(model.coefficients, parameter);
    model.coefficients = model.coefficients * object.transpose();
}

}  // namespace

const char* to_string(ScaleNormalization mode) {
    switch (mode) {
        case ScaleNormalization::surface_area:
            return "surface_area";
        case ScaleNormalization::none:
            return "none";
    }
    return "none";
}

SpharmModel foe_normalize(const SpharmModel& input, const FoeOptions& options) {
    validate_model(input, "foe_normalize");
    if (input.degree < 1 && options.rotation) {
        throw InvalidArgumentError(
            "foe_normalize: the first-order ellipsoid needs a model of degree 1 or more, got "
            "degree 0");
    }
    if (options.area_level < -1 || options.area_level > 8) {
        throw InvalidArgumentError(
            "foe_normalize: area_level must be -1 (automatic) or in [0, 8], got " +
            std::to_string(options.area_level));
    }
    SpharmModel model = input;
    FoeNormalization n;
    if (input.normalization) n = *input.normalization;  // composes with an earlier normalisation
    const double c00 = std::sqrt(4.0 * std::numbers::pi);

    if (options.translation) {
        const Eigen::Vector3d t = model.coefficients.row(0).transpose() / c00;
        // The composed map is s R_o (v - t_old) - t_new' : fold the new shift back into t.
        n.translation += n.object_rotation.transpose() * t / n.scale;
        model.coefficients.row(0).setZero();
        n.translation_applied = true;
    }

    if (input.degree >= 1) {
        const Eigen::Matrix3d a = degree1_matrix(model.coefficients);
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
        const Eigen::Vector3d sigma = svd.singularValues();  // decreasing
        n.semi_axes = sigma / n.scale;
        if (options.rotation) {
            if (!(sigma(2) > 1e-12 * std::max(sigma(0), 1e-300))) {
                throw InvalidArgumentError(
                    std::string("foe_normalize: the first-order ellipsoid is flat (semi-axes ") +
                    g(sigma(0)) + ", " + g(sigma(1)) + ", " + g(sigma(2)) +
                    "): the degree-1 part does not fix an orientation");
            }
            const Eigen::Matrix3d& u = svd.matrixU();
            const Eigen::Matrix3d& v = svd.matrixV();
            const Eigen::Matrix3d rp = frame(v.col(2), v.col(1), v.col(0));
            const Eigen::Matrix3d ro = frame(u.col(2), u.col(1), u.col(0));
            rotate_both(model, rp, ro);
            Eigen::Matrix3d rp_total = rp * n.parameter_rotation;
            Eigen::Matrix3d ro_total = ro * n.object_rotation;

            // The half-turn that makes the third moments along z and y non-negative. A half-turn
            // about an axis flips the two other coordinates, so (dx, dy, dz) has product 1.
            const Eigen::Vector3d m3 = third_moments(model);
            const double dz = m3(2) < 0.0 ? -1.0 : 1.0, dy = m3(1) < 0.0 ? -1.0 : 1.0;
            const Eigen::Vector3d d(dy * dz, dy, dz);
            n.sign_choice = d(0) > 0 && d(1) > 0 ? 0 : d(0) > 0 ? 1 : d(1) > 0 ? 2 : 3;
            if (n.sign_choice != 0) {
                const Eigen::Matrix3d half_turn = d.asDiagonal();
                rotate_both(model, half_turn, half_turn);
                rp_total = half_turn * rp_total;
                ro_total = half_turn * ro_total;
            }
            n.third_moments = d.cwiseProduct(m3);
            n.parameter_rotation = rp_total;
            n.object_rotation = ro_total;
            n.orientation_reversed = a.determinant() < 0.0;
            n.rotation_applied = true;

            n.warnings.clear();
            const double tol = 1.0 + options.degenerate_tolerance;
            if (sigma(0) < tol * sigma(1)) {
                n.warnings.push_back(
                    std::string("the two longest axes of the first-order ellipsoid are within ") +
                    g(100.0 * (sigma(0) / sigma(1) - 1.0), "%.1f") + "% (" + g(sigma(0)) + ", " +
                    g(sigma(1)) + "): the alignment about them is not stable");
            }
            if (sigma(1) < tol * sigma(2)) {
                n.warnings.push_back(
                    std::string("the two shortest axes of the first-order ellipsoid are within ") +
                    g(100.0 * (sigma(1) / sigma(2) - 1.0), "%.1f") + "% (" + g(sigma(1)) + ", " +
                    g(sigma(2)) + "): the alignment about them is not stable");
            }
            for (int axis : {2, 1}) {
                if (std::abs(m3(axis)) < options.symmetric_tolerance) {
                    n.warnings.push_back(std::string("the surface is nearly symmetric along ") +
                                         (axis == 2 ? "z (longest axis)" : "y (middle axis)") +
                                         " (third moment " + g(m3(axis), "%.3g") +
                                         "): the sign of that axis is not stable");
                }
            }
            if (n.orientation_reversed) {
                n.warnings.push_back(
                    "the map reverses orientation at degree 1 (det A < 0): the shortest axis "
                    "points to -x");
            }
        }
    }

    // A record that was scaled once stays scaled, whatever a later step does.
    if (options.scale == ScaleNormalization::surface_area) {
        n.scale_mode = ScaleNormalization::surface_area;
    }
    if (options.scale == ScaleNormalization::surface_area) {
        // Enough icosphere points for the model's detail: about 10 per coefficient.
        int level = options.area_level;
        if (level < 0) {
            level = 5;
            while (level < 8 && 10.0 * std::pow(4.0, level) + 2.0 < 10.0 * sh_count(model.degree)) {
                ++level;
            }
        }
        const double area = surface_area(spharm_reconstruct(model, level));
        if (!(area > 0.0) || !std::isfinite(area)) {
            throw InvalidArgumentError(
                "foe_normalize: the model's surface has no area; cannot scale it to unit area");
        }
        const double s = 1.0 / std::sqrt(area);
        model.coefficients *= s;
        n.surface_area = area / (n.scale * n.scale);
        n.scale *= s;
    }
    model.normalization = n;
    return model;
}

void apply_normalization(const FoeNormalization& n, Vertices& object, Vertices& sphere) {
    for (Eigen::Index i = 0; i < object.rows(); ++i) {
        const Eigen::Vector3d v = object.row(i).transpose() - n.translation;
        object.row(i) = (n.scale * (n.object_rotation * v)).transpose();
    }
    sphere = sphere * n.parameter_rotation.transpose();
}

}  // namespace cald
