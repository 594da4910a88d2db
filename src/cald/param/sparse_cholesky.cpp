// Based on: Chen, Davis, Hager & Rajamanickam 2008 (CHOLMOD). See sparse_cholesky.h.

#include "cald/param/sparse_cholesky.h"

#include <dlfcn.h>

#include <omp.h>

#include <Eigen/CholmodSupport>
#include <mutex>
#include <optional>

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

}  // namespace

struct SparseCholesky::Factor {
    /// Eigen's wrapper, opened for the factor it holds.
    struct Llt : Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> {
        [[nodiscard]] const cholmod_factor* factor() const { return m_cholmodFactor; }
    };
    Llt llt;
    std::optional<TreeSolve> tree;  ///< the solves of a supernodal factor
};

SparseCholesky::~SparseCholesky() = default;

SparseCholesky::SparseCholesky(const Eigen::SparseMatrix<double>& matrix, Ordering ordering)
    : SparseCholesky(matrix, ordering, AnalyseOnly{}) {
    factor(matrix);
}

SparseCholesky::SparseCholesky(const Eigen::SparseMatrix<double>& pattern, Ordering ordering,
                               AnalyseOnly)
    : factor_(std::make_unique<Factor>()) {
    cholmod_common& c = factor_->llt.cholmod();
    c.print = 0;  // the library never prints: a failure is ok() == false, for the caller to report
    // Eigen's supernodal wrapper keeps the factor supernodal (supernodal = CHOLMOD_SUPERNODAL,
    // final_asis), which is what TreeSolve reads.
    if (ordering == Ordering::nested_dissection) {
        c.nmethods = 1;
        c.method[0].ordering = CHOLMOD_NESDIS;
    }
    const SerialBlas serial;
    factor_->llt.analyzePattern(pattern);
    // Eigen's wrapper does not look at the analysis' status before factoring, and a failed one
    // (out of memory) leaves no factor to factor into.
    analysed_ = c.status >= CHOLMOD_OK;
    if (analysed_) {
        entries_ = c.lnz;
        flops_ = c.fl;
    }
}

bool SparseCholesky::factor(const Eigen::SparseMatrix<double>& matrix) {
    ok_ = false;
    factor_->tree.reset();
    if (!analysed_) return false;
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
