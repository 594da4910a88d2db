#pragma once
// The kind of system the maps solve, for the tests of the sparse solvers: the positive cotangent
// Laplacian of an icosphere (weights clamped at 0.05, as sobolev_metric.cpp does) plus a little
// mass on the diagonal.

#include <Eigen/SparseCore>
#include <algorithm>
#include <vector>

#include "cald/core/geometry.h"
#include "cald/core/shapes.h"

namespace cald::test {

/// 10 * 4^subdivisions + 2 rows.
inline Eigen::SparseMatrix<double> laplacian_plus_mass(int subdivisions) {
    const TriMesh m = icosphere(subdivisions);
    const Eigen::Matrix<double, Eigen::Dynamic, 3> cot = corner_cotangents(m);
    std::vector<Eigen::Triplet<double>> t;
    for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k) {
            const double w = std::max(0.5 * cot(f, k), 0.05);
            const int a = m.F(f, (k + 1) % 3), b = m.F(f, (k + 2) % 3);
            t.emplace_back(a, a, w + 1e-3);
            t.emplace_back(b, b, w);
            t.emplace_back(a, b, -w);
            t.emplace_back(b, a, -w);
        }
    }
    Eigen::SparseMatrix<double> A(m.num_vertices(), m.num_vertices());
    A.setFromTriplets(t.begin(), t.end());
    return A;
}

}  // namespace cald::test
