// Based on: Chen, Davis, Hager & Rajamanickam 2008 (CHOLMOD); Davis 2005 (the up-looking
// simplicial LL' that Eigen's SimplicialLLT implements). See sparse_cholesky.h.

#include "cald/param/sparse_cholesky.h"

#include <dlfcn.h>

#include <omp.h>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <mutex>
#include <new>
#include <optional>
#include <vector>

#include "cald/core/errors.h"
#include "cald/param/tree_solve.h"

namespace cald::param_detail {
namespace {

/// OpenBLAS on one thread while CHOLMOD runs, from the guard's construction on. OpenBLAS comes
/// in two builds (openblas_get_parallel(): 1 pthreads, 2 OpenMP), looked up at run time since
/// the BLAS under CHOLMOD is chosen by the system (Debian's alternatives), not at link time:
/// - The OpenMP build runs each call on the calling thread's OpenMP thread count: that count is
///   set to 1 for the guard's life and then given back. It is per thread, so two factorisations
///   at once (authalic.cpp) do not meet.
/// - The pthread build has one global count: it is set to 1 and left there. Giving it back
///   would wake its workers at the next call, and they spin (sched_yield) for about 0.1 s beside
///   the map's own threads. (Even idle from its start, this build cost a 1002-vertex map 0.14 s
///   instead of 0.05 s, which is why install-deps installs the OpenMP build.)
/// Another BLAS is left alone (Debian's reference BLAS is single-threaded).
class SerialBlas {
  public:
    SerialBlas() {
        const Functions& f = functions();
        if (f.parallel == 2) {
            saved_ = omp_get_max_threads();
            if (saved_ != 1) omp_set_num_threads(1);
        } else if (f.set != nullptr && f.get != nullptr) {
            static std::mutex mutex;
            const std::lock_guard<std::mutex> lock(mutex);
            if (f.get() != 1) f.set(1);
        }
    }
    ~SerialBlas() {
        if (saved_ > 1) omp_set_num_threads(saved_);
    }
    SerialBlas(const SerialBlas&) = delete;
    SerialBlas& operator=(const SerialBlas&) = delete;

  private:
    using Set = void (*)(int);
    using Get = int (*)();
    struct Functions {
        int parallel = 0;  // 0: not OpenBLAS, or a serial build
        Set set = nullptr;
        Get get = nullptr;
    };
    static const Functions& functions() {
        static const Functions f = [] {
            Functions r;
            const auto parallel =
                reinterpret_cast<Get>(dlsym(RTLD_DEFAULT, "openblas_get_parallel"));
            if (parallel == nullptr) return r;
            r.parallel = parallel();
            r.set = reinterpret_cast<Set>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
            r.get = reinterpret_cast<Get>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
            return r;
        }();
        return f;
    }
    int saved_ = 0;
};

/// The lock that the analyses which may call METIS take in turn: METIS draws on the C
/// library's rand(), one state for the process (sparse_cholesky.h, "the orderings take turns").
std::mutex& analysis_mutex() {
    static std::mutex mutex;
    return mutex;
}

/// CHOLMOD's nnz(A) for its test below: the entries strictly below the diagonal, plus n (what
/// cholmod_amd counts, the diagonal whether stored or not).
double amd_matrix_entries(const Eigen::SparseMatrix<double>& pattern) {
    double count = static_cast<double>(pattern.rows());
    for (Eigen::Index col = 0; col < pattern.outerSize(); ++col) {
        for (Eigen::SparseMatrix<double>::InnerIterator it(pattern, col); it; ++it) {
            count += it.row() > col ? 1.0 : 0.0;
        }
    }
    return count;
}

/// Whether CHOLMOD's default ordering would go on to METIS after AMD: its own test
/// (cholmod_analyze.c), on AMD's estimates of the factor's flops and entries, which an analysis
/// keeps in its method's record: unless AMD's factor has under 500 flops an entry or under 5
/// entries a matrix entry.
bool default_tries_metis(double amd_flops, double amd_entries, double matrix_entries) {
    return !(amd_flops < 500.0 * amd_entries || amd_entries < 5.0 * matrix_entries);
}

}  // namespace

/// Where the supernodal factorisation stops paying: flops per factor entry (sparse_cholesky.h).
constexpr double kSupernodalFrom = 180.0;

struct SparseCholesky::Factor {
    /// Eigen's wrapper, opened for the factor it holds.
    struct Llt : Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> {
        [[nodiscard]] const cholmod_factor* factor() const { return m_cholmodFactor; }
    };
    Llt llt;  ///< the analysis, and the supernodal factor

    /// The simplicial form: the matrix permuted by the analysis' ordering P, its upper triangle
    /// (which Eigen's factorize reads in place; its analyzePattern makes a passing copy),
    /// factored in that order; its factor is then copied into the supernodal storage of
    /// CHOLMOD's analysis (`values`), whose dense blocks the solves read at their speed: on the
    /// elephant's Gauss-Newton metric the tree solve took 0.42-0.6 ms on the supernodes, 0.85-1.4
    /// ms on the simplicial columns.
    struct Simplicial {
        Eigen::SparseMatrix<double> permuted;
        Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::NaturalOrdering<int>>
            llt;
        std::vector<int> outer, inner;  ///< the analysed pattern's lower triangle
        std::vector<int> place;         ///< each of its entries' place in permuted's values
        std::vector<double> values;     ///< the factor in the analysis' supernodal storage
    };
    std::optional<Simplicial> simplicial;
    std::optional<TreeSolve> tree;  ///< the solves of the factor, either form

    /// Whether the analysis is a supernodal symbolic factor, which the simplicial form needs.
    [[nodiscard]] bool symbolic_supernodal() const {
        const cholmod_factor* f = llt.factor();
        return f != nullptr && f->is_super && f->itype == CHOLMOD_INT && f->super != nullptr &&
               f->pi != nullptr && f->px != nullptr && f->s != nullptr;
    }

    /// The simplicial form of `pattern`'s lower triangle, in the order of the analysis.
    void make_simplicial(const Eigen::SparseMatrix<double>& pattern) {
        Simplicial& m = simplicial.emplace();
        const cholmod_factor& f = *llt.factor();
        const auto n = static_cast<int>(f.n);
        const int* perm = static_cast<const int*>(f.Perm);
        std::vector<int> inverse(static_cast<std::size_t>(n));
        for (int k = 0; k < n; ++k)
            inverse[static_cast<std::size_t>(perm != nullptr ? perm[k] : k)] = k;
        m.outer.assign(1, 0);
        std::vector<Eigen::Triplet<double>> t;
        t.reserve(static_cast<std::size_t>(pattern.nonZeros()));
        for (int col = 0; col < pattern.outerSize(); ++col) {
            for (Eigen::SparseMatrix<double>::InnerIterator it(pattern, col); it; ++it) {
                const auto row = static_cast<int>(it.row());
                if (row < col) continue;
                const int a = inverse[static_cast<std::size_t>(row)];
                const int b = inverse[static_cast<std::size_t>(col)];
                // The entry's index, exact in a double, to find where it lands.
                t.emplace_back(std::min(a, b), std::max(a, b), static_cast<double>(m.inner.size()));
                m.inner.push_back(row);
            }
            m.outer.push_back(static_cast<int>(m.inner.size()));
        }
        m.permuted.resize(n, n);
        m.permuted.setFromTriplets(t.begin(), t.end());
        m.permuted.makeCompressed();
        m.place.resize(m.inner.size());
        for (Eigen::Index q = 0; q < m.permuted.nonZeros(); ++q) {
            m.place[static_cast<std::size_t>(m.permuted.valuePtr()[q])] = static_cast<int>(q);
        }
        m.llt.analyzePattern(m.permuted);
        m.values.resize(static_cast<std::size_t>(static_cast<const int*>(f.px)[f.nsuper]));
    }

    enum class Outcome { factored, refused, unlike_supernodes };

    /// Factors `matrix` in the simplicial form: refused if its pattern is not the analysed one
    /// or it is not positive definite; unlike_supernodes if Eigen's factor does not fit the
    /// analysis' supernodes (never seen: the same ordering gives the same structure), for the
    /// caller to factor it the supernodal way instead.
    Outcome factor_simplicial(const Eigen::SparseMatrix<double>& matrix) {
        Simplicial& m = *simplicial;
        double* value = m.permuted.valuePtr();
        std::size_t j = 0;
        if (matrix.outerSize() + 1 != static_cast<Eigen::Index>(m.outer.size()))
            return Outcome::refused;
        for (int col = 0; col < matrix.outerSize(); ++col) {
            for (Eigen::SparseMatrix<double>::InnerIterator it(matrix, col); it; ++it) {
                if (it.row() < col) continue;
                if (j >= m.inner.size() || it.row() != m.inner[j]) return Outcome::refused;
                value[m.place[j++]] = it.value();
            }
            if (j != static_cast<std::size_t>(m.outer[static_cast<std::size_t>(col) + 1])) {
                return Outcome::refused;
            }
        }
        m.llt.factorize(m.permuted);
        if (m.llt.info() != Eigen::Success) return Outcome::refused;
        // Each column of Eigen's factor (its diagonal first, its rows ascending: how the
        // up-looking factorisation fills it, checked as it goes) into its supernode's column,
        // whose rows (its own columns, then the rest ascending) hold the column's: the same
        // ordering, so the same structure, which CHOLMOD's relaxed supernodes pad with zeros.
        const SupernodalLayout S = supernodal_layout(*llt.factor(), m.values.data());
        const Eigen::SparseMatrix<double>& L = m.llt.matrixL().nestedExpression();
        if (!L.isCompressed() || L.outerSize() != S.n) return Outcome::unlike_supernodes;
        const int* begin = L.outerIndexPtr();
        const int* row = L.innerIndexPtr();
        const double* x = L.valuePtr();
        std::fill(m.values.begin(), m.values.end(), 0.0);
        for (int sn = 0; sn < S.nsuper; ++sn) {
            const int rows = S.pi[sn + 1] - S.pi[sn];
            const int* srow = S.s + S.pi[sn];
            for (int c = S.super[sn]; c < S.super[sn + 1]; ++c) {
                const int local = c - S.super[sn];
                double* out =
                    m.values.data() + S.px[sn] + static_cast<std::ptrdiff_t>(local) * rows;
                if (begin[c] >= begin[c + 1] || row[begin[c]] != c) {
                    return Outcome::unlike_supernodes;
                }
                int i = local;
                for (int p = begin[c]; p < begin[c + 1]; ++p) {
                    while (i < rows && srow[i] < row[p]) ++i;
                    if (i == rows || srow[i] != row[p]) return Outcome::unlike_supernodes;
                    out[i] = x[p];
                }
            }
        }
        tree.emplace(S);
        return Outcome::factored;
    }
};

SparseCholesky::~SparseCholesky() = default;

SparseCholesky::SparseCholesky(const Eigen::SparseMatrix<double>& matrix, Ordering ordering,
                               Numeric numeric)
    : SparseCholesky(matrix, ordering, AnalyseOnly{}, numeric) {
    factor(matrix);
}

SparseCholesky::SparseCholesky(const Eigen::SparseMatrix<double>& pattern, Ordering ordering,
                               AnalyseOnly, Numeric numeric)
    : factor_(std::make_unique<Factor>()) {
    cholmod_common& c = factor_->llt.cholmod();
    c.print = 0;  // the library never prints: a failure is ok() == false, for the caller to report
    // Eigen's supernodal wrapper keeps the factor supernodal (supernodal = CHOLMOD_SUPERNODAL,
    // final_asis), which is what TreeSolve reads.
    const SerialBlas serial;
    if (ordering == Ordering::nested_dissection) {
        c.nmethods = 1;
        c.method[0].ordering = CHOLMOD_NESDIS;
        const std::lock_guard<std::mutex> lock(analysis_mutex());
        factor_->llt.analyzePattern(pattern);
    } else {
        // CHOLMOD's default tries AMD, then METIS where AMD's fill is high, and keeps the
        // ordering with the fewer entries. AMD alone first, outside the lock; the default after
        // it, under the lock, only where its own test would try METIS (or AMD failed, out of
        // memory, when it would go on to METIS too): the result is the default's either way,
        // and the small matrices do not wait for a large one's nested dissection (at 1M
        // vertices the start's first level waited 3.2 s for the full mesh's).
        c.nmethods = 1;
        c.method[0].ordering = CHOLMOD_AMD;
        factor_->llt.analyzePattern(pattern);
        if (c.status < CHOLMOD_OK ||
            default_tries_metis(c.method[0].fl, c.method[0].lnz, amd_matrix_entries(pattern))) {
            c.nmethods = 0;
            const std::lock_guard<std::mutex> lock(analysis_mutex());
            factor_->llt.analyzePattern(pattern);
        }
    }
    // Eigen's wrapper does not look at the analysis' status before factoring, and a failed one
    // (out of memory) leaves no factor to factor into.
    analysed_ = c.status >= CHOLMOD_OK;
    if (!analysed_) return;
    entries_ = c.lnz;
    flops_ = c.fl;
    supernodal_ = numeric == Numeric::supernodal ||
                  (numeric == Numeric::automatic && flops_ >= kSupernodalFrom * entries_);
    if (!factor_->symbolic_supernodal()) supernodal_ = true;
    if (supernodal_) return;
    try {
        factor_->make_simplicial(pattern);
    } catch (const std::bad_alloc&) {  // reported as CHOLMOD's failures are: not analysed
        factor_->simplicial.reset();
        analysed_ = false;
    }
}

bool SparseCholesky::factor(const Eigen::SparseMatrix<double>& matrix) {
    ok_ = false;
    factor_->tree.reset();
    if (!analysed_) return false;
    if (!supernodal_) {
        Factor::Outcome outcome = Factor::Outcome::refused;
        try {
            outcome = factor_->factor_simplicial(matrix);
        } catch (const std::bad_alloc&) {  // as CHOLMOD's out of memory is: not factored
        }
        if (outcome != Factor::Outcome::unlike_supernodes) {
            ok_ = outcome == Factor::Outcome::factored;
            return ok_;
        }
        supernodal_ = true;
        factor_->simplicial.reset();
    }
    const SerialBlas serial;
    factor_->llt.factorize(matrix);
    const cholmod_common& c = factor_->llt.cholmod();
    ok_ = c.status >= CHOLMOD_OK && factor_->llt.info() == Eigen::Success &&
          factor_->llt.factor()->is_super;
    if (ok_) factor_->tree.emplace(*factor_->llt.factor());
    return ok_;
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& rhs) const {
    if (!ok_) throw NumericalError("SparseCholesky::solve: there is no factor to solve with");
    return factor_->tree->solve(rhs);
}

}  // namespace cald::param_detail
