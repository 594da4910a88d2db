#pragma once
// Smoothing of extracted surfaces that does not shrink them.
//
// Based on: G. Taubin, "A signal processing approach to fair surface design", SIGGRAPH 1995.
// Each iteration is a Laplacian step with a positive factor lambda followed by one with a
// negative factor mu, |mu| slightly above lambda: together a low-pass filter with pass-band
// frequency k = 1/lambda + 1/mu, which removes the voxel staircase (high frequencies) but leaves
// the low frequencies that carry the shape, so the volume is kept (plain Laplacian smoothing
// shrinks every convex shape towards a point).

#include "cald/core/trimesh.h"

namespace cald {

struct TaubinOptions {
    int iterations = 10;  ///< lambda|mu pairs
    double lambda = 0.5;  ///< in (0, 1)
    double mu = -0.53;    ///< in (-1, -lambda): pass-band 1/lambda + 1/mu ~ 0.11
};

/// Smooths with uniform (umbrella) weights; connectivity is unchanged.
/// \throw InvalidArgumentError if iterations < 0 or lambda, mu are outside their ranges
[[nodiscard]] TriMesh taubin_smooth(const TriMesh& mesh, const TaubinOptions& options = {});

}  // namespace cald
