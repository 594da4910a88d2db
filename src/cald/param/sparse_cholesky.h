#pragma once
// A sparse Cholesky factorization of a symmetric positive definite matrix, solved with many
// times: the harmonic and Tutte systems (harmonic.h) and the Sobolev metric of the authalic
// descent (authalic.h); or one analysis refactored with new values of the same pattern, for the
// Gauss-Newton metric (gauss_newton_metric.h).
//
// Based on: Chen, Davis, Hager & Rajamanickam 2008 (CHOLMOD), through Eigen's wrapper.
//
// - CHOLMOD orders and analyses. The numeric factorization is then one of two:
//   - supernodal, CHOLMOD's (dense BLAS-3 blocks), where the factor is dense enough for the
//     blocks to pay: from 180 flops per factor entry. Measured on a subdivided hippocampus with
//     Debian's OpenBLAS on one thread, against CHOLMOD's simplicial one: 0.95 s against 2.14 s
//     at 256k vertices, 0.30 s against 0.95 s at 64k; in the authalic map at 1M vertices the
//     factorisation went 28.9 s -> 12.9 s (its nested-dissection analysis, 7 s, is now the
//     larger part).
//   - simplicial, Eigen's (SimplicialLLT, up-looking, on the matrix permuted by CHOLMOD's
//     ordering), below: there the supernodes are a few columns wide, and CHOLMOD's BLAS calls
//     on them cost more than their flops. Measured (one thread, the same ordering), Eigen's
//     against CHOLMOD's supernodal: the Sobolev metric of a 625-vertex hippocampus (20 flops an
//     entry) 0.16 against 3.0 ms, of the 6k elephant (39) 3.5 against 17.7 ms, of the 13k
//     striatum (71) 10.6 against 35 ms; the 2V x 2V Gauss-Newton metric of the elephant (78) 15
//     against 36-67 ms, of the striatum (142) 67-85 against 100-157 ms. Above 180: the
//     fsaverage pial's Gauss-Newton metric (264) 185-271 against 128-162 ms; a 64k hippocampus'
//     Sobolev metric (367) 613 against 404-435 ms. (CHOLMOD's own simplicial factorisation took
//     2-2.5x Eigen's time on these.) Its factor is copied into the analysis' supernodal storage
//     for the solves, so this form holds two copies of the factor (Eigen's, which it refactors
//     into, and the copy): below 180 flops an entry the factors are small (the largest met,
//     the 13.8k bear's 2V Gauss-Newton metric, 1.7M entries).
// - The solves are tree_solve.h's, on two threads, for either form, not CHOLMOD's: with three
//   right-hand sides CHOLMOD's supernodal solve makes small BLAS calls on one thread. Against it,
//   on the metric of the subdivided hippocampus: 20.6 -> 8.7 ms at 64k vertices (nested
//   dissection), 84.6 -> 43.9 ms at 256k. Until session 10 the metric's factor was converted to a
//   simplicial one below 200k vertices for faster solves (16 ms at 64k, AMD); the tree solve
//   takes 9.5 ms there, without the conversion, which held both forms in memory at once.
// - OpenBLAS runs on one thread while CHOLMOD runs. A threaded OpenBLAS splits its blocks by
//   its thread count, and the factor then differs in the last bits between 1 and 2 threads
//   (measured: 6.3109220630324678 against ...732 in one solution entry); cald promises the same
//   output for any thread count. The OpenMP build of OpenBLAS (what install-deps installs) gets
//   the calling thread's OpenMP count set to 1 for the call; the pthread build gets its global
//   count set to 1 and left there (a program that embeds cald and wants its BLAS threads back
//   sets them after). sparse_cholesky.cpp says why. Another BLAS (Debian's reference BLAS is
//   single-threaded) is left alone.
// - The orderings take turns. METIS, under CHOLMOD's nested dissection and its default's
//   AMD-or-METIS choice, draws on the C library's rand(), whose one state the whole process
//   shares, and reseeds it at each call: two orderings at once interleave their draws and give
//   other orderings, other factors, other last bits (at 1M vertices authalic_map's start orders
//   its largest levels beside the full mesh's metric, and its map changed from run to run). So
//   an analysis that may call METIS holds a process-wide lock. AMD, which draws nothing, runs
//   first outside it, and the default's choice after it, under the lock, only where CHOLMOD's
//   own test on AMD's counts would try METIS. The numeric factorisations still run at once. A
//   program that embeds cald and calls rand() or srand() on another thread while a map runs can
//   still move an ordering.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>

namespace cald::param_detail {

class SparseCholesky {
  public:
    enum class Ordering {
        /// CHOLMOD's default: AMD, then METIS where AMD fills in much, keeping the better.
        automatic,
        /// CHOLMOD's nested dissection alone: on large meshes (over about 200k vertices) the AMD
        /// attempt is wasted time and memory (at 1M vertices, AMD's factor holds 111M entries
        /// against 63M).
        nested_dissection,
    };

    /// The numeric factorisation asked for. (A simplicial factor that does not fit the
    /// analysis' supernodes, never seen since the same ordering gives the same structure, is
    /// factored again the supernodal way, and stays so: supernodal() tells.)
    enum class Numeric {
        /// Simplicial below 180 flops per factor entry (the analysis' counts), else supernodal.
        automatic,
        supernodal,
        simplicial,
    };

    /// Analyses and factors `matrix` (its lower triangle is read). ok() tells whether it was
    /// positive definite.
    explicit SparseCholesky(const Eigen::SparseMatrix<double>& matrix,
                            Ordering ordering = Ordering::automatic,
                            Numeric numeric = Numeric::automatic);
    /// Analyses the pattern of `pattern` (its lower triangle) without factoring: ok() is false
    /// until factor() is called. For a matrix refactored many times with one pattern (the
    /// Gauss-Newton metric of gauss_newton_metric.h): the ordering and the symbolic
    /// factorisation are made once.
    struct AnalyseOnly {};
    SparseCholesky(const Eigen::SparseMatrix<double>& pattern, Ordering ordering, AnalyseOnly,
                   Numeric numeric = Numeric::automatic);
    ~SparseCholesky();
    SparseCholesky(const SparseCholesky&) = delete;
    SparseCholesky& operator=(const SparseCholesky&) = delete;

    [[nodiscard]] bool ok() const { return ok_; }
    /// Whether the analysis succeeded (it fails only for want of memory).
    [[nodiscard]] bool analysed() const { return analysed_; }
    /// The analysis' count of the factor's entries and of the factorisation's floating-point
    /// operations (0 if it failed).
    [[nodiscard]] double factor_entries() const { return entries_; }
    [[nodiscard]] double factor_flops() const { return flops_; }
    /// Whether the numeric factorization is supernodal (CHOLMOD's) rather than simplicial
    /// (Eigen's): what Numeric asked for or the analysis decided, unless a simplicial factor did
    /// not fit (Numeric).
    [[nodiscard]] bool supernodal() const { return supernodal_; }
    /// Factors `matrix` anew on the analysis already made; it must have the analysed pattern
    /// (its lower triangle: the same nonzero positions; the simplicial form checks it, and
    /// refuses a subset too). Returns ok(): false if the analysis failed, the matrix is not
    /// positive definite, (simplicial) its pattern is not the analysed one, or memory ran out.
    bool factor(const Eigen::SparseMatrix<double>& matrix);
    /// The solution of matrix * x = rhs, one column per right-hand side; the same bits for any
    /// thread count.
    /// \throw NumericalError if not ok()
    [[nodiscard]] Eigen::MatrixXd solve(const Eigen::MatrixXd& rhs) const;

  private:
    struct Factor;  // CHOLMOD's and Eigen's, kept out of this header
    std::unique_ptr<Factor> factor_;
    bool analysed_ = false;
    bool supernodal_ = true;
    double entries_ = 0.0, flops_ = 0.0;
    bool ok_ = false;
};

}  // namespace cald::param_detail
