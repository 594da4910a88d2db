#include <gtest/gtest.h>

#include <numbers>
#include <string>

#include "cald/core/errors.h"
#include "cald/core/genus_zero_mesh.h"
#include "cald/core/shapes.h"
#include "cald/core/sphere.h"
#include "cald/param/authalic.h"
#include "cald/param/bijectivity.h"
#include "cald/param/progressive_map.h"
#include "support/hedgehog.h"

namespace cald {
namespace {

void expect_on_unit_sphere(const Vertices& points) {
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
        ASSERT_NEAR(points.row(i).norm(), 1.0, 1e-12) << "vertex " << i;
    }
}

TEST(ProgressiveMapTest, PutsBackEveryVertexOfAnEllipsoidOneToOne) {
    const GenusZeroMesh mesh(ellipsoid({3.0, 1.0, 0.6}, 3));
    const ProgressiveMap map = progressive_sphere_map(mesh);
    EXPECT_EQ(map.base_vertices, 4);
    EXPECT_TRUE(map.certificate.bijective());
    EXPECT_NEAR(map.certificate.total_area, 4.0 * std::numbers::pi, 1e-9);
    expect_on_unit_sphere(map.points);
    EXPECT_GT(map.levels, 0);
}

TEST(ProgressiveMapTest, SplitsAloneKeepTheMapOneToOne) {
    // No descent at any level and none at any vertex: only the placement inside each split's
    // wedge stands between the map and a fold.
    const GenusZeroMesh mesh(cube(6));
    ProgressiveMapOptions o;
    o.level_iterations = 0;
    o.placement_steps = 0;
    const ProgressiveMap map = progressive_sphere_map(mesh, o);
    EXPECT_TRUE(map.certificate.bijective());
    EXPECT_EQ(map.level_iterations, 0);
}

TEST(ProgressiveMapTest, MapsTheSpikesThatDefeatTheTutteStart) {
    const GenusZeroMesh mesh(test::hedgehog());
    ASSERT_THROW((void)tutte_sphere_map(mesh), NumericalError);
    const ProgressiveMap map = progressive_sphere_map(mesh);
    EXPECT_TRUE(map.certificate.bijective());
    expect_on_unit_sphere(map.points);
}

TEST(ProgressiveMapTest, TheTetrahedronIsItsOwnBase) {
    const GenusZeroMesh mesh(tetrahedron());
    const ProgressiveMap map = progressive_sphere_map(mesh);
    EXPECT_TRUE(map.certificate.bijective());
    EXPECT_EQ(map.levels, 0);
}

TEST(ProgressiveMapTest, SameInputGivesTheSameMapBitForBit) {
    const GenusZeroMesh mesh(ellipsoid({1.0, 2.5, 0.8}, 2));
    const ProgressiveMap a = progressive_sphere_map(mesh);
    const ProgressiveMap b = progressive_sphere_map(mesh);
    EXPECT_EQ(a.points, b.points);
}

TEST(ProgressiveMapTest, OutOfRangeOptionsAreRefused) {
    const GenusZeroMesh mesh(icosphere(1));
    ProgressiveMapOptions o;
    o.level_growth = 1.0;
    try {
        (void)progressive_sphere_map(mesh, o);
        FAIL() << "expected InvalidArgumentError";
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("progressive_sphere_map"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("level_growth"), std::string::npos);
    }
}

TEST(AuthalicStartTest, TheDefaultStartMapsTheSpikesThatDefeatTheTutteStart) {
    const GenusZeroMesh mesh(test::hedgehog());
    AuthalicOptions o;
    o.max_iterations = 20;
    const AuthalicResult r = authalic_map(mesh, o);
    EXPECT_EQ(r.start_projection, "progressive");
    EXPECT_TRUE(r.certificate.bijective());
}

TEST(AuthalicStartTest, TheTutteStartAloneFailsThereWithItsOwnError) {
    const GenusZeroMesh mesh(test::hedgehog());
    AuthalicOptions o;
    o.start_method = AuthalicStart::tutte;
    EXPECT_THROW((void)authalic_map(mesh, o), NumericalError);
}

TEST(AuthalicStartTest, TheProgressiveStartLowersTheEnergyItStartsFrom) {
    const GenusZeroMesh mesh(ellipsoid({4.0, 1.0, 0.8}, 3));
    AuthalicOptions o;
    o.max_iterations = 30;
    const AuthalicResult r = authalic_map(mesh, o);
    EXPECT_EQ(r.start_projection, "progressive");
    EXPECT_GT(r.start_levels, 0);
    EXPECT_TRUE(r.certificate.bijective());
    EXPECT_LT(r.history.back().energy, r.history.front().energy);
    EXPECT_LT(r.final_metrics.area_distortion, 1.05);
}

TEST(AuthalicDescentTest, RefusesAStartThatIsNotABijectionAndNamesTheFold) {
    const TriMesh s = icosphere(2);
    Vertices p = s.V;
    normalize_rows(p);
    p.col(0) *= -1.0;  // a mirror: every face folds
    try {
        (void)authalic_descent(s, p);
        FAIL() << "expected InvalidArgumentError";
    } catch (const InvalidArgumentError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("authalic_descent"), std::string::npos) << what;
        EXPECT_NE(what.find("320 folded faces, first face 0"), std::string::npos) << what;
    }
}

TEST(AuthalicDescentTest, RefusesAStartOfTheWrongSize) {
    const TriMesh s = icosphere(1);
    EXPECT_THROW((void)authalic_descent(s, Vertices::Zero(3, 3)), InvalidArgumentError);
}

}  // namespace
}  // namespace cald
