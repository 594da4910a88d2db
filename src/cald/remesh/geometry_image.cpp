// Based on: Praun & Hoppe 2003, "Spherical parametrization and remeshing", Section 5: the
// octahedron unfolded onto the square, its boundary glued by the symmetry about each edge's
// midpoint, sampled at (2^k + 1)^2 grid points including the square's corners.

#include "cald/remesh/geometry_image.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"

namespace cald {
namespace {

// sign with sign(0) = +1, so that the glued points of the boundary (where the folded formula's
// zero factor meets the sign) come out the same whichever side they are approached from.
double sign_of(double x) { return x >= 0.0 ? 1.0 : -1.0; }
long long sign_of(long long x) { return x >= 0 ? 1 : -1; }

void check_size(const char* function, int size) {
    if (size < min_geometry_image_size || size > max_geometry_image_size) {
        throw InvalidArgumentError(std::string(function) + ": size " + std::to_string(size) +
                                   " is outside [" + std::to_string(min_geometry_image_size) +
                                   ", " + std::to_string(max_geometry_image_size) + "]");
    }
    if (size % 2 == 0) {
        throw InvalidArgumentError(
            std::string(function) + ": size " + std::to_string(size) +
            " is even; the octahedral grid needs an odd size such as 2^k + 1 (e.g. " +
            std::to_string(size + 1) +
            "), so that the octahedron's vertices and edges fall on samples and the glued "
            "boundary samples pair up");
    }
}

// The point of the unit octahedron (scaled by m) of pixel (row, column), from integers so that
// glued pixels give exactly the same point. a and b are the numerators of u = a / m, v = b / m.
Eigen::Vector3d octahedron_point(int row, int column, int size) {
    const long long m = size - 1;
    const long long a = 2LL * column - m;
    const long long b = m - 2LL * row;
    const long long z = m - std::llabs(a) - std::llabs(b);
    if (z >= 0) return {static_cast<double>(a), static_cast<double>(b), static_cast<double>(z)};
    return {static_cast<double>(sign_of(a) * (m - std::llabs(b))),
            static_cast<double>(sign_of(b) * (m - std::llabs(a))), static_cast<double>(z)};
}

// The first of the pixels glued to (row, column), in row-major order: the corners are pixel 0,
// each edge's pixels pair up with their mirror images about the edge's midpoint.
int canonical_pixel(int row, int column, int size) {
    const int m = size - 1;
    const bool top = row == 0, bottom = row == m, left = column == 0, right = column == m;
    if ((top || bottom) && (left || right)) return 0;
    if (top || bottom) return row * size + std::min(column, m - column);
    if (left || right) return std::min(row, m - row) * size + column;
    return row * size + column;
}

}  // namespace

Eigen::Vector3d octahedral_to_sphere(const Eigen::Vector2d& square) {
    const double u = square(0), v = square(1);
    if (!(std::abs(u) <= 1.0) || !(std::abs(v) <= 1.0)) {
        throw InvalidArgumentError("octahedral_to_sphere: the point (" + std::to_string(u) + ", " +
                                   std::to_string(v) +
                                   ") is outside the square [-1, 1]^2 or not finite");
    }
    const double z = 1.0 - std::abs(u) - std::abs(v);
    Eigen::Vector3d p(u, v, z);
    if (z < 0.0) {
        // The corners of the square fold over the diamond's edges onto the lower faces. Adding
        // +0.0 turns a -0.0 into +0.0, so glued boundary points give bitwise equal results.
        p.x() = sign_of(u) * (1.0 - std::abs(v)) + 0.0;
        p.y() = sign_of(v) * (1.0 - std::abs(u)) + 0.0;
    }
    return p.normalized();
}

Eigen::Vector2d sphere_to_octahedral(const Eigen::Vector3d& direction) {
    const double l1 = direction.cwiseAbs().sum();
    if (!(l1 > 0.0) || !std::isfinite(l1)) {
        throw InvalidArgumentError("sphere_to_octahedral: the direction is zero or not finite");
    }
    // Central projection onto |x| + |y| + |z| = 1, then the unfolding.
    const Eigen::Vector3d p = direction / l1;
    if (p.z() >= 0.0) return {p.x(), p.y()};
    return {sign_of(p.x()) * (1.0 - std::abs(p.y())), sign_of(p.y()) * (1.0 - std::abs(p.x()))};
}

Eigen::Vector2d geometry_image_square_point(int row, int column, int size) {
    check_size("geometry_image_square_point", size);
    if (row < 0 || row >= size || column < 0 || column >= size) {
        throw InvalidArgumentError("geometry_image_square_point: pixel (" + std::to_string(row) +
                                   ", " + std::to_string(column) + ") is outside the " +
                                   std::to_string(size) + " by " + std::to_string(size) + " image");
    }
    const double m = size - 1;
    // Integer numerators keep mirrored pixels exact negatives of each other.
    return {(2.0 * column - m) / m, (m - 2.0 * row) / m};
}

Vertices geometry_image_directions(int size) {
    check_size("geometry_image_directions", size);
    Vertices directions(static_cast<Eigen::Index>(size) * size, 3);
    for (int r = 0; r < size; ++r) {
        for (int c = 0; c < size; ++c) {
            directions.row(static_cast<Eigen::Index>(r) * size + c) =
                octahedron_point(r, c, size).normalized().transpose();
        }
    }
    return directions;
}

GeometryImageGrid geometry_image_grid(int size) {
    check_size("geometry_image_grid", size);
    GeometryImageGrid grid;
    grid.size = size;
    const int pixels = size * size;
    grid.pixel_vertex.assign(static_cast<std::size_t>(pixels), -1);
    for (int r = 0; r < size; ++r) {
        for (int c = 0; c < size; ++c) {
            const int p = r * size + c;
            const int first = canonical_pixel(r, c, size);
            if (first == p) {
                grid.pixel_vertex[static_cast<std::size_t>(p)] =
                    static_cast<int>(grid.vertex_pixel.size());
                grid.vertex_pixel.push_back(p);
            } else {
                // The canonical pixel comes earlier in row-major order, so it is numbered.
                grid.pixel_vertex[static_cast<std::size_t>(p)] =
                    grid.pixel_vertex[static_cast<std::size_t>(first)];
            }
        }
    }
    const int m = size - 1;
    grid.faces.resize(2 * static_cast<Eigen::Index>(m) * m, 3);
    Eigen::Index f = 0;
    const auto vertex = [&](int r, int c) {
        return grid.pixel_vertex[static_cast<std::size_t>(r * size + c)];
    };
    for (int r = 0; r < m; ++r) {
        for (int c = 0; c < m; ++c) {
            // Corners of the cell: t = top (row r, larger v), b = bottom, l = left, r = right.
            const int tl = vertex(r, c), tr = vertex(r, c + 1);
            const int bl = vertex(r + 1, c), br = vertex(r + 1, c + 1);
            // The cell's quadrant from its centre (never on an axis, as m is even). Along
            // u + v = 1 (and -u - v = 1) the octahedron's edge runs from bottom-right to
            // top-left of the cells it crosses; along u - v = 1 and v - u = 1 from bottom-left
            // to top-right. Splitting every cell of a quadrant the same way keeps each triangle
            // inside one octahedron face, so a flat object face is sampled by flat triangles.
            const bool u_positive = 2 * c + 1 > m;
            const bool v_positive = 2 * r + 1 < m;
            // Counter-clockwise in (u, v) with v up: bottom-left, bottom-right, top-right,
            // top-left.
            if (u_positive == v_positive) {
                grid.faces.row(f++) << bl, br, tl;
                grid.faces.row(f++) << br, tr, tl;
            } else {
                grid.faces.row(f++) << bl, br, tr;
                grid.faces.row(f++) << bl, tr, tl;
            }
        }
    }
    return grid;
}

GeometryImage geometry_image(const TriMesh& object, const Vertices& sphere, int size) {
    check_size("geometry_image", size);
    if (object.num_vertices() != sphere.rows()) {
        throw InvalidArgumentError("geometry_image: the object has " +
                                   std::to_string(object.num_vertices()) +
                                   " vertices but its map " + std::to_string(sphere.rows()) +
                                   "; the sphere must be the map of this mesh, vertex for vertex");
    }
    return geometry_image(object, SphereLocator(sphere, object.F), size);
}

GeometryImage geometry_image(const TriMesh& object, const SphereLocator& locator, int size) {
    check_size("geometry_image", size);
    if (locator.sphere().rows() != object.num_vertices() ||
        locator.faces().rows() != object.num_faces()) {
        throw InvalidArgumentError(
            "geometry_image: the locator's map has " + std::to_string(locator.sphere().rows()) +
            " vertices and " + std::to_string(locator.faces().rows()) + " faces but the object " +
            std::to_string(object.num_vertices()) + " and " + std::to_string(object.num_faces()) +
            "; build it from the object's map and faces");
    }
    const GeometryImageGrid grid = geometry_image_grid(size);
    const auto samples = static_cast<Eigen::Index>(grid.vertex_pixel.size());

    // Glued pixels are one sphere point: sample each once.
    Vertices directions(samples, 3);
    for (Eigen::Index s = 0; s < samples; ++s) {
        const int p = grid.vertex_pixel[static_cast<std::size_t>(s)];
        directions.row(s) = octahedron_point(p / size, p % size, size).normalized().transpose();
    }
    const std::vector<SphereHit> hits = locator.locate_all(directions);
    const Eigen::MatrixXd normals_at_vertices = vertex_normals(object);
    const Eigen::MatrixXd normals = interpolate(normals_at_vertices, object.F, hits);
    const Eigen::MatrixXd face_normal = face_normals(object);

    GeometryImage image;
    image.size = size;
    const auto pixels = static_cast<Eigen::Index>(size) * size;
    image.positions.resize(pixels, 3);
    image.normals.resize(pixels, 3);
    Vertices sample_positions(samples, 3), sample_normals(samples, 3);
    for (Eigen::Index s = 0; s < samples; ++s) {
        const SphereHit& hit = hits[static_cast<std::size_t>(s)];
        sample_positions.row(s) = inverse_map(object, hit).transpose();
        Eigen::Vector3d n = normals.row(s).transpose();
        // Interpolated normals cancel only across a fold of the object; the face's own normal,
        // and failing that (a degenerate face) the sphere's, keeps every pixel a unit vector.
        if (!(n.norm() > 1e-12)) n = face_normal.row(hit.face).transpose();
        if (!(n.norm() > 1e-12)) n = directions.row(s).transpose();
        sample_normals.row(s) = n.normalized().transpose();
    }
    for (Eigen::Index p = 0; p < pixels; ++p) {
        const Eigen::Index s = grid.pixel_vertex[static_cast<std::size_t>(p)];
        image.positions.row(p) = sample_positions.row(s);
        image.normals.row(p) = sample_normals.row(s);
    }
    return image;
}

TriMesh geometry_image_to_mesh(const Vertices& positions, int size) {
    check_size("geometry_image_to_mesh", size);
    const auto pixels = static_cast<Eigen::Index>(size) * size;
    if (positions.rows() != pixels) {
        throw InvalidArgumentError("geometry_image_to_mesh: " + std::to_string(positions.rows()) +
                                   " positions for a " + std::to_string(size) + " by " +
                                   std::to_string(size) + " image, which has " +
                                   std::to_string(pixels));
    }
    GeometryImageGrid grid = geometry_image_grid(size);
    TriMesh mesh;
    mesh.V.resize(static_cast<Eigen::Index>(grid.vertex_pixel.size()), 3);
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
        const int p = grid.vertex_pixel[static_cast<std::size_t>(v)];
        if (!positions.row(p).allFinite()) {
            throw InvalidArgumentError("geometry_image_to_mesh: pixel (" +
                                       std::to_string(p / size) + ", " + std::to_string(p % size) +
                                       ") (row, column) is not finite");
        }
        mesh.V.row(v) = positions.row(p);
    }
    mesh.F = std::move(grid.faces);
    return mesh;
}

Unorm16Values encode_unorm16(const Vertices& values, const Eigen::Vector3d& lower,
                             const Eigen::Vector3d& upper) {
    if (!lower.allFinite() || !upper.allFinite()) {
        throw InvalidArgumentError("encode_unorm16: the box is not finite");
    }
    for (int k = 0; k < 3; ++k) {
        if (upper(k) < lower(k)) {
            throw InvalidArgumentError("encode_unorm16: the box's upper bound " +
                                       std::to_string(upper(k)) + " is below its lower bound " +
                                       std::to_string(lower(k)) + " in column " +
                                       std::to_string(k));
        }
    }
    Unorm16Values out(values.rows(), 3);
    for (Eigen::Index i = 0; i < values.rows(); ++i) {
        if (!values.row(i).allFinite()) {
            throw InvalidArgumentError("encode_unorm16: row " + std::to_string(i) +
                                       " is not finite");
        }
        for (int k = 0; k < 3; ++k) {
            const double extent = upper(k) - lower(k);
            const double t =
                extent > 0.0 ? std::clamp((values(i, k) - lower(k)) / extent, 0.0, 1.0) : 0.0;
            out(i, k) = static_cast<std::uint16_t>(std::lround(t * 65535.0));
        }
    }
    return out;
}

Vertices decode_unorm16(const Unorm16Values& values, const Eigen::Vector3d& lower,
                        const Eigen::Vector3d& upper) {
    Vertices out(values.rows(), 3);
    for (Eigen::Index i = 0; i < values.rows(); ++i) {
        for (int k = 0; k < 3; ++k) {
            out(i, k) = lower(k) + (upper(k) - lower(k)) * (values(i, k) / 65535.0);
        }
    }
    return out;
}

}  // namespace cald
