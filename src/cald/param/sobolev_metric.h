#pragma once
// The metric of the authalic descent (authalic.h), L + delta M: the object's cotangent Laplacian
// (weights made positive) plus its lumped mass, the object scaled to area 4 pi, factored once.
// Its inverse smooths the gradient over the surface (a Sobolev gradient), so that a step moves
// whole regions rather than single vertices. It depends on the object alone, not on the map, so
// it can be factored before the map is known: authalic_map factors the full mesh's beside the
// start, and the progressive start factors each level's beside the splits before it.
//
// Based on: Neuberger 1997 (Sobolev gradients); Pinkall & Polthier 1993 (cotangent weights).

#include <Eigen/SparseCore>
#include <memory>
#include <string>

#include "cald/core/trimesh.h"
#include "cald/param/sparse_cholesky.h"

namespace cald::param_detail {

/// The lower triangle of L + shift M, with `area` the object's face areas (scaled to 4 pi).
[[nodiscard]] Eigen::SparseMatrix<double> sobolev_metric(const TriMesh& mesh,
                                                         const Eigen::VectorXd& area, double shift);

struct FactoredMetric {
    std::unique_ptr<SparseCholesky> factor;
    double seconds = 0.0;
};

/// sobolev_metric factored (nested dissection from 200k vertices, CHOLMOD's automatic ordering
/// below), its solves shared by two threads (tree_solve.h).
/// \throw NumericalError (naming `function`) if it is not positive definite
[[nodiscard]] FactoredMetric factor_sobolev_metric(const TriMesh& object,
                                                   const Eigen::VectorXd& area, double shift,
                                                   const std::string& function);

}  // namespace cald::param_detail
