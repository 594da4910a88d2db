// The single-vertex placement and descent of the progressive start (vertex_fan.h).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "cald/core/sphere.h"
#include "cald/param/vertex_fan.h"

namespace cald {
namespace {

using param_detail::FanFace;
using param_detail::VertexFan;

/// Faces (v, ring[i], ring[i + 1]) with v at row 0 and the ring at rows 1.., running
/// counter-clockwise seen from outside; object faces equilateral of area `area`.
void set_ring(VertexFan& fan, int ring_size, double area) {
    fan.faces().clear();
    const double cot = 1.0 / std::sqrt(3.0);
    for (int i = 0; i < ring_size; ++i) {
        FanFace f;
        f.b = 1 + i;
        f.c = 1 + (i + 1) % ring_size;
        f.slot = 0;
        f.area = area;
        f.cot = {cot, cot, cot};
        fan.faces().push_back(f);
    }
}

Eigen::Vector3d from_angles(double theta, double phi) {
    return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

/// Row 0 at the north pole, rows 1..6 a regular ring at colatitude 0.5.
Vertices ring_round_the_pole() {
    Vertices points(7, 3);
    points.row(0) << 0.0, 0.0, 1.0;
    for (int i = 0; i < 6; ++i) {
        points.row(1 + i) = from_angles(0.5, 2.0 * std::numbers::pi * i / 6.0).transpose();
    }
    return points;
}

/// Each face's object area: its spherical area at p times factor[i].
void scale_object_areas(VertexFan& fan, const Vertices& points, const Eigen::Vector3d& p,
                        const std::array<double, 6>& factor) {
    for (int i = 0; i < 6; ++i) {
        FanFace& f = fan.faces()[static_cast<std::size_t>(i)];
        f.area =
            spherical_triangle_area(p, points.row(f.b).transpose(), points.row(f.c).transpose()) *
            factor[static_cast<std::size_t>(i)];
    }
}

TEST(VertexFanTest, KernelCentreOfARegularRingIsItsAxis) {
    Vertices points(7, 3);
    points.row(0) = from_angles(0.3, 0.2).transpose();
    for (int i = 0; i < 6; ++i) {
        points.row(1 + i) = from_angles(0.5, 2.0 * std::numbers::pi * i / 6.0).transpose();
    }
    VertexFan fan(points, 0.01);
    set_ring(fan, 6, 0.1);
    const Eigen::Vector3d k = fan.kernel_centre();
    EXPECT_NEAR(k.norm(), 1.0, 1e-12);
    EXPECT_GT(k.z(), 1.0 - 1e-4);
    EXPECT_TRUE(fan.positive(k));
}

TEST(VertexFanTest, KernelCentreOpensARingWhoseCentroidIsOnOneOfItsVertices) {
    // Seen on a sponge-like label's coarse level: the ring is the regular tetrahedron plus u,
    // so the centroid of the ring falls on u and leaves two faces of no area; the kernel of
    // the ring is a wide region elsewhere.
    const double s = 1.0 / std::sqrt(3.0);
    Vertices points(6, 3);
    points.row(1) << -s, s, -s;
    points.row(2) << s, -s, -s;
    points.row(3) << -s, -s, s;
    points.row(4) << s, s, s;
    points.row(5) = Eigen::RowVector3d(-0.9817, 0.1224, -0.1458).normalized();
    VertexFan fan(points, 0.01);
    set_ring(fan, 5, 4.0 * std::numbers::pi / 8.0);
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const FanFace& f : fan.faces()) {
        centroid += points.row(f.b).transpose() + points.row(f.c).transpose();
    }
    centroid.normalize();
    EXPECT_LT(fan.worst_ratio(centroid), 1e-12);
    const Eigen::Vector3d k = fan.kernel_centre();
    ASSERT_TRUE(fan.positive(k));
    EXPECT_GT(fan.worst_ratio(k), 0.01);
    const double area = fan.spherical_area(k);
    EXPECT_TRUE(std::isfinite(fan.value(k, nullptr, area)));
}

TEST(VertexFanTest, DescentLowersTheEnergyAndKeepsEveryFacePositive) {
    Vertices points(7, 3);
    points.row(0) = from_angles(0.4, 0.1).transpose();  // inside the ring, off centre
    for (int i = 0; i < 6; ++i) {
        points.row(1 + i) = from_angles(0.5, 2.0 * std::numbers::pi * i / 6.0).transpose();
    }
    VertexFan fan(points, 0.01);
    const Eigen::Vector3d p = points.row(0).transpose();
    set_ring(fan, 6, 0.1);
    ASSERT_TRUE(fan.positive(p));
    const double area = fan.spherical_area(p);
    const double before = fan.value(p, nullptr, area);
    const Eigen::Vector3d q = fan.descend(p, area, 10);
    EXPECT_TRUE(fan.positive(q));
    EXPECT_LT(fan.value(q, nullptr, area), before);
    EXPECT_LT(q.head<2>().norm(), p.head<2>().norm());  // towards the axis
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
}

TEST(VertexFanTest, DescentReachesTheFansMinimumInAFewStepsAndStopsThere) {
    // Object areas 0.7-2 times the faces' spherical ones put the minimum 0.19 from the start.
    // The quasi-Newton steps reach it in five (steepest descent, session 18's, was still 2.5e-4
    // from it, its gradient 1.2e-3), and the descent then stops by itself: a budget of 1000
    // steps ends at the same point.
    const Vertices points = ring_round_the_pole();
    VertexFan fan(points, 0.01);
    set_ring(fan, 6, 1.0);
    const Eigen::Vector3d p = points.row(0).transpose();
    scale_object_areas(fan, points, p, {1.0, 1.4, 2.0, 1.4, 1.0, 0.7});
    const double area = fan.spherical_area(p);
    const Eigen::Vector3d q = fan.descend(p, area, 5);
    Eigen::Vector3d g;
    EXPECT_LT(fan.value(q, &g, area), fan.value(p, nullptr, area));
    EXPECT_LT(g.norm(), 1e-6);
    EXPECT_GT((q - p).norm(), 0.1);
    EXPECT_TRUE(fan.positive(q));
    EXPECT_EQ(fan.descend(p, area, 1000), q);
}

TEST(VertexFanTest, KeepingTheWorstFaceRefusesStepsThatShrinkIt) {
    // The worst face (ratio 0.5) is outpulled by the three across from it (0.6 each), which
    // all want to grow: the plain descent lowers the worst ratio to raise theirs, and
    // keep_worst stops there.
    const Vertices points = ring_round_the_pole();
    VertexFan fan(points, 0.0);
    set_ring(fan, 6, 1.0);
    const Eigen::Vector3d p = points.row(0).transpose();
    // Sphere to object area ratios 0.5, 1, 0.6, 0.6, 0.6, 1.
    scale_object_areas(fan, points, p, {1.0 / 0.5, 1.0, 1.0 / 0.6, 1.0 / 0.6, 1.0 / 0.6, 1.0});
    const double area = fan.spherical_area(p);
    const double worst = fan.worst_ratio(p);
    ASSERT_NEAR(worst, 0.5, 1e-12);
    const Eigen::Vector3d plain = fan.descend(p, area, 10);
    const Eigen::Vector3d kept = fan.descend(p, area, 10, true);
    ASSERT_LT(fan.worst_ratio(plain), worst);  // the case this test is about
    EXPECT_GE(fan.worst_ratio(kept), worst);
    EXPECT_TRUE(fan.positive(kept));
    EXPECT_LE(fan.value(kept, nullptr, area), fan.value(p, nullptr, area));
}

TEST(VertexFanTest, DescentFromAFoldedPointLeavesItWhereItIs) {
    Vertices points(7, 3);
    points.row(0) = from_angles(0.9, 0.0).transpose();  // outside the ring: faces fold
    for (int i = 0; i < 6; ++i) {
        points.row(1 + i) = from_angles(0.5, 2.0 * std::numbers::pi * i / 6.0).transpose();
    }
    VertexFan fan(points, 0.01);
    set_ring(fan, 6, 0.1);
    const Eigen::Vector3d p = points.row(0).transpose();
    ASSERT_FALSE(fan.positive(p));
    EXPECT_EQ(fan.descend(p, 0.5, 10), p);
}

TEST(VertexFanTest, TheGradientMatchesFiniteDifferences) {
    Vertices points(7, 3);
    points.row(0) = from_angles(0.3, 0.7).transpose();
    for (int i = 0; i < 6; ++i) {
        points.row(1 + i) =
            from_angles(0.5 + 0.1 * (i % 2), 2.0 * std::numbers::pi * i / 6.0).transpose();
    }
    VertexFan fan(points, 0.05);
    set_ring(fan, 6, 0.08);
    const Eigen::Vector3d p = points.row(0).transpose();
    const double area = fan.spherical_area(p);
    Eigen::Vector3d g;
    fan.value(p, &g, area);
    EXPECT_NEAR(g.dot(p), 0.0, 1e-12);  // tangent
    const Eigen::Vector3d t1 = p.unitOrthogonal(), t2 = p.cross(t1);
    for (const Eigen::Vector3d& t : {t1, t2}) {
        const double h = 1e-6;
        const double numeric = (fan.value((p + h * t).normalized(), nullptr, area) -
                                fan.value((p - h * t).normalized(), nullptr, area)) /
                               (2.0 * h);
        EXPECT_NEAR(g.dot(t), numeric, 1e-5 * std::max(1.0, std::abs(numeric)));
    }
}

}  // namespace
}  // namespace cald
