// Based on: Shen & Makedon 2006, eqs. 1-5; Sander, Snyder, Gortler & Hoppe 2001 (stretch).

#include "cald/param/metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/core/sphere.h"

namespace cald {
namespace {

// Ratios are kept inside these bounds so that a collapsed triangle gives a huge, finite number.
constexpr double min_ratio = 1e-12;
constexpr double max_ratio = 1e12;

double angle(const Eigen::Vector3d& at, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const Eigen::Vector3d x = b - at, y = c - at;
    return std::atan2(x.cross(y).norm(), x.dot(y));
}

}  // namespace

Eigen::Matrix2d planar_frame(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                             const Eigen::Vector3d& p2) {
    const Eigen::Vector3d e1 = p1 - p0, e2 = p2 - p0;
    const double l1 = e1.norm();
    const Eigen::Vector3d u = e1 / l1;
    const Eigen::Vector3d w = (e2 - e2.dot(u) * u).normalized();
    Eigen::Matrix2d m;
    m << l1, e2.dot(u), 0.0, e2.dot(w);
    return m;
}

Eigen::Vector2d triangle_stretch(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                 const Eigen::Vector3d& p2, const Eigen::Vector3d& q0,
                                 const Eigen::Vector3d& q1, const Eigen::Vector3d& q2) {
    const Eigen::Matrix2d source = planar_frame(p0, p1, p2);
    const Eigen::Matrix2d target = planar_frame(q0, q1, q2);
    const Eigen::Matrix2d jacobian = target * source.inverse();
    // Closed-form singular values of a 2x2 matrix.
    const double a = jacobian(0, 0), b = jacobian(0, 1), c = jacobian(1, 0), d = jacobian(1, 1);
    const double e = (a + d) / 2, f = (a - d) / 2, g = (c + b) / 2, h = (c - b) / 2;
    const double q = std::hypot(e, h), r = std::hypot(f, g);
    return {q + r, std::abs(q - r)};
}

DistortionMetrics distortion_metrics(const TriMesh& object, const Vertices& sphere,
                                     const DistortionMetricsOptions& options) {
    if (sphere.rows() != object.num_vertices()) {
        throw InvalidArgumentError("distortion_metrics: the map has " +
                                   std::to_string(sphere.rows()) + " points for " +
                                   std::to_string(object.num_vertices()) + " vertices");
    }
    const Eigen::VectorXd object_area_raw = face_areas(object);
    const double total_object = object_area_raw.sum();
    if (!(total_object > 0.0) || !std::isfinite(total_object)) {
        throw InvalidArgumentError("distortion_metrics: the object has no surface area");
    }
    // Scale the object to the area of the unit sphere, as the paper assumes for every measure.
    const double area_scale = 4.0 * std::numbers::pi / total_object;
    const double length_scale = std::sqrt(area_scale);
    const Eigen::VectorXd object_area = object_area_raw * area_scale;
    const Eigen::VectorXd sphere_area = spherical_face_areas(sphere, object.F);

    const Eigen::Index nf = object.num_faces();
    DistortionMetrics m;
    double total_sphere = 0.0;
    for (Eigen::Index f = 0; f < nf; ++f) total_sphere += std::abs(sphere_area(f));

    double ca = 0.0, ca_obj = 0.0, cs = 0.0, log_ratio = 0.0, angles = 0.0;
    for (Eigen::Index f = 0; f < nf; ++f) {
        const double a_sphere = sphere_area(f);
        if (!(a_sphere > 0.0)) ++m.flipped_triangles;
        const double magnitude = std::abs(a_sphere);
        const double ratio = std::clamp(
            object_area(f) > 0.0 ? magnitude / object_area(f) : max_ratio, min_ratio, max_ratio);
        const double symmetric = std::max(ratio, 1.0 / ratio);
        ca += symmetric * magnitude;
        ca_obj += symmetric * object_area(f);
        log_ratio += std::abs(std::log(ratio)) * object_area(f);

        const Eigen::Vector3d p0 = object.V.row(object.F(f, 0)).transpose() * length_scale;
        const Eigen::Vector3d p1 = object.V.row(object.F(f, 1)).transpose() * length_scale;
        const Eigen::Vector3d p2 = object.V.row(object.F(f, 2)).transpose() * length_scale;
        const Eigen::Vector3d q0 = sphere.row(object.F(f, 0)).transpose();
        const Eigen::Vector3d q1 = sphere.row(object.F(f, 1)).transpose();
        const Eigen::Vector3d q2 = sphere.row(object.F(f, 2)).transpose();

        // Stretch to the chord triangle, rescaled to the spherical triangle's area.
        const double chord_area = 0.5 * (q1 - q0).cross(q2 - q0).norm();
        Eigen::Vector2d s = triangle_stretch(p0, p1, p2, q0, q1, q2);
        if (chord_area > 0.0) s *= std::sqrt(magnitude / chord_area);
        const double big = std::isfinite(s(0)) ? std::clamp(s(0), min_ratio, max_ratio) : max_ratio;
        const double small =
            std::isfinite(s(1)) ? std::clamp(s(1), min_ratio, max_ratio) : min_ratio;
        cs += (big * big + 1.0 / (small * small)) * magnitude;
        m.worst_length_distortion = std::max({m.worst_length_distortion, big, 1.0 / small});

        if (!options.angle_distortion) continue;
        const double object_angles[3] = {angle(p0, p1, p2), angle(p1, p2, p0), angle(p2, p0, p1)};
        const double sphere_angles[3] = {spherical_corner_angle(q0, q1, q2),
                                         spherical_corner_angle(q1, q2, q0),
                                         spherical_corner_angle(q2, q0, q1)};
        for (int k = 0; k < 3; ++k) angles += std::abs(object_angles[k] - sphere_angles[k]);
    }
    const double total_obj = object_area.sum();
    m.area_distortion = total_sphere > 0.0 ? ca / total_sphere : max_ratio;
    m.area_distortion_object_weighted = ca_obj / total_obj;
    m.length_distortion = total_sphere > 0.0 ? std::sqrt(cs / (2.0 * total_sphere)) : max_ratio;
    m.mean_abs_log_area_ratio = log_ratio / total_obj;
    m.angle_distortion_deg =
        nf > 0 && options.angle_distortion
            ? angles / (3.0 * static_cast<double>(nf)) * 180.0 / std::numbers::pi
            : 0.0;
    return m;
}

}  // namespace cald
