#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>
#include <vector>

#include <Eigen/LU>
#include <numbers>

#include "cald/core/shapes.h"
#include "cald/core/sphere.h"

namespace cald {
namespace {

constexpr double pi = std::numbers::pi;

TEST(SphereTest, SphericalCoordinatesRoundTrip) {
    for (const double theta : {0.1, 1.0, 2.0, 3.0}) {
        for (const double phi : {0.0, 1.0, 3.0, 6.0}) {
            const Eigen::Vector2d s = to_spherical(from_spherical(theta, phi));
            EXPECT_NEAR(s(0), theta, 1e-12);
            EXPECT_NEAR(s(1), phi, 1e-12);
        }
    }
    EXPECT_EQ(to_spherical(Eigen::Vector3d(0, 0, 2))(0), 0.0);
}

TEST(SphereTest, OctantHasAnEighthOfTheSphere) {
    const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                          z = Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(spherical_triangle_area(x, y, z), pi / 2, 1e-14);
    EXPECT_NEAR(spherical_triangle_area(x, z, y), -pi / 2, 1e-14);
    EXPECT_NEAR(spherical_corner_angle(x, y, z), pi / 2, 1e-14);
}

TEST(SphereTest, TriangleAreaAgreesWithAtan2AtEveryScale) {
    // The small-triangle fast path must give the Van Oosterom-Strackee value to rounding. The
    // reference is computed in long double from the cancellation-free triple product; the plain
    // a . (b x c) of three nearly equal unit vectors loses about 1e-5 of its value at size 1e-6.
    std::mt19937 rng(5);
    std::normal_distribution<double> normal;
    for (double size : {1e-6, 1e-3, 0.03, 0.1, 0.2, 0.5, 1.5}) {
        for (int i = 0; i < 200; ++i) {
            const Eigen::Vector3d a =
                Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
            const Eigen::Vector3d b =
                (a + size * Eigen::Vector3d(normal(rng), normal(rng), normal(rng))).normalized();
            const Eigen::Vector3d c =
                (a + size * Eigen::Vector3d(normal(rng), normal(rng), normal(rng))).normalized();
            using V = Eigen::Matrix<long double, 3, 1>;
            const V al = a.cast<long double>(), bl = b.cast<long double>(),
                    cl = c.cast<long double>();
            const long double det = al.dot((bl - al).cross(cl - al));
            const double exact = static_cast<double>(
                2.0L * std::atan2(det, 1.0L + al.dot(bl) + bl.dot(cl) + cl.dot(al)));
            // Rounding of the triple product is relative to |b - a| |c - a|, not to the area (a
            // thin triangle has far less area than that).
            const double conditioning = (b - a).norm() * (c - a).norm();
            EXPECT_NEAR(spherical_triangle_area(a, b, c), exact,
                        2e-15 * (std::abs(exact) + conditioning))
                << size << " " << i;
        }
    }
}

TEST(SphereTest, ProjectedIcosphereCoversExactlyFourPi) {
    const TriMesh m = icosphere(3);
    const Eigen::VectorXd areas = spherical_face_areas(m.V, m.F);
    EXPECT_NEAR(areas.sum(), 4 * pi, 1e-10);
    EXPECT_GT(areas.minCoeff(), 0.0);
}

TEST(SphereTest, RotationTakesThePointToTheNorthPole) {
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 0, -1),
                                     Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(-1, 0, 0)}) {
        const Eigen::Matrix3d r = rotation_to_north_pole(p);
        EXPECT_NEAR((r * p.normalized() - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-14);
        EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
    }
}

TEST(HemispheresCentreTest, TheCentreOfARegularRingIsItsAxis) {
    std::vector<Eigen::Vector3d> normals;
    for (int k = 0; k < 6; ++k) {
        normals.push_back(from_spherical(std::numbers::pi / 6.0, k * std::numbers::pi / 3.0));
    }
    const Eigen::Vector3d c = hemispheres_centre(normals);
    EXPECT_NEAR(c.norm(), 1.0, 1e-12);
    EXPECT_GT(c.z(), 0.999);
}

TEST(HemispheresCentreTest, FindsAPointInEveryNonEmptyIntersectionAndNoneInAnEmptyOne) {
    std::mt19937 rng(11);
    std::normal_distribution<double> normal;
    const auto random_unit = [&] {
        return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    };
    for (int trial = 0; trial < 200; ++trial) {
        // Normals all within a hemisphere round p, every one nearly on its edge, so that the
        // intersection is thin (an approximate centre or a perceptron's 200 steps miss it).
        const Eigen::Vector3d p = random_unit();
        std::vector<Eigen::Vector3d> normals;
        for (int k = 0; k < 3 + trial % 12; ++k) {
            Eigen::Vector3d n = random_unit();
            if (n.dot(p) < 0.0) n = -n;
            n = (n - n.dot(p) * p + 1e-3 * p).normalized();
            normals.push_back(n);
        }
        const Eigen::Vector3d c = hemispheres_centre(normals);
        ASSERT_FALSE(c.isZero()) << trial;
        // The deepest point is at least as deep as p.
        double depth = 1.0, depth_p = 1.0;
        for (const Eigen::Vector3d& n : normals) {
            depth = std::min(depth, c.dot(n));
            depth_p = std::min(depth_p, p.dot(n));
        }
        EXPECT_GE(depth, depth_p - 1e-12) << trial;
        EXPECT_GT(depth, 0.0) << trial;
    }
    const Eigen::Vector3d n = random_unit();
    const std::vector<Eigen::Vector3d> opposite{n, -n};
    EXPECT_TRUE(hemispheres_centre(opposite).isZero());
    EXPECT_TRUE(hemispheres_centre({}).isZero());
}

TEST(HemispheresCentreTest, ThreeNormalsGiveTheirCircumcentreAndTooManyStillAPointInside) {
    // Three normals of an acute spherical triangle: the deepest point is equidistant from all
    // three, which the pair caps cannot give.
    const std::vector<Eigen::Vector3d> three{Eigen::Vector3d(1.0, 0.1, 0.6).normalized(),
                                             Eigen::Vector3d(-0.3, 0.9, 0.5).normalized(),
                                             Eigen::Vector3d(-0.6, -0.7, 0.8).normalized()};
    const Eigen::Vector3d c = hemispheres_centre(three);
    ASSERT_FALSE(c.isZero());
    EXPECT_NEAR(c.dot(three[0]), c.dot(three[1]), 1e-12);
    EXPECT_NEAR(c.dot(three[0]), c.dot(three[2]), 1e-12);
    // The four normals of a regular tetrahedron need more than a hemisphere: no kernel.
    const std::vector<Eigen::Vector3d> tetrahedron{
        Eigen::Vector3d(1, 1, 1).normalized(), Eigen::Vector3d(1, -1, -1).normalized(),
        Eigen::Vector3d(-1, 1, -1).normalized(), Eigen::Vector3d(-1, -1, 1).normalized()};
    EXPECT_TRUE(hemispheres_centre(tetrahedron).isZero());
    // More normals than the exact search takes, within 60 degrees of z.
    std::vector<Eigen::Vector3d> many;
    for (int k = 0; k < 40; ++k) many.push_back(from_spherical(1.0 + 0.01 * (k % 5), 0.3 * k));
    ASSERT_GT(many.size(), kExactHemispheres);
    const Eigen::Vector3d m = hemispheres_centre(many);
    ASSERT_FALSE(m.isZero());
    for (const Eigen::Vector3d& n : many) EXPECT_GT(m.dot(n), 0.0);
}

}  // namespace
}  // namespace cald
