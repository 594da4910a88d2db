#include "cald/param/tree_solve.h"

#include <gtest/gtest.h>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <vector>

#include "cald/core/errors.h"
#include "support/metric_matrix.h"
#include "support/threads.h"

namespace cald {
namespace {

using param_detail::TreeSolve;
using test::laplacian_plus_mass;

/// Eigen's CHOLMOD wrapper, opened for its factor; supernodal, with the ordering asked for.
struct Factor : Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> {
    Factor(const Eigen::SparseMatrix<double>& A, int ordering) {
        cholmod().nmethods = 1;
        cholmod().method[0].ordering = ordering;
        cholmod().supernodal = CHOLMOD_SUPERNODAL;
        compute(A);
    }
    [[nodiscard]] const cholmod_factor& factor() const { return *m_cholmodFactor; }
};

Eigen::MatrixXd right_hand_sides(Eigen::Index n, Eigen::Index columns) {
    Eigen::MatrixXd b(n, columns);
    for (Eigen::Index i = 0; i < n; ++i) {
        for (Eigen::Index c = 0; c < columns; ++c) {
            b(i, c) = std::sin(0.37 * static_cast<double>(i) + static_cast<double>(c)) +
                      static_cast<double>((i + c) % 7) - 3.0;
        }
    }
    return b;
}

void expect_solves(const Eigen::SparseMatrix<double>& A, int ordering, const char* what) {
    const Factor factor(A, ordering);
    ASSERT_EQ(factor.info(), Eigen::Success) << what;
    const TreeSolve tree(factor.factor());
    const Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> reference(A);
    for (Eigen::Index columns : {1, 2, 3, 5}) {
        const Eigen::MatrixXd b = right_hand_sides(A.rows(), columns);
        const Eigen::MatrixXd expected = reference.solve(b);
        const Eigen::MatrixXd x = tree.solve(b);
        EXPECT_LT((x - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.cwiseAbs().maxCoeff())
            << what << ", " << columns << " columns";
        EXPECT_LT((A * x - b).cwiseAbs().maxCoeff(), 1e-9) << what << ", " << columns;
    }
}

TEST(TreeSolve, SolvesAsEigensOwnFactorisationDoes) {
    const Eigen::SparseMatrix<double> A = laplacian_plus_mass(4);
    expect_solves(A, CHOLMOD_AMD, "AMD");
    expect_solves(A, CHOLMOD_NESDIS, "nested dissection");
    expect_solves(A, CHOLMOD_NATURAL, "no ordering");
}

TEST(TreeSolve, SplitsTheTreeBetweenTwoThreads) {
    // Both orderings of a mesh's metric branch near the root: the two groups hold most of the
    // supernodes, which is what makes the solve parallel at all.
    const Eigen::SparseMatrix<double> A = laplacian_plus_mass(5);
    for (int ordering : {CHOLMOD_AMD, CHOLMOD_NESDIS}) {
        const Factor factor(A, ordering);
        const TreeSolve tree(factor.factor());
        EXPECT_GT(tree.shared_supernodes(), static_cast<int>(factor.factor().nsuper) / 2)
            << "ordering " << ordering;
    }
}

TEST(TreeSolve, SameBitsForOneAndTwoThreads) {
    const Eigen::SparseMatrix<double> A = laplacian_plus_mass(5);
    const Eigen::MatrixXd b = right_hand_sides(A.rows(), 3);
    const Factor factor(A, CHOLMOD_NESDIS);
    const TreeSolve tree(factor.factor());
    ASSERT_GT(tree.shared_supernodes(), 0);
    const Eigen::MatrixXd one = test::with_threads(1, [&] { return tree.solve(b); });
    const Eigen::MatrixXd two = test::with_threads(2, [&] { return tree.solve(b); });
    EXPECT_TRUE(one == two);
}

TEST(TreeSolve, AMatrixInPiecesAndAChain) {
    // Two icospheres' Laplacians side by side: a forest of two trees, split at the roots.
    const Eigen::SparseMatrix<double> a = laplacian_plus_mass(3);
    const Eigen::Index n = a.rows();
    std::vector<Eigen::Triplet<double>> t;
    for (int k = 0; k < a.outerSize(); ++k) {
        for (Eigen::SparseMatrix<double>::InnerIterator it(a, k); it; ++it) {
            t.emplace_back(it.row(), it.col(), it.value());
            t.emplace_back(it.row() + n, it.col() + n, 2.0 * it.value());
        }
    }
    Eigen::SparseMatrix<double> forest(2 * n, 2 * n);
    forest.setFromTriplets(t.begin(), t.end());
    expect_solves(forest, CHOLMOD_AMD, "two pieces");
    // A tridiagonal matrix in its natural order: the tree is a chain, solved by one thread.
    const int m = 300;
    t.clear();
    for (int i = 0; i < m; ++i) {
        t.emplace_back(i, i, 4.0);
        if (i + 1 < m) {
            t.emplace_back(i, i + 1, -1.0);
            t.emplace_back(i + 1, i, -1.0);
        }
    }
    Eigen::SparseMatrix<double> chain(m, m);
    chain.setFromTriplets(t.begin(), t.end());
    expect_solves(chain, CHOLMOD_NATURAL, "a chain");
    const Factor factor(chain, CHOLMOD_NATURAL);
    EXPECT_EQ(TreeSolve(factor.factor()).shared_supernodes(), 0);
}

TEST(TreeSolve, RefusesTheWrongRowCount) {
    const Eigen::SparseMatrix<double> A = laplacian_plus_mass(1);
    const Factor factor(A, CHOLMOD_AMD);
    const TreeSolve tree(factor.factor());
    try {
        (void)tree.solve(Eigen::MatrixXd::Ones(A.rows() + 1, 3));
        FAIL() << "no error";
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find(std::to_string(A.rows() + 1) + " rows"),
                  std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace cald
