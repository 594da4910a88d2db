#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/core/topology.h"
#include "cald/param/area_ratio.h"
#include "cald/param/metrics.h"

namespace cald {
namespace {

TEST(MetricsTest, IdentityMapOfAFineIcosphereHasNoDistortion) {
    const TriMesh m = icosphere(4);
    const DistortionMetrics d = distortion_metrics(m, m.V);
    EXPECT_NEAR(d.area_distortion, 1.0, 0.02);
    EXPECT_NEAR(d.area_distortion_object_weighted, 1.0, 0.02);
    EXPECT_NEAR(d.length_distortion, 1.0, 0.02);
    EXPECT_LT(d.worst_length_distortion, 1.2);
    EXPECT_EQ(d.flipped_triangles, 0u);
    EXPECT_LT(d.mean_abs_log_area_ratio, 0.02);
    EXPECT_LT(d.angle_distortion_deg, 1.0);
}

TEST(MetricsTest, ScaleDoesNotChangeDistortion) {
    TriMesh m = icosphere(3);
    const DistortionMetrics a = distortion_metrics(m, m.V);
    m.V *= 37.0;
    const DistortionMetrics b = distortion_metrics(m, icosphere(3).V);
    EXPECT_NEAR(a.area_distortion, b.area_distortion, 1e-12);
    EXPECT_NEAR(a.length_distortion, b.length_distortion, 1e-12);
}

TEST(MetricsTest, KnownAffineStretchGivesItsSingularValues) {
    const Eigen::Vector3d p0(0, 0, 0), p1(1, 0, 0), p2(0.3, 1, 0);
    const Eigen::Matrix3d a = Eigen::Vector3d(2.0, 0.5, 1.0).asDiagonal();
    const Eigen::Vector2d s = triangle_stretch(p0, p1, p2, a * p0, a * p1, a * p2);
    EXPECT_NEAR(s(0), 2.0, 1e-12);
    EXPECT_NEAR(s(1), 0.5, 1e-12);
    // A rotation of the target plane changes nothing.
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    const Eigen::Vector2d t = triangle_stretch(p0, p1, p2, r * a * p0, r * a * p1, r * a * p2);
    EXPECT_NEAR(t(0), 2.0, 1e-12);
    EXPECT_NEAR(t(1), 0.5, 1e-12);
}

TEST(MetricsTest, FlippedTrianglesAreCounted) {
    const TriMesh m = icosphere(2);
    Vertices mirrored = m.V;
    mirrored.col(0) *= -1.0;  // a reflection turns every triangle over
    EXPECT_EQ(distortion_metrics(m, mirrored).flipped_triangles,
              static_cast<std::size_t>(m.num_faces()));
}

TEST(AreaRatioTest, ConstantExpansionsGiveTheirClosedFormCf) {
    // Y_00 = 1 / sqrt(4 pi): coefficient c sqrt(4 pi) is the constant c.
    const EqualAreaGrid grid(6, 40);
    Eigen::VectorXd coefficients = Eigen::VectorXd::Zero(49);
    coefficients(0) = 0.5 * std::sqrt(4.0 * std::numbers::pi);
    EXPECT_NEAR(grid.average_distortion(coefficients), 2.0, 1e-12);                // F = 0.5
    EXPECT_NEAR(grid.average_log_distortion(coefficients), std::exp(0.5), 1e-12);  // log F = 0.5
    // A fit that dips below zero reads as 1e-6 there: the literal C_F explodes.
    coefficients(0) = 0.0;
    coefficients(2) = 1.0;  // Y_10, negative on the southern half
    EXPECT_GT(grid.average_distortion(coefficients), 1e5);
    EXPECT_THROW((void)grid.average_distortion(Eigen::VectorXd::Zero(4)), InvalidArgumentError);
}

TEST(AreaRatioTest, AreaPreservingMapHasUnitRatioEverywhere) {
    const TriMesh m = icosphere(3);
    const Eigen::VectorXd ratio = area_scaling_ratio(m, Topology(m), m.V);
    EXPECT_NEAR((ratio.array() - 1.0).abs().maxCoeff(), 0.0, 0.05);
}

TEST(MetricsTest, LeavingOutTheAnglesChangesNoOtherMeasure) {
    const TriMesh m = icosphere(2);
    Vertices moved = m.V;
    moved.col(0) *= 1.7;  // an ellipsoid's points pushed back onto the sphere
    moved.rowwise().normalize();
    const DistortionMetrics full = distortion_metrics(m, moved);
    const DistortionMetrics light = distortion_metrics(m, moved, {.angle_distortion = false});
    EXPECT_GT(full.angle_distortion_deg, 0.0);
    EXPECT_EQ(light.angle_distortion_deg, 0.0);
    EXPECT_EQ(light.area_distortion, full.area_distortion);
    EXPECT_EQ(light.area_distortion_object_weighted, full.area_distortion_object_weighted);
    EXPECT_EQ(light.length_distortion, full.length_distortion);
    EXPECT_EQ(light.worst_length_distortion, full.worst_length_distortion);
    EXPECT_EQ(light.flipped_triangles, full.flipped_triangles);
    EXPECT_EQ(light.mean_abs_log_area_ratio, full.mean_abs_log_area_ratio);
}

TEST(MetricsTest, MismatchedSizesAreRefused) {
    const TriMesh m = icosphere(1);
    EXPECT_THROW((void)distortion_metrics(m, icosphere(0).V), InvalidArgumentError);
}

}  // namespace
}  // namespace cald
