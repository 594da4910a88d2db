#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <numbers>
#include <random>

#include "cald/core/errors.h"
#include "cald/sh/basis.h"
#include "cald/sh/fit.h"

namespace cald {
namespace {

constexpr double pi = std::numbers::pi;

TEST(ShBasisTest, BasisIsOrthonormalOnTheSphere) {
    // Gauss-Legendre in cos(theta) (Golub-Welsch) times a uniform rule in phi integrates the
    // products of degree <= 2 * 8 exactly.
    const int degree = 8, n = 12, m = 2 * degree + 2;
    Eigen::MatrixXd jacobi = Eigen::MatrixXd::Zero(n, n);
    for (int k = 1; k < n; ++k)
        jacobi(k, k - 1) = jacobi(k - 1, k) = k / std::sqrt(4.0 * k * k - 1.0);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(jacobi);
    Eigen::VectorXd theta(n * m), phi(n * m), weight(n * m);
    for (int i = 0; i < n; ++i) {
        const double w = 2.0 * eig.eigenvectors()(0, i) * eig.eigenvectors()(0, i);
        for (int j = 0; j < m; ++j) {
            theta(i * m + j) = std::acos(eig.eigenvalues()(i));
            phi(i * m + j) = 2.0 * pi * j / m;
            weight(i * m + j) = w * 2.0 * pi / m;
        }
    }
    const Eigen::MatrixXd Y = sh_basis(theta, phi, degree);
    const Eigen::MatrixXd gram = Y.transpose() * weight.asDiagonal() * Y;
    const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(sh_count(degree), sh_count(degree));
    EXPECT_NEAR((gram - identity).cwiseAbs().maxCoeff(), 0.0, 1e-12);
}

TEST(ShBasisTest, LowDegreeFunctionsHaveTheirClosedForms) {
    Eigen::VectorXd theta(1), phi(1);
    theta << 0.7;
    phi << 1.3;
    const Eigen::MatrixXd Y = sh_basis(theta, phi, 1);
    EXPECT_NEAR(Y(0, sh_index(0, 0)), 0.5 / std::sqrt(pi), 1e-15);
    const double c = std::sqrt(3.0 / (4 * pi));
    EXPECT_NEAR(Y(0, sh_index(1, 0)), c * std::cos(0.7), 1e-15);
    EXPECT_NEAR(Y(0, sh_index(1, 1)), c * std::sin(0.7) * std::cos(1.3), 1e-15);
    EXPECT_NEAR(Y(0, sh_index(1, -1)), c * std::sin(0.7) * std::sin(1.3), 1e-15);
}

TEST(ShFitTest, FitRecoversBandLimitedData) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int degree = 5, samples = 3000;
    Eigen::VectorXd theta(samples), phi(samples);
    for (int i = 0; i < samples; ++i) {
        theta(i) = std::acos(2 * u(rng) - 1);
        phi(i) = 2 * pi * u(rng);
    }
    Eigen::MatrixXd truth(sh_count(degree), 3);
    for (Eigen::Index i = 0; i < truth.size(); ++i) truth(i) = u(rng) - 0.5;
    const Eigen::MatrixXd basis = sh_basis(theta, phi, degree);
    const Eigen::MatrixXd fitted = sh_fit(basis, basis * truth);
    EXPECT_NEAR((fitted - truth).cwiseAbs().maxCoeff(), 0.0, 1e-9);
}

TEST(ShFitTest, TooFewSamplesAreANumericalError) {
    Eigen::VectorXd theta(3), phi(3);
    theta << 0.1, 0.2, 0.3;
    phi << 0, 1, 2;
    const Eigen::MatrixXd basis = sh_basis(theta, phi, 3);
    EXPECT_THROW((void)sh_fit(basis, Eigen::VectorXd::Ones(3)), NumericalError);
    EXPECT_THROW((void)sh_basis(theta, phi, -1), InvalidArgumentError);
    EXPECT_THROW((void)sh_fit(basis, Eigen::VectorXd::Ones(4)), InvalidArgumentError);
}

}  // namespace
}  // namespace cald
