// Based on: Van Oosterom & Strackee 1983 (solid angle); Hormann & Greiner 2000 (MIPS). See
// authalic_energy.h for the energy.

#include "cald/param/authalic_energy.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>

#include "cald/core/geometry.h"
#include "cald/param/authalic_face.h"

namespace cald {

AuthalicEnergy::AuthalicEnergy(const TriMesh& object, double shape_weight)
    : faces_(object.F),
      area_(face_areas(object)),
      cot_(corner_cotangents(object)),
      shape_weight_(shape_weight),
      vertices_(object.num_vertices()) {
    area_ *= 4.0 * std::numbers::pi / area_.sum();
}

double AuthalicEnergy::value(const Vertices& points) const {
    return evaluate<false>(points, nullptr);
}

double AuthalicEnergy::value_and_gradient(const Vertices& points, Vertices& gradient) const {
    gradient.setZero(points.rows(), 3);
    const double e = evaluate<true>(points, &gradient);
    if (!std::isfinite(e)) return e;
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
        const Eigen::RowVector3d x = points.row(i);
        gradient.row(i) -= gradient.row(i).dot(x) * x;
    }
    return e;
}

template <bool WithGradient>
double AuthalicEnergy::evaluate(const Vertices& points, Vertices* gradient) const {
    constexpr double infinity = std::numeric_limits<double>::infinity();
    const Eigen::Index nf = faces_.rows();
    // Each face's terms go to their own slots, in parallel; the sums and the gather to the
    // vertices run in face order afterwards, so the result is the same for any thread count.
    Eigen::VectorXd energy(nf), omega(nf);
    Eigen::Matrix<double, Eigen::Dynamic, 9> corner;
    if constexpr (WithGradient) corner.resize(nf, 9);
    int folded = 0;
#pragma omp parallel for schedule(static) reduction(+ : folded)
    for (Eigen::Index f = 0; f < nf; ++f) {
        const Eigen::Vector3d a = points.row(faces_(f, 0)).transpose();
        const Eigen::Vector3d b = points.row(faces_(f, 1)).transpose();
        const Eigen::Vector3d c = points.row(faces_(f, 2)).transpose();
        const double cot[3] = {cot_(f, 0), cot_(f, 1), cot_(f, 2)};
        Eigen::Vector3d g[3];
        const double e = param_detail::face_energy<WithGradient>(a, b, c, area_(f), cot,
                                                                 shape_weight_, omega(f), g);
        if (!std::isfinite(e)) {
            ++folded;
            energy(f) = 0.0;
            continue;
        }
        energy(f) = e;
        if constexpr (WithGradient) {
            corner.block<1, 3>(f, 0) = g[0].transpose();
            corner.block<1, 3>(f, 3) = g[1].transpose();
            corner.block<1, 3>(f, 6) = g[2].transpose();
        }
    }
    if (folded > 0) return infinity;
    double total_energy = 0.0, total_area = 0.0;
    for (Eigen::Index f = 0; f < nf; ++f) {
        total_energy += energy(f);
        total_area += omega(f);
    }
    // Every face positive and the area 4 pi: a covering of degree one (bijectivity.h).
    if (std::abs(total_area - 4.0 * std::numbers::pi) > std::numbers::pi) return infinity;
    if constexpr (WithGradient) {
        for (Eigen::Index f = 0; f < nf; ++f) {
            for (int k = 0; k < 3; ++k) gradient->row(faces_(f, k)) += corner.block<1, 3>(f, 3 * k);
        }
    }
    return total_energy;
}

}  // namespace cald
