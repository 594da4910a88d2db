#include "cald/param/harmonic.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <string>

#include "cald/core/disjoint_sets.h"
#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/param/sparse_cholesky.h"

namespace cald::param_detail {

Eigen::VectorXd inverse_length_weights(const TriMesh& mesh, const Topology& topology) {
    const auto& edges = topology.edges();
    Eigen::VectorXd w(edges.rows());
    for (Eigen::Index e = 0; e < edges.rows(); ++e) {
        const double length = (mesh.V.row(edges(e, 0)) - mesh.V.row(edges(e, 1))).norm();
        // check_mesh refuses zero-area faces, so lengths are positive; the floor is defensive.
        w(e) = 1.0 / std::max(length, 1e-300);
    }
    return w;
}

Eigen::VectorXd solve_harmonic(const Topology& topology, const Eigen::VectorXd& weights,
                               const std::vector<Role>& role, const Eigen::VectorXd& value,
                               const Eigen::VectorXd& extra_rhs) {
    return solve_harmonic(topology, weights, role, Eigen::MatrixXd(value),
                          Eigen::MatrixXd(extra_rhs))
        .col(0);
}

Eigen::VectorXd positive_cotangent_weights(const TriMesh& mesh, const Topology& topology,
                                           double floor_fraction) {
    Eigen::VectorXd w = Eigen::VectorXd::Zero(topology.num_edges());
    const Faces& fe = topology.face_edges();
    const Eigen::Matrix<double, Eigen::Dynamic, 3> cot = corner_cotangents(mesh);
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k) {
            // The angle at corner k is opposite the edge from corner k + 1 to corner k + 2. A
            // corner of a degenerate face (no finite cotangent) adds nothing.
            if (std::isfinite(cot(f, k))) w(fe(f, (k + 1) % 3)) += 0.5 * cot(f, k);
        }
    }
    const double floor = floor_fraction * w.cwiseAbs().mean();
    for (Eigen::Index e = 0; e < w.size(); ++e) w(e) = std::max(w(e), floor);
    return w;
}

Eigen::MatrixXd solve_harmonic(const Topology& topology, const Eigen::VectorXd& weights,
                               const std::vector<Role>& role, const Eigen::MatrixXd& value,
                               const Eigen::MatrixXd& extra_rhs) {
    const auto n = static_cast<Eigen::Index>(role.size());
    std::vector<int> unknown(role.size(), -1);
    int count = 0;
    for (std::size_t v = 0; v < role.size(); ++v) {
        if (role[v] == Role::free) unknown[v] = count++;
    }
    const Eigen::Index columns = value.cols();
    Eigen::MatrixXd x = Eigen::MatrixXd::Zero(n, columns);
    for (Eigen::Index v = 0; v < n; ++v) {
        if (role[v] == Role::fixed) x.row(v) = value.row(v);
    }
    if (count == 0) return x;

    // Each part of the free vertices (joined by edges of positive weight) needs a fixed
    // neighbour, or its system is singular. That is checked on the graph: the factorization's
    // pivots only tell it up to rounding.
    const auto& edges = topology.edges();
    {
        DisjointSets parts(role.size());
        for (Eigen::Index e = 0; e < edges.rows(); ++e) {
            const int a = edges(e, 0), b = edges(e, 1);
            if (!(weights(e) > 0.0)) continue;  // an edge of weight 0 joins nothing
            if (role[a] == Role::free && role[b] == Role::free) parts.unite(a, b);
        }
        std::vector<char> anchored(role.size(), 0);
        for (Eigen::Index e = 0; e < edges.rows(); ++e) {
            const int a = edges(e, 0), b = edges(e, 1);
            if (!(weights(e) > 0.0)) continue;
            if (role[a] == Role::free && role[b] == Role::fixed) anchored[parts.find(a)] = 1;
            if (role[b] == Role::free && role[a] == Role::fixed) anchored[parts.find(b)] = 1;
        }
        for (std::size_t v = 0; v < role.size(); ++v) {
            if (role[v] == Role::free && anchored[parts.find(v)] == 0) {
                throw NumericalError("solve_harmonic: the " + std::to_string(count) +
                                     "-unknown Laplacian system is singular: the free part "
                                     "holding vertex " +
                                     std::to_string(v) + " has no fixed neighbour");
            }
        }
    }

    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(static_cast<std::size_t>(topology.num_edges()) * 4);
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(count, columns);
    for (Eigen::Index v = 0; v < n; ++v) {
        if (unknown[v] >= 0) rhs.row(unknown[v]) = extra_rhs.row(v);
    }
    for (Eigen::Index e = 0; e < edges.rows(); ++e) {
        const int a = edges(e, 0), b = edges(e, 1);
        if (role[a] == Role::dropped || role[b] == Role::dropped) continue;
        const double w = weights(e);
        const int ua = unknown[a], ub = unknown[b];
        if (ua >= 0) triplets.emplace_back(ua, ua, w);
        if (ub >= 0) triplets.emplace_back(ub, ub, w);
        if (ua >= 0 && ub >= 0) {
            triplets.emplace_back(ua, ub, -w);
            triplets.emplace_back(ub, ua, -w);
        } else if (ua >= 0) {
            rhs.row(ua) += w * x.row(b);
        } else if (ub >= 0) {
            rhs.row(ub) += w * x.row(a);
        }
    }
    Eigen::SparseMatrix<double> A(count, count);
    A.setFromTriplets(triplets.begin(), triplets.end());
    // Large systems take nested dissection, as the authalic metric does (sobolev_metric.cpp).
    const SparseCholesky solver(A, count >= 200000 ? SparseCholesky::Ordering::nested_dissection
                                                   : SparseCholesky::Ordering::automatic);
    if (!solver.ok()) {
        throw NumericalError("solve_harmonic: the " + std::to_string(count) +
                             "-unknown Laplacian system could not be factored (not positive "
                             "definite to rounding)");
    }
    const Eigen::MatrixXd solution = solver.solve(rhs);
    if (!solution.allFinite()) {
        throw NumericalError("solve_harmonic: the Laplacian solve gave non-finite values");
    }
    for (Eigen::Index v = 0; v < n; ++v) {
        if (unknown[v] >= 0) x.row(v) = solution.row(unknown[v]);
    }
    return x;
}

}  // namespace cald::param_detail
