#include "cald/param/sparse_cholesky.h"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <thread>
#include <vector>

#include "cald/core/errors.h"
#include "support/metric_matrix.h"
#include "support/threads.h"

namespace cald {
namespace {

using param_detail::SparseCholesky;
using test::laplacian_plus_mass;

Eigen::MatrixXd right_hand_sides(Eigen::Index n) {
    Eigen::MatrixXd b(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
        b(i, 0) = 1.0;
        b(i, 1) = std::sin(0.37 * static_cast<double>(i));
        b(i, 2) = static_cast<double>(i % 7) - 3.0;
    }
    return b;
}

using Numeric = SparseCholesky::Numeric;

/// A dense symmetric positive definite matrix of n rows: 2n/3 flops per factor entry.
Eigen::SparseMatrix<double> dense_matrix(int n) {
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            t.emplace_back(i, j, i == j ? 2.0 * n : 1.0 / (1.0 + std::abs(i - j)));
        }
    }
    Eigen::SparseMatrix<double> A(n, n);
    A.setFromTriplets(t.begin(), t.end());
    return A;
}

/// The 7-point Laplacian of a k x k x k grid plus the identity: a 3D pattern, whose factor
/// fills in far more than a surface's.
Eigen::SparseMatrix<double> grid_laplacian(int k) {
    const auto at = [k](int x, int y, int z) { return (x * k + y) * k + z; };
    std::vector<Eigen::Triplet<double>> t;
    for (int x = 0; x < k; ++x) {
        for (int y = 0; y < k; ++y) {
            for (int z = 0; z < k; ++z) {
                const int i = at(x, y, z);
                t.emplace_back(i, i, 7.0);
                const int next[3][3] = {{x + 1, y, z}, {x, y + 1, z}, {x, y, z + 1}};
                for (const auto& n : next) {
                    if (n[0] == k || n[1] == k || n[2] == k) continue;
                    const int j = at(n[0], n[1], n[2]);
                    t.emplace_back(i, j, -1.0);
                    t.emplace_back(j, i, -1.0);
                }
            }
        }
    }
    Eigen::SparseMatrix<double> A(k * k * k, k * k * k);
    A.setFromTriplets(t.begin(), t.end());
    return A;
}

/// The solutions of A x = b from four factorisations made at once, on four threads.
std::vector<Eigen::MatrixXd> factored_at_once(
    const Eigen::SparseMatrix<double>& A, const Eigen::MatrixXd& b, Numeric numeric,
    SparseCholesky::Ordering ordering = SparseCholesky::Ordering::automatic) {
    std::vector<Eigen::MatrixXd> solutions(4);
    std::vector<std::thread> threads;
    for (std::size_t k = 0; k < solutions.size(); ++k) {
        threads.emplace_back([&, k] {
            const SparseCholesky solver(A, ordering, numeric);
            solutions[k] = solver.solve(b);
        });
    }
    for (std::thread& t : threads) t.join();
    return solutions;
}

TEST(SparseCholesky, SolvesAsEigensOwnFactorisationDoes) {
    const Eigen::SparseMatrix<double> A = laplacian_plus_mass(3);
    const Eigen::MatrixXd b = right_hand_sides(A.rows());
    Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> reference(A);
    const Eigen::MatrixXd expected = reference.solve(b);
    for (auto ordering :
         {SparseCholesky::Ordering::automatic, SparseCholesky::Ordering::nested_dissection}) {
        for (auto numeric : {Numeric::supernodal, Numeric::simplicial}) {
            SCOPED_TRACE(numeric == Numeric::supernodal ? "supernodal" : "simplicial");
            const SparseCholesky solver(A, ordering, numeric);
            ASSERT_TRUE(solver.ok());
            EXPECT_EQ(solver.supernodal(), numeric == Numeric::supernodal);
            const Eigen::MatrixXd x = solver.solve(b);
            EXPECT_LT((x - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.cwiseAbs().maxCoeff());
            EXPECT_LT((A * x - b).cwiseAbs().maxCoeff(), 1e-9);
            // Its lower triangle alone is all it reads (sobolev_metric.cpp assembles only that).
            const Eigen::SparseMatrix<double> lower = A.triangularView<Eigen::Lower>();
            const SparseCholesky from_lower(lower, ordering, numeric);
            ASSERT_TRUE(from_lower.ok());
            EXPECT_LT((from_lower.solve(b) - x).cwiseAbs().maxCoeff(),
                      1e-12 * x.cwiseAbs().maxCoeff());
        }
    }
}

TEST(SparseCholesky, ChoosesTheSupernodalFormWhereTheFactorIsDense) {
    // 642 vertices: about 20 flops a factor entry, simplicial. Dense, 400 rows: about 267.
    const Eigen::SparseMatrix<double> sparse = laplacian_plus_mass(3);
    const SparseCholesky a(sparse);
    ASSERT_TRUE(a.ok());
    EXPECT_FALSE(a.supernodal()) << a.factor_flops() / a.factor_entries() << " flops an entry";
    const Eigen::SparseMatrix<double> dense = dense_matrix(400);
    const SparseCholesky b(dense);
    ASSERT_TRUE(b.ok());
    EXPECT_TRUE(b.supernodal()) << b.factor_flops() / b.factor_entries() << " flops an entry";
    const Eigen::MatrixXd rhs = right_hand_sides(dense.rows());
    EXPECT_LT((dense * b.solve(rhs) - rhs).cwiseAbs().maxCoeff(), 1e-10);
    // The simplicial form of the dense matrix solves it too.
    const SparseCholesky c(dense, SparseCholesky::Ordering::automatic, Numeric::simplicial);
    ASSERT_TRUE(c.ok());
    EXPECT_LT((dense * c.solve(rhs) - rhs).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(SparseCholesky, RefactorsNewValuesInEitherForm) {
    // The Gauss-Newton metric's use: one analysis, values that change, one of them not
    // positive definite on the way.
    const Eigen::SparseMatrix<double> A = laplacian_plus_mass(4);
    Eigen::SparseMatrix<double> B = A, indefinite = A;
    for (int k = 0; k < B.outerSize(); ++k) {
        for (Eigen::SparseMatrix<double>::InnerIterator it(B, k); it; ++it) {
            if (it.row() == it.col()) it.valueRef() *= 1.5;
        }
    }
    indefinite.coeffRef(7, 7) = -1.0;
    const Eigen::MatrixXd b = right_hand_sides(A.rows());
    for (auto numeric : {Numeric::supernodal, Numeric::simplicial}) {
        SCOPED_TRACE(numeric == Numeric::supernodal ? "supernodal" : "simplicial");
        SparseCholesky solver(A, SparseCholesky::Ordering::automatic, SparseCholesky::AnalyseOnly{},
                              numeric);
        EXPECT_FALSE(solver.ok());
        ASSERT_TRUE(solver.factor(A));
        EXPECT_EQ(solver.supernodal(), numeric == Numeric::supernodal);
        EXPECT_LT((A * solver.solve(b) - b).cwiseAbs().maxCoeff(), 1e-9);
        EXPECT_FALSE(solver.factor(indefinite));
        EXPECT_THROW((void)solver.solve(b), NumericalError);
        ASSERT_TRUE(solver.factor(B));
        EXPECT_EQ(solver.supernodal(), numeric == Numeric::supernodal);
        EXPECT_LT((B * solver.solve(b) - b).cwiseAbs().maxCoeff(), 1e-9);
    }
}

TEST(SparseCholesky, BothFormsGiveTheSameSolutionToRounding) {
    // The simplicial factor copied into the supernodes is the supernodal factor, to rounding:
    // a misplaced column or padding would be far off.
    const Eigen::SparseMatrix<double> A = laplacian_plus_mass(4);
    const Eigen::MatrixXd b = right_hand_sides(A.rows());
    const SparseCholesky supernodal(A, SparseCholesky::Ordering::automatic, Numeric::supernodal);
    const SparseCholesky simplicial(A, SparseCholesky::Ordering::automatic, Numeric::simplicial);
    ASSERT_TRUE(supernodal.ok() && simplicial.ok());
    ASSERT_FALSE(simplicial.supernodal());
    const Eigen::MatrixXd x = supernodal.solve(b);
    EXPECT_LT((simplicial.solve(b) - x).cwiseAbs().maxCoeff(), 1e-12 * x.cwiseAbs().maxCoeff());
}

TEST(SparseCholesky, ConcurrentSimplicialFactorisationsGiveTheSameBits) {
    // authalic_map factors the full mesh's metric beside the start's levels.
    const Eigen::SparseMatrix<double> A = laplacian_plus_mass(4);
    const Eigen::MatrixXd b = right_hand_sides(A.rows());
    const Eigen::MatrixXd expected =
        SparseCholesky(A, SparseCholesky::Ordering::automatic, Numeric::simplicial).solve(b);
    const std::vector<Eigen::MatrixXd> solutions = factored_at_once(A, b, Numeric::simplicial);
    for (std::size_t k = 0; k < solutions.size(); ++k) {
        EXPECT_TRUE(solutions[k] == expected) << "factorisation " << k;
    }
}

// The default ordering runs AMD alone first (outside the lock on the analyses) and CHOLMOD's
// default choice only where, by CHOLMOD's own test, it tries METIS: the analysis is the
// default's either way. The matrices take both ways: the surfaces and the 20^3 grid keep AMD
// untried by METIS, the 24^3 and 28^3 grids fill in enough for METIS to be tried.
TEST(SparseCholesky, AutomaticOrderingIsCholmodsDefault) {
    bool untried = false, tried = false;
    for (const Eigen::SparseMatrix<double>& A :
         {laplacian_plus_mass(3), laplacian_plus_mass(5), grid_laplacian(20), grid_laplacian(24),
          grid_laplacian(28)}) {
        Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> reference;
        reference.cholmod().print = 0;
        reference.analyzePattern(A);
        const cholmod_common& c = reference.cholmod();
        ASSERT_GE(c.status, CHOLMOD_OK);
        // The default's methods: the user's ordering (none), AMD, METIS (-1 where not tried).
        (c.method[2].lnz >= 0.0 ? tried : untried) = true;
        const SparseCholesky solver(A, SparseCholesky::Ordering::automatic,
                                    SparseCholesky::AnalyseOnly{});
        EXPECT_EQ(solver.factor_entries(), c.lnz) << A.rows() << " rows";
        EXPECT_EQ(solver.factor_flops(), c.fl) << A.rows() << " rows";
    }
    EXPECT_TRUE(untried);
    EXPECT_TRUE(tried);
}

// METIS, under CHOLMOD's nested dissection, draws on the C library's rand(), one state for the
// whole process, and seeds it at each call: two orderings at once interleave their draws, and
// their factors (the same matrix, another order) differ in the last bits. authalic_map orders
// the full mesh's metric that way beside the start's largest levels (at 1M vertices its map
// was not the same from run to run). Without the lock on the analyses this failed in most runs.
TEST(SparseCholesky, ConcurrentNestedDissectionsGiveTheSameBits) {
    const Eigen::SparseMatrix<double> A = laplacian_plus_mass(5);
    const Eigen::MatrixXd b = right_hand_sides(A.rows());
    constexpr auto nested = SparseCholesky::Ordering::nested_dissection;
    const Eigen::MatrixXd expected = SparseCholesky(A, nested, Numeric::supernodal).solve(b);
    for (int round = 0; round < 3; ++round) {
        const std::vector<Eigen::MatrixXd> solutions =
            factored_at_once(A, b, Numeric::supernodal, nested);
        for (std::size_t k = 0; k < solutions.size(); ++k) {
            EXPECT_TRUE(solutions[k] == expected) << "round " << round << ", factorisation " << k;
        }
    }
}

TEST(SparseCholesky, SimplicialFormRefusesAnotherPattern) {
    const Eigen::SparseMatrix<double> A = laplacian_plus_mass(2);
    SparseCholesky solver(A, SparseCholesky::Ordering::automatic, Numeric::simplicial);
    ASSERT_TRUE(solver.ok());
    Eigen::SparseMatrix<double> other = A;
    other.coeffRef(A.rows() - 1, 0) = 1e-3;  // an entry the analysis did not see
    other.coeffRef(0, A.rows() - 1) = 1e-3;
    EXPECT_FALSE(solver.factor(other));
    EXPECT_FALSE(solver.ok());
    EXPECT_THROW((void)solver.solve(right_hand_sides(A.rows())), NumericalError);
    // One entry fewer than the analysis saw is refused too (this form reads the values by
    // their place in the analysed pattern).
    Eigen::SparseMatrix<double> fewer = A.triangularView<Eigen::Lower>();
    Eigen::Index neighbour = 0;  // vertex 0's first neighbour below it
    for (Eigen::SparseMatrix<double>::InnerIterator it(fewer, 0); it && neighbour == 0; ++it) {
        neighbour = it.row();
    }
    ASSERT_GT(neighbour, 0);
    fewer.coeffRef(neighbour, 0) = 0.0;
    fewer.prune(0.0);
    ASSERT_EQ(fewer.nonZeros() + 1,
              Eigen::SparseMatrix<double>(A.triangularView<Eigen::Lower>()).nonZeros());
    EXPECT_FALSE(solver.factor(fewer));
    // And the analysed pattern is factored again after both refusals.
    EXPECT_TRUE(solver.factor(A));
}

TEST(SparseCholesky, SimplicialFormGivesTheSameBitsForOneAndTwoThreads) {
    const Eigen::SparseMatrix<double> A = laplacian_plus_mass(5);
    const Eigen::MatrixXd b = right_hand_sides(A.rows());
    const SparseCholesky solver(A, SparseCholesky::Ordering::automatic, Numeric::simplicial);
    ASSERT_TRUE(solver.ok());
    ASSERT_FALSE(solver.supernodal());
    const Eigen::MatrixXd one = test::with_threads(1, [&] { return solver.solve(b); });
    const Eigen::MatrixXd two = test::with_threads(2, [&] { return solver.solve(b); });
    EXPECT_TRUE(one == two);
    EXPECT_LT((A * one - b).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(SparseCholesky, SolvesATinySystem) {
    // A 3 x 3 system: one supernode, nothing for two threads to share.
    Eigen::SparseMatrix<double> A(3, 3);
    A.insert(0, 0) = 2.0;
    A.insert(1, 1) = 3.0;
    A.insert(2, 2) = 4.0;
    A.insert(1, 0) = -1.0;
    A.insert(0, 1) = -1.0;
    const SparseCholesky solver(A);
    ASSERT_TRUE(solver.ok());
    const Eigen::MatrixXd x = solver.solve(Eigen::MatrixXd::Ones(3, 1));
    EXPECT_LT((A * x - Eigen::MatrixXd::Ones(3, 1)).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(SparseCholesky, RefusesAMatrixThatIsNotPositiveDefinite) {
    Eigen::SparseMatrix<double> A = laplacian_plus_mass(1);
    A.coeffRef(5, 5) = -1.0;
    for (auto numeric : {Numeric::supernodal, Numeric::simplicial}) {
        const SparseCholesky solver(A, SparseCholesky::Ordering::automatic, numeric);
        EXPECT_FALSE(solver.ok());
        EXPECT_THROW((void)solver.solve(Eigen::MatrixXd::Ones(A.rows(), 1)), NumericalError);
    }
}

/// Tests that set OpenBLAS's thread count: skipped where the BLAS under CHOLMOD is not
/// OpenBLAS, and the count given back after.
class SparseCholeskyOpenBlas : public ::testing::Test {
  protected:
    using Set = void (*)(int);
    using Get = int (*)();
    void SetUp() override {
        if (set == nullptr || get == nullptr) {
            GTEST_SKIP() << "the BLAS under CHOLMOD is not OpenBLAS";
        }
        original_ = get();
    }
    void TearDown() override {
        if (original_ > 0) set(original_);
    }
    const Set set = reinterpret_cast<Set>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
    const Get get = reinterpret_cast<Get>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));

  private:
    int original_ = 0;
};

// With a threaded OpenBLAS under CHOLMOD, a factor made with its threads differs in the last
// bits from one made on one thread; the solver runs the BLAS on one thread. (With that disabled
// this test failed at 2 and 4 threads with the pthread build, on this 40,962-vertex matrix.)
TEST_F(SparseCholeskyOpenBlas, SameBitsWhateverTheBlasThreadCount) {
    // Large enough for OpenBLAS to split its blocks between threads (40,962 vertices).
    const Eigen::SparseMatrix<double> A = laplacian_plus_mass(6);
    const Eigen::MatrixXd b = right_hand_sides(A.rows());
    std::vector<Eigen::MatrixXd> solutions;
    for (int threads : {1, 2, 4}) {
        set(threads);
        const SparseCholesky solver(A, SparseCholesky::Ordering::automatic, Numeric::supernodal);
        ASSERT_TRUE(solver.ok());
        solutions.push_back(solver.solve(b));
    }
    for (std::size_t k = 1; k < solutions.size(); ++k) {
        EXPECT_TRUE(solutions[k] == solutions[0]) << "BLAS thread count " << (k == 1 ? 2 : 4);
    }
}

// Two factorisations at once (authalic_map factors its metric beside the start's level
// descents), started with the BLAS on two threads: each gives the one-thread bits.
TEST_F(SparseCholeskyOpenBlas, ConcurrentFactorisationsKeepOneBlasThread) {
    const Eigen::SparseMatrix<double> A = laplacian_plus_mass(6);
    const Eigen::MatrixXd b = right_hand_sides(A.rows());
    set(1);
    const Eigen::MatrixXd expected =
        SparseCholesky(A, SparseCholesky::Ordering::automatic, Numeric::supernodal).solve(b);
    set(2);
    const std::vector<Eigen::MatrixXd> solutions = factored_at_once(A, b, Numeric::supernodal);
    for (std::size_t k = 0; k < solutions.size(); ++k) {
        EXPECT_TRUE(solutions[k] == expected) << "factorisation " << k;
    }
}

}  // namespace
}  // namespace cald
