#pragma once
// The authalic descent (authalic.h) with its energy and its factored metric made by the caller:
// for the progressive start (progressive_map.h), which factors each level's metric on a second
// thread while it makes the splits that lead to the level.

#include "cald/core/trimesh.h"
#include "cald/param/authalic.h"
#include "cald/param/authalic_energy.h"
#include "cald/param/sparse_cholesky.h"

namespace cald::param_detail {

/// authalic_descent of a start the caller has certified (it is not certified again), with
/// `energy` made of `object` and `metric` the factored sobolev_metric of its object areas
/// (sobolev_metric.h). The distortion metrics are left out (initial_metrics and final_metrics
/// stay empty); the result's certificate is checked, as in authalic_descent.
/// \throw InvalidArgumentError if an option is out of range or the start's size is wrong
[[nodiscard]] AuthalicResult authalic_descent_prepared(const TriMesh& object,
                                                       const AuthalicEnergy& energy,
                                                       const SparseCholesky& metric, Vertices start,
                                                       const AuthalicOptions& options);

}  // namespace cald::param_detail
