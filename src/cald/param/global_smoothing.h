#pragma once
// One step of CALD's global smoothing.
//
// Based on: Shen & Makedon 2006, Section 2.3, Algorithm 3 and eq. 12: the area scaling ratio F
// (eq. 7) is expanded in spherical harmonics with the most distorted vertex turned to the north
// pole; F is clamped to [t^-1/2, t^1/2] and rescaled by s so that the integral of 1/F over the
// sphere stays 4 pi; each colatitude moves to theta' = arccos(1 - G(theta) / (2 pi)),
// G(theta) = integral over [0, theta] x [0, 2 pi] of (1/F) sin, by numerical integration on a
// grid. Longitudes do not move.

#include "cald/core/topology.h"
#include "cald/core/trimesh.h"

namespace cald {

struct GlobalSmoothingOptions {
    int degree = 6;      ///< degree of the ASRF expansion (the paper: 6, 49 coefficients)
    double clamp = 2.0;  ///< t: F is kept within [t^-1/2, t^1/2] before rescaling
    int grid = 50;       ///< the integration grid is grid by grid in (theta, phi)
};

/// Global smoothing with its integration grid's basis computed once, for repeated steps.
class GlobalSmoother {
  public:
    /// \throw InvalidArgumentError if an option is out of range
    explicit GlobalSmoother(const GlobalSmoothingOptions& options = {});
    /// The map after one step (points stay on the unit sphere).
    /// \throw NumericalError if the expansion cannot be fitted
    [[nodiscard]] Vertices step(const TriMesh& object, const Topology& topology,
                                const Vertices& sphere) const;

  private:
    GlobalSmoothingOptions options_;
    Eigen::MatrixXd grid_basis_;  ///< the basis at the grid's band-mid points
};

/// One step with a fresh GlobalSmoother.
[[nodiscard]] Vertices global_smoothing(const TriMesh& object, const Topology& topology,
                                        const Vertices& sphere,
                                        const GlobalSmoothingOptions& options = {});

}  // namespace cald
