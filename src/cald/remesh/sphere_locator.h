#pragma once
// Point location on a spherical map: which spherical triangle contains a point of the sphere,
// and where in it.
//
// Based on: Shen & Makedon 2006, Section 3.3 (after Praun & Hoppe 2003): a point of the sphere
// belongs to the triangle whose chord triangle the ray from the centre through the point
// crosses, and its barycentric coordinates are those of the crossing ("gnomonic" barycentric
// coordinates): P_s = (a A_s + b B_s + c C_s) / |a A_s + b B_s + c C_s|, a + b + c = 1.
// A bounding-volume hierarchy over the spherical caps of the triangles makes a query cost about
// log n for a map without large triangles.

#include <vector>

#include <Eigen/Core>

#include "cald/core/trimesh.h"

namespace cald {

/// Where a point of the sphere lies on the map.
struct SphereHit {
    Eigen::Index face = -1;  ///< the containing triangle
    /// Gnomonic barycentric coordinates with respect to the face's three vertices, in its vertex
    /// order: non-negative (to rounding) and summing to 1.
    Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
};

/// A reusable point locator for one spherical map (sphere points, faces). Queries are const and
/// may run concurrently.
class SphereLocator {
  public:
    /// \param sphere one unit vector per vertex
    /// \param faces the map's triangles, all counter-clockwise seen from outside (or all
    ///        clockwise, as the map of an inward-facing mesh: the orientation is detected)
    /// \throw InvalidArgumentError if a face index is out of range, a point is not unit length
    ///        (the first offending vertex named), or there are no faces
    SphereLocator(const Vertices& sphere, const Faces& faces);

    /// The triangle that contains the direction (any non-zero vector; it is normalised). On an
    /// edge or a vertex one of the triangles that share it is returned, always the same one, and
    /// a point is never lost between triangles: if rounding leaves it outside every candidate,
    /// the triangle it is least outside of is returned. On a map with folded triangles, the
    /// triangle oriented the right way is preferred.
    /// \throw InvalidArgumentError if the direction is zero or not finite
    [[nodiscard]] SphereHit locate(const Eigen::Vector3d& direction) const;

    /// locate() for every row.
    [[nodiscard]] std::vector<SphereHit> locate_all(const Vertices& directions) const;

    [[nodiscard]] const Vertices& sphere() const { return sphere_; }
    [[nodiscard]] const Faces& faces() const { return faces_; }

  private:
    struct Node {
        Eigen::Vector3d lo = Eigen::Vector3d::Zero(),
                        hi = Eigen::Vector3d::Zero();  ///< box of the caps below
        int first = 0;  ///< leaf: first index into order_; inner: left child
        int count = 0;  ///< leaf: number of faces; inner: 0 (right child = left + 1)
    };
    /// Gnomonic coordinates of q in face f (unnormalised solution of [A B C] x = q, divided by
    /// its sum when positive) and the smallest of them: >= 0 inside.
    [[nodiscard]] double coordinates(Eigen::Index f, const Eigen::Vector3d& q,
                                     Eigen::Vector3d& barycentric) const;

    Vertices sphere_;
    Faces faces_;
    std::vector<Eigen::Vector3d> lo_, hi_;  ///< per-face cap bounding boxes
    std::vector<int> order_;
    std::vector<Node> nodes_;
    double orientation_ = 1.0;  ///< -1 for a map whose faces are clockwise seen from outside
};

/// The object point of a located sphere point: the barycentric combination of the object
/// triangle's vertices (the inverse map of Section 3.3).
[[nodiscard]] Eigen::Vector3d inverse_map(const TriMesh& object, const SphereHit& hit);

/// Per-vertex values (one row per vertex of the map, any number of columns) interpolated at the
/// hits, one row per hit.
[[nodiscard]] Eigen::MatrixXd interpolate(const Eigen::MatrixXd& values, const Faces& faces,
                                          const std::vector<SphereHit>& hits);

}  // namespace cald
