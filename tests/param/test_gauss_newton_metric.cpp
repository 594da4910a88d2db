#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "cald/core/errors.h"
#include "cald/core/genus_zero_mesh.h"
#include "cald/core/geometry.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "cald/param/authalic.h"
#include "cald/param/authalic_energy.h"
#include "cald/param/gauss_newton_metric.h"
#include "cald/param/progressive_map.h"
#include "support/banana.h"
#include "support/test_data.h"
#include "support/threads.h"

namespace cald {
namespace {

using param_detail::GaussNewtonMetric;

using test::banana;

/// d in the metric's tangent coordinates (two a vertex) for the tangent field u.
Eigen::VectorXd coordinates(const GaussNewtonMetric& metric, const Vertices& u) {
    const auto& basis = metric.basis();
    Eigen::VectorXd d(2 * u.rows());
    for (Eigen::Index i = 0; i < u.rows(); ++i) {
        d(2 * i) = basis.block<1, 3>(i, 0).dot(u.row(i));
        d(2 * i + 1) = basis.block<1, 3>(i, 3).dot(u.row(i));
    }
    return d;
}

Vertices random_tangent(const Vertices& points, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal;
    Vertices u(points.rows(), 3);
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
        const Eigen::RowVector3d r(normal(rng), normal(rng), normal(rng));
        const Eigen::RowVector3d x = points.row(i);
        u.row(i) = r - r.dot(x) * x;
    }
    return u;
}

/// The banana at 2 subdivisions, its progressive start, and its energy (mu = 0.01).
struct BananaMap {
    GenusZeroMesh mesh{banana(2)};
    Vertices start = progressive_sphere_map(mesh).points;
    AuthalicEnergy energy{mesh.mesh(), 0.01};
};

TEST(GaussNewtonMetricTest, IsPositiveDefiniteAndSolvesItsOwnMatrix) {
    const BananaMap banana_map;
    const auto& [mesh, start, energy] = banana_map;
    GaussNewtonMetric metric(mesh.mesh(), energy, 0.01, "test");
    metric.update(start);
    EXPECT_EQ(metric.updates(), 1);
    const Eigen::SparseMatrix<double> full = metric.matrix().selfadjointView<Eigen::Lower>();
    ASSERT_EQ(full.rows(), 2 * mesh.mesh().num_vertices());
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const Vertices u = random_tangent(start, seed);
        const Vertices x = metric.solve(u);
        // The solution is tangent at each point, and solves the metric's own system.
        for (Eigen::Index i = 0; i < x.rows(); ++i) {
            EXPECT_NEAR(x.row(i).dot(start.row(i)), 0.0, 1e-12) << i;
        }
        const Eigen::VectorXd d = coordinates(metric, x);
        const Eigen::VectorXd r = coordinates(metric, u);
        EXPECT_LT((full * d - r).norm(), 1e-9 * r.norm()) << seed;
    }
}

TEST(GaussNewtonMetricTest, ItsConformalPartIsTheCotangentStiffnessOverTheChordArea) {
    // The metric with mu minus the metric without is mu A / S times the Hessian of Q, whose
    // quadratic form is sum_k cot_k |u_{k+1} - u_{k+2}|^2 (the corners' cotangents, each with
    // its opposite edge) for a displacement u of the corners.
    const BananaMap banana_map;
    const auto& [mesh, points, energy] = banana_map;
    const TriMesh& object = mesh.mesh();
    const double mu = 0.01;  // the energy's
    GaussNewtonMetric with(object, energy, mu, "test"), without(object, energy, 0.0, "test");
    with.update(points);
    without.update(points);
    ASSERT_EQ(with.basis(), without.basis());
    const Eigen::SparseMatrix<double> difference =
        Eigen::SparseMatrix<double>(with.matrix().selfadjointView<Eigen::Lower>()) -
        Eigen::SparseMatrix<double>(without.matrix().selfadjointView<Eigen::Lower>());
    const Eigen::VectorXd& area = energy.object_areas();
    const auto cot = corner_cotangents(object);
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const Vertices u = random_tangent(points, seed);
        const Eigen::VectorXd d = coordinates(with, u);
        double expected = 0.0;
        for (Eigen::Index f = 0; f < object.num_faces(); ++f) {
            const int v[3] = {object.F(f, 0), object.F(f, 1), object.F(f, 2)};
            const Eigen::Vector3d a = points.row(v[0]).transpose();
            const Eigen::Vector3d b = points.row(v[1]).transpose();
            const Eigen::Vector3d c = points.row(v[2]).transpose();
            const double chord = 0.5 * (b - a).cross(c - a).norm();
            double form = 0.0;
            for (int k = 0; k < 3; ++k) {
                form += cot(f, k) * (u.row(v[(k + 1) % 3]) - u.row(v[(k + 2) % 3])).squaredNorm();
            }
            expected += mu * area(f) / chord * form;
        }
        EXPECT_NEAR(d.dot(difference * d), expected, 1e-9 * expected) << seed;
    }
}

TEST(GaussNewtonMetricTest, ANewShapeWeightTakesEffectAtTheNextUpdate) {
    // The area target's rounds carry a metric into a descent with a lighter weight
    // (authalic.cpp): the factor stays until the next update, which assembles with the new one.
    const BananaMap banana_map;
    const auto& [mesh, points, energy] = banana_map;
    const TriMesh& object = mesh.mesh();
    GaussNewtonMetric carried(object, energy, 0.01, "test"), light(object, energy, 0.001, "test");
    carried.update(points);
    light.update(points);
    const Eigen::SparseMatrix<double> before = carried.matrix();
    const Vertices u = random_tangent(points, 7);
    const Vertices solved = carried.solve(u);
    carried.set_shape_weight(0.001);
    EXPECT_TRUE(carried.solve(u) == solved);  // the factor as it was
    EXPECT_EQ(Eigen::SparseMatrix<double>(carried.matrix() - before).norm(), 0.0);
    carried.update(points);
    EXPECT_EQ(Eigen::SparseMatrix<double>(carried.matrix() - light.matrix()).norm(), 0.0);
    EXPECT_GT(Eigen::SparseMatrix<double>(carried.matrix() - before).norm(), 0.0);
    EXPECT_TRUE(carried.solve(u) == light.solve(u));
}

TEST(GaussNewtonMetricTest, AFoldedMapIsRefusedByNameAndTheLastMetricIsKept) {
    const BananaMap banana_map;
    const auto& [mesh, start, energy] = banana_map;
    GaussNewtonMetric metric(mesh.mesh(), energy, 0.01, "test_function");
    metric.update(start);
    const Vertices u = random_tangent(start, 7);
    const Vertices before = metric.solve(u);
    Vertices mirrored = start;
    mirrored.col(0) = -mirrored.col(0);  // every face turned over
    try {
        metric.update(mirrored);
        FAIL() << "a folded map was taken";
    } catch (const NumericalError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("test_function"), std::string::npos) << message;
        EXPECT_NE(
            message.find(std::to_string(mesh.mesh().num_faces()) + " faces with no positive area"),
            std::string::npos)
            << message;
    }
    // Nothing half-done: the metric of the last good update, in its own basis.
    EXPECT_EQ(metric.updates(), 1);
    EXPECT_EQ(metric.solve(u), before);
}

TEST(GaussNewtonMetricTest, IsTheEnergysHessianWhereEveryFaceKeepsItsArea) {
    // The regular icosahedron on its sphere: its 20 faces are congruent, so every spherical
    // face has exactly its object area (both scaled to 4 pi) and the gradient vanishes. There,
    // with no conformal term, the left-out part of the area term's Hessian (g' times the
    // Hessian of omega) is zero, and the metric is the Hessian itself, up to its mass shift.
    const TriMesh object = icosphere(0);
    const Vertices points = object.V.rowwise().normalized();
    const AuthalicEnergy energy(object, 0.0);
    Vertices g;
    const double e0 = energy.value_and_gradient(points, g);
    ASSERT_LT(e0, 1e-24);
    ASSERT_LT(g.norm(), 1e-12);
    GaussNewtonMetric metric(object, energy, 0.0, "test");
    metric.update(points);
    const Eigen::SparseMatrix<double> full = metric.matrix().selfadjointView<Eigen::Lower>();
    for (unsigned seed = 1; seed <= 4; ++seed) {
        const Vertices u = random_tangent(points, seed);
        const Eigen::VectorXd d = coordinates(metric, u);
        const double t = 1e-4;
        Vertices plus = points + t * u, minus = points - t * u;
        plus.rowwise().normalize();
        minus.rowwise().normalize();
        const double second = (energy.value(plus) - 2.0 * e0 + energy.value(minus)) / (t * t);
        const double quadratic = d.dot(full * d);
        EXPECT_NEAR(quadratic, second, 2e-3 * second) << seed;
    }
}

TEST(GaussNewtonMetricTest, TheDescentWithItGoesLowerThanWithTheSobolevMetric) {
    const GenusZeroMesh mesh(banana(3));
    AuthalicOptions sobolev;
    sobolev.gauss_newton_max_vertices = 0;
    sobolev.max_iterations = 60;
    sobolev.tolerance = 0.0;
    AuthalicOptions gauss_newton = sobolev;
    gauss_newton.gauss_newton_max_vertices = 20000;
    gauss_newton.gauss_newton_after = 10;
    const AuthalicResult a = authalic_map(mesh, sobolev);
    const AuthalicResult b = authalic_map(mesh, gauss_newton);
    EXPECT_EQ(a.gauss_newton_updates, 0);
    // Updated at iteration 11 (and not again: every 80 or more).
    EXPECT_EQ(b.gauss_newton_updates, 1);
    ASSERT_EQ(a.iterations, 60);
    ASSERT_GT(b.iterations, 10);
    // The first 10 iterations are the same descent. Then, in at most as many iterations, the
    // Gauss-Newton descent goes lower (on this mesh it stalls, converged, before 60).
    EXPECT_EQ(a.history[10].energy, b.history[10].energy);
    EXPECT_LT(b.history.back().energy, a.history.back().energy);
    EXPECT_TRUE(b.certificate.bijective());
    EXPECT_EQ(b.final_metrics.flipped_triangles, 0u);
    for (std::size_t i = 1; i < b.history.size(); ++i) {
        EXPECT_LE(b.history[i].energy, b.history[i - 1].energy) << i;
    }
}

TEST(GaussNewtonMetricTest, ADescentStillFarFromItsEndChangesToItEarly) {
    const GenusZeroMesh mesh(banana(3));
    AuthalicOptions o;
    o.max_iterations = 40;
    o.tolerance = 0.0;
    o.area_target = 0.0;
    o.gauss_newton_after = 30;
    o.gauss_newton_early_energy = 0.0;  // every descent is still far from its end at 20
    const AuthalicResult early = authalic_map(mesh, o);
    o.gauss_newton_early_energy = 1e9;  // none is: the change comes at 30
    const AuthalicResult late = authalic_map(mesh, o);
    EXPECT_EQ(early.gauss_newton_updates, 1);
    EXPECT_EQ(late.gauss_newton_updates, 1);
    // The same 20 iterations; the 21st is the first with the Gauss-Newton metric.
    ASSERT_GT(early.history.size(), 22u);
    ASSERT_GT(late.history.size(), 22u);
    EXPECT_EQ(early.history[20].energy, late.history[20].energy);
    EXPECT_NE(early.history[21].energy, late.history[21].energy);
    EXPECT_TRUE(early.certificate.bijective());
}

TEST(GaussNewtonMetricTest, TheDescentWithItIsTheSameForOneAndTwoThreads) {
    const GenusZeroMesh mesh(banana(2));
    AuthalicOptions o;
    o.gauss_newton_after = 5;
    o.gauss_newton_refresh = 20;  // updated at least twice: the refactorisation too
    o.max_iterations = 70;
    const AuthalicResult one = test::with_threads(1, [&] { return authalic_map(mesh, o); });
    const AuthalicResult two = test::with_threads(2, [&] { return authalic_map(mesh, o); });
    EXPECT_GE(one.gauss_newton_updates, 2);
    EXPECT_EQ(one.points, two.points);
}

TEST(GaussNewtonMetricTest, OutOfRangeOptionsAreRefused) {
    const GenusZeroMesh mesh(icosphere(1));
    AuthalicOptions o;
    o.gauss_newton_refresh = 0;
    EXPECT_THROW((void)authalic_map(mesh, o), InvalidArgumentError);
    o = {};
    o.gauss_newton_after = -1;
    EXPECT_THROW((void)authalic_map(mesh, o), InvalidArgumentError);
    o = {};
    o.gauss_newton_max_vertices = -1;
    EXPECT_THROW((void)authalic_map(mesh, o), InvalidArgumentError);
}

TEST(GaussNewtonMetricRealDataTest, TheKnightsLongDescentIsShort) {
    CALD_REQUIRE_SHARED_DATA();
    // Under the Sobolev metric alone the decimated knight takes 2141 iterations to Ca 1.071
    // (session 11's bench_map, Sobolev-only column); with the Gauss-Newton metric from iteration
    // 21 (the early change), 178 to 1.090 (session 13), where its stale metric's short steps
    // ended it; judged on a fresh metric (authalic.cpp), 487 to 1.029, the area target met in
    // two rounds (session 18). From session 19's start, 207 to 1.075: its two rounds reach
    // 1.0355, short of the area target, and are undone (authalic.h). (1.085 below: short of the
    // stale metric's end, 1.090.)
    const GenusZeroMesh mesh(
        read_mesh(*test::shared_data() / "meshes" / "knight_decimated_502v.off").mesh);
    const AuthalicResult r = authalic_map(mesh);
    EXPECT_TRUE(r.converged) << r.stop_reason;
    EXPECT_LT(r.iterations, 1000);
    EXPECT_GT(r.gauss_newton_updates, 0);
    EXPECT_TRUE(r.certificate.bijective());
    EXPECT_EQ(r.final_metrics.flipped_triangles, 0u);
    EXPECT_LT(r.final_metrics.area_distortion, 1.085);
    EXPECT_LT(r.final_metrics.area_distortion_object_weighted, 1.085);
}

}  // namespace
}  // namespace cald
