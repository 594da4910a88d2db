#include <gtest/gtest.h>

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

}  // namespace
}  // namespace cald
