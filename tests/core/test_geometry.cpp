#include <gtest/gtest.h>

#include <numbers>

#include "cald/core/geometry.h"
#include "cald/core/shapes.h"

namespace cald {
namespace {

TEST(GeometryTest, CubeAreaAndVolumeAreExact) {
    const TriMesh m = cube(2);
    EXPECT_NEAR(surface_area(m), 24.0, 1e-12);
    EXPECT_NEAR(signed_volume(m), 8.0, 1e-12);
    EXPECT_NEAR(bounding_box_diagonal(m), 2.0 * std::sqrt(3.0), 1e-12);
    EXPECT_NEAR(surface_centroid(m).norm(), 0.0, 1e-12);
}

TEST(GeometryTest, FineIcosphereApproachesTheSphere) {
    const TriMesh m = icosphere(5);
    EXPECT_NEAR(surface_area(m), 4.0 * std::numbers::pi, 4.0 * std::numbers::pi * 2e-3);
    EXPECT_NEAR(signed_volume(m), 4.0 / 3.0 * std::numbers::pi, 4e-3 * 4.0);
}

TEST(GeometryTest, ReversedFacesNegateTheVolume) {
    TriMesh m = icosphere(2);
    const double v = signed_volume(m);
    m.F.col(1).swap(m.F.col(2));
    EXPECT_NEAR(signed_volume(m), -v, 1e-12);
}

TEST(GeometryTest, VertexNormalsOfASpherePointOutward) {
    const TriMesh m = icosphere(3);
    const auto n = vertex_normals(m);
    for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
        EXPECT_GT(n.row(v).dot(m.V.row(v)), 0.999);
    }
    const auto fn = face_normals(m);
    EXPECT_NEAR((fn.rowwise().norm().array() - 1.0).abs().maxCoeff(), 0.0, 1e-12);
}

TEST(GeometryTest, ZeroAreaFaceHasZeroNormal) {
    TriMesh m;
    m.V.resize(3, 3);
    m.V << 0, 0, 0, 1, 0, 0, 2, 0, 0;
    m.F.resize(1, 3);
    m.F << 0, 1, 2;
    EXPECT_EQ(face_normals(m).row(0).norm(), 0.0);
    EXPECT_EQ(face_areas(m)(0), 0.0);
    const auto lengths = face_edge_lengths(m);
    EXPECT_DOUBLE_EQ(lengths(0, 0), 1.0);
    EXPECT_DOUBLE_EQ(lengths(0, 2), 2.0);
}

TEST(GeometryTest, PointTriangleDistanceInsideOnEdgesAndAtCorners) {
    const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
    EXPECT_DOUBLE_EQ(point_triangle_distance({0.2, 0.2, 0.5}, a, b, c), 0.5);    // above the face
    EXPECT_DOUBLE_EQ(point_triangle_distance({0.5, -2.0, 0.0}, a, b, c), 2.0);   // beside edge ab
    EXPECT_DOUBLE_EQ(point_triangle_distance({-3.0, -4.0, 0.0}, a, b, c), 5.0);  // off corner a
    EXPECT_DOUBLE_EQ(point_triangle_distance({2.0, 0.0, 0.0}, a, b, b), 1.0);    // degenerate
}

}  // namespace
}  // namespace cald
