#pragma once
// The two triangular solves of a supernodal Cholesky factor LL' (in CHOLMOD's storage: its own,
// or sparse_cholesky.cpp's copy of a simplicial factor), split along the elimination tree so that
// two threads share them, with the same result for any thread count.
//
// Based on: Liu 1990 ("The role of elimination trees in sparse factorization": a column's
// nonzeros are its ancestors in the tree, so disjoint subtrees are solved independently);
// Chen, Davis, Hager & Rajamanickam 2008 (CHOLMOD's supernodal storage).
//
// Why not CHOLMOD's own solve: with three right-hand sides (the descent's gradient, authalic.cpp)
// it calls the BLAS once or twice per supernode on blocks a few columns wide, and serially.
// Measured on the Sobolev metric of a subdivided hippocampus with nested dissection (one thread
// for CHOLMOD): 64k vertices 20.6 ms a solve, against 17.2 ms for this file's loops on one
// thread and 8.7 ms on two; 256k vertices 84.6, 70.4 and 43.9 ms. With the ordering the metric
// gets at 64k (AMD, sobolev_metric.cpp): 16 ms for CHOLMOD's simplicial solve (what the metric
// used before), 15.6 ms here on one thread, 9.5 ms on two. The descent's iteration at 64k was
// 60% solve.
//
// How it splits: the heaviest subtree is opened into its children, its root joining the "top"
// (solved by one thread), and so on while the top holds under a third of the work; the subtrees
// go into two groups of about equal work, and of the splits seen the one with the least work
// on its critical path (top plus heavier group) is kept. A nested-dissection ordering splits at
// its top separator; AMD's trees take a few more steps. The forward solve runs the groups at
// once; each adds its updates to the top's rows into a buffer of its own, and the buffers are
// subtracted in group order, so the sums do not depend on which thread ran first or how many
// there are. Then the top is solved, and the backward solve runs the other way: the top first,
// then the groups at once, each reading the top and writing only its own rows. The split
// depends on the factor alone.

#include <cholmod.h>

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace cald::param_detail {

/// A factor L (lower triangular, of A = P' L L' P) in CHOLMOD's supernodal storage, read in
/// place: supernode k holds the columns super[k] .. super[k+1]-1 as one dense column-major block
/// of pi[k+1]-pi[k] rows at x + px[k], its row indices at s + pi[k], its own columns first and
/// the rest ascending; (P b)[j] = b[perm[j]], perm null for none.
struct SupernodalLayout {
    int n = 0, nsuper = 0;
    const int* super = nullptr;
    const int* pi = nullptr;
    const int* px = nullptr;
    const int* s = nullptr;
    const double* x = nullptr;
    const int* perm = nullptr;
};

/// The supernodal structure of `factor` (a symbolic factor's too: CHOLMOD's analysis), with `x`
/// for its values.
[[nodiscard]] SupernodalLayout supernodal_layout(const cholmod_factor& factor, const double* x);

class TreeSolve {
  public:
    /// \pre the layout's arrays outlive this object, and its supernodes are in a postorder of
    /// their tree (CHOLMOD's are; otherwise one thread solves it all)
    explicit TreeSolve(const SupernodalLayout& factor);
    /// \pre factor is supernodal, LL', with the real values of double (CHOLMOD's default for a
    /// supernodal factorisation), and outlives this object with its arrays where they are (its
    /// pointers are read here, once)
    explicit TreeSolve(const cholmod_factor& factor);

    /// x with A x = rhs, for A = P' L L' P the factored matrix, one column per right-hand side.
    [[nodiscard]] Eigen::MatrixXd solve(const Eigen::MatrixXd& rhs) const;

    /// Supernodes the threads share (the two groups); the rest, the top, is solved by one
    /// thread. For the tests.
    [[nodiscard]] int shared_supernodes() const;

  private:
    /// Runs of supernodes [first, end), each a whole subtree in CHOLMOD's postorder.
    using Ranges = std::vector<std::pair<int, int>>;

    template <int K>
    void solve_block(double* y, Eigen::Index stride) const;

    SupernodalLayout factor_;
    std::vector<Ranges> groups_;    ///< two, or none (then the top is every supernode)
    std::vector<int> top_;          ///< the supernodes above the groups' subtrees, ascending
    std::vector<int> top_columns_;  ///< their columns, ascending
    std::vector<int> top_index_;    ///< each column's position in top_columns_, or -1
    int below_ = 0;                 ///< the most rows of a supernode below its own columns
};

}  // namespace cald::param_detail
