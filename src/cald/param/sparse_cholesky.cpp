// Based on: Chen, Davis, Hager & Rajamanickam 2008 (CHOLMOD). See sparse_cholesky.h.

#include "cald/param/sparse_cholesky.h"

#include <dlfcn.h>

#include <Eigen/CholmodSupport>
#include <mutex>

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
        std::mutex mutex;
        Set set = reinterpret_cast<Set>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
        Get get = reinterpret_cast<Get>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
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
    factor_->llt.compute(matrix);
    ok_ = factor_->llt.info() == Eigen::Success;
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& rhs) const {
    // A supernodal factor's solve calls the BLAS (a simplicial one does not; the guard costs
    // two calls).
    const OneBlasThread one_thread;
    return factor_->llt.solve(rhs);
}

}  // namespace cald::param_detail
