// Based on: Van Oosterom & Strackee 1983 (solid angle); Badoiu & Clarkson 2003 (smallest
// enclosing ball, for many hemispheres). See sphere.h.

#include "cald/core/sphere.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>

namespace cald {

Eigen::Vector2d to_spherical(const Eigen::Vector3d& point) {
    const double r = point.norm();
    if (r == 0.0) return {0.0, 0.0};
    const double theta = std::acos(std::clamp(point.z() / r, -1.0, 1.0));
    double phi = std::atan2(point.y(), point.x());
    if (phi < 0.0) phi += 2.0 * std::numbers::pi;
    return {theta, phi};
}

Eigen::Vector3d from_spherical(double theta, double phi) {
    const double s = std::sin(theta);
    return {s * std::cos(phi), s * std::sin(phi), std::cos(theta)};
}

double spherical_orientation(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& c) {
    return a.dot((b - a).cross(c - a));
}

double solid_angle(double det, double denominator) {
    // For the small triangles of a fine map det / denominator is tiny, and the series
    // (solid_angle_series) equals atan2 to rounding at a fraction of libm's cost: this is the
    // innermost call of local smoothing and of the authalic energy.
    if (denominator > 0.0) {
        const double t = det / denominator;
        if (std::abs(t) <= kSolidAngleSeriesLimit) return solid_angle_series(t);
    }
    return 2.0 * std::atan2(det, denominator);
}

double spherical_triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
    return solid_angle(spherical_orientation(a, b, c), 1.0 + a.dot(b) + b.dot(c) + c.dot(a));
}

Eigen::VectorXd spherical_face_areas(const Vertices& sphere, const Faces& faces) {
    Eigen::VectorXd areas(faces.rows());
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
        areas(f) = spherical_triangle_area(sphere.row(faces(f, 0)), sphere.row(faces(f, 1)),
                                           sphere.row(faces(f, 2)));
    }
    return areas;
}

double spherical_corner_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              const Eigen::Vector3d& c) {
    // Tangents at a of the arcs towards b and c; their angle is the corner angle.
    const Eigen::Vector3d tb = b - a.dot(b) * a;
    const Eigen::Vector3d tc = c - a.dot(c) * a;
    return std::atan2(tb.cross(tc).norm(), tb.dot(tc));
}

Eigen::Matrix3d rotation_to_north_pole(const Eigen::Vector3d& from) {
    const Eigen::Vector3d north = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d p = from.normalized();
    const Eigen::Vector3d axis = p.cross(north);
    const double s = axis.norm();
    const double c = p.dot(north);
    if (s < 1e-15) {
        return c > 0.0
                   ? Eigen::Matrix3d::Identity()
                   : Eigen::Matrix3d(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
    }
    return Eigen::AngleAxisd(std::atan2(s, c), axis / s).toRotationMatrix();
}

Eigen::Vector3d hemispheres_centre(std::span<const Eigen::Vector3d> normals) {
    // The smallest cap holding the normals touches two of them (its axis their midpoint) or
    // three (its axis their circumcircle's): try every pair and triple, keep the smallest cap
    // that holds them all. Its axis p has the largest min p . n; if that is not positive, the
    // normals need a hemisphere or more and the intersection is empty.
    const std::size_t n = normals.size();
    Eigen::Vector3d best = Eigen::Vector3d::Zero();
    double best_depth = 0.0;
    const auto consider = [&](Eigen::Vector3d axis, std::size_t on) {
        const double length = axis.norm();
        if (!(length > 0.0)) return;
        axis /= length;
        if (axis.dot(normals[on]) < 0.0) axis = -axis;
        const double depth = axis.dot(normals[on]);
        if (!(depth > best_depth)) return;
        for (std::size_t k = 0; k < n; ++k) {
            if (axis.dot(normals[k]) < depth - 1e-12) return;
        }
        best = axis;
        best_depth = depth;
    };
    if (n == 1) {
        consider(normals[0], 0);
    } else if (n > kExactHemispheres) {
        // Too many for the O(n^4) search: the centre of the normals' smallest enclosing ball by
        // Badoiu-Clarkson steps (step towards the farthest normal by 1 / (k + 1); within a
        // relative 1 / sqrt(k) of the smallest ball after k steps).
        Eigen::Vector3d x = normals.front();
        for (int k = 1; k <= 256; ++k) {
            std::size_t far = 0;
            double far_distance = -1.0;
            for (std::size_t i = 0; i < n; ++i) {
                const double d = (normals[i] - x).squaredNorm();
                if (d > far_distance) {
                    far_distance = d;
                    far = i;
                }
            }
            x += (normals[far] - x) / static_cast<double>(k + 1);
        }
        if (x.norm() > 0.0) best = x.normalized();
    } else {
        for (std::size_t a = 0; a < n; ++a) {
            for (std::size_t b = a + 1; b < n; ++b) {
                consider(normals[a] + normals[b], a);
                for (std::size_t c = b + 1; c < n; ++c) {
                    consider((normals[b] - normals[a]).cross(normals[c] - normals[a]), a);
                }
            }
        }
    }
    // The depth is the smallest p . n: a point in every open hemisphere by a margin above
    // rounding, or none.
    for (const Eigen::Vector3d& normal : normals) {
        if (!(best.dot(normal) > 1e-12)) return Eigen::Vector3d::Zero();
    }
    return best;
}

void normalize_rows(Vertices& points) {
    for (Eigen::Index v = 0; v < points.rows(); ++v) {
        const double n = points.row(v).norm();
        if (n > 0.0) points.row(v) /= n;
    }
}

}  // namespace cald
