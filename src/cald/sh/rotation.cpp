// Based on: J. Ivanic and K. Ruedenberg, J. Phys. Chem. 100 (1996) 6342-6347, Tables 1 and 2
// (the u, v, w coefficients and the U, V, W functions built from P), in the corrected form of
// J. Phys. Chem. A 102 (1998) 9099-9100, with one change for stability at high degree.
//
// The change. I-R obtain column n of D_l by multiplying the harmonics of column n of D_{l-1} by z
// and projecting onto degree l, which divides by the coupling coefficient sqrt(l^2 - n^2); only
// the edge columns |n| = l come from x +- i y. Every step then amplifies rounding errors by up to
// l / sqrt(l^2 - n^2), and they grow exponentially with the degree: for a 45 or 90 degree tilt,
// max |D^T D - I| is about 1e-12 at degree 50, 1e-7 at degree 100 and 1e5 at degree 200. Column n
// (k = |n|) can equally be reached from column +-(k - 1) through x +- i y and from column
// +-(k + 1) through x -+ i y, and each of the three couplings alone gives D_l exactly. Averaging
// them with the squared Clebsch-Gordan coefficients as weights (they sum to 1) makes the step
// D_l = C^T (D_1 (x) D_{l-1}) C with C an isometry, which cannot amplify an error: the error then
// grows linearly, about 1e-13 at degree 200. The row side (u, v, w and U, V, W) is the paper's,
// with its 1 / sqrt(denominator) moved into the column weights.
//
// Sign convention: I-R's real harmonics make the sectoral pair (l, +-l) positive multiples of Re
// and Im of (x + i y)^l, which is what the two edge cases of P encode. Without the Condon-Shortley
// phase, Pbar_ll > 0 and the basis of cald/sh/basis.h has the same property, so the conventions
// agree and no (-1)^m correction is needed; tests/sh/test_rotation.cpp pins this by refitting.

#include "cald/sh/rotation.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/LU>

#include "cald/core/errors.h"
#include "cald/sh/basis.h"

namespace cald {
namespace {

constexpr int max_degree = 200;
constexpr double orthogonality_tolerance = 1e-9;

std::string format_number(double value) {
    std::ostringstream out;
    out.precision(3);
    out << value;
    return out.str();
}

void check_rotation(const Eigen::Matrix3d& rotation, const char* function) {
    // First, because maxCoeff and the comparisons below may step over a NaN instead of failing.
    for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) {
            if (!std::isfinite(rotation(i, j))) {
                throw InvalidArgumentError(std::string(function) + ": entry (" + std::to_string(i) +
                                           ", " + std::to_string(j) +
                                           ") of the matrix is not finite");
            }
        }
    }
    const double deviation =
        (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (deviation > orthogonality_tolerance) {
        throw InvalidArgumentError(std::string(function) +
                                   ": the matrix is not orthogonal: max |R^T R - I| = " +
                                   format_number(deviation) + " (tolerance 1e-9)");
    }
    const double det = rotation.determinant();
    if (det < 0.0) {
        throw InvalidArgumentError(
            std::string(function) +
            ": the matrix is a reflection, not a rotation: det R = " + format_number(det));
    }
}

// D_l from D_1 and D_{l-1}. (m, n) here is the paper's (m, m'); orders run from -l to l and are
// shifted by l (by l - 1 in D_{l-1}) to index the matrices.
Eigen::MatrixXd next_matrix(const Eigen::Matrix3d& d1, const Eigen::MatrixXd& previous, int l) {
    const double sqrt2 = std::numbers::sqrt2;
    const int size = 2 * l + 1, previous_size = 2 * l - 1;

    // The row side of the recursion, u U + v V + w W, is the same linear combination of P for
    // every column n: list it once per degree as (index into p, factor) pairs. u, v, w are the
    // paper's times the square root of its denominator, which moves into the column weights.
    struct Term {
        Eigen::Index index;
        double factor;
    };
    std::vector<std::vector<Term>> row_terms(size);
    const auto at = [&](int i, int a) {
        return static_cast<Eigen::Index>((i + 1) * previous_size + a + l - 1);
    };
    for (int m = -l; m <= l; ++m) {
        const int am = std::abs(m);
        std::vector<Term>& terms = row_terms[m + l];
        // u vanishes at |m| = l and w at |m| >= l - 1, exactly where U and W would read orders
        // outside D_{l-1}.
        if (am < l) terms.push_back({at(0, m), std::sqrt(static_cast<double>((l + m) * (l - m)))});
        if (m == 0) {
            const double v = -0.5 * std::sqrt(2.0 * (l - 1) * l);
            terms.push_back({at(1, 1), v});
            terms.push_back({at(-1, -1), v});
        } else {
            const double v = 0.5 * std::sqrt(static_cast<double>((l + am - 1) * (l + am)));
            if (m == 1) {
                terms.push_back({at(1, 0), sqrt2 * v});
            } else if (m == -1) {
                terms.push_back({at(-1, 0), sqrt2 * v});
            } else if (m > 0) {
                terms.push_back({at(1, m - 1), v});
                terms.push_back({at(-1, -m + 1), -v});
            } else {
                terms.push_back({at(1, m + 1), v});
                terms.push_back({at(-1, -m - 1), v});
            }
            if (am <= l - 2) {
                const double w = -0.5 * std::sqrt(static_cast<double>((l - am - 1) * (l - am)));
                if (m > 0) {
                    terms.push_back({at(1, m + 1), w});
                    terms.push_back({at(-1, -m - 1), w});
                } else {
                    terms.push_back({at(1, m - 1), w});
                    terms.push_back({at(-1, -m + 1), -w});
                }
            }
        }
    }

    Eigen::MatrixXd d(size, size);
    // p(a + l - 1, i + 1), at(i, a) in p.data(), is the paper's P(i, a, n) for the current column
    // n, already mixed over the three couplings and divided by their denominators.
    Eigen::MatrixXd p(previous_size, 3);
    const double scale = 1.0 / (2.0 * l * (2.0 * l - 1.0));
    for (int n = -l; n <= l; ++n) {
        const int k = std::abs(n);
        p.setZero();
        // Each term adds (column b of D_{l-1}) times (column j of D_1): the harmonics of column
        // n come from Y_{l-1,b} times the degree-1 harmonic j.
        const auto add = [&](double weight, int b, int j) {
            const double* column =
                previous.data() + static_cast<Eigen::Index>(b + l - 1) * previous_size;
            for (int i = 0; i < 3; ++i) {
                const double factor = weight * d1(i, j + 1);
                double* out = p.data() + static_cast<Eigen::Index>(i) * previous_size;
                for (int a = 0; a < previous_size; ++a) out[a] += factor * column[a];
            }
        };
        // Weights: the coupling's squared Clebsch-Gordan coefficient over the square root of its
        // denominator in the paper, which leaves 2 sqrt(l^2 - k^2) for z and sqrt((l + k)(l + k -
        // 1)), sqrt((l - k)(l - k - 1)) for x +- i y over a common 2l (2l - 1). The extra sqrt2 at
        // k = 1 and k = 0 is the real basis's: Y_l,+-m carry sqrt2 and Y_l0 does not.
        if (k < l) {  // z times column n
            add(2.0 * std::sqrt(static_cast<double>((l - k) * (l + k))) * scale, n, 0);
        }
        if (k >= 1) {  // x +- i y times column +-(k - 1), the paper's edge case for k = l
            const double weight = std::sqrt(static_cast<double>((l + k) * (l + k - 1))) * scale;
            if (k == 1) {
                add(sqrt2 * weight, 0, n);
            } else if (n > 0) {
                add(weight, k - 1, 1);
                add(-weight, -(k - 1), -1);
            } else {
                add(weight, -(k - 1), 1);
                add(weight, k - 1, -1);
            }
        }
        if (k <= l - 2) {  // x -+ i y times column +-(k + 1)
            // Negative: with the row side normalised for the two couplings above, this one
            // comes out with the opposite sign (each coupling alone must reproduce D_l).
            const double weight = -std::sqrt(static_cast<double>((l - k) * (l - k - 1))) *
                                  (k == 0 ? sqrt2 : 1.0) * scale;
            if (n >= 0) {
                add(weight, k + 1, 1);
                add(weight, -(k + 1), -1);
            } else {
                add(weight, -(k + 1), 1);
                add(-weight, k + 1, -1);
            }
        }
        for (int m = -l; m <= l; ++m) {
            double value = 0.0;
            for (const Term& term : row_terms[m + l]) value += term.factor * p.data()[term.index];
            d(m + l, n + l) = value;
        }
    }
    return d;
}

std::vector<Eigen::MatrixXd> rotation_matrices(const Eigen::Matrix3d& rotation, int degree) {
    std::vector<Eigen::MatrixXd> d;
    d.reserve(static_cast<std::size_t>(degree) + 1);
    d.push_back(Eigen::MatrixXd::Identity(1, 1));
    if (degree == 0) return d;
    // Y_1,-1, Y_1,0, Y_1,1 are the same positive multiple of y, z, x.
    constexpr int yzx[3] = {1, 2, 0};
    Eigen::Matrix3d d1;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) d1(i, j) = rotation(yzx[i], yzx[j]);
    }
    d.push_back(d1);
    for (int l = 2; l <= degree; ++l) d.push_back(next_matrix(d1, d[l - 1], l));
    return d;
}

}  // namespace

std::vector<Eigen::MatrixXd> sh_rotation_matrices(const Eigen::Matrix3d& rotation, int degree) {
    if (degree < 0 || degree > max_degree) {
        throw InvalidArgumentError("sh_rotation_matrices: degree must be in [0, 200], got " +
                                   std::to_string(degree));
    }
    check_rotation(rotation, "sh_rotation_matrices");
    return rotation_matrices(rotation, degree);
}

Eigen::MatrixXd rotate_sh_coefficients(const Eigen::MatrixXd& coefficients,
                                       const Eigen::Matrix3d& rotation) {
    const Eigen::Index rows = coefficients.rows();
    const auto side = static_cast<Eigen::Index>(std::llround(std::sqrt(static_cast<double>(rows))));
    if (rows == 0 || side * side != rows) {
        throw InvalidArgumentError("rotate_sh_coefficients: " + std::to_string(rows) +
                                   " coefficient rows is not a square (L + 1)^2");
    }
    const auto degree = static_cast<int>(side - 1);
    if (degree > max_degree) {
        throw InvalidArgumentError("rotate_sh_coefficients: " + std::to_string(rows) +
                                   " coefficient rows means degree " + std::to_string(degree) +
                                   ", above the maximum 200");
    }
    check_rotation(rotation, "rotate_sh_coefficients");
    const std::vector<Eigen::MatrixXd> d = rotation_matrices(rotation, degree);
    Eigen::MatrixXd rotated(rows, coefficients.cols());
    for (int l = 0; l <= degree; ++l) {
        const int first = sh_index(l, -l), size = 2 * l + 1;
        rotated.middleRows(first, size).noalias() = d[l] * coefficients.middleRows(first, size);
    }
    return rotated;
}

}  // namespace cald
