// Based on: Gauss-Newton; Teran et al. 2005 and Shtengel et al. 2017 (per-element positive
// semi-definite Hessians). See gauss_newton_metric.h for the matrix.

#include "cald/param/gauss_newton_metric.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/core/sphere.h"
#include "cald/param/authalic_face.h"

namespace cald::param_detail {
namespace {

constexpr int kEntries = GaussNewtonMetric::kFaceEntries;

/// (row, column) in the face's 6 x 6 block of entry e, in the order the values are made: the
/// diagonal blocks' (0,0), (1,0), (1,1) for corners 0, 1, 2; then the blocks of corners (0,1),
/// (0,2), (1,2), entries (0,0), (0,1), (1,0), (1,1).
struct Entry {
    int p, s, q, u;  // corner p's coordinate s, corner q's coordinate u
};
constexpr Entry kEntry[kEntries] = {
    {0, 0, 0, 0}, {0, 1, 0, 0}, {0, 1, 0, 1}, {1, 0, 1, 0}, {1, 1, 1, 0}, {1, 1, 1, 1},
    {2, 0, 2, 0}, {2, 1, 2, 0}, {2, 1, 2, 1}, {0, 0, 1, 0}, {0, 0, 1, 1}, {0, 1, 1, 0},
    {0, 1, 1, 1}, {0, 0, 2, 0}, {0, 0, 2, 1}, {0, 1, 2, 0}, {0, 1, 2, 1}, {1, 0, 2, 0},
    {1, 0, 2, 1}, {1, 1, 2, 0}, {1, 1, 2, 1}};

/// The entry's place in the whole matrix's lower triangle.
std::pair<int, int> global_position(const Entry& e, const int* v) {
    const int row = 2 * v[e.p] + e.s, col = 2 * v[e.q] + e.u;
    return row >= col ? std::pair{row, col} : std::pair{col, row};
}

}  // namespace

GaussNewtonMetric::GaussNewtonMetric(const TriMesh& object, const AuthalicEnergy& energy,
                                     double shape_weight, const std::string& function)
    : faces_(energy.faces()),
      area_(energy.object_areas()),
      cot_(corner_cotangents(object)),
      shape_weight_(shape_weight),
      function_(function) {
    // The pattern's indices are int (CHOLMOD's int interface, and face * 21 + entry).
    if (faces_.rows() > std::numeric_limits<int>::max() / kEntries) {
        throw NumericalError(function_ + ": the mesh's " + std::to_string(faces_.rows()) +
                             " faces are too many for the Gauss-Newton metric");
    }
    const auto n = static_cast<int>(object.num_vertices());
    const auto nf = static_cast<int>(faces_.rows());
    // The pattern, column by column, from each vertex's neighbours of higher index (a triplet
    // per face entry took 21 a face and a transposed copy, fresh memory that this machine's
    // page faults made cost more than the rest of the set-up): column 2i holds rows 2i, 2i + 1
    // and column 2i + 1 row 2i + 1 (the vertex's block), then both hold 2j, 2j + 1 for each
    // neighbour j > i, ascending.
    std::vector<int> higher_begin(static_cast<std::size_t>(n) + 1, 0), higher;
    {
        std::vector<std::pair<int, int>> edges;
        edges.reserve(3 * static_cast<std::size_t>(nf));
        for (int f = 0; f < nf; ++f) {
            for (int k = 0; k < 3; ++k) {
                const int a = faces_(f, k), b = faces_(f, (k + 1) % 3);
                if (a != b) edges.emplace_back(std::min(a, b), std::max(a, b));
            }
        }
        std::sort(edges.begin(), edges.end());
        edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
        higher.reserve(edges.size());
        for (const auto& [a, b] : edges) {
            ++higher_begin[static_cast<std::size_t>(a) + 1];
            higher.push_back(b);
        }
        for (int i = 0; i < n; ++i) {
            higher_begin[static_cast<std::size_t>(i) + 1] +=
                higher_begin[static_cast<std::size_t>(i)];
        }
    }
    const std::size_t stored = 3 * static_cast<std::size_t>(n) + 4 * higher.size();
    if (stored > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
        throw NumericalError(function_ + ": the mesh's " + std::to_string(n) +
                             " vertices are too many for the Gauss-Newton metric");
    }
    matrix_.resize(2 * n, 2 * n);
    matrix_.resizeNonZeros(static_cast<Eigen::Index>(stored));
    int* outer = matrix_.outerIndexPtr();
    int* inner = matrix_.innerIndexPtr();
    int q = 0;
    for (int i = 0; i < n; ++i) {
        for (int s = 0; s < 2; ++s) {
            outer[2 * i + s] = q;
            if (s == 0) inner[q++] = 2 * i;
            inner[q++] = 2 * i + 1;
            for (int h = higher_begin[static_cast<std::size_t>(i)];
                 h < higher_begin[static_cast<std::size_t>(i) + 1]; ++h) {
                inner[q++] = 2 * higher[static_cast<std::size_t>(h)];
                inner[q++] = 2 * higher[static_cast<std::size_t>(h)] + 1;
            }
        }
    }
    outer[2 * n] = q;
    std::fill_n(matrix_.valuePtr(), q, 1.0);
    const auto position = [&](int row, int col) {
        const int* begin = matrix_.innerIndexPtr() + matrix_.outerIndexPtr()[col];
        const int* end = matrix_.innerIndexPtr() + matrix_.outerIndexPtr()[col + 1];
        return static_cast<int>(std::lower_bound(begin, end, row) - matrix_.innerIndexPtr());
    };
    const auto values = static_cast<std::size_t>(matrix_.nonZeros());
    mass_values_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(values));
    const Eigen::VectorXd mass = lumped_vertex_areas(object, area_);
    for (int i = 0; i < n; ++i) {
        mass_values_(position(2 * i, 2 * i)) = kMassShift * mass(i);
        mass_values_(position(2 * i + 1, 2 * i + 1)) = kMassShift * mass(i);
    }
    std::vector<int> target(static_cast<std::size_t>(nf) * kEntries);
    source_begin_.assign(values + 1, 0);
    for (int f = 0; f < nf; ++f) {
        const int v[3] = {faces_(f, 0), faces_(f, 1), faces_(f, 2)};
        for (int e = 0; e < kEntries; ++e) {
            const auto [row, col] = global_position(kEntry[e], v);
            const int k = position(row, col);
            target[static_cast<std::size_t>(f) * kEntries + e] = k;
            ++source_begin_[static_cast<std::size_t>(k) + 1];
        }
    }
    for (std::size_t k = 0; k < values; ++k) source_begin_[k + 1] += source_begin_[k];
    sources_.resize(target.size());
    std::vector<int> next(source_begin_.begin(), source_begin_.end() - 1);
    for (std::size_t j = 0; j < target.size(); ++j) {
        sources_[static_cast<std::size_t>(next[static_cast<std::size_t>(target[j])]++)] =
            static_cast<int>(j);
    }
    factor_ = std::make_unique<SparseCholesky>(matrix_, SparseCholesky::Ordering::automatic,
                                               SparseCholesky::AnalyseOnly{});
    if (!factor_->analysed()) {
        throw NumericalError(function_ + ": the Gauss-Newton metric of the " + std::to_string(n) +
                             "-vertex mesh could not be analysed (out of memory, or too large for "
                             "CHOLMOD's int interface)");
    }
    basis_.resize(n, 6);
}

void GaussNewtonMetric::update(const Vertices& points) {
    const Eigen::Index n = points.rows(), nf = faces_.rows();
    // The new basis is kept apart until the factorisation succeeds: a failed update leaves no
    // factor (solve() throws) rather than a factor of one basis read in another.
    Eigen::Matrix<double, Eigen::Dynamic, 6> basis(n, 6);
#pragma omp parallel for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector3d p = points.row(i).transpose();
        Eigen::Index k = 0;
        p.cwiseAbs().minCoeff(&k);
        const Eigen::Vector3d e1 = p.cross(Eigen::Vector3d::Unit(k)).normalized();
        basis.block<1, 3>(i, 0) = e1.transpose();
        basis.block<1, 3>(i, 3) = p.cross(e1).transpose();
    }
    // Kept from one update to the next: fresh, its pages would be faulted in again each time.
    Eigen::Matrix<double, Eigen::Dynamic, kEntries>& entries = entries_;
    entries.resize(nf, kEntries);
    const double mu = shape_weight_;
    int bad = 0;
#pragma omp parallel for schedule(static) reduction(+ : bad)
    for (Eigen::Index f = 0; f < nf; ++f) {
        const int v[3] = {faces_(f, 0), faces_(f, 1), faces_(f, 2)};
        const Eigen::Vector3d a = points.row(v[0]).transpose();
        const Eigen::Vector3d b = points.row(v[1]).transpose();
        const Eigen::Vector3d c = points.row(v[2]).transpose();
        const Eigen::Vector3d normal = (b - a).cross(c - a);
        const double det = a.dot(normal);
        const double denom = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
        const double omega = solid_angle(det, denom);
        const double S = 0.5 * normal.norm();
        const double A = area_(f);
        if (!(omega > 0.0) || !(S > 0.0)) {
            ++bad;
            continue;
        }
        const double scale = 2.0 / (det * det + denom * denom);
        const Eigen::Vector3d d_omega[3] = {solid_angle_derivative(b, c, det, denom, scale),
                                            solid_angle_derivative(c, a, det, denom, scale),
                                            solid_angle_derivative(a, b, det, denom, scale)};
        const double log_ratio = std::log(omega / A);
        const double curvature = std::max(
            0.0, 2.0 * log_ratio / omega + (A + omega) * (1.0 - log_ratio) / (omega * omega));
        Eigen::Matrix<double, 3, 2> tangent[3];
        Eigen::Matrix<double, 6, 1> j;
        for (int k = 0; k < 3; ++k) {
            tangent[k].col(0) = basis.block<1, 3>(v[k], 0).transpose();
            tangent[k].col(1) = basis.block<1, 3>(v[k], 3).transpose();
            j.segment<2>(2 * k) = tangent[k].transpose() * d_omega[k];
        }
        // The cotangent stiffness: Q = 1/2 (cot_0 |c - b|^2 + cot_1 |c - a|^2 + cot_2 |b - a|^2).
        const double c0 = cot_(f, 0), c1 = cot_(f, 1), c2 = cot_(f, 2);
        Eigen::Matrix3d K;
        K << c1 + c2, -c2, -c1, -c2, c0 + c2, -c0, -c1, -c0, c0 + c1;
        K *= mu * A / S;
        for (int e = 0; e < kEntries; ++e) {
            const Entry& x = kEntry[e];
            const double tt = tangent[x.p].col(x.s).dot(tangent[x.q].col(x.u));
            entries(f, e) = curvature * j(2 * x.p + x.s) * j(2 * x.q + x.u) + K(x.p, x.q) * tt;
        }
    }
    if (bad > 0) {
        throw NumericalError(function_ + ": internal error: the Gauss-Newton metric met " +
                             std::to_string(bad) + " faces with no positive area");
    }
    double* value = matrix_.valuePtr();
    const double* entry = entries.data();  // column-major: face f's entry e at e * nf + f
    const auto values = static_cast<Eigen::Index>(matrix_.nonZeros());
#pragma omp parallel for schedule(static)
    for (Eigen::Index k = 0; k < values; ++k) {
        double sum = mass_values_(k);
        for (int j = source_begin_[static_cast<std::size_t>(k)];
             j < source_begin_[static_cast<std::size_t>(k) + 1]; ++j) {
            const int src = sources_[static_cast<std::size_t>(j)];
            sum += entry[static_cast<Eigen::Index>(src % kEntries) * nf + src / kEntries];
        }
        value[k] = sum;
    }
    if (!factor_->factor(matrix_)) {
        throw NumericalError(function_ + ": the Gauss-Newton metric of the " + std::to_string(n) +
                             "-vertex map is not positive definite");
    }
    basis_ = std::move(basis);
    ++updates_;
}

int GaussNewtonMetric::solves_per_factorisation() const {
    const double entries = std::max(1.0, factor_->factor_entries());
    return static_cast<int>(std::ceil(factor_->factor_flops() / (4.0 * entries)));
}

Vertices GaussNewtonMetric::solve(const Vertices& v) const {
    const Eigen::Index n = v.rows();
    Eigen::MatrixXd rhs(2 * n, 1);
    for (Eigen::Index i = 0; i < n; ++i) {
        rhs(2 * i, 0) = basis_.block<1, 3>(i, 0).dot(v.row(i));
        rhs(2 * i + 1, 0) = basis_.block<1, 3>(i, 3).dot(v.row(i));
    }
    const Eigen::MatrixXd d = factor_->solve(rhs);
    Vertices out(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
        out.row(i) =
            d(2 * i, 0) * basis_.block<1, 3>(i, 0) + d(2 * i + 1, 0) * basis_.block<1, 3>(i, 3);
    }
    return out;
}

}  // namespace cald::param_detail
