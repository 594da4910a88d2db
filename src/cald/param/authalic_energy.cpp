// Based on: Van Oosterom & Strackee 1983 (solid angle); Hormann & Greiner 2000 (MIPS). See
// authalic_energy.h for the energy.

#include "cald/param/authalic_energy.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>

#include "cald/core/geometry.h"
#include "cald/core/sphere.h"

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
        const Eigen::Vector3d ab = b - a, ac = c - a, bc = c - b;
        const Eigen::Vector3d n = ab.cross(ac);  // chord normal, |n| = 2 S
        const double det = a.dot(n);             // a . (b x c) without cancellation
        if (!(det > 0.0)) {
            ++folded;
            energy(f) = omega(f) = 0.0;
            continue;
        }
        const double denom = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
        omega(f) = solid_angle(det, denom);
        const double A = area_(f);
        const double log_ratio = std::log(omega(f) / A);
        const double norm_n = n.norm();
        const double S = 0.5 * norm_n;
        const double Q = 0.5 * (cot_(f, 0) * bc.squaredNorm() + cot_(f, 1) * ac.squaredNorm() +
                                cot_(f, 2) * ab.squaredNorm());
        const double mips = Q / S;
        // The area term weighted by the mean of object and sphere area: weighted by object
        // area alone, a region that the map inflates (little object, much sphere) costs almost
        // nothing, and Ca (eq. 3, sphere-area weights) stays high while Ca_obj is 1.02.
        const double weight = 0.5 * (A + omega(f));
        energy(f) = weight * log_ratio * log_ratio + A * shape_weight_ * (mips - 2.0);
        if constexpr (WithGradient) {
            // d omega = 2 (denom d det - det d denom) / (det^2 + denom^2), with
            // d det / d a = b x c and d denom / d a = b + c (and cyclically).
            const double scale = 2.0 / (det * det + denom * denom);
            const double d_omega =
                0.5 * log_ratio * log_ratio + weight * 2.0 * log_ratio / omega(f);
            const Eigen::Vector3d ga = scale * (denom * b.cross(c) - det * (b + c));
            const Eigen::Vector3d gb = scale * (denom * c.cross(a) - det * (a + c));
            const Eigen::Vector3d gc = scale * (denom * a.cross(b) - det * (a + b));
            // d S / d p_i = 1/2 nhat x (opposite edge, counter-clockwise).
            const Eigen::Vector3d nhat = n / norm_n;
            const Eigen::Vector3d sa = 0.5 * nhat.cross(bc);
            const Eigen::Vector3d sb = 0.5 * nhat.cross(-ac);
            const Eigen::Vector3d sc = 0.5 * nhat.cross(ab);
            // d Q / d a = cot_b (a - c) + cot_c (a - b), and cyclically.
            const Eigen::Vector3d qa = -cot_(f, 1) * ac - cot_(f, 2) * ab;
            const Eigen::Vector3d qb = cot_(f, 2) * ab - cot_(f, 0) * bc;
            const Eigen::Vector3d qc = cot_(f, 0) * bc + cot_(f, 1) * ac;
            const double d_mips = shape_weight_ * A / S;
            corner.block<1, 3>(f, 0) = (d_omega * ga + d_mips * (qa - mips * sa)).transpose();
            corner.block<1, 3>(f, 3) = (d_omega * gb + d_mips * (qb - mips * sb)).transpose();
            corner.block<1, 3>(f, 6) = (d_omega * gc + d_mips * (qc - mips * sc)).transpose();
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
