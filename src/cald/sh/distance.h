#pragma once
// Distance between two SPHARM models, from their coefficients.
//
// Based on: Shen & Makedon 2006, Section 3.2 (after Gerig et al. 2001):
//     MSD = (1 / 4 pi) sum_{l=0}^{N} sum_{m=-l}^{l} |c1_l^m - c2_l^m|^2,
// the mean over the sphere of the squared distance between corresponding points, since the basis
// is orthonormal. Models of different degrees are compared as if the missing coefficients were
// zero, which is what their surfaces are.

#include "cald/sh/spharm.h"

namespace cald {

struct SpharmDistance {
    int degree = 0;    ///< the degree compared
    double msd = 0.0;  ///< mean squared distance, object units squared
    double rms = 0.0;  ///< sqrt(msd), object units
};

/// MSD and RMS distance between two models up to `degree` (-1: the larger of their degrees).
/// \throw InvalidArgumentError if a model is not valid or degree is negative other than -1 or
///        above 200
[[nodiscard]] SpharmDistance spharm_distance(const SpharmModel& a, const SpharmModel& b,
                                             int degree = -1);

}  // namespace cald
