#pragma once
// A certificate that a spherical map is a bijection, checked from the map alone.
//
// Every face is mapped to the geodesic triangle of its three points. If every such triangle is
// positively oriented (counter-clockwise seen from outside, as the mesh's faces are), the map is a
// local homeomorphism away from the vertices and a branched covering of the sphere; its degree is
// the total spherical area over 4 pi. A branched covering of degree one has no branch points
// (Riemann-Hurwitz), so it is a homeomorphism. Hence: no folded face and total area 4 pi
// together prove that the map is one-to-one and onto.

#include <cstddef>

#include <Eigen/Core>

#include "cald/core/trimesh.h"

namespace cald {

struct MapCertificate {
    std::size_t folded_faces = 0;    ///< faces whose spherical orientation is not positive
    Eigen::Index first_folded = -1;  ///< the lowest-numbered of them, -1 if none
    double total_area = 0.0;         ///< sum of the signed spherical areas of the faces
    /// The degree of the covering, total_area / 4 pi rounded (meaningful when nothing folds).
    long degree = 0;
    /// No folded face and degree one: the map is a bijection of the sphere.
    [[nodiscard]] bool bijective() const { return folded_faces == 0 && degree == 1; }
};

/// Checks the map that sends vertex i to row i of `points` (unit vectors).
/// \pre every index of faces is a row of points
[[nodiscard]] MapCertificate certify_spherical_map(const Faces& faces, const Vertices& points);

}  // namespace cald
