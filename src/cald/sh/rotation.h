#pragma once
// Exact rotation of real spherical-harmonic expansions: rotating a model rotates its
// coefficients, degree by degree, without refitting.
//
// Based on: J. Ivanic and K. Ruedenberg, "Rotation matrices for real spherical harmonics. Direct
// determination by recursion", J. Phys. Chem. 100 (1996) 6342-6347, with the corrections of
// J. Phys. Chem. A 102 (1998) 9099-9100. The matrix of degree l is built from the matrix of degree
// l - 1 and the 3 x 3 rotation itself, so the cost is O(L^3) for all degrees up to L and no Wigner
// d-function is evaluated. As published, the recursion amplifies rounding errors exponentially with
// the degree (max |D^T D - I| near 1e-7 at degree 100 and far above 1 at degree 200 when the z axis
// tilts by 45 to 135 degrees); here each column is averaged over the three ways the recursion can
// reach it, which keeps the error growing linearly (about 1e-13 at degree 200), see rotation.cpp.
// The basis is the one of cald/sh/basis.h (orthonormal, no Condon-Shortley phase, index
// l^2 + l + m), in which Y_1,-1, Y_1,0, Y_1,1 are proportional to y, z, x: the recursion's degree-1
// matrix is R itself with rows and columns taken in the order (y, z, x).

#include <vector>

#include <Eigen/Core>

namespace cald {

/// The (2l + 1) x (2l + 1) matrices D_l, l = 0 .. degree, such that for every function f with
/// coefficients c_l (orders m = -l .. l, in index order) the rotated function
/// g(u) = f(R^T u) has coefficients D_l c_l. Each D_l is orthogonal, D_1 is R in (y, z, x) order,
/// and D_l(R1 R2) = D_l(R1) D_l(R2).
/// \throw InvalidArgumentError if R is not a rotation (a non-finite entry, an entry of R^T R - I
///        larger than 1e-9 in magnitude, or det R < 0) or degree is outside [0, 200]
[[nodiscard]] std::vector<Eigen::MatrixXd> sh_rotation_matrices(const Eigen::Matrix3d& rotation,
                                                                int degree);

/// Coefficients of the rotated function g(u) = f(R^T u), where f has the given coefficients:
/// (L + 1)^2 rows in basis order, any number of columns (x, y, z of a surface, say), rotated
/// column by column. For a SPHARM surface this is the rotation of the parameter space: the point
/// that was at u on the sphere is at R u afterwards, and the surface itself does not move.
/// \throw InvalidArgumentError if the row count is not a square (L + 1)^2, L is above 200, or R
///        is not a rotation
[[nodiscard]] Eigen::MatrixXd rotate_sh_coefficients(const Eigen::MatrixXd& coefficients,
                                                     const Eigen::Matrix3d& rotation);

}  // namespace cald
