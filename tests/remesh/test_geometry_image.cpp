// Geometry images: the octahedral map and its inverse, the grid as a closed mesh, sampling an
// object through its map, and the round trip through the image files back to a mesh.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <random>
#include <set>
#include <string>

#include "cald/core/check.h"
#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/core/shapes.h"
#include "cald/io/image_io.h"
#include "cald/remesh/geometry_image.h"
#include "support/test_data.h"

namespace cald {
namespace {

template <class Error, class F>
std::string message_of(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "another exception: " << e.what();
        return {};
    }
    ADD_FAILURE() << "no exception";
    return {};
}

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

// The representative sphere_to_octahedral returns for a square point, by the header's rule.
Eigen::Vector2d canonical(const Eigen::Vector2d& s) {
    const double u = s(0), v = s(1);
    if (std::abs(u) == 1.0 && std::abs(v) == 1.0) return {1.0, 1.0};
    if (std::abs(v) == 1.0) return {std::abs(u), v};
    if (std::abs(u) == 1.0) return {u, std::abs(v)};
    return s;
}

// Is q on the chord polyhedron of the unit-sphere mesh `sphere`, i.e. in the cone of some face
// and on its plane? Brute force over the faces, independent of SphereLocator.
class ChordSurface {
  public:
    explicit ChordSurface(const TriMesh& sphere) {
        for (Eigen::Index f = 0; f < sphere.num_faces(); ++f) {
            Eigen::Matrix3d m;
            for (int k = 0; k < 3; ++k) m.col(k) = sphere.V.row(sphere.F(f, k)).transpose();
            inverses_.push_back(m.inverse());
        }
    }
    // |sum of the gnomonic coordinates - 1| in the face whose cone holds q: 0 on the surface.
    [[nodiscard]] double off_surface(const Eigen::Vector3d& q) const {
        double best_inside = -1e300, residual = 1e300;
        for (const Eigen::Matrix3d& inv : inverses_) {
            const Eigen::Vector3d x = inv * q;
            if (x.minCoeff() > best_inside) {
                best_inside = x.minCoeff();
                residual = std::abs(x.sum() - 1.0);
            }
        }
        EXPECT_GE(best_inside, -1e-12) << "no face's cone holds " << q.transpose();
        return residual;
    }

  private:
    std::vector<Eigen::Matrix3d> inverses_;
};

TEST(OctahedralMapTest, RoundTripsOnRandomPoints) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> square(-1.0, 1.0);
    std::normal_distribution<double> normal;
    for (int i = 0; i < 20000; ++i) {
        const Eigen::Vector2d s(square(rng), square(rng));
        const Eigen::Vector3d p = octahedral_to_sphere(s);
        EXPECT_NEAR(p.norm(), 1.0, 1e-15);
        EXPECT_LE((sphere_to_octahedral(p) - s).norm(), 1e-12) << s.transpose();

        const Eigen::Vector3d d(normal(rng), normal(rng), normal(rng));
        const Eigen::Vector2d t = sphere_to_octahedral(d);
        EXPECT_LE(t.cwiseAbs().maxCoeff(), 1.0);
        EXPECT_LE((octahedral_to_sphere(t) - d.normalized()).norm(), 1e-12) << d.transpose();
    }
}

TEST(OctahedralMapTest, RoundTripsOnTheSeamsTheAxesAndTheBoundary) {
    std::vector<Eigen::Vector2d> points;
    for (int i = 0; i <= 64; ++i) {
        const double t = -1.0 + 2.0 * i / 64.0;
        const double a = std::abs(t);
        // The diamond's edges |u| + |v| = 1, where the fold is, and points just either side.
        for (const double eps : {0.0, 1e-9, -1e-9}) {
            const double b = std::clamp(1.0 - a + eps, 0.0, 1.0);
            points.emplace_back(t, b);
            points.emplace_back(t, -b);
        }
        points.emplace_back(t, 0.0);  // the axes
        points.emplace_back(0.0, t);
        points.emplace_back(t, 1.0);  // the glued boundary
        points.emplace_back(t, -1.0);
        points.emplace_back(1.0, t);
        points.emplace_back(-1.0, t);
    }
    for (const Eigen::Vector2d& s : points) {
        const Eigen::Vector2d back = sphere_to_octahedral(octahedral_to_sphere(s));
        EXPECT_LE((back - canonical(s)).norm(), 1e-12)
            << s.transpose() << " -> " << back.transpose();
    }
}

TEST(OctahedralMapTest, GluedBoundaryPointsAreOneSpherePoint) {
    for (int i = 0; i <= 100; ++i) {
        const double t = i / 100.0;
        EXPECT_EQ(octahedral_to_sphere({t, 1.0}), octahedral_to_sphere({-t, 1.0})) << t;
        EXPECT_EQ(octahedral_to_sphere({t, -1.0}), octahedral_to_sphere({-t, -1.0})) << t;
        EXPECT_EQ(octahedral_to_sphere({1.0, t}), octahedral_to_sphere({1.0, -t})) << t;
        EXPECT_EQ(octahedral_to_sphere({-1.0, t}), octahedral_to_sphere({-1.0, -t})) << t;
    }
    for (const Eigen::Vector2d& corner : {Eigen::Vector2d(1, 1), Eigen::Vector2d(1, -1),
                                          Eigen::Vector2d(-1, 1), Eigen::Vector2d(-1, -1)}) {
        EXPECT_EQ(octahedral_to_sphere(corner), Eigen::Vector3d(0, 0, -1)) << corner.transpose();
    }
}

TEST(OctahedralMapTest, OctahedronVerticesAreWhereTheHeaderSays) {
    EXPECT_EQ(octahedral_to_sphere({0, 0}), Eigen::Vector3d(0, 0, 1));
    EXPECT_EQ(octahedral_to_sphere({1, 0}), Eigen::Vector3d(1, 0, 0));
    EXPECT_EQ(octahedral_to_sphere({-1, 0}), Eigen::Vector3d(-1, 0, 0));
    EXPECT_EQ(octahedral_to_sphere({0, 1}), Eigen::Vector3d(0, 1, 0));
    EXPECT_EQ(octahedral_to_sphere({0, -1}), Eigen::Vector3d(0, -1, 0));
    EXPECT_EQ(geometry_image_square_point(0, 0, 5), Eigen::Vector2d(-1, 1));
    EXPECT_EQ(geometry_image_square_point(2, 2, 5), Eigen::Vector2d(0, 0));
    EXPECT_EQ(geometry_image_square_point(4, 3, 5), Eigen::Vector2d(0.5, -1));
}

TEST(OctahedralMapTest, RefusesPointsOutsideTheSquareAndZeroDirections) {
    EXPECT_TRUE(contains(message_of<InvalidArgumentError>([] {
                             (void)octahedral_to_sphere({1.5, 0.0});
                         }),
                         "octahedral_to_sphere: the point (1.5"));
    EXPECT_TRUE(contains(message_of<InvalidArgumentError>([] {
                             (void)octahedral_to_sphere({0.0, std::nan("")});
                         }),
                         "octahedral_to_sphere"));
    EXPECT_TRUE(contains(message_of<InvalidArgumentError>(
                             [] { (void)sphere_to_octahedral(Eigen::Vector3d::Zero()); }),
                         "sphere_to_octahedral: the direction is zero"));
    EXPECT_TRUE(contains(message_of<InvalidArgumentError>([] {
                             (void)sphere_to_octahedral({INFINITY, 0.0, 1.0});
                         }),
                         "not finite"));
}

TEST(GeometryImageGridTest, IsAClosedGenusZeroOutwardMeshOfTheExpectedSize) {
    for (const int n : {3, 5, 9, 17, 65}) {
        const TriMesh mesh = geometry_image_to_mesh(geometry_image_directions(n), n);
        EXPECT_EQ(mesh.num_vertices(), n * n - 2 * n + 3) << n;
        EXPECT_EQ(mesh.num_faces(), 2 * (n - 1) * (n - 1)) << n;
        const MeshReport report = check_mesh(mesh);
        EXPECT_TRUE(report.can_map_to_sphere) << n << "\n" << describe_problems(report);
        EXPECT_EQ(report.orientation, "outward") << n;
        EXPECT_EQ(report.genus, 0) << n;
        EXPECT_EQ(report.coincident_vertices, 0u) << n;
    }
}

TEST(GeometryImageGridTest, SizeThreeIsTheOctahedron) {
    const TriMesh mesh = geometry_image_to_mesh(geometry_image_directions(3), 3);
    ASSERT_EQ(mesh.num_vertices(), 6);
    std::set<std::vector<double>> points;
    for (Eigen::Index v = 0; v < 6; ++v) {
        points.insert({mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2)});
    }
    const std::set<std::vector<double>> axes = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                                {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
    EXPECT_EQ(points, axes);
    EXPECT_NEAR(signed_volume(mesh), 4.0 / 3.0, 1e-15);
}

TEST(GeometryImageGridTest, EveryTriangleLiesInOneOctahedronFace) {
    for (const int n : {5, 17, 33}) {
        const TriMesh mesh = geometry_image_to_mesh(geometry_image_directions(n), n);
        for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
            // Corners in one closed octant: no coordinate positive at one corner and negative at
            // another.
            for (int k = 0; k < 3; ++k) {
                double lo = 0.0, hi = 0.0;
                for (int c = 0; c < 3; ++c) {
                    lo = std::min(lo, mesh.V(mesh.F(f, c), k));
                    hi = std::max(hi, mesh.V(mesh.F(f, c), k));
                }
                EXPECT_FALSE(lo < -1e-15 && hi > 1e-15)
                    << "size " << n << " face " << f << " axis " << k;
            }
        }
    }
}

TEST(GeometryImageGridTest, GluedPixelsShareAVertexAndTakeTheFirstPixel) {
    const int n = 9, m = n - 1;
    const GeometryImageGrid grid = geometry_image_grid(n);
    const auto vertex = [&](int r, int c) {
        return grid.pixel_vertex[static_cast<std::size_t>(r * n + c)];
    };
    for (int i = 0; i < n; ++i) {
        EXPECT_EQ(vertex(0, i), vertex(0, m - i));
        EXPECT_EQ(vertex(m, i), vertex(m, m - i));
        EXPECT_EQ(vertex(i, 0), vertex(m - i, 0));
        EXPECT_EQ(vertex(i, m), vertex(m - i, m));
    }
    EXPECT_EQ(vertex(0, 0), 0);
    EXPECT_EQ(vertex(m, m), 0);
    for (std::size_t v = 0; v < grid.vertex_pixel.size(); ++v) {
        const int p = grid.vertex_pixel[v];
        EXPECT_EQ(grid.pixel_vertex[static_cast<std::size_t>(p)], static_cast<int>(v));
        if (v > 0) {
            EXPECT_GT(p, grid.vertex_pixel[v - 1]);
        }
    }
    // Glued pixels are the same sphere point, bitwise.
    const Vertices d = geometry_image_directions(n);
    for (int p = 0; p < n * n; ++p) {
        const int first = grid.vertex_pixel[static_cast<std::size_t>(
            grid.pixel_vertex[static_cast<std::size_t>(p)])];
        EXPECT_EQ(d.row(p), d.row(first)) << p;
    }
}

TEST(GeometryImageGridTest, RefusesEvenOrOutOfRangeSizesAndBadPositions) {
    std::string e = message_of<InvalidArgumentError>([] { (void)geometry_image_grid(512); });
    EXPECT_TRUE(contains(e, "geometry_image_grid: size 512 is even")) << e;
    EXPECT_TRUE(contains(e, "513")) << e;
    e = message_of<InvalidArgumentError>([] { (void)geometry_image_grid(1); });
    EXPECT_TRUE(contains(e, "size 1 is outside [3, 4097]")) << e;
    e = message_of<InvalidArgumentError>([] { (void)geometry_image_directions(4099); });
    EXPECT_TRUE(contains(e, "geometry_image_directions: size 4099")) << e;
    e = message_of<InvalidArgumentError>(
        [] { (void)geometry_image_to_mesh(geometry_image_directions(5), 7); });
    EXPECT_TRUE(contains(e, "geometry_image_to_mesh: 25 positions for a 7 by 7 image")) << e;
    Vertices bad = geometry_image_directions(5);
    bad(2 * 5 + 3, 1) = std::nan("");
    e = message_of<InvalidArgumentError>([&] { (void)geometry_image_to_mesh(bad, 5); });
    EXPECT_TRUE(contains(e, "pixel (2, 3)")) << e;
    e = message_of<InvalidArgumentError>([] { (void)geometry_image_square_point(5, 0, 5); });
    EXPECT_TRUE(contains(e, "pixel (5, 0) is outside the 5 by 5 image")) << e;
}

TEST(GeometryImageTest, IdentityMapOfAnIcosphereGivesUnitPositionsWithinTheChordError) {
    const TriMesh sphere = icosphere(3);
    // The chord triangles are at least this far from the centre: the lower bound of |p|.
    double nearest_plane = 1.0;
    for (Eigen::Index f = 0; f < sphere.num_faces(); ++f) {
        const Eigen::Vector3d a = sphere.V.row(sphere.F(f, 0)).transpose();
        const Eigen::Vector3d b = sphere.V.row(sphere.F(f, 1)).transpose();
        const Eigen::Vector3d c = sphere.V.row(sphere.F(f, 2)).transpose();
        nearest_plane = std::min(nearest_plane, (b - a).cross(c - a).normalized().dot(a));
    }
    const int n = 65;
    const GeometryImage image = geometry_image(sphere, sphere.V, n);
    ASSERT_EQ(image.size, n);
    ASSERT_EQ(image.positions.rows(), n * n);
    const Vertices directions = geometry_image_directions(n);
    double shortest = 1.0;
    for (Eigen::Index p = 0; p < image.positions.rows(); ++p) {
        const Eigen::Vector3d x = image.positions.row(p).transpose();
        const Eigen::Vector3d d = directions.row(p).transpose();
        shortest = std::min(shortest, x.norm());
        EXPECT_LE(x.norm(), 1.0 + 1e-12) << p;
        EXPECT_GE(x.norm(), nearest_plane - 1e-12) << p;
        EXPECT_LE((x.normalized() - d).norm(), 1e-12) << p;  // sampled along its own ray
        EXPECT_NEAR(image.normals.row(p).norm(), 1.0, 1e-12) << p;
        EXPECT_GT(image.normals.row(p).dot(d.transpose()), std::cos(0.1)) << p;
    }
    EXPECT_LT(shortest, 1.0 - 1e-4);  // the flat triangles were sampled, not the sphere
}

struct EllipsoidCase {
    Eigen::Vector3d radii{1.0, 2.0, 3.0};
    int level = 2;
    TriMesh object = ellipsoid(radii, level);
    TriMesh sphere = icosphere(level);
};

TEST(GeometryImageTest, EllipsoidSamplesLieOnItsTrianglesAndTheMeshPassesTheCheck) {
    const EllipsoidCase e;
    const int n = 129;
    const GeometryImage image = geometry_image(e.object, e.sphere.V, n);
    const Vertices directions = geometry_image_directions(n);
    const ChordSurface chords(e.sphere);
    // Under the natural map the ellipsoid is the icosphere scaled by the radii, so a sample
    // divided by them lies on the icosphere's chord triangles, along its pixel's ray.
    for (Eigen::Index p = 0; p < image.positions.rows(); ++p) {
        const Eigen::Vector3d q = image.positions.row(p).transpose().cwiseQuotient(e.radii);
        EXPECT_LE(chords.off_surface(q), 1e-12) << p;
        EXPECT_LE((q.normalized() - directions.row(p).transpose()).norm(), 1e-12) << p;
        // The normal is unit and near the smooth ellipsoid's (gradient of sum (x_k / r_k)^2).
        const Eigen::Vector3d smooth = q.cwiseQuotient(e.radii).normalized();
        EXPECT_NEAR(image.normals.row(p).norm(), 1.0, 1e-12) << p;
        EXPECT_GT(image.normals.row(p).dot(smooth.transpose()), std::cos(0.25)) << p;
    }
    const TriMesh mesh = geometry_image_to_mesh(image.positions, n);
    EXPECT_EQ(mesh.num_vertices(), n * n - 2 * n + 3);
    const MeshReport report = check_mesh(mesh);
    EXPECT_TRUE(report.can_map_to_sphere) << describe_problems(report);
    EXPECT_EQ(report.orientation, "outward");
    // The volume of the resampled surface is close to the sampled one's (both inscribed).
    EXPECT_NEAR(signed_volume(mesh) / signed_volume(e.object), 1.0, 2e-3);
}

TEST(GeometryImageTest, GluedPixelsHoldIdenticalValuesAndSamplingIsDeterministic) {
    const EllipsoidCase e;
    const int n = 33;
    const GeometryImage a = geometry_image(e.object, e.sphere.V, n);
    const GeometryImage b = geometry_image(e.object, SphereLocator(e.sphere.V, e.object.F), n);
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.normals, b.normals);
    const GeometryImageGrid grid = geometry_image_grid(n);
    for (int p = 0; p < n * n; ++p) {
        const int first = grid.vertex_pixel[static_cast<std::size_t>(
            grid.pixel_vertex[static_cast<std::size_t>(p)])];
        EXPECT_EQ(a.positions.row(p), a.positions.row(first)) << p;
        EXPECT_EQ(a.normals.row(p), a.normals.row(first)) << p;
    }
}

TEST(GeometryImageTest, RefusesAMapOfAnotherMeshOrAnEvenSize) {
    const EllipsoidCase e;
    std::string m = message_of<InvalidArgumentError>(
        [&] { (void)geometry_image(e.object, icosphere(1).V, 33); });
    EXPECT_TRUE(contains(m, "geometry_image: the object has 162 vertices but its map 42")) << m;
    m = message_of<InvalidArgumentError>([&] { (void)geometry_image(e.object, e.sphere.V, 32); });
    EXPECT_TRUE(contains(m, "geometry_image: size 32 is even")) << m;
    m = message_of<InvalidArgumentError>([&] {
        const TriMesh other = icosphere(1);
        (void)geometry_image(e.object, SphereLocator(other.V, other.F), 33);
    });
    EXPECT_TRUE(contains(m, "the locator's map has 42 vertices")) << m;
    // An object given as its own "sphere" is refused by the locator, naming the vertex.
    m = message_of<InvalidArgumentError>([&] { (void)geometry_image(e.object, e.object.V, 33); });
    EXPECT_TRUE(contains(m, "sphere vertex 0")) << m;
}

// The round trip through the files, at the bounds the formats allow.
class GeometryImageFileTest : public ::testing::TestWithParam<int> {};

TEST_P(GeometryImageFileTest, PfmRoundTripStaysWithinFloatRounding) {
    const int n = GetParam();
    const EllipsoidCase e;
    const GeometryImage image = geometry_image(e.object, e.sphere.V, n);
    const test::TempDir dir;
    RgbFloatImage pfm;
    pfm.width = pfm.height = n;
    pfm.pixels = image.positions.cast<float>();
    write_pfm(dir / "g.pfm", pfm);
    const RgbFloatImage back = read_pfm(dir / "g.pfm");
    ASSERT_EQ(back.width, n);
    const TriMesh mesh = geometry_image_to_mesh(back.pixels.cast<double>(), n);
    const TriMesh exact = geometry_image_to_mesh(image.positions, n);
    EXPECT_TRUE(check_mesh(mesh).can_map_to_sphere);
    // Rounding a double to float moves each coordinate by at most 2^-24 of itself, so a vertex
    // moves by at most 2^-24 of its length off the sampled triangles.
    for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
        const double bound = std::ldexp(exact.V.row(v).norm(), -24);
        EXPECT_LE((mesh.V.row(v) - exact.V.row(v)).norm(), bound) << v;
    }
}

TEST_P(GeometryImageFileTest, PngRoundTripStaysWithinHalfAQuantumOfTheBox) {
    const int n = GetParam();
    const EllipsoidCase e;
    const GeometryImage image = geometry_image(e.object, e.sphere.V, n);
    const Eigen::Vector3d lo = image.positions.colwise().minCoeff().transpose();
    const Eigen::Vector3d hi = image.positions.colwise().maxCoeff().transpose();
    const test::TempDir dir;
    Rgb16Image png;
    png.width = png.height = n;
    png.pixels = encode_unorm16(image.positions, lo, hi);
    write_png16(dir / "g.png", png);
    const Rgb16Image back = read_png16(dir / "g.png");
    EXPECT_EQ(back.pixels, png.pixels);
    const TriMesh mesh = geometry_image_to_mesh(decode_unorm16(back.pixels, lo, hi), n);
    const TriMesh exact = geometry_image_to_mesh(image.positions, n);
    EXPECT_TRUE(check_mesh(mesh).can_map_to_sphere);
    const Eigen::Vector3d extent = hi - lo;
    const double rounding = 1e-14 * extent.maxCoeff();
    const double diagonal_bound = std::sqrt(3.0) / 2.0 * extent.maxCoeff() / 65535.0 + rounding;
    for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
        for (int k = 0; k < 3; ++k) {
            EXPECT_LE(std::abs(mesh.V(v, k) - exact.V(v, k)), extent(k) / 131070.0 + rounding)
                << v << " axis " << k;
        }
        EXPECT_LE((mesh.V.row(v) - exact.V.row(v)).norm(), diagonal_bound) << v;
    }
}

INSTANTIATE_TEST_SUITE_P(GeometryImage, GeometryImageFileTest, ::testing::Values(65, 129));

TEST(Unorm16Test, EncodesTheBoxEndsExactlyAndRefusesBadInput) {
    Vertices values(3, 3);
    values << -1, 0, 5, 1, 0, 7, 0, 0, 6;
    const Eigen::Vector3d lo(-1, 0, 5), hi(1, 0, 7);
    const Unorm16Values q = encode_unorm16(values, lo, hi);
    EXPECT_EQ(q(0, 0), 0);
    EXPECT_EQ(q(1, 0), 65535);
    EXPECT_EQ(q(2, 0), 32768);  // 0.5 * 65535 = 32767.5 rounds away from zero
    EXPECT_EQ(q(1, 1), 0);      // an empty box axis
    EXPECT_EQ(decode_unorm16(q, lo, hi).row(1), values.row(1));
    values(2, 2) = std::nan("");
    const std::string m =
        message_of<InvalidArgumentError>([&] { (void)encode_unorm16(values, lo, hi); });
    EXPECT_TRUE(contains(m, "encode_unorm16: row 2 is not finite")) << m;
}

}  // namespace
}  // namespace cald
