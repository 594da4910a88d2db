// Based on: Van Oosterom & Strackee 1983 (solid angle); Hormann & Greiner 2000 (MIPS). See
// authalic_energy.h for the energy.

#include "cald/param/authalic_energy.h"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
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
    return evaluate<false>(points, nullptr, shape_weight_);
}

double AuthalicEnergy::area_value(const Vertices& points) const {
    return evaluate<false>(points, nullptr, 0.0);
}

double AuthalicEnergy::value_and_gradient(const Vertices& points, Vertices& gradient) const {
    const Eigen::Index n = points.rows();
    gradient.resize(n, 3);
#pragma omp parallel for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i) gradient.row(i).setZero();
    const double e = evaluate<true>(points, &gradient, shape_weight_);
    if (!std::isfinite(e)) return e;
#pragma omp parallel for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::RowVector3d x = points.row(i);
        gradient.row(i) -= gradient.row(i).dot(x) * x;
    }
    return e;
}

template <bool WithGradient>
double AuthalicEnergy::evaluate(const Vertices& points, Vertices* gradient,
                                double shape_weight) const {
    constexpr double infinity = std::numeric_limits<double>::infinity();
    const Eigen::Index nf = faces_.rows();
    // The faces go in chunks: each chunk's terms go to their own slots, in parallel; then the
    // chunk's sums run in face order, and its gather to the vertices in face order for each
    // vertex (the threads take ranges of vertices), so the result is the same for any thread
    // count, and the slots take a chunk's memory rather than the mesh's (at 2M faces the
    // gradient's slots for all faces were 144 MB). Each thread scans the chunk's faces for its
    // vertices: twice the index reads on two threads.
    constexpr Eigen::Index chunk = 1 << 15;
    const Eigen::Index slots = std::min(nf, chunk);
    Eigen::VectorXd energy(slots), omega(slots);
    Eigen::Matrix<double, Eigen::Dynamic, 9> corner;
    if constexpr (WithGradient) corner.resize(slots, 9);
    double total_energy = 0.0, total_area = 0.0;
    for (Eigen::Index begin = 0; begin < nf; begin += chunk) {
        const Eigen::Index end = std::min(nf, begin + chunk);
        int folded = 0;
#pragma omp parallel
        {
#pragma omp for schedule(static) reduction(+ : folded)
            for (Eigen::Index f = begin; f < end; ++f) {
                const Eigen::Index i = f - begin;
                const Eigen::Vector3d a = points.row(faces_(f, 0)).transpose();
                const Eigen::Vector3d b = points.row(faces_(f, 1)).transpose();
                const Eigen::Vector3d c = points.row(faces_(f, 2)).transpose();
                const double cot[3] = {cot_(f, 0), cot_(f, 1), cot_(f, 2)};
                Eigen::Vector3d g[3];
                const double e = param_detail::face_energy<WithGradient>(a, b, c, area_(f), cot,
                                                                         shape_weight, omega(i), g);
                if (!std::isfinite(e)) {
                    ++folded;
                    energy(i) = 0.0;
                    continue;
                }
                energy(i) = e;
                if constexpr (WithGradient) {
                    corner.block<1, 3>(i, 0) = g[0].transpose();
                    corner.block<1, 3>(i, 3) = g[1].transpose();
                    corner.block<1, 3>(i, 6) = g[2].transpose();
                }
            }
            // The gather to the vertices: each thread takes a range of vertices and adds their
            // corners in face order, as one thread would, so the sums are the same bits for any
            // thread count.
            if constexpr (WithGradient) {
                if (folded == 0) {
                    const auto threads = static_cast<Eigen::Index>(omp_get_num_threads());
                    const auto t = static_cast<Eigen::Index>(omp_get_thread_num());
                    const Eigen::Index first = vertices_ * t / threads;
                    const Eigen::Index last = vertices_ * (t + 1) / threads;
                    for (Eigen::Index f = begin; f < end; ++f) {
                        for (int k = 0; k < 3; ++k) {
                            const int v = faces_(f, k);
                            if (v >= first && v < last) {
                                gradient->row(v) += corner.block<1, 3>(f - begin, 3 * k);
                            }
                        }
                    }
                }
            }
        }
        if (folded > 0) return infinity;
        for (Eigen::Index f = begin; f < end; ++f) {
            total_energy += energy(f - begin);
            total_area += omega(f - begin);
        }
    }
    // Every face positive and the area 4 pi: a covering of degree one (bijectivity.h).
    if (std::abs(total_area - 4.0 * std::numbers::pi) > std::numbers::pi) return infinity;
    return total_energy;
}

}  // namespace cald
