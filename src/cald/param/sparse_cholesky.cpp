// Based on: Chen, Davis, Hager & Rajamanickam 2008 (CHOLMOD). See sparse_cholesky.h.

#include "cald/param/sparse_cholesky.h"

#include <dlfcn.h>

#include <Eigen/CholmodSupport>
#include <mutex>

#include "cald/core/errors.h"

namespace cald::param_detail {
namespace {

/// OpenBLAS held to one thread while any guard lives (factorisations may run on two threads at
/// once: authalic.h factors its metric beside the start), then given back its thread count. The
/// functions are looked up at run time, since the BLAS under CHOLMOD is chosen by the system
/// (Debian's alternatives), not at link time.
class OneBlasThread {
  public:
    OneBlasThread() {
        State& s = state();
        const std::lock_guard<std::mutex> lock(s.mutex);
        if (s.holders++ == 0 && s.set != nullptr && s.get != nullptr) {
            s.previous = s.get();
            if (s.previous != 1) s.set(1);
        }
    }
    ~OneBlasThread() {
        State& s = state();
        const std::lock_guard<std::mutex> lock(s.mutex);
        if (--s.holders == 0 && s.set != nullptr && s.previous != 1) s.set(s.previous);
    }
    OneBlasThread(const OneBlasThread&) = delete;
    OneBlasThread& operator=(const OneBlasThread&) = delete;

  private:
    using Set = void (*)(int);
    using Get = int (*)();
    struct State {
        State() {
            // An OpenMP build of OpenBLAS (openblas_get_parallel() == 2) follows each calling
            // thread's OpenMP setting, and its set_num_threads sets that of the caller's thread
            // only: holding it from two threads would leave one of them on one OpenMP thread
            // for good. It is left alone.
            const auto parallel =
                reinterpret_cast<Get>(dlsym(RTLD_DEFAULT, "openblas_get_parallel"));
            if (parallel != nullptr && parallel() == 2) return;
            set = reinterpret_cast<Set>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
            get = reinterpret_cast<Get>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
        }
        std::mutex mutex;
        Set set = nullptr;
        Get get = nullptr;
        int holders = 0;
        int previous = 1;
    };
    static State& state() {
        static State s;
        return s;
    }
};

}  // namespace

struct SparseCholesky::Factor {
    Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> llt;
};

SparseCholesky::~SparseCholesky() = default;

SparseCholesky::SparseCholesky(const Eigen::SparseMatrix<double>& matrix, Ordering ordering,
                               Solves solves)
    : factor_(std::make_unique<Factor>()) {
    cholmod_common& c = factor_->llt.cholmod();
    c.print = 0;  // the library never prints: a failure is ok() == false, for the caller to report
    if (solves == Solves::simplicial) {
        // A packed, monotonic simplicial LL' after factoring.
        c.final_asis = 0;
        c.final_super = 0;
        c.final_ll = 1;
        c.final_pack = 1;
        c.final_monotonic = 1;
    }
    if (ordering == Ordering::nested_dissection) {
        c.nmethods = 1;
        c.method[0].ordering = CHOLMOD_NESDIS;
    }
    const OneBlasThread one_thread;
    // Eigen's wrapper does not look at the analysis' status before factoring, and a failed one
    // (out of memory) leaves no factor to factor into.
    factor_->llt.analyzePattern(matrix);
    if (c.status < CHOLMOD_OK) return;
    factor_->llt.factorize(matrix);
    ok_ = c.status >= CHOLMOD_OK && factor_->llt.info() == Eigen::Success;
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& rhs) const {
    // A supernodal factor's solve calls the BLAS (a simplicial one does not; the guard costs
    // two calls).
    if (!ok_) throw NumericalError("SparseCholesky::solve: there is no factor to solve with");
    const OneBlasThread one_thread;
    Eigen::MatrixXd x = factor_->llt.solve(rhs);
    if (factor_->llt.info() != Eigen::Success) {
        throw NumericalError("SparseCholesky::solve: CHOLMOD's solve failed (out of memory?)");
    }
    return x;
}

}  // namespace cald::param_detail
