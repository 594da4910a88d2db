#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/sh/basis.h"
#include "cald/sh/distance.h"
#include "cald/sh/fit.h"
#include "cald/sh/quadrature.h"
#include "cald/sh/spharm.h"

namespace cald {
namespace {

constexpr double pi = std::numbers::pi;

Eigen::MatrixXd random_coefficients(int degree, int columns, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal;
    Eigen::MatrixXd c(sh_count(degree), columns);
    for (Eigen::Index i = 0; i < c.size(); ++i) c.data()[i] = normal(rng);
    return c;
}

Vertices random_unit_vectors(Eigen::Index n, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal;
    Vertices p(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
        Eigen::Vector3d v(normal(rng), normal(rng), normal(rng));
        p.row(i) = v.normalized().transpose();
    }
    return p;
}

TEST(SphereQuadratureTest, WeightsSumToTheSphereArea) {
    for (int exactness : {0, 1, 7, 40}) {
        const SphereQuadrature q = gauss_legendre_sphere(exactness);
        EXPECT_NEAR(q.weights.sum(), 4.0 * pi, 1e-12) << exactness;
        EXPECT_NEAR((q.points.rowwise().norm().array() - 1.0).abs().maxCoeff(), 0.0, 1e-15);
    }
}

TEST(SphereQuadratureTest, BasisIsOrthonormalUpToDegree50) {
    // The whole Gram matrix of the 2601 functions under a rule exact to degree 100.
    const int degree = 50;
    const SphereQuadrature q = gauss_legendre_sphere(2 * degree);
    Eigen::MatrixXd y = sh_basis(q.points, degree);
    y.array().colwise() *= q.weights.array().sqrt();
    Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(y.cols(), y.cols());
    gram.selfadjointView<Eigen::Lower>().rankUpdate(y.transpose());
    const Eigen::MatrixXd full = gram.selfadjointView<Eigen::Lower>();
    EXPECT_LT((full - Eigen::MatrixXd::Identity(full.rows(), full.cols())).cwiseAbs().maxCoeff(),
              1e-10);
}

// Orders are orthogonal by the longitude rule alone (exact for equally spaced longitudes), so
// what the recurrences must get right is each order's Legendre functions: checked at phi = 0
// against Gauss-Legendre colatitudes, which is cheap enough for degree 100.
double legendre_orthonormality_error(int degree) {
    Eigen::VectorXd x, w;
    gauss_legendre(degree + 1, x, w);
    const Eigen::VectorXd theta = x.array().acos().matrix();
    const Eigen::VectorXd phi = Eigen::VectorXd::Zero(theta.size());
    const Eigen::MatrixXd y = sh_basis(theta, phi, degree);
    double worst = 0.0;
    for (int m = 0; m <= degree; ++m) {
        const double c = m == 0 ? 1.0 : std::numbers::sqrt2;
        Eigen::MatrixXd p(theta.size(), degree - m + 1);
        for (int l = m; l <= degree; ++l) p.col(l - m) = y.col(sh_index(l, m)) / c;
        const Eigen::MatrixXd gram = 2.0 * pi * p.transpose() * w.asDiagonal() * p;
        worst = std::max(
            worst,
            (gram - Eigen::MatrixXd::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff());
    }
    return worst;
}

TEST(SphereQuadratureTest, LegendreFunctionsAreOrthonormalToDegree50AndStableAt100) {
    EXPECT_LT(legendre_orthonormality_error(50), 1e-10);
    EXPECT_LT(legendre_orthonormality_error(100), 1e-9);
}

TEST(ShLeastSquaresTest, RecoversABandLimitedFunctionExactly) {
    const int degree = 8;
    const Eigen::MatrixXd c = random_coefficients(degree, 3, 7);
    const Vertices p = random_unit_vectors(600, 11);
    const Eigen::MatrixXd values = sh_basis(p, degree) * c;
    const ShLeastSquares fit = sh_least_squares(p, values, degree);
    EXPECT_LT((fit.coefficients - c).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_GE(fit.condition, 1.0);
    // Weights change nothing when the data are exactly in the space.
    const Eigen::VectorXd weights = Eigen::VectorXd::LinSpaced(p.rows(), 0.5, 2.0);
    EXPECT_LT((sh_least_squares(p, values, degree, weights).coefficients - c).cwiseAbs().maxCoeff(),
              1e-10);
}

TEST(ShLeastSquaresTest, ConditionEstimateIsCloseToTheTrueCondition) {
    for (int degree : {4, 10}) {
        const Vertices p = random_unit_vectors(400, 19);
        const Eigen::MatrixXd b = sh_basis(p, degree);
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(b.transpose() * b);
        const double exact = std::sqrt(eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff());
        const double estimate =
            sh_least_squares(p, Eigen::MatrixXd::Zero(400, 1), degree).condition;
        EXPECT_LE(estimate, exact * (1.0 + 1e-9)) << degree;
        EXPECT_GE(estimate, 0.9 * exact) << degree;
        EXPECT_GT(exact, 1.5) << degree;  // random points: a condition that means something
    }
}

TEST(ShLeastSquaresTest, RefusesADegreeTooHighForThePoints) {
    const Vertices p = random_unit_vectors(50, 3);
    try {
        (void)sh_least_squares(p, Eigen::MatrixXd::Zero(50, 3), 8);
        FAIL() << "expected InvalidArgumentError";
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("degree 8 has 81 coefficients"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("got 50"), std::string::npos) << e.what();
    }
}

TEST(ShLeastSquaresTest, RefusesClusteredPoints) {
    // Enough points, but all in a small cap: the high-degree system is hopeless.
    Vertices p = random_unit_vectors(2000, 5);
    for (Eigen::Index i = 0; i < p.rows(); ++i) {
        p.row(i) = (Eigen::Vector3d(0, 0, 1) + 0.05 * p.row(i).transpose()).normalized();
    }
    EXPECT_THROW((void)sh_least_squares(p, Eigen::MatrixXd::Zero(2000, 1), 12), NumericalError);
}

TEST(ShLeastSquaresTest, RefusesNonPositiveWeights) {
    const Vertices p = random_unit_vectors(30, 3);
    Eigen::VectorXd w = Eigen::VectorXd::Ones(30);
    w(17) = 0.0;
    try {
        (void)sh_least_squares(p, Eigen::MatrixXd::Zero(30, 1), 2, w);
        FAIL();
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("point 17"), std::string::npos) << e.what();
    }
}

// The identity map of a polynomial surface: v(u) = f(u) is band-limited, so fits are exact.
TriMesh polynomial_surface(const TriMesh& sphere) {
    TriMesh object = sphere;
    for (Eigen::Index i = 0; i < object.V.rows(); ++i) {
        const Eigen::Vector3d u = sphere.V.row(i).transpose();
        object.V.row(i) << 2.0 * u.x() + 0.3 * u.y() * u.y(), 1.4 * u.y() + 0.2 * u.z() * u.z(),
            u.z() + 0.25 * u.x() * u.x() + 0.5;
    }
    return object;
}

TEST(SpharmFitTest, FitsAPolynomialSurfaceExactlyAndReportsErrorsPerDegree) {
    const TriMesh sphere = icosphere(3);
    const TriMesh object = polynomial_surface(sphere);
    for (bool weighted : {false, true}) {
        SpharmFitOptions options;
        options.degree = 4;
        options.area_weighted = weighted;
        const SpharmFit fit = spharm_fit(object, sphere.V, options);
        ASSERT_EQ(fit.errors.size(), 5u);
        EXPECT_GT(fit.errors[0].mean, 0.5);   // a point is a poor model
        EXPECT_GT(fit.errors[1].mean, 1e-3);  // an ellipsoid misses the quadratic terms
        EXPECT_LT(fit.errors[2].max, 1e-10);  // degree 2 is exact
        EXPECT_LT(fit.errors[4].max, 1e-10);
        EXPECT_LT((spharm_evaluate(fit.model, sphere.V) - object.V).cwiseAbs().maxCoeff(), 1e-10);
    }
}

TEST(SpharmFitTest, AreaWeightsDoNotDependOnTheFaceOrientation) {
    const TriMesh sphere = icosphere(3);
    TriMesh object = polynomial_surface(sphere);
    // Off the model space, so that the weights matter.
    for (Eigen::Index i = 0; i < object.V.rows(); ++i)
        object.V(i, 0) += 0.05 * std::sin(7.0 * static_cast<double>(i));
    SpharmFitOptions options;
    options.degree = 3;
    options.area_weighted = true;
    const SpharmFit outward = spharm_fit(object, sphere.V, options);
    TriMesh inward = object;
    inward.F.col(1).swap(inward.F.col(2));
    const SpharmFit flipped = spharm_fit(inward, sphere.V, options);
    EXPECT_LT((outward.model.coefficients - flipped.model.coefficients).cwiseAbs().maxCoeff(),
              1e-12);
    options.area_weighted = false;
    EXPECT_GT(
        (spharm_fit(object, sphere.V, options).model.coefficients - outward.model.coefficients)
            .cwiseAbs()
            .maxCoeff(),
        1e-6);
}

TEST(SpharmFitTest, ReconstructionSharesTheIcosphereConnectivity) {
    const TriMesh sphere = icosphere(3);
    const SpharmFit fit = spharm_fit(polynomial_surface(sphere), sphere.V, {.degree = 3});
    const TriMesh a = spharm_reconstruct(fit.model, 2);
    const TriMesh b = spharm_reconstruct(fit.model, 2, 1);
    EXPECT_EQ(a.num_vertices(), 162);
    EXPECT_EQ(a.F, icosphere(2).F);
    EXPECT_EQ(a.F, b.F);
    EXPECT_GT((a.V - b.V).cwiseAbs().maxCoeff(), 1e-3);  // truncation removes the quadratic terms
    EXPECT_THROW((void)spharm_reconstruct(fit.model, 2, 4), InvalidArgumentError);
    EXPECT_THROW((void)spharm_reconstruct(fit.model, 12), InvalidArgumentError);
}

TEST(SpharmFitTest, RefusesASphereThatIsNotTheMapOfTheMesh) {
    const TriMesh sphere = icosphere(2);
    const TriMesh object = polynomial_surface(sphere);
    EXPECT_THROW((void)spharm_fit(object, icosphere(1).V), InvalidArgumentError);
    Vertices off = sphere.V;
    off.row(40) *= 1.5;
    try {
        (void)spharm_fit(object, off, {.degree = 2});
        FAIL();
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("sphere vertex 40"), std::string::npos) << e.what();
    }
    // 162 vertices cannot carry a degree-15 model (256 coefficients).
    EXPECT_THROW((void)spharm_fit(object, sphere.V, {.degree = 15}), InvalidArgumentError);
}

TEST(SpharmDistanceTest, IsZeroToItselfSymmetricAndATranslationAway) {
    SpharmModel a{.degree = 5, .coefficients = random_coefficients(5, 3, 1), .normalization = {}};
    SpharmModel b{.degree = 3, .coefficients = random_coefficients(3, 3, 2), .normalization = {}};
    EXPECT_EQ(spharm_distance(a, a).msd, 0.0);
    EXPECT_EQ(spharm_distance(a, b).msd, spharm_distance(b, a).msd);
    EXPECT_EQ(spharm_distance(a, b).degree, 5);
    // Moving a surface by t moves every point by t: the MSD is |t|^2.
    SpharmModel moved = a;
    const Eigen::Vector3d t(0.3, -1.2, 2.0);
    moved.coefficients.row(0) += std::sqrt(4.0 * pi) * t.transpose();
    EXPECT_NEAR(spharm_distance(a, moved).msd, t.squaredNorm(), 1e-12);
    EXPECT_NEAR(spharm_distance(a, moved).rms, t.norm(), 1e-12);
    // And it agrees with the mean over the sphere of the squared point distance.
    const SphereQuadrature q = gauss_legendre_sphere(10);
    const Vertices pa = spharm_evaluate(a, q.points), pb = spharm_evaluate(b, q.points);
    const double mean = q.weights.dot((pa - pb).rowwise().squaredNorm()) / (4.0 * pi);
    EXPECT_NEAR(spharm_distance(a, b).msd, mean, 1e-10 * mean);
}

}  // namespace
}  // namespace cald
