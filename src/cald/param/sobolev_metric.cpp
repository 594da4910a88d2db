// Based on: Neuberger 1997 (Sobolev gradients); Pinkall & Polthier 1993. See sobolev_metric.h.

#include "cald/param/sobolev_metric.h"

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"

namespace cald::param_detail {
namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

// (Reweighting the metric by the current area ratios, as the stretch Laplacian of Yueh et al.
// 2019 does, was tried: it took more iterations on the shared meshes.)
Eigen::SparseMatrix<double> sobolev_metric(const TriMesh& mesh, const Eigen::VectorXd& area,
                                           double shift) {
    // Only the lower triangle, which is all CHOLMOD reads, with the diagonal summed apart: 3
    // entries a face instead of 12 (at 1M vertices the triplets were 384 MB).
    const auto n = mesh.num_vertices();
    Eigen::VectorXd diagonal = shift * lumped_vertex_areas(mesh, area);
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<std::size_t>(mesh.num_faces() * 3 + n));
    const Eigen::Matrix<double, Eigen::Dynamic, 3> cot = corner_cotangents(mesh);
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k) {
            const double w = std::max(0.5 * cot(f, k), 0.05);
            const int a = mesh.F(f, (k + 1) % 3), b = mesh.F(f, (k + 2) % 3);
            diagonal(a) += w;
            diagonal(b) += w;
            t.emplace_back(std::max(a, b), std::min(a, b), -w);
        }
    }
    for (Eigen::Index v = 0; v < n; ++v) t.emplace_back(v, v, diagonal(v));
    Eigen::SparseMatrix<double> L(n, n);
    L.setFromTriplets(t.begin(), t.end());
    return L;
}

FactoredMetric factor_sobolev_metric(const TriMesh& object, const Eigen::VectorXd& area,
                                     double shift, const std::string& function) {
    const auto t0 = Clock::now();
    // CHOLMOD's default ordering tries AMD, then METIS where AMD fills in much, and keeps the
    // better. On large meshes nested dissection wins, and the AMD attempt is wasted: at 256k
    // vertices (a subdivided hippocampus) AMD's factor holds 22.8M entries against nested
    // dissection's 13.6M, and at 1M 111M against 63M (1.9 GiB of memory). Below, AMD's cheaper
    // analysis wins (at 64k: 0.03 s against 0.3 s, on the thread beside the start, where the
    // extra time slowed the start as much as the faster solves gained).
    const bool large = object.num_vertices() >= 200000;
    FactoredMetric m;
    m.factor = std::make_unique<SparseCholesky>(
        sobolev_metric(object, area, shift),
        large ? SparseCholesky::Ordering::nested_dissection : SparseCholesky::Ordering::automatic);
    if (!m.factor->ok()) {
        throw NumericalError(function + ": the Sobolev metric of the " +
                             std::to_string(object.num_vertices()) +
                             "-vertex mesh could not be factored");
    }
    m.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return m;
}

}  // namespace cald::param_detail
