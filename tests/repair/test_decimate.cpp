// decimate: topology, orientation and shape survive; the refusals name what is wrong.

#include "cald/repair/decimate.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "cald/core/check.h"
#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "support/test_data.h"

namespace cald {
namespace {

class DecimatePlacementTest : public ::testing::TestWithParam<DecimatePlacement> {};

TEST_P(DecimatePlacementTest, IcosphereKeepsGenusZeroOrientationAndVolume) {
    const TriMesh sphere = icosphere(5);  // 10242 vertices
    DecimateOptions options;
    options.target_vertices = 500;
    options.placement = GetParam();
    const TriMesh small = decimate(sphere, options);
    EXPECT_LE(small.num_vertices(), 500);
    EXPECT_GE(small.num_vertices(), 450);
    const MeshReport r = check_mesh(small);
    EXPECT_TRUE(r.can_map_to_sphere) << describe_problems(r);
    EXPECT_EQ(r.genus, 0);
    EXPECT_EQ(r.boundary_edges, 0u);
    EXPECT_EQ(r.orientation, "outward");
    EXPECT_NEAR(signed_volume(small) / signed_volume(sphere), 1.0, 0.03);
    // Still on the sphere, roughly: the shape has not shrunk or bulged.
    const Eigen::ArrayXd radius = small.V.rowwise().norm().array();
    EXPECT_GT(radius.minCoeff(), 0.97);
    EXPECT_LT(radius.maxCoeff(), 1.03);
}

INSTANTIATE_TEST_SUITE_P(Placements, DecimatePlacementTest,
                         ::testing::Values(DecimatePlacement::garland_heckbert,
                                           DecimatePlacement::lindstrom_turk));

TEST(DecimateTest, TorusKeepsItsGenus) {
    const TriMesh t = torus(2.0, 0.7, 60, 30);
    DecimateOptions options;
    options.target_vertices = 300;
    const MeshReport r = check_mesh(decimate(t, options));
    EXPECT_EQ(r.genus, 1);
    EXPECT_EQ(r.boundary_edges, 0u);
    EXPECT_EQ(r.non_manifold_edges + r.non_manifold_vertices, 0u);
    EXPECT_EQ(r.orientation, "outward");
}

TEST(DecimateTest, InwardMeshStaysInward) {
    TriMesh m = icosphere(3);
    m.F.col(1).swap(m.F.col(2));
    DecimateOptions options;
    options.target_vertices = 100;
    EXPECT_EQ(check_mesh(decimate(m, options)).orientation, "inward");
}

TEST(DecimateTest, TargetAtOrAboveTheVertexCountIsANoOp) {
    const TriMesh m = icosphere(2);
    DecimateOptions options;
    options.target_vertices = static_cast<std::size_t>(m.num_vertices());
    const TriMesh same = decimate(m, options);
    EXPECT_EQ(same.V, m.V);
    EXPECT_EQ(same.F, m.F);
}

TEST(DecimateTest, DownToATetrahedron) {
    DecimateOptions options;
    options.target_vertices = 4;
    const TriMesh t = decimate(icosphere(2), options);
    const MeshReport r = check_mesh(t);
    EXPECT_EQ(r.genus, 0);
    EXPECT_EQ(r.boundary_edges, 0u);
    EXPECT_EQ(r.non_manifold_edges + r.non_manifold_vertices, 0u);
    EXPECT_LE(t.num_vertices(),
              12);  // the link condition may stop it early, never past a tetrahedron
    EXPECT_GE(t.num_vertices(), 4);
}

TEST(DecimateTest, RefusalsNameTheElement) {
    DecimateOptions options;
    options.target_vertices = 3;
    try {
        (void)decimate(icosphere(1), options);
        FAIL() << "no exception";
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("target_vertices"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("got 3"), std::string::npos) << e.what();
    }
    options.target_vertices = 10;
    try {
        (void)decimate(pinched_spheres(1), options);
        FAIL() << "no exception";
    } catch (const InvalidMeshError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("decimate: ", 0), 0u) << e.what();
        EXPECT_NE(std::string(e.what()).find("vertex"), std::string::npos) << e.what();
    }
    TriMesh flipped = icosphere(1);
    std::swap(flipped.F(6, 1), flipped.F(6, 2));
    EXPECT_THROW((void)decimate(flipped, options), InvalidMeshError);
    TriMesh repeated = icosphere(1);
    repeated.F(4, 1) = repeated.F(4, 0);
    try {
        (void)decimate(repeated, options);
        FAIL() << "no exception";
    } catch (const InvalidMeshError& e) {
        EXPECT_NE(std::string(e.what()).find("face 4"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)decimate(TriMesh{}, options), InvalidMeshError);
}

// A real surface of the size cald surface extracts, decimated to mapping size.
TEST(DecimateRealDataTest, BunnyKeepsItsTopologyAndShape) {
    CALD_REQUIRE_SHARED_DATA();
    const auto path = *test::shared_data() / "meshes" / "bunny_closed_cgal_37706v.off";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
    const TriMesh bunny = read_mesh(path).mesh;
    DecimateOptions options;
    options.target_vertices = 3000;
    const TriMesh small = decimate(bunny, options);
    const MeshReport r = check_mesh(small);
    EXPECT_TRUE(r.can_map_to_sphere) << describe_problems(r);
    EXPECT_LE(small.num_vertices(), 3000);
    EXPECT_NEAR(signed_volume(small) / signed_volume(bunny), 1.0, 0.02);
}

}  // namespace
}  // namespace cald
