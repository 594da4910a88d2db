#pragma once
// Points on the unit sphere: spherical coordinates in the convention of the spherical-harmonics
// literature (theta the colatitude in [0, pi], phi the longitude in [0, 2 pi)), rotations, and
// exact spherical-triangle measures.

#include <Eigen/Core>
#include <cstddef>
#include <span>

#include "cald/core/trimesh.h"

namespace cald {

/// (theta, phi) of a point; the point need not have unit length. At a pole phi is 0.
[[nodiscard]] Eigen::Vector2d to_spherical(const Eigen::Vector3d& point);
/// The unit vector at colatitude theta and longitude phi.
[[nodiscard]] Eigen::Vector3d from_spherical(double theta, double phi);

/// a . (b x c), computed as a . ((b - a) x (c - a)) so that it keeps its relative accuracy for
/// tiny triangles (the plain triple product of three nearly equal unit vectors cancels): the sign
/// is the triangle's orientation seen from outside, positive counter-clockwise.
[[nodiscard]] double spherical_orientation(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                           const Eigen::Vector3d& c);
/// 2 atan2(det, denominator), the solid angle of a spherical triangle from its triple product
/// and 1 + a.b + b.c + c.a (Van Oosterom & Strackee), with a fast exact path for small ones.
[[nodiscard]] double solid_angle(double det, double denominator);

/// The largest |det / denominator| for which solid_angle takes solid_angle_series.
inline constexpr double kSolidAngleSeriesLimit = 0.08;

/// solid_angle's fast path: for t = det / denominator with denominator > 0 and |t| <=
/// kSolidAngleSeriesLimit, 2 atan(t) by its odd Taylor series to t^13, which equals atan2 to
/// rounding there (the first term left out is below t^14 / 15 < 3e-17 relative). Inline, so
/// that a loop over many faces can run it in vector registers (authalic_energy.cpp).
[[nodiscard]] inline double solid_angle_series(double t) {
    const double t2 = t * t;
    const double series =
        1.0 +
        t2 * (-1.0 / 3.0 +
              t2 * (1.0 / 5.0 +
                    t2 * (-1.0 / 7.0 + t2 * (1.0 / 9.0 + t2 * (-1.0 / 11.0 + t2 * (1.0 / 13.0))))));
    return 2.0 * t * series;
}

/// Signed area of the spherical triangle with unit-vector corners a, b, c (its solid angle),
/// positive when a, b, c run counter-clockwise seen from outside. Van Oosterom & Strackee (1983):
/// tan(E / 2) = a . (b x c) / (1 + a . b + b . c + c . a).
[[nodiscard]] double spherical_triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                             const Eigen::Vector3d& c);

/// Signed spherical area of each face of a mesh whose vertices lie on the unit sphere.
[[nodiscard]] Eigen::VectorXd spherical_face_areas(const Vertices& sphere, const Faces& faces);

/// Interior angle at a of the spherical triangle a, b, c (the angle between the great-circle
/// arcs ab and ac), in radians.
[[nodiscard]] double spherical_corner_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                            const Eigen::Vector3d& c);

/// The rotation that takes the unit vector `from` to the north pole (0, 0, 1), turning about the
/// axis perpendicular to both (the identity for the north pole, a half turn about x for south).
[[nodiscard]] Eigen::Matrix3d rotation_to_north_pole(const Eigen::Vector3d& from);

/// The unit point deepest inside the intersection of the open hemispheres {x : x . n > 0} of
/// the unit normals n (the p that maximises min p . n: the axis of the smallest cap holding the
/// normals), or zero if the intersection is empty or its depth below about 1e-12. Exact up to
/// kExactHemispheres normals, by trying the caps through every pair and triple (O(n^4), meant
/// for a vertex's ring: a vertex placed there keeps every triangle of the ring positively
/// oriented, with the most room); beyond, the centre of their smallest enclosing ball by 256
/// Badoiu-Clarkson steps (2003), within about 1/16 of the cap's radius, which can miss a thin
/// intersection.
inline constexpr std::size_t kExactHemispheres = 24;
[[nodiscard]] Eigen::Vector3d hemispheres_centre(std::span<const Eigen::Vector3d> normals);

/// Each row scaled to unit length (rows of zero length are left as they are).
void normalize_rows(Vertices& points);

}  // namespace cald
