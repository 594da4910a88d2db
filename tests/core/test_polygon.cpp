#include <gtest/gtest.h>

#include <vector>

#include <Eigen/Geometry>

#include "cald/core/polygon.h"

namespace cald {
namespace {

Vertices planar(const std::vector<std::pair<double, double>>& xy) {
    Vertices v(static_cast<Eigen::Index>(xy.size()), 3);
    for (std::size_t i = 0; i < xy.size(); ++i) {
        v.row(static_cast<Eigen::Index>(i)) << xy[i].first, xy[i].second, 0.0;
    }
    return v;
}

double signed_z_area(const Vertices& v, const std::array<int, 3>& t) {
    const Eigen::Vector3d a = v.row(t[0]), b = v.row(t[1]), c = v.row(t[2]);
    return 0.5 * (b - a).cross(c - a).z();
}

TEST(PolygonTest, TriangleIsReturnedAsIs) {
    const Vertices v = planar({{0, 0}, {1, 0}, {0, 1}});
    const std::vector<int> c = {0, 1, 2};
    const auto t = triangulate_polygon(v, c);
    ASSERT_EQ(t.size(), 1u);
    EXPECT_EQ(t[0], (std::array<int, 3>{0, 1, 2}));
}

TEST(PolygonTest, NonConvexPolygonIsCoveredWithConsistentlyOrientedTriangles) {
    // An L shape, counter-clockwise, area 3; a fan from corner 0 would cover outside area.
    const Vertices v = planar({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}});
    const std::vector<int> c = {2, 3, 4, 5, 0, 1};  // start at a corner whose fan is wrong
    const auto t = triangulate_polygon(v, c);
    ASSERT_EQ(t.size(), 4u);
    double area = 0.0;
    for (const auto& tri : t) {
        EXPECT_GT(signed_z_area(v, tri), 0.0);
        area += signed_z_area(v, tri);
    }
    EXPECT_NEAR(area, 3.0, 1e-12);
}

TEST(PolygonTest, ClockwisePolygonKeepsItsOrientation) {
    const Vertices v = planar({{0, 0}, {0, 1}, {1, 1}, {1, 0}});
    const std::vector<int> c = {0, 1, 2, 3};
    for (const auto& tri : triangulate_polygon(v, c)) EXPECT_LT(signed_z_area(v, tri), 0.0);
}

TEST(PolygonTest, DegeneratePolygonStillGivesNMinusTwoTriangles) {
    const Vertices v = planar({{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}});
    const std::vector<int> c = {0, 1, 2, 3, 4};
    EXPECT_EQ(triangulate_polygon(v, c).size(), 3u);
}

}  // namespace
}  // namespace cald
