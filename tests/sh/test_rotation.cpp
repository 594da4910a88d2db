#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/sphere.h"
#include "cald/sh/basis.h"
#include "cald/sh/fit.h"
#include "cald/sh/rotation.h"

namespace cald {
namespace {

constexpr double pi = std::numbers::pi;

// Uniform random rotation: a unit quaternion with Gaussian components.
Eigen::Matrix3d random_rotation(std::mt19937& rng) {
    std::normal_distribution<double> normal;
    Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
    return q.normalized().toRotationMatrix();
}

Eigen::Matrix3d turn(double angle, const Eigen::Vector3d& axis) {
    return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// Fibonacci points: nearly uniform, so the least-squares fits below are well conditioned.
Vertices fibonacci_points(int count) {
    Vertices points(count, 3);
    const double golden = pi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < count; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / count;
        const double r = std::sqrt(1.0 - z * z);
        points.row(i) << r * std::cos(golden * i), r * std::sin(golden * i), z;
    }
    return points;
}

Eigen::MatrixXd random_coefficients(int degree, int columns, std::mt19937& rng) {
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    Eigen::MatrixXd c(sh_count(degree), columns);
    for (Eigen::Index i = 0; i < c.size(); ++i) c(i) = uniform(rng);
    return c;
}

// Rotations that include the awkward ones: entries exactly 0 and +-1, half turns, the pole axis.
std::vector<Eigen::Matrix3d> test_rotations() {
    std::mt19937 rng(2024);
    std::vector<Eigen::Matrix3d> rotations;
    for (int k = 0; k < 4; ++k) rotations.push_back(random_rotation(rng));
    rotations.push_back(turn(pi, Eigen::Vector3d::UnitX()));
    rotations.push_back(turn(pi / 2, Eigen::Vector3d::UnitY()));
    rotations.push_back(turn(0.3, Eigen::Vector3d::UnitZ()));
    rotations.push_back(rotation_to_north_pole(Eigen::Vector3d(0.3, -0.5, 0.8)));
    return rotations;
}

double orthogonality_error(const Eigen::MatrixXd& d) {
    return (d.transpose() * d - Eigen::MatrixXd::Identity(d.rows(), d.cols()))
        .cwiseAbs()
        .maxCoeff();
}

// The rejection must be an InvalidArgumentError whose message starts with the function's name
// and contains the offending value.
template <typename Call>
void expect_invalid_argument(Call call, const std::string& function, const std::string& detail) {
    try {
        call();
        ADD_FAILURE() << "no exception; expected one from " << function;
    } catch (const InvalidArgumentError& e) {
        const std::string message = e.what();
        EXPECT_EQ(message.rfind(function + ": ", 0), 0u) << message;
        EXPECT_NE(message.find(detail), std::string::npos) << message;
    }
}

TEST(ShRotationTest, RotatedCoefficientsEqualRefittingTheRotatedFunction) {
    std::mt19937 rng(11);
    const int degree = 12;
    const Vertices points = fibonacci_points(2000);
    const Eigen::MatrixXd basis = sh_basis(points, degree);
    const Eigen::MatrixXd f = random_coefficients(degree, 3, rng);
    for (const Eigen::Matrix3d& rotation : test_rotations()) {
        // g(u) = f(R^T u): sample f at R^T u (rows of points * R) and fit.
        const Eigen::MatrixXd moved_basis = sh_basis(points * rotation, degree);
        const Eigen::MatrixXd refit = sh_fit(basis, moved_basis * f);
        const Eigen::MatrixXd rotated = rotate_sh_coefficients(f, rotation);
        EXPECT_NEAR((rotated - refit).cwiseAbs().maxCoeff(), 0.0, 1e-10);
    }
}

TEST(ShRotationTest, RotatedExpansionAtRuEqualsOriginalAtU) {
    std::mt19937 rng(12);
    const int degree = 12;
    Vertices points(500, 3);
    std::normal_distribution<double> normal;
    for (Eigen::Index i = 0; i < points.size(); ++i) points(i) = normal(rng);
    normalize_rows(points);
    const Eigen::MatrixXd f = random_coefficients(degree, 2, rng);
    const Eigen::MatrixXd original = sh_basis(points, degree) * f;
    for (const Eigen::Matrix3d& rotation : test_rotations()) {
        const Eigen::MatrixXd rotated = rotate_sh_coefficients(f, rotation);
        // Rows of points * R^T are the points R u.
        const Eigen::MatrixXd moved = sh_basis(points * rotation.transpose(), degree) * rotated;
        EXPECT_NEAR((moved - original).cwiseAbs().maxCoeff(), 0.0, 1e-11);
    }
}

TEST(ShRotationTest, IdentitySurfaceRotatedIsTheSameSurfaceReparametrised) {
    // The coefficients of x(u) = u, from fitting the points themselves: after rotating the
    // parameter space by R, the point that was at u is at R u, so evaluating at R u gives u back,
    // and the rotated map as a whole is u -> R^T u.
    const int degree = 3;
    const Vertices points = fibonacci_points(400);
    const Eigen::MatrixXd basis = sh_basis(points, degree);
    const Eigen::MatrixXd surface = sh_fit(basis, points);
    std::mt19937 rng(13);
    const Eigen::Matrix3d rotation = random_rotation(rng);
    const Eigen::MatrixXd rotated = rotate_sh_coefficients(surface, rotation);
    const Eigen::MatrixXd at_moved_points =
        sh_basis(points * rotation.transpose(), degree) * rotated;
    EXPECT_NEAR((at_moved_points - points).cwiseAbs().maxCoeff(), 0.0, 1e-12);
    const Eigen::MatrixXd rotated_map = basis * rotated;  // rows: R^T u = u^T R
    EXPECT_NEAR((rotated_map - points * rotation).cwiseAbs().maxCoeff(), 0.0, 1e-12);
    // Only degree 1 carries the identity map; rotation must not leak into other degrees.
    EXPECT_NEAR(rotated.row(0).cwiseAbs().maxCoeff(), 0.0, 1e-12);
    EXPECT_NEAR(rotated.bottomRows(sh_count(degree) - 4).cwiseAbs().maxCoeff(), 0.0, 1e-12);
}

// Tilts of the z axis by 45 and 90 degrees are where the recursion as published loses most:
// there its orthogonality error reaches 1e-7 at degree 100 and exceeds 1 at degree 200.
std::vector<Eigen::Matrix3d> hard_rotations() {
    std::mt19937 rng(14);
    return {random_rotation(rng), turn(pi / 4, Eigen::Vector3d(1, 1, 0)),
            turn(0.3, Eigen::Vector3d::UnitZ()) * turn(pi / 2, Eigen::Vector3d::UnitY()) *
                turn(1.1, Eigen::Vector3d::UnitZ())};
}

TEST(ShRotationTest, MatricesStayOrthogonalToDegree100) {
    for (const Eigen::Matrix3d& rotation : hard_rotations()) {
        const std::vector<Eigen::MatrixXd> d = sh_rotation_matrices(rotation, 100);
        ASSERT_EQ(d.size(), 101u);
        for (int l = 0; l <= 100; ++l) {
            ASSERT_EQ(d[l].rows(), 2 * l + 1);
            ASSERT_EQ(d[l].cols(), 2 * l + 1);
            // Rounding grows about linearly with l (near 6e-14 at degree 100), not exponentially.
            EXPECT_LE(orthogonality_error(d[l]), 1e-11) << "degree " << l;
        }
        EXPECT_GT(d[100].determinant(), 0.0);
    }
}

TEST(ShRotationTest, HighestDegreeIsStillOrthogonalAndComposes) {
    const std::vector<Eigen::Matrix3d> rotations = hard_rotations();
    const std::vector<Eigen::MatrixXd> d = sh_rotation_matrices(rotations[2], 200);
    EXPECT_LE(orthogonality_error(d[200]), 1e-11);
    // Orthogonal is not enough: composition pins the values themselves.
    const int degree = 150;
    const std::vector<Eigen::MatrixXd> d1 = sh_rotation_matrices(rotations[1], degree);
    const std::vector<Eigen::MatrixXd> d2 = sh_rotation_matrices(rotations[2], degree);
    const std::vector<Eigen::MatrixXd> d12 =
        sh_rotation_matrices(rotations[1] * rotations[2], degree);
    EXPECT_NEAR((d12[degree] - d1[degree] * d2[degree]).cwiseAbs().maxCoeff(), 0.0, 1e-11);
}

TEST(ShRotationTest, HighDegreeBandRotatesExactly) {
    // Only the band l = 120, evaluated directly: the rotated band at R u equals the band at u.
    const int degree = 120;
    std::mt19937 rng(18);
    Eigen::MatrixXd f = Eigen::MatrixXd::Zero(sh_count(degree), 1);
    f.bottomRows(2 * degree + 1) = random_coefficients(degree, 1, rng).bottomRows(2 * degree + 1);
    const Vertices points = fibonacci_points(60);
    const Eigen::MatrixXd original = sh_basis(points, degree) * f;
    for (const Eigen::Matrix3d& rotation : hard_rotations()) {
        const Eigen::MatrixXd rotated = rotate_sh_coefficients(f, rotation);
        const Eigen::MatrixXd moved = sh_basis(points * rotation.transpose(), degree) * rotated;
        EXPECT_NEAR((moved - original).cwiseAbs().maxCoeff(), 0.0, 1e-10 * original.norm());
    }
}

TEST(ShRotationTest, CompositionIsTheMatrixProduct) {
    std::mt19937 rng(15);
    const int degree = 30;
    for (int trial = 0; trial < 3; ++trial) {
        const Eigen::Matrix3d r1 = random_rotation(rng), r2 = random_rotation(rng);
        const std::vector<Eigen::MatrixXd> d1 = sh_rotation_matrices(r1, degree);
        const std::vector<Eigen::MatrixXd> d2 = sh_rotation_matrices(r2, degree);
        const std::vector<Eigen::MatrixXd> d12 = sh_rotation_matrices(r1 * r2, degree);
        for (int l = 0; l <= degree; ++l) {
            EXPECT_NEAR((d12[l] - d1[l] * d2[l]).cwiseAbs().maxCoeff(), 0.0, 1e-11)
                << "degree " << l;
        }
    }
}

TEST(ShRotationTest, InverseRotationGivesTheTranspose) {
    std::mt19937 rng(16);
    const Eigen::Matrix3d rotation = random_rotation(rng);
    const std::vector<Eigen::MatrixXd> d = sh_rotation_matrices(rotation, 20);
    const std::vector<Eigen::MatrixXd> inverse = sh_rotation_matrices(rotation.transpose(), 20);
    for (int l = 0; l <= 20; ++l) {
        EXPECT_NEAR((inverse[l] - d[l].transpose()).cwiseAbs().maxCoeff(), 0.0, 1e-12)
            << "degree " << l;
    }
}

TEST(ShRotationTest, IdentityGivesIdentity) {
    const std::vector<Eigen::MatrixXd> d = sh_rotation_matrices(Eigen::Matrix3d::Identity(), 40);
    for (int l = 0; l <= 40; ++l) {
        EXPECT_NEAR((d[l] - Eigen::MatrixXd::Identity(2 * l + 1, 2 * l + 1)).cwiseAbs().maxCoeff(),
                    0.0, 1e-14)
            << "degree " << l;
    }
}

TEST(ShRotationTest, TurnAboutZMixesOnlyOrderPairsByCosAndSin) {
    // g(phi) = f(phi - a): cos(m phi) -> cos(ma) cos(m phi) + sin(ma) sin(m phi) and
    // sin(m phi) -> cos(ma) sin(m phi) - sin(ma) cos(m phi).
    const double a = 0.7;
    const int degree = 25;
    const std::vector<Eigen::MatrixXd> d =
        sh_rotation_matrices(turn(a, Eigen::Vector3d::UnitZ()), degree);
    for (int l = 0; l <= degree; ++l) {
        Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(2 * l + 1, 2 * l + 1);
        expected(l, l) = 1.0;
        for (int m = 1; m <= l; ++m) {
            const double c = std::cos(m * a), s = std::sin(m * a);
            expected(l + m, l + m) = c;
            expected(l - m, l - m) = c;
            expected(l - m, l + m) = s;
            expected(l + m, l - m) = -s;
        }
        EXPECT_NEAR((d[l] - expected).cwiseAbs().maxCoeff(), 0.0, 1e-13) << "degree " << l;
    }
}

TEST(ShRotationTest, DegreeOneMatrixIsRInYzxOrder) {
    std::mt19937 rng(17);
    const Eigen::Matrix3d r = random_rotation(rng);
    const std::vector<Eigen::MatrixXd> d = sh_rotation_matrices(r, 1);
    ASSERT_EQ(d.size(), 2u);
    EXPECT_EQ(d[0](0, 0), 1.0);
    const int yzx[3] = {1, 2, 0};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) EXPECT_EQ(d[1](i, j), r(yzx[i], yzx[j]));
    }
}

TEST(ShRotationTest, DegreeZeroAndEmptyColumnsAreAccepted) {
    const Eigen::Matrix3d r = turn(1.0, Eigen::Vector3d(1, 2, 3));
    ASSERT_EQ(sh_rotation_matrices(r, 0).size(), 1u);
    const Eigen::MatrixXd constant = Eigen::MatrixXd::Constant(1, 2, 3.5);
    EXPECT_EQ(rotate_sh_coefficients(constant, r), constant);
    const Eigen::MatrixXd none(9, 0);
    EXPECT_EQ(rotate_sh_coefficients(none, r).rows(), 9);
}

TEST(ShRotationTest, RoundoffWithinToleranceIsAccepted) {
    Eigen::Matrix3d r = turn(0.4, Eigen::Vector3d(0, 1, 1));
    r(0, 1) += 1e-11;
    EXPECT_NO_THROW((void)sh_rotation_matrices(r, 5));
}

TEST(ShRotationTest, ReflectionIsRejected) {
    const Eigen::Matrix3d reflection =
        turn(0.4, Eigen::Vector3d(1, 0, 1)) * Eigen::Vector3d(1, 1, -1).asDiagonal();
    expect_invalid_argument([&] { (void)sh_rotation_matrices(reflection, 4); },
                            "sh_rotation_matrices", "det R = -1");
    expect_invalid_argument(
        [&] { (void)rotate_sh_coefficients(Eigen::MatrixXd::Ones(4, 3), reflection); },
        "rotate_sh_coefficients", "det R = -1");
}

TEST(ShRotationTest, NonOrthogonalMatrixIsRejected) {
    const Eigen::Matrix3d scaled = 1.01 * turn(0.4, Eigen::Vector3d(1, 0, 1));
    expect_invalid_argument([&] { (void)sh_rotation_matrices(scaled, 4); }, "sh_rotation_matrices",
                            "max |R^T R - I| = 0.0201");
    Eigen::Matrix3d sheared = Eigen::Matrix3d::Identity();
    sheared(0, 2) = 1e-6;
    expect_invalid_argument(
        [&] { (void)rotate_sh_coefficients(Eigen::MatrixXd::Ones(4, 1), sheared); },
        "rotate_sh_coefficients", "max |R^T R - I| = 1e-06");
    Eigen::Matrix3d not_a_number = Eigen::Matrix3d::Identity();
    not_a_number(1, 1) = std::numeric_limits<double>::quiet_NaN();
    expect_invalid_argument([&] { (void)sh_rotation_matrices(not_a_number, 4); },
                            "sh_rotation_matrices", "entry (1, 1)");
}

TEST(ShRotationTest, RowCountThatIsNotASquareIsRejected) {
    const Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (const int rows : {0, 2, 5, 15}) {
        expect_invalid_argument(
            [&] { (void)rotate_sh_coefficients(Eigen::MatrixXd::Ones(rows, 3), r); },
            "rotate_sh_coefficients", std::to_string(rows) + " coefficient rows");
    }
    expect_invalid_argument(
        [&] { (void)rotate_sh_coefficients(Eigen::MatrixXd::Ones(sh_count(201), 1), r); },
        "rotate_sh_coefficients", "degree 201");
}

TEST(ShRotationTest, DegreeOutsideRangeIsRejected) {
    const Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    expect_invalid_argument([&] { (void)sh_rotation_matrices(r, -1); }, "sh_rotation_matrices",
                            "got -1");
    expect_invalid_argument([&] { (void)sh_rotation_matrices(r, 201); }, "sh_rotation_matrices",
                            "got 201");
}

}  // namespace
}  // namespace cald
