#include <gtest/gtest.h>

#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/genus_zero_mesh.h"
#include "cald/core/shapes.h"
#include "cald/core/sphere.h"
#include "cald/param/authalic.h"
#include "cald/param/authalic_energy.h"
#include "cald/param/authalic_prepared.h"
#include "cald/param/bijectivity.h"
#include "cald/param/progressive_map.h"
#include "cald/param/sobolev_metric.h"
#include "support/hedgehog.h"
#include "support/threads.h"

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

TEST(ProgressiveMapTest, TheLevelsEndTwoGrowthStepsBelowTheFullMeshTheFirstOneStep) {
    // Levels at 200, 400, 800, ... up to #V / 4; the first one up to #V / 2.
    struct Case {
        int subdivisions;
        int vertices;
        int levels;
    };
    for (const Case c : {Case{2, 162, 0}, Case{3, 642, 1}, Case{4, 2562, 2}, Case{5, 10242, 4}}) {
        const GenusZeroMesh mesh(ellipsoid({2.0, 1.0, 0.5}, c.subdivisions));
        ASSERT_EQ(mesh.mesh().num_vertices(), c.vertices);
        ProgressiveMapOptions o;
        o.level_iterations = 1;
        const ProgressiveMap map = progressive_sphere_map(mesh, o);
        EXPECT_EQ(map.levels, c.levels) << c.vertices << " vertices";
        EXPECT_TRUE(map.certificate.bijective());
    }
}

TEST(ProgressiveMapTest, LevelsPreparedAheadGiveTheSameMapAsLevelsMadeInTurn) {
    // 2562 vertices: levels at 200 and 400 (and none within two doublings of the mesh).
    const GenusZeroMesh mesh(ellipsoid({2.0, 1.0, 0.5}, 4));
    ProgressiveMapOptions ahead, in_turn;
    in_turn.prepare_levels_ahead = false;
    const ProgressiveMap a =
        test::with_threads(2, [&] { return progressive_sphere_map(mesh, ahead); });
    const ProgressiveMap b =
        test::with_threads(2, [&] { return progressive_sphere_map(mesh, in_turn); });
    // One OpenMP thread makes them in turn too (AuthalicOptions::work_ahead).
    const ProgressiveMap c =
        test::with_threads(1, [&] { return progressive_sphere_map(mesh, ahead); });
    EXPECT_EQ(a.levels, 2);
    EXPECT_TRUE(a.levels_prepared_ahead);
    for (const ProgressiveMap* m : {&b, &c}) {
        EXPECT_FALSE(m->levels_prepared_ahead);
        EXPECT_EQ(a.levels, m->levels);
        EXPECT_EQ(a.level_iterations, m->level_iterations);
        EXPECT_EQ(a.points, m->points);
        // Made in turn, the levels' making is all waiting, and it takes time.
        EXPECT_GT(m->seconds_level_preparation, 0.0);
    }
}

/// Vertices go in at their ring's centroid (the kernel's centre only where the centroid folds
/// a face), and neither they nor their rings nor the levels may move.
ProgressiveMapOptions nothing_moves() {
    ProgressiveMapOptions o;
    o.level_iterations = 0;
    o.relax_sweeps = 0;
    o.relax_ratio = 0.0;
    o.placement_steps = 0;
    return o;
}

TEST(ProgressiveMapTest, SplitsPlacedTogetherGiveTheSameMapAsSplitsOneAtATime) {
    // The hedgehog's spikes squeeze fans, so batches also end at splits whose rings are moved.
    int relaxed = 0;
    for (const TriMesh& m : {ellipsoid({2.0, 1.0, 0.5}, 4), test::hedgehog()}) {
        const GenusZeroMesh mesh(m);
        ProgressiveMapOptions together, alone;
        alone.parallel_splits = false;
        const ProgressiveMap a = progressive_sphere_map(mesh, together);
        const ProgressiveMap b = progressive_sphere_map(mesh, alone);
        EXPECT_GT(a.batched_splits, mesh.mesh().num_vertices() / 2);
        EXPECT_EQ(b.batched_splits, 0);
        EXPECT_EQ(a.relaxed_splits, b.relaxed_splits);
        EXPECT_EQ(a.rescues, b.rescues);
        EXPECT_EQ(a.level_iterations, b.level_iterations);
        EXPECT_EQ(a.points, b.points);
        relaxed += a.relaxed_splits;
    }
    EXPECT_GT(relaxed, 0);
    // A split that cannot be placed ends its batch and goes to the rescues: with nothing allowed
    // to move both paths stop at the same vertex.
    const GenusZeroMesh hedgehog(test::hedgehog());
    ProgressiveMapOptions o = nothing_moves();
    std::vector<std::string> errors;
    for (const bool together : {true, false}) {
        o.parallel_splits = together;
        try {
            (void)progressive_sphere_map(hedgehog, o);
            ADD_FAILURE() << "expected NumericalError";
        } catch (const NumericalError& e) {
            errors.emplace_back(e.what());
        }
    }
    ASSERT_EQ(errors.size(), 2u);
    EXPECT_EQ(errors[0], errors[1]);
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
    for (const bool sweeps : {false, true}) {
        o = ProgressiveMapOptions{};
        if (sweeps) {
            o.relax_sweeps = -1;
        } else {
            o.relax_ratio = -1.0;
        }
        try {
            (void)progressive_sphere_map(mesh, o);
            FAIL() << "expected InvalidArgumentError";
        } catch (const InvalidArgumentError& e) {
            EXPECT_NE(std::string(e.what()).find(sweeps ? "relax_sweeps" : "relax_ratio"),
                      std::string::npos);
        }
    }
    o = ProgressiveMapOptions{};
    o.placement_shape_weight = -0.1;
    try {
        (void)progressive_sphere_map(mesh, o);
        FAIL() << "expected InvalidArgumentError";
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("placement_shape_weight"), std::string::npos);
    }
}

TEST(ProgressiveMapTest, ThePlacementsWeighAnglesByTheirOwnWeight) {
    // The fans' angle weight is the placements' own: the map's weight alone (the energy of the
    // levels' descents) leaves them as they were, and theirs moves them.
    const GenusZeroMesh mesh(ellipsoid({2.0, 1.0, 0.5}, 3));
    ProgressiveMapOptions o;
    o.level_iterations = 0;
    const ProgressiveMap base = progressive_sphere_map(mesh, o);
    ProgressiveMapOptions other_map_weight = o;
    other_map_weight.shape_weight = 0.5;
    EXPECT_EQ(progressive_sphere_map(mesh, other_map_weight).points, base.points);
    ProgressiveMapOptions other_placement_weight = o;
    other_placement_weight.placement_shape_weight = 0.01;
    EXPECT_NE(progressive_sphere_map(mesh, other_placement_weight).points, base.points);
}

/// The smallest ratio of sphere to object area over the faces (object scaled to 4 pi).
double worst_area_ratio(const TriMesh& object, const Vertices& points) {
    const AuthalicEnergy energy(object, 0.0);
    double worst = std::numeric_limits<double>::infinity();
    for (Eigen::Index f = 0; f < object.num_faces(); ++f) {
        const double omega = spherical_triangle_area(points.row(object.F(f, 0)).transpose(),
                                                     points.row(object.F(f, 1)).transpose(),
                                                     points.row(object.F(f, 2)).transpose());
        worst = std::min(worst, omega / energy.object_areas()(f));
    }
    return worst;
}

TEST(ProgressiveMapTest, MovingTheRingsOfSqueezedSplitsOpensTheWorstFace) {
    // With no descent of whole levels, only the placement of each vertex and the moves of the
    // rings of squeezed ones stand between the spikes and faces of almost no area.
    const GenusZeroMesh mesh(test::hedgehog());
    ProgressiveMapOptions o;
    o.level_iterations = 0;
    o.relax_ratio = 0.0;
    const ProgressiveMap plain = progressive_sphere_map(mesh, o);
    EXPECT_EQ(plain.relaxed_splits, 0);
    o.relax_ratio = ProgressiveMapOptions{}.relax_ratio;
    const ProgressiveMap relaxed = progressive_sphere_map(mesh, o);
    EXPECT_GT(relaxed.relaxed_splits, 0);
    EXPECT_TRUE(relaxed.certificate.bijective());
    EXPECT_GT(worst_area_ratio(mesh.mesh(), relaxed.points),
              worst_area_ratio(mesh.mesh(), plain.points));
}

TEST(ProgressiveMapTest, ASplitThatNothingMayOpenIsAnErrorThatNamesTheVertex) {
    // With nothing allowed to move (nothing_moves) a spike's fan squeezes shut, the five rescues
    // can do nothing, and the error says so.
    const GenusZeroMesh mesh(test::hedgehog());
    ProgressiveMapOptions o = nothing_moves();
    try {
        (void)progressive_sphere_map(mesh, o);
        FAIL() << "expected NumericalError";
    } catch (const NumericalError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("progressive_sphere_map: vertex "), std::string::npos) << what;
        EXPECT_NE(what.find("cannot be put back"), std::string::npos) << what;
        EXPECT_NE(what.find("5 rescues"), std::string::npos) << what;
    }
    // The default moves open it.
    o = ProgressiveMapOptions{};
    o.level_iterations = 0;
    EXPECT_TRUE(progressive_sphere_map(mesh, o).certificate.bijective());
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

TEST(AuthalicDescentTest, ThePreparedDescentRefusesAStartOfTheWrongSizeAndSaysSo) {
    const TriMesh s = icosphere(1);
    const AuthalicEnergy energy(s, 0.01);
    const param_detail::FactoredMetric metric =
        param_detail::factor_sobolev_metric(s, energy.object_areas(), 1.0, "test");
    try {
        (void)param_detail::authalic_descent_prepared(s, energy, *metric.factor,
                                                      Vertices::Zero(3, 3), {});
        FAIL() << "expected InvalidArgumentError";
    } catch (const InvalidArgumentError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("3 points for " + std::to_string(s.num_vertices()) + " vertices"),
                  std::string::npos)
            << what;
    }
}

}  // namespace
}  // namespace cald
