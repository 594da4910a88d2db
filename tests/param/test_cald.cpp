#include <gtest/gtest.h>
#include <string>
#include <utility>

#include <numbers>

#include "cald/core/errors.h"
#include "cald/core/genus_zero_mesh.h"
#include "cald/core/shapes.h"
#include "cald/core/sphere.h"
#include "cald/core/topology.h"
#include "cald/io/mesh_io.h"
#include "cald/param/cald.h"
#include "cald/param/harmonic.h"
#include "cald/param/initial_map.h"
#include "cald/param/local_smoothing.h"
#include "support/test_data.h"

namespace cald {
namespace {

void expect_valid_sphere_map(const GenusZeroMesh& mesh, const Vertices& points) {
    ASSERT_EQ(points.rows(), mesh.mesh().num_vertices());
    EXPECT_NEAR((points.rowwise().norm().array() - 1.0).abs().maxCoeff(), 0.0, 1e-12);
    const Eigen::VectorXd areas = spherical_face_areas(points, mesh.mesh().F);
    EXPECT_NEAR(areas.sum(), 4.0 * std::numbers::pi, 1e-8);
    EXPECT_GT(areas.minCoeff(), 0.0);
}

TEST(InitialMapTest, EllipsoidMapCoversTheSphereWithPolesOnTheLongAxis) {
    const GenusZeroMesh mesh(ellipsoid({3.0, 1.5, 1.0}, 3));
    const InitialMap m = initial_map(mesh);
    // Algorithm 1 is not bijective by construction (two separate harmonic coordinates); the
    // smoothing steps and the untangling pass make the final map so. Here: unit points that
    // cover the sphere about once.
    EXPECT_NEAR((m.points.rowwise().norm().array() - 1.0).abs().maxCoeff(), 0.0, 1e-12);
    const Eigen::VectorXd areas = spherical_face_areas(m.points, mesh.mesh().F);
    EXPECT_NEAR(areas.sum(), 4.0 * std::numbers::pi, 1e-6);
    EXPECT_NE(m.north_pole, m.south_pole);
    EXPECT_GE(m.chosen, 0);
    EXPECT_LE(m.chosen, 2);
    EXPECT_EQ(m.area_distortion[m.chosen],
              *std::min_element(m.area_distortion.begin(), m.area_distortion.end()));
    // The poles lie at the ends of the long axis.
    EXPECT_NEAR(std::abs(mesh.mesh().V(m.north_pole, 0)), 3.0, 1e-9);
}

TEST(InitialMapTest, ChoiceOptionPicksTheMapItNames) {
    const GenusZeroMesh mesh(ellipsoid({3.0, 1.5, 1.0}, 3));
    const InitialMap first = initial_map(mesh, {.choice = InitialChoice::first});
    EXPECT_EQ(first.chosen, 0);
    EXPECT_EQ(first.points, first.variants[0]);
    const InitialMap length = initial_map(mesh, {.choice = InitialChoice::length});
    EXPECT_EQ(length.length_distortion[length.chosen],
              *std::min_element(length.length_distortion.begin(), length.length_distortion.end()));
    EXPECT_EQ(length.points, length.variants[length.chosen]);
    for (const double cs : length.length_distortion) EXPECT_GE(cs, 1.0);
}

TEST(CaldTest, SmoothingLowersAreaDistortionAndStaysBijective) {
    const GenusZeroMesh mesh(ellipsoid({2.5, 1.0, 0.8}, 3));
    const CaldResult r = cald_map(mesh);
    expect_valid_sphere_map(mesh, r.points);
    EXPECT_LT(r.final_metrics.area_distortion, r.initial_metrics.area_distortion);
    EXPECT_LT(r.final_metrics.area_distortion, 1.1);
    EXPECT_EQ(r.final_metrics.flipped_triangles, 0u);
    EXPECT_GE(r.history.size(), 2u);
}

TEST(CaldTest, SameInputGivesTheSameMapBitForBit) {
    const GenusZeroMesh mesh(ellipsoid({2.0, 1.0, 1.0}, 2));
    EXPECT_EQ(cald_map(mesh).points, cald_map(mesh).points);
}

TEST(CaldTest, InitOnlyReturnsTheInitialMap) {
    const GenusZeroMesh mesh(ellipsoid({2.0, 1.0, 1.0}, 2));
    CaldOptions options;
    options.init_only = true;
    const CaldResult r = cald_map(mesh, options);
    EXPECT_EQ(r.iterations, 0);
    // 162 vertices: refined before mapping; the input's vertices come first.
    ASSERT_GT(r.refined_object.num_vertices(), mesh.mesh().num_vertices());
    EXPECT_EQ(r.points, r.initial.points.topRows(mesh.mesh().num_vertices()));
}

TEST(CaldTest, InwardMeshIsMappedWithItsOrientationFixed) {
    TriMesh m = ellipsoid({2.0, 1.0, 1.0}, 2);
    m.F.col(1).swap(m.F.col(2));
    const GenusZeroMesh mesh(m);
    ASSERT_TRUE(mesh.reoriented());
    const CaldResult r = cald_map(mesh);
    expect_valid_sphere_map(mesh, r.points);
}

TEST(CaldTest, CoarseMeshIsRefinedAndItsOwnTrianglesStayUnfolded) {
    const GenusZeroMesh mesh(tetrahedron());
    const CaldResult r = cald_map(mesh);
    EXPECT_GE(r.refined_object.num_vertices(), 200);
    EXPECT_EQ(r.refined_object.V.topRows(4), mesh.mesh().V);
    expect_valid_sphere_map(mesh, r.points);
    EXPECT_EQ(r.final_input_metrics.flipped_triangles, 0u);
}

TEST(LocalSmoothingTest, VertexOnTheFarSideOfItsRingIsMovedBackAcrossIt) {
    // The tetrahedron with vertex 0 put inside the opposite triangle: its three triangles fold
    // and the map covers the sphere zero times. Neither the area-ideal centre nor the ring's
    // centroid (the same point) helps; a point of the ring's kernel does.
    const GenusZeroMesh mesh(tetrahedron());
    Vertices points = mesh.mesh().V.rowwise().normalized();
    points.row(0) = (points.row(1) + points.row(2) + points.row(3)).normalized();
    ASSERT_GT((spherical_face_areas(points, mesh.mesh().F).array() <= 0.0).count(), 0);
    const LocalSmoother local(mesh);
    const LocalSmoothingStats stats = local.sweep(points, {0});
    EXPECT_EQ(stats.kernel_moves, 1u);
    expect_valid_sphere_map(mesh, points);
}

TEST(LocalSmoothingTest, SweepsWithMemoryGiveTheSameMapAndCountsAsFullSweeps) {
    const GenusZeroMesh mesh(ellipsoid({2.5, 1.0, 0.8}, 3));
    const LocalSmoother local(mesh);
    Vertices full = initial_map(mesh).points;
    Vertices remembered = full;
    LocalSmoother::Memory memory;
    for (int s = 0; s < 12; ++s) {
        const LocalSmoothingStats a = local.sweep(full);
        const LocalSmoothingStats b = local.sweep(remembered, memory);
        EXPECT_EQ(a.moved, b.moved) << "sweep " << s;
        EXPECT_EQ(a.guard_rejections, b.guard_rejections) << "sweep " << s;
        ASSERT_EQ(full, remembered) << "sweep " << s;
    }
}

TEST(HarmonicTest, SystemWithoutAFixedVertexIsANumericalError) {
    const TriMesh m = icosphere(1);
    const Topology topology(m);
    const std::vector<param_detail::Role> all_free(static_cast<std::size_t>(m.num_vertices()),
                                                   param_detail::Role::free);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m.num_vertices());
    try {
        (void)param_detail::solve_harmonic(
            topology, param_detail::inverse_length_weights(m, topology), all_free, zero, zero);
        FAIL() << "expected NumericalError";
    } catch (const NumericalError& e) {
        EXPECT_NE(std::string(e.what()).find("solve_harmonic"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("42-unknown"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("holding vertex 0 has no fixed neighbour"),
                  std::string::npos)
            << e.what();
    }
}

TEST(HarmonicTest, AFreePartCutOffFromEveryFixedVertexIsNamed) {
    // Vertex 0 fixed; the last vertex's neighbours dropped, which leaves it a free part of its
    // own with no fixed neighbour, while the rest of the free vertices are anchored.
    const TriMesh m = icosphere(2);
    const Topology topology(m);
    const auto last = static_cast<int>(m.num_vertices() - 1);
    std::vector<param_detail::Role> role(static_cast<std::size_t>(m.num_vertices()),
                                         param_detail::Role::free);
    role[0] = param_detail::Role::fixed;
    for (const int w : topology.vertex_neighbors()[static_cast<std::size_t>(last)]) {
        ASSERT_NE(w, 0);
        role[static_cast<std::size_t>(w)] = param_detail::Role::dropped;
    }
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m.num_vertices());
    try {
        (void)param_detail::solve_harmonic(
            topology, param_detail::inverse_length_weights(m, topology), role, zero, zero);
        FAIL() << "expected NumericalError";
    } catch (const NumericalError& e) {
        EXPECT_NE(std::string(e.what()).find("holding vertex " + std::to_string(last) +
                                             " has no fixed neighbour"),
                  std::string::npos)
            << e.what();
    }
}

TEST(HarmonicTest, SolutionStaysBetweenTheFixedValues) {
    // Two vertices of the cube held at 0 and 1: every other value lies between them (the
    // discrete maximum principle, which the latitude of Algorithm 1 relies on).
    const TriMesh m = cube(2);
    const Topology topology(m);
    std::vector<param_detail::Role> role(static_cast<std::size_t>(m.num_vertices()),
                                         param_detail::Role::free);
    Eigen::VectorXd value = Eigen::VectorXd::Zero(m.num_vertices());
    role[0] = role[static_cast<std::size_t>(m.num_vertices() - 1)] = param_detail::Role::fixed;
    value(m.num_vertices() - 1) = 1.0;
    const Eigen::VectorXd x =
        param_detail::solve_harmonic(topology, param_detail::inverse_length_weights(m, topology),
                                     role, value, Eigen::VectorXd::Zero(m.num_vertices()));
    EXPECT_GE(x.minCoeff(), 0.0);
    EXPECT_LE(x.maxCoeff(), 1.0);
    EXPECT_EQ(x(0), 0.0);
    EXPECT_EQ(x(m.num_vertices() - 1), 1.0);
}

TEST(CaldTest, OutOfRangeOptionsAreRefused) {
    const GenusZeroMesh mesh(icosphere(1));
    CaldOptions options;
    options.patience = 0;
    EXPECT_THROW((void)cald_map(mesh, options), InvalidArgumentError);
    // The mean-stretch stop's target and tolerance, each named in the message.
    for (const auto& [target, tolerance] : {std::pair{0.5, 1e-3}, std::pair{1.001, -1.0}}) {
        CaldOptions o;
        o.stop = CaldStop::mean_stretch;
        o.stretch_target = target;
        o.stretch_tolerance = tolerance;
        try {
            (void)cald_map(mesh, o);
            FAIL() << "expected InvalidArgumentError";
        } catch (const InvalidArgumentError& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find("stretch_target >= 1"), std::string::npos) << what;
            EXPECT_NE(what.find("stretch_tolerance >= 0"), std::string::npos) << what;
        }
    }
}

TEST(CaldRealDataTest, SharedHippocampusImprovesOnItsInitialMap) {
    CALD_REQUIRE_SHARED_DATA();
    const GenusZeroMesh mesh(
        read_mesh(*test::shared_data() / "meshes" / "med_hippocampus_spharmpdm_1002v.off").mesh);
    const CaldResult r = cald_map(mesh);
    expect_valid_sphere_map(mesh, r.points);
    EXPECT_LT(r.final_metrics.area_distortion, r.initial_metrics.area_distortion);
    EXPECT_LT(r.final_metrics.area_distortion, 1.083);  // the original CALD's figure
}

TEST(CaldRealDataTest, SharedBullWhoseFirstRunFoldsIsRestartedUntilUnfolded) {
    // Thin limbs squeezed to almost nothing by Algorithm 1's least-Ca map leave folds that no
    // local move undoes; the run from another of its maps ends unfolded.
    CALD_REQUIRE_SHARED_DATA();
    const GenusZeroMesh mesh(
        read_mesh(*test::shared_data() / "meshes" / "bull_cgal_6200v.off").mesh);
    const CaldResult r = cald_map(mesh);
    expect_valid_sphere_map(mesh, r.points);
    EXPECT_EQ(r.final_metrics.flipped_triangles, 0u);
    EXPECT_GE(r.initial_restarts, 1u);
    EXPECT_NE(r.initial.chosen, r.first_initial_choice);
}

}  // namespace
}  // namespace cald
