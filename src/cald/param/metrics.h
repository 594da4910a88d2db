#pragma once
// Distortion of a spherical map, every measure cald reports, computed in one place.
//
// Based on: Shen & Makedon 2006, Section 1.2: area distortion Ca (eq. 3), average length
// distortion Cs (eq. 4) and worst length distortion Cws (eq. 5), with the stretches of Sander et
// al. 2001. The object is scaled to total area 4 pi first, as the paper assumes; spherical
// triangle areas are exact (solid angles), not chord-triangle areas.

#include <cstddef>

#include "cald/core/trimesh.h"

namespace cald {

struct DistortionMetrics {
    /// Ca, eq. 3: mean over triangles of max(r, 1/r), r = sphere area / object area, weighted by
    /// sphere area. 1 for an area-preserving map.
    double area_distortion = 0.0;
    /// The same mean weighted by object area: it exposes regions squeezed to almost nothing on
    /// the sphere, which the sphere-area weights of eq. 3 hide.
    double area_distortion_object_weighted = 0.0;
    /// Cs, eq. 4: sqrt(sum (G^2 + 1/g^2) A(J(t)) / (2 A(J(M)))), G >= g the singular values of
    /// the map from each object triangle to its sphere triangle. 1 for an isometry.
    double length_distortion = 0.0;
    /// Cws, eq. 5: the largest max(G, 1/g) over all triangles.
    double worst_length_distortion = 0.0;
    /// Triangles whose sphere orientation is opposite to the object's (or of zero area).
    std::size_t flipped_triangles = 0;
    /// Object-area-weighted mean of |log r|: 0 for an area-preserving map.
    double mean_abs_log_area_ratio = 0.0;
    /// Mean absolute change of the corner angles, object triangle to spherical triangle, degrees:
    /// 0 for a conformal map (in the limit of fine meshes).
    double angle_distortion_deg = 0.0;
};

/// The larger of Ca and Ca_obj: area distortion however it is weighted (the bound the authalic
/// map's area target keeps, authalic.h).
[[nodiscard]] inline double worst_area_distortion(const DistortionMetrics& m) {
    return m.area_distortion > m.area_distortion_object_weighted
               ? m.area_distortion
               : m.area_distortion_object_weighted;
}

struct DistortionMetricsOptions {
    /// false: angle_distortion_deg is left at 0 (it costs six arc tangents per triangle; a
    /// caller that tracks Ca, Cs and flips per iteration does not need it). The other fields
    /// are the same either way, to the last bit.
    bool angle_distortion = true;
};

/// Distortion of the map that sends vertex i of `object` to row i of `sphere`.
/// \pre sphere has one unit-length row per object vertex; object faces point outward
/// \throw InvalidArgumentError if the sizes differ or the object has no area
[[nodiscard]] DistortionMetrics distortion_metrics(const TriMesh& object, const Vertices& sphere,
                                                   const DistortionMetricsOptions& options = {});

/// The triangle in a 2-D frame of its own plane: columns are p1 - p0 and p2 - p0, the first
/// along the x axis (so the matrix is upper triangular with a positive diagonal).
[[nodiscard]] Eigen::Matrix2d planar_frame(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                           const Eigen::Vector3d& p2);

/// Singular values (largest first) of the linear map that takes triangle (p0, p1, p2) to
/// (q0, q1, q2), each measured in its own plane. Non-finite when the source is degenerate.
[[nodiscard]] Eigen::Vector2d triangle_stretch(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                               const Eigen::Vector3d& p2, const Eigen::Vector3d& q0,
                                               const Eigen::Vector3d& q1,
                                               const Eigen::Vector3d& q2);

}  // namespace cald
