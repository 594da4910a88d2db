#pragma once
// An elongated, bent, asymmetric closed surface: a conformal map squeezes its ends, and the
// authalic descent has to open them (test_authalic.cpp, test_gauss_newton_metric.cpp).

#include "cald/core/shapes.h"
#include "cald/core/trimesh.h"

namespace cald::test {

/// The ellipsoid with semi-axes (4, 1, 0.8) at `subdivisions`, bent along z and twisted.
inline TriMesh banana(int subdivisions) {
    TriMesh m = ellipsoid({4.0, 1.0, 0.8}, subdivisions);
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
        const double x = m.V(v, 0);
        m.V(v, 2) += 0.15 * x * x;
        m.V(v, 1) += 0.05 * x * m.V(v, 2);
    }
    return m;
}

}  // namespace cald::test
