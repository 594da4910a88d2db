// Based on: Liu 1990 (elimination trees); Chen, Davis, Hager & Rajamanickam 2008 (CHOLMOD's
// supernodal storage, as SupernodalLayout in tree_solve.h reads it). See tree_solve.h.

#include "cald/param/tree_solve.h"

#include <omp.h>

#include <algorithm>
#include <numeric>
#include <string>

#include "cald/core/errors.h"

namespace cald::param_detail {
namespace {

using Layout = SupernodalLayout;

/// L y = y over the supernodes [first, end), ascending. With `top` (the top's position of each
/// column, -1 off it), updates to the top's rows go to `buffer` (top position t, column c at
/// c * buffer_stride + t) instead of y. `u` holds K times the most rows below a supernode's
/// own columns.
template <int K>
void forward(const Layout& L, int first, int end, double* y, Eigen::Index stride, const int* top,
             double* buffer, Eigen::Index buffer_stride, double* u) {
    for (int sn = first; sn < end; ++sn) {
        const int k1 = L.super[sn], cols = L.super[sn + 1] - k1;
        const int rows = L.pi[sn + 1] - L.pi[sn], below = rows - cols;
        const int* row = L.s + L.pi[sn] + cols;
        const double* block = L.x + L.px[sn];
        std::fill(u, u + static_cast<std::ptrdiff_t>(K) * below, 0.0);
        for (int j = 0; j < cols; ++j) {
            const double* column = block + static_cast<std::ptrdiff_t>(j) * rows;
            double a[K];
            for (int c = 0; c < K; ++c) {
                double* yc = y + c * stride + k1;
                a[c] = yc[j] / column[j];
                yc[j] = a[c];
                for (int i = j + 1; i < cols; ++i) yc[i] -= column[i] * a[c];
            }
            const double* l = column + cols;
            for (int i = 0; i < below; ++i) {
                for (int c = 0; c < K; ++c) u[c * below + i] += l[i] * a[c];
            }
        }
        for (int i = 0; i < below; ++i) {
            const int r = row[i];
            const int t = top != nullptr ? top[r] : -1;
            if (t >= 0) {
                for (int c = 0; c < K; ++c) buffer[c * buffer_stride + t] += u[c * below + i];
            } else {
                for (int c = 0; c < K; ++c) y[c * stride + r] -= u[c * below + i];
            }
        }
    }
}

/// L' y = y over the supernodes [first, end), descending; the rows below them are final.
template <int K>
void backward(const Layout& L, int first, int end, double* y, Eigen::Index stride, double* g) {
    for (int sn = end - 1; sn >= first; --sn) {
        const int k1 = L.super[sn], cols = L.super[sn + 1] - k1;
        const int rows = L.pi[sn + 1] - L.pi[sn], below = rows - cols;
        const int* row = L.s + L.pi[sn] + cols;
        const double* block = L.x + L.px[sn];
        for (int i = 0; i < below; ++i) {
            for (int c = 0; c < K; ++c) g[c * below + i] = y[c * stride + row[i]];
        }
        for (int j = cols - 1; j >= 0; --j) {
            const double* column = block + static_cast<std::ptrdiff_t>(j) * rows;
            const double* l = column + cols;
            double b[K];
            for (int c = 0; c < K; ++c) b[c] = 0.0;
            for (int i = 0; i < below; ++i) {
                for (int c = 0; c < K; ++c) b[c] += l[i] * g[c * below + i];
            }
            for (int c = 0; c < K; ++c) {
                double* yc = y + c * stride + k1;
                double v = yc[j] - b[c];
                for (int i = j + 1; i < cols; ++i) v -= column[i] * yc[i];
                yc[j] = v / column[j];
            }
        }
    }
}

SupernodalLayout cholmod_layout(const cholmod_factor& f) {
    if (!f.is_super || !f.is_ll || f.itype != CHOLMOD_INT || f.xtype != CHOLMOD_REAL ||
        f.dtype != CHOLMOD_DOUBLE) {
        throw InvalidArgumentError(
            "TreeSolve: the factor must be supernodal LL' with int indices and real doubles");
    }
    return supernodal_layout(f, static_cast<const double*>(f.x));
}

}  // namespace

SupernodalLayout supernodal_layout(const cholmod_factor& f, const double* x) {
    SupernodalLayout L;
    L.n = static_cast<int>(f.n);
    L.nsuper = static_cast<int>(f.nsuper);
    L.super = static_cast<const int*>(f.super);
    L.pi = static_cast<const int*>(f.pi);
    L.px = static_cast<const int*>(f.px);
    L.s = static_cast<const int*>(f.s);
    L.x = x;
    L.perm = static_cast<const int*>(f.Perm);
    return L;
}

TreeSolve::TreeSolve(const cholmod_factor& factor) : TreeSolve(cholmod_layout(factor)) {}

TreeSolve::TreeSolve(const SupernodalLayout& factor) : factor_(factor) {
    const int ns = factor.nsuper;
    const Layout& L = factor_;
    const auto n = static_cast<std::size_t>(factor.n);
    const auto at = [](auto& v, int i) -> auto& { return v[static_cast<std::size_t>(i)]; };
    for (int sn = 0; sn < ns; ++sn) {
        below_ = std::max(below_, L.pi[sn + 1] - L.pi[sn] - (L.super[sn + 1] - L.super[sn]));
    }
    // Until a split is found, every supernode is the top's: one thread, in order.
    top_.resize(static_cast<std::size_t>(ns));
    std::iota(top_.begin(), top_.end(), 0);
    std::vector<int> super_of(n);
    for (int sn = 0; sn < ns; ++sn) {
        for (int k = L.super[sn]; k < L.super[sn + 1]; ++k)
            super_of[static_cast<std::size_t>(k)] = sn;
    }
    // The supernodal tree: a supernode's parent holds its first row below its own columns.
    std::vector<int> parent(static_cast<std::size_t>(ns), -1), first(static_cast<std::size_t>(ns));
    std::vector<int> count(static_cast<std::size_t>(ns), 1);
    std::vector<double> own(static_cast<std::size_t>(ns)), work(static_cast<std::size_t>(ns));
    std::iota(first.begin(), first.end(), 0);
    for (int sn = 0; sn < ns; ++sn) {
        const int cols = L.super[sn + 1] - L.super[sn], rows = L.pi[sn + 1] - L.pi[sn];
        if (rows > cols) at(parent, sn) = at(super_of, L.s[L.pi[sn] + cols]);
        at(own, sn) = static_cast<double>(cols) * rows;
        at(work, sn) += at(own, sn);
        const int p = at(parent, sn);
        if (p < 0) continue;
        // CHOLMOD postorders the tree, so a parent comes after its children and every subtree
        // is one run [first, root]. Anything else is solved by one thread.
        if (p <= sn) return;
        at(work, p) += at(work, sn);
        at(count, p) += at(count, sn);
        at(first, p) = std::min(at(first, p), at(first, sn));
    }
    for (int sn = 0; sn < ns; ++sn) {
        if (at(count, sn) != sn - at(first, sn) + 1) return;
    }
    std::vector<std::vector<int>> children(static_cast<std::size_t>(ns));
    std::vector<int> subtrees;  // the roots, where the matrix falls apart
    for (int sn = 0; sn < ns; ++sn) {
        if (at(parent, sn) >= 0) {
            at(children, at(parent, sn)).push_back(sn);
        } else {
            subtrees.push_back(sn);
        }
    }
    // Open the heaviest subtree into its children (its root joins the top, solved by one
    // thread), and so on while the top holds under a third of the work; of the splits seen, keep
    // the one with the least work on its critical path (the top plus the heavier group), if that
    // is under 85% of the whole. Each step depends on the factor alone.
    double total = 0.0;
    for (const int r : subtrees) total += at(work, r);
    const auto heavier = [&](int a, int b) {
        return at(work, a) != at(work, b) ? at(work, a) > at(work, b) : a < b;
    };
    std::vector<int> top, best_top, best_subtrees;
    std::vector<int> group, best_group;
    double top_work = 0.0, best = 0.85 * total;
    // (At most 64 steps: each sorts the subtrees, and a tall tree of small supernodes could
    // otherwise make this quadratic.)
    for (int step = 0; step < 64 && !subtrees.empty() && top_work < total / 3.0; ++step) {
        std::sort(subtrees.begin(), subtrees.end(), heavier);
        double load[2] = {0.0, 0.0};
        group.assign(subtrees.size(), 0);
        for (std::size_t i = 0; i < subtrees.size(); ++i) {
            group[i] = load[0] <= load[1] ? 0 : 1;
            load[group[i]] += at(work, subtrees[i]);
        }
        const double path = top_work + std::max(load[0], load[1]);
        if (subtrees.size() >= 2 && path < best) {
            best = path;
            best_top = top;
            best_subtrees = subtrees;
            best_group = group;
        }
        const int h = subtrees[0];
        subtrees.erase(subtrees.begin());
        top.push_back(h);
        top_work += at(own, h);
        for (const int c : at(children, h)) subtrees.push_back(c);
    }
    if (best_subtrees.empty()) return;
    groups_.assign(2, {});
    for (std::size_t i = 0; i < best_subtrees.size(); ++i) {
        groups_[static_cast<std::size_t>(best_group[i])].emplace_back(at(first, best_subtrees[i]),
                                                                      best_subtrees[i] + 1);
    }
    for (Ranges& g : groups_) std::sort(g.begin(), g.end());
    top = std::move(best_top);
    std::sort(top.begin(), top.end());
    std::vector<int> top_index(n, -1), top_columns;
    for (const int sn : top) {
        for (int k = L.super[sn]; k < L.super[sn + 1]; ++k) {
            top_index[static_cast<std::size_t>(k)] = static_cast<int>(top_columns.size());
            top_columns.push_back(k);
        }
    }
    // What the groups' independence rests on, checked once: every row below a group's supernode
    // lies in its own subtree's columns or in the top. Otherwise one thread solves it all.
    for (const Ranges& g : groups_) {
        for (const auto& [a, b] : g) {
            const int lo = L.super[a], hi = L.super[b];
            for (int sn = a; sn < b; ++sn) {
                const int cols = L.super[sn + 1] - L.super[sn];
                for (int p = L.pi[sn] + cols; p < L.pi[sn + 1]; ++p) {
                    const int r = L.s[p];
                    if ((r < lo || r >= hi) && top_index[static_cast<std::size_t>(r)] < 0) {
                        groups_.clear();
                        return;
                    }
                }
            }
        }
    }
    top_ = std::move(top);
    top_index_ = std::move(top_index);
    top_columns_ = std::move(top_columns);
}

int TreeSolve::shared_supernodes() const {
    int shared = 0;
    for (const Ranges& g : groups_) {
        for (const auto& [a, b] : g) shared += b - a;
    }
    return shared;
}

template <int K>
void TreeSolve::solve_block(double* y, Eigen::Index stride) const {
    const Layout& L = factor_;
    const std::size_t scratch = static_cast<std::size_t>(K) * static_cast<std::size_t>(below_);
    std::vector<double> u(3 * scratch);  // one per group, one for the top
    const bool parallel = !groups_.empty() && omp_get_max_threads() > 1;
    if (!groups_.empty()) {
        const auto ntop = static_cast<Eigen::Index>(top_columns_.size());
        std::vector<double> buffer(2 * static_cast<std::size_t>(K) *
                                   static_cast<std::size_t>(ntop));
#pragma omp parallel for num_threads(2) schedule(static, 1) if (parallel)
        for (int g = 0; g < 2; ++g) {
            double* b = buffer.data() + static_cast<std::ptrdiff_t>(g) * K * ntop;
            for (const auto& [first, end] : groups_[static_cast<std::size_t>(g)]) {
                forward<K>(L, first, end, y, stride, top_index_.data(), b, ntop,
                           u.data() + static_cast<std::ptrdiff_t>(g) * scratch);
            }
        }
        // The groups' updates of the top's rows, in group order.
        for (int g = 0; g < 2; ++g) {
            const double* b = buffer.data() + static_cast<std::ptrdiff_t>(g) * K * ntop;
            for (int c = 0; c < K; ++c) {
                double* yc = y + c * stride;
                for (Eigen::Index t = 0; t < ntop; ++t) {
                    yc[top_columns_[static_cast<std::size_t>(t)]] -= b[c * ntop + t];
                }
            }
        }
    }
    double* own = u.data() + 2 * scratch;
    for (const int sn : top_) forward<K>(L, sn, sn + 1, y, stride, nullptr, nullptr, 0, own);
    for (auto it = top_.rbegin(); it != top_.rend(); ++it) {
        backward<K>(L, *it, *it + 1, y, stride, own);
    }
    if (!groups_.empty()) {
#pragma omp parallel for num_threads(2) schedule(static, 1) if (parallel)
        for (int g = 0; g < 2; ++g) {
            const Ranges& ranges = groups_[static_cast<std::size_t>(g)];
            for (auto it = ranges.rbegin(); it != ranges.rend(); ++it) {
                backward<K>(L, it->first, it->second, y, stride,
                            u.data() + static_cast<std::ptrdiff_t>(g) * scratch);
            }
        }
    }
}

Eigen::MatrixXd TreeSolve::solve(const Eigen::MatrixXd& rhs) const {
    const auto n = static_cast<Eigen::Index>(factor_.n);
    if (rhs.rows() != n) {
        throw InvalidArgumentError("TreeSolve::solve: " + std::to_string(rhs.rows()) +
                                   " rows for a " + std::to_string(n) + "-row factor");
    }
    const int* perm = factor_.perm;
    const auto at = [perm](Eigen::Index k) { return perm != nullptr ? perm[k] : k; };
    Eigen::MatrixXd y(n, rhs.cols());
    for (Eigen::Index c = 0; c < rhs.cols(); ++c) {
        for (Eigen::Index k = 0; k < n; ++k) y(k, c) = rhs(at(k), c);
    }
    for (Eigen::Index c = 0; c < rhs.cols(); c += 3) {
        switch (std::min<Eigen::Index>(3, rhs.cols() - c)) {
            case 1:
                solve_block<1>(y.col(c).data(), n);
                break;
            case 2:
                solve_block<2>(y.col(c).data(), n);
                break;
            default:
                solve_block<3>(y.col(c).data(), n);
                break;
        }
    }
    Eigen::MatrixXd x(n, rhs.cols());
    for (Eigen::Index c = 0; c < rhs.cols(); ++c) {
        for (Eigen::Index k = 0; k < n; ++k) x(at(k), c) = y(k, c);
    }
    return x;
}

}  // namespace cald::param_detail
