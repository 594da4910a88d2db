#pragma once
// Geometry images of a spherical map: the sphere unfolded onto a square through the octahedron,
// the object sampled on a regular N by N grid of that square, and the way back to a mesh.
//
// Based on: Praun & Hoppe 2003, "Spherical parametrization and remeshing" (ACM Transactions on
// Graphics 22(3), Section 5 and Figure 6): the octahedron's upper four faces fill the diamond
// |u| + |v| <= 1 of the square [-1, 1]^2 and its lower four faces the square's corners, folded
// over the diamond's edges. The square's boundary is glued to itself, (u, 1) ~ (-u, 1),
// (u, -1) ~ (-u, -1), (1, v) ~ (1, -v), (-1, v) ~ (-1, -v), and its four corners are one point,
// so a grid of the square is a closed genus-zero mesh. The grid samples the square's corners
// ("corner sampling", u_i = -1 + 2 i / (N - 1)), so that glued boundary samples are the same
// sphere point; with N odd (Praun & Hoppe use 2^k + 1) the octahedron's vertices and edges are
// on the grid and each grid cell lies in one octahedron face.
//
// Between the unit octahedron |x| + |y| + |z| = 1 and the unit sphere this file uses the central
// (radial) projection, which has a closed-form inverse; Praun & Hoppe optimise that map for
// stretch instead. The central projection samples the sphere about 3 sqrt(3) = 5.2 times more
// densely (per area) at the octahedron's vertices than at its face centres.
//
// Pixel (row r, column c) of an N by N image is at the square point
//   (u, v) = (-1 + 2 c / (N - 1), 1 - 2 r / (N - 1)),
// so that v points up in an image viewer; images are stored row-major, row r * N + c. The
// diamond's centre (u, v) = (0, 0) is +z, (1, 0) is +x, (0, 1) is +y, the corners are -z.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cald/core/trimesh.h"
#include "cald/remesh/sphere_locator.h"

namespace cald {

/// Smallest and largest geometry image size (pixels per side) the functions below accept.
inline constexpr int min_geometry_image_size = 3;
inline constexpr int max_geometry_image_size = 4097;

/// The sphere point of a square point (the octahedral map followed by the central projection).
/// \throw InvalidArgumentError if a coordinate is outside [-1, 1] or not finite
[[nodiscard]] Eigen::Vector3d octahedral_to_sphere(const Eigen::Vector2d& square);

/// The square point of a direction (any non-zero vector), the inverse of octahedral_to_sphere.
/// Where square points are glued, the one returned has u >= 0 on the edges v = +-1 and v >= 0 on
/// the edges u = +-1 (zero counts as positive, whatever its sign bit); -z gives (1, 1).
/// \throw InvalidArgumentError if the direction is zero or not finite
[[nodiscard]] Eigen::Vector2d sphere_to_octahedral(const Eigen::Vector3d& direction);

/// The square point of pixel (row, column) of a size by size geometry image.
/// \throw InvalidArgumentError if size is not valid (see geometry_image) or the pixel is outside
[[nodiscard]] Eigen::Vector2d geometry_image_square_point(int row, int column, int size);

/// The unit sphere direction of every pixel, row-major (size * size rows). Computed from integer
/// grid coordinates, so that glued boundary pixels get bitwise equal directions.
/// \throw InvalidArgumentError if size is not valid (see geometry_image)
[[nodiscard]] Vertices geometry_image_directions(int size);

/// An object sampled on the grid.
struct GeometryImage {
    int size = 0;        ///< N: the image has N by N pixels
    Vertices positions;  ///< N * N rows, pixel (r, c) in row r * N + c: points of the object
    Vertices normals;    ///< unit normals, same layout
};

/// Samples the object through its spherical map at every pixel: each pixel's direction is
/// located on the map and the object point is the gnomonic-barycentric combination of the object
/// triangle's corners (inverse_map). Normals are the object's area-weighted vertex normals,
/// interpolated the same way and normalised (the face normal where they cancel). Glued boundary
/// pixels are sampled once and copied, so they hold identical values.
/// \param object the surface; its vertex i is mapped to sphere row i, its faces are the map's
/// \param sphere one unit vector per object vertex
/// \param size N, odd, in [min_geometry_image_size, max_geometry_image_size]
/// \throw InvalidArgumentError if size is even or out of range, the vertex counts differ, or as
///        SphereLocator (a sphere point that is not unit length, a bad face index)
[[nodiscard]] GeometryImage geometry_image(const TriMesh& object, const Vertices& sphere, int size);

/// geometry_image() with a locator built once for several images of the same map. The locator's
/// faces must be the object's.
/// \throw InvalidArgumentError as geometry_image, or if the locator's vertex or face count
///        differs from the object's
[[nodiscard]] GeometryImage geometry_image(const TriMesh& object, const SphereLocator& locator,
                                           int size);

/// The connectivity of the grid as a closed genus-zero mesh.
struct GeometryImageGrid {
    int size = 0;
    /// 2 (N - 1)^2 triangles over the mesh vertices, counter-clockwise in (u, v), which is
    /// outward on the sphere. Each grid cell is split along the diagonal that follows the
    /// octahedron's edge |u| + |v| = 1 in its quadrant.
    Faces faces;
    /// The pixel (row-major index) each mesh vertex takes its value from: the first of its glued
    /// pixels in row-major order. N^2 - 2 N + 3 vertices, in increasing pixel order.
    std::vector<int> vertex_pixel;
    /// The mesh vertex of each pixel (N * N entries); glued pixels share one.
    std::vector<int> pixel_vertex;
};

/// The grid's connectivity for a size by size image.
/// \throw InvalidArgumentError if size is even or out of range
[[nodiscard]] GeometryImageGrid geometry_image_grid(int size);

/// The mesh of a geometry image: one vertex per group of glued pixels (the value of the group's
/// first pixel in row-major order), the grid's faces. On an image of a closed genus-zero object
/// it passes check_mesh unless samples coincide (a degenerate object or map).
/// \param positions size * size rows, row-major
/// \throw InvalidArgumentError if size is even or out of range, the row count is not
///        size * size, or a position used by the mesh is not finite (its pixel named)
[[nodiscard]] TriMesh geometry_image_to_mesh(const Vertices& positions, int size);

/// Unsigned 16-bit samples, three per row, laid out as an RGB image's pixels.
using Unorm16Values = Eigen::Matrix<std::uint16_t, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Values normalised to the box [lower, upper] per column and rounded to 16 bits:
/// q = round((x - lower) / (upper - lower) * 65535), values outside the box clamped; a column
/// whose box is empty (upper == lower) gives 0.
/// \throw InvalidArgumentError if a value or a bound is not finite (the row named) or
///        upper < lower
[[nodiscard]] Unorm16Values encode_unorm16(const Vertices& values, const Eigen::Vector3d& lower,
                                           const Eigen::Vector3d& upper);

/// The inverse of encode_unorm16: x = lower + q / 65535 * (upper - lower); the error is at most
/// half a quantum, (upper - lower) / 131070 per column, plus rounding.
[[nodiscard]] Vertices decode_unorm16(const Unorm16Values& values, const Eigen::Vector3d& lower,
                                      const Eigen::Vector3d& upper);

}  // namespace cald
