#pragma once
// Weighted-Laplacian (harmonic) problems on a mesh graph: the linear systems of the initial map
// (Shen & Makedon 2006, Algorithm 1, after Brechbuehler, Gerig & Kuebler 1995). Each free vertex
// takes the weighted average of its neighbours; fixed vertices hold a value; dropped vertices
// (the poles, for longitude) take no part and their terms vanish from their neighbours' rows.

#include <vector>

#include <Eigen/Core>

#include "cald/core/topology.h"
#include "cald/core/trimesh.h"

namespace cald::param_detail {

enum class Role : unsigned char { free, fixed, dropped };

/// w_ij = 1 / |v_i - v_j| for each edge of the topology (the paper's inverse-distance weights).
[[nodiscard]] Eigen::VectorXd inverse_length_weights(const TriMesh& mesh, const Topology& topology);

/// Solves sum_j w_ij (x_i - x_j) = extra_rhs_i for every free vertex i, over the neighbours j
/// that are not dropped, with x_j = value_j at fixed vertices. Returns x (values of fixed
/// vertices copied, dropped vertices 0). CHOLMOD factors the (symmetric positive definite)
/// system.
/// \throw NumericalError if a part of the free vertices has no fixed neighbour (naming one of
/// its vertices), or the factorization fails
[[nodiscard]] Eigen::VectorXd solve_harmonic(const Topology& topology,
                                             const Eigen::VectorXd& weights,
                                             const std::vector<Role>& role,
                                             const Eigen::VectorXd& value,
                                             const Eigen::VectorXd& extra_rhs);

/// The same for several right-hand sides at once (one column each), with one factorization.
[[nodiscard]] Eigen::MatrixXd solve_harmonic(const Topology& topology,
                                             const Eigen::VectorXd& weights,
                                             const std::vector<Role>& role,
                                             const Eigen::MatrixXd& value,
                                             const Eigen::MatrixXd& extra_rhs);

/// Cotangent weights (cot a + cot b) / 2 of each edge, raised to at least `floor_fraction` of
/// their mean absolute value so that every weight is positive (a barycentric, Tutte-type system
/// then embeds a disk with a convex boundary without folds, whatever the mesh's angles).
[[nodiscard]] Eigen::VectorXd positive_cotangent_weights(const TriMesh& mesh,
                                                         const Topology& topology,
                                                         double floor_fraction = 1e-2);

}  // namespace cald::param_detail
