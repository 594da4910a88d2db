#pragma once
// Real spherical harmonics, orthonormal on the unit sphere.
//
// Based on: the real form of the spherical harmonics used by SPHARM (Brechbuehler et al. 1995;
// Shen & Makedon 2006, Section 3), with fully normalised associated Legendre functions computed
// by the standard three-term recurrences, stable to high degree. No Condon-Shortley phase:
//   Y_l0 = Pbar_l0(cos theta),  Y_lm = sqrt2 Pbar_lm cos(m phi),  Y_l,-m = sqrt2 Pbar_lm sin(m phi)
// where Pbar_lm = sqrt((2l + 1) / (4 pi) (l - m)! / (l + m)!) P_lm, m > 0: the cosine is at +m,
// the sine at -m. Coefficient (l, m) is stored at index l^2 + l + m. theta is the colatitude
// from +z, phi = atan2(y, x).
//
// The convention is the one of the cald coefficient file ("basis" field, cald/io/spharm_io.h).
// To the usual complex harmonics with the Condon-Shortley phase, Y_l^m = (-1)^m Pbar_lm e^{i m phi}
// and Y_l^-m = (-1)^m conj(Y_l^m), real coefficients a_lm convert as (m > 0)
//     b_l^0 = a_l0,   b_l^m = (-1)^m (a_lm - i a_l,-m) / sqrt2,   b_l^-m = (a_lm + i a_l,-m) /
//     sqrt2,
// so that sum_m a_lm Y_lm = sum_m b_l^m Y_l^m. Y_1,-1, Y_1,0, Y_1,1 are sqrt(3 / 4 pi) (y, z, x).
//
// Accuracy: the recurrences are the ones that stay stable for the fully normalised functions;
// tests check orthonormality under exact quadrature to 1e-10 up to degree 50 and 1e-9 at 100.

#include <Eigen/Core>

#include "cald/core/trimesh.h"

namespace cald {

/// Number of basis functions up to and including `degree`: (degree + 1)^2.
[[nodiscard]] constexpr int sh_count(int degree) { return (degree + 1) * (degree + 1); }
/// Index of (l, m), -l <= m <= l.
[[nodiscard]] constexpr int sh_index(int l, int m) { return l * l + l + m; }

/// Basis values: row i holds every Y_lm (l <= degree) at (theta(i), phi(i)).
/// \throw InvalidArgumentError if degree is outside [0, 200] or the sizes differ
[[nodiscard]] Eigen::MatrixXd sh_basis(const Eigen::VectorXd& theta, const Eigen::VectorXd& phi,
                                       int degree);
/// Basis values at points given as (not necessarily unit) vectors, one per row.
[[nodiscard]] Eigen::MatrixXd sh_basis(const Vertices& points, int degree);

}  // namespace cald
