#pragma once
// Test shapes built in code, so tests and examples need no files. All closed shapes face outward.

#include <Eigen/Core>

#include "cald/core/trimesh.h"

namespace cald {

/// Unit icosphere: the icosahedron with each face split into 4^subdivisions triangles, vertices
/// projected onto the unit sphere; 10 * 4^s + 2 vertices.
/// \throw InvalidArgumentError if subdivisions is outside [0, 10]
[[nodiscard]] TriMesh icosphere(int subdivisions);
/// The icosphere scaled by radii along x, y, z.
[[nodiscard]] TriMesh ellipsoid(const Eigen::Vector3d& radii, int subdivisions);
/// The cube [-1, 1]^3 with each side an n by n grid of squares split into two triangles.
/// \throw InvalidArgumentError if n is outside [1, 1000]
[[nodiscard]] TriMesh cube(int n);
/// The regular tetrahedron inscribed in the unit sphere.
[[nodiscard]] TriMesh tetrahedron();
/// A torus about the z axis (genus 1): rings around the axis by segments around the tube.
/// \throw InvalidArgumentError if rings or segments < 3 or radii not 0 < minor < major
[[nodiscard]] TriMesh torus(double major_radius, double minor_radius, int rings, int segments);
/// Two icospheres that share one vertex: closed, one component, one non-manifold (pinched) vertex.
[[nodiscard]] TriMesh pinched_spheres(int subdivisions);
/// An icosphere with one face removed: open, one boundary loop of three edges.
[[nodiscard]] TriMesh open_sphere(int subdivisions);

}  // namespace cald
