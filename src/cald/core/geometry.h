#pragma once
// Basic measures of a triangle mesh. All take the mesh as given (no check), so they also serve
// check_mesh on broken input; non-finite coordinates give non-finite results.

#include <Eigen/Core>

#include "cald/core/trimesh.h"

namespace cald {

/// Area of each face (#F).
[[nodiscard]] Eigen::VectorXd face_areas(const TriMesh& mesh);
/// Lumped (barycentric) area of each vertex (#V): the sum of a third of the area of each face
/// it is a corner of; zero for a vertex used by no face. The areas sum to the surface area.
[[nodiscard]] Eigen::VectorXd lumped_vertex_areas(const TriMesh& mesh);
/// The same for given per-face values (#F), e.g. face areas scaled to another total: entry v is
/// the sum of face_area(f) / 3 over the faces f that have v as a corner.
[[nodiscard]] Eigen::VectorXd lumped_vertex_areas(const TriMesh& mesh,
                                                  const Eigen::VectorXd& face_area);
/// Unit normal of each face (#F by 3), zero for a face of zero area.
[[nodiscard]] Eigen::Matrix<double, Eigen::Dynamic, 3> face_normals(const TriMesh& mesh);
/// Area-weighted unit normal of each vertex (#V by 3), zero for a vertex used by no face.
[[nodiscard]] Eigen::Matrix<double, Eigen::Dynamic, 3> vertex_normals(const TriMesh& mesh);
/// Sum of face areas.
[[nodiscard]] double surface_area(const TriMesh& mesh);
/// Signed enclosed volume (divergence theorem); positive when the faces point outward.
[[nodiscard]] double signed_volume(const TriMesh& mesh);
/// Length of each edge of each face: entry (f, k) is |V(F(f, k+1)) - V(F(f, k))|.
[[nodiscard]] Eigen::Matrix<double, Eigen::Dynamic, 3> face_edge_lengths(const TriMesh& mesh);
/// Cotangent of the angle at each corner of each face (#F by 3): entry (f, k) is dot(x, y) /
/// |cross(x, y)| for the edges x, y from corner k to corners k + 1 and k + 2: the angle opposite
/// the edge from corner k + 1 to corner k + 2. Negative for an obtuse angle; not finite where
/// cross(x, y) = 0 (a face of zero area).
[[nodiscard]] Eigen::Matrix<double, Eigen::Dynamic, 3> corner_cotangents(const TriMesh& mesh);
/// The same for one corner: the cotangent of the angle at p in the triangle (p, q, r).
[[nodiscard]] double corner_cotangent(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                      const Eigen::Vector3d& r);
/// Area-weighted centroid of the surface.
[[nodiscard]] Eigen::Vector3d surface_centroid(const TriMesh& mesh);
/// Length of the diagonal of the axis-aligned bounding box of the vertices (0 for no vertex).
[[nodiscard]] double bounding_box_diagonal(const TriMesh& mesh);
/// Euclidean distance from p to the closed triangle (a, b, c); a degenerate triangle counts as
/// its edges.
[[nodiscard]] double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                             const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace cald
