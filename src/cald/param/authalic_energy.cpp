// Based on: Van Oosterom & Strackee 1983 (solid angle); Hormann & Greiner 2000 (MIPS). See
// authalic_energy.h for the energy.

#include "cald/param/authalic_energy.h"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "cald/core/errors.h"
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
    gradient.resize(points.rows(), 3);
    return evaluate<true>(points, &gradient, shape_weight_);
}

/// face_block (authalic_face.h): one step for all the block's faces before the next.
/// face_energy is one chain of dependent latencies per face (a square root, an atan2, a
/// division, a log); here the faces' chains are independent, so the processor overlaps them,
/// and the loops without a call or a branch run in vector registers. Every expression is
/// face_energy's, operation for operation (the same roundings in the same order; the project
/// builds with -ffp-contract=off, so neither side fuses a multiply and an add), so each face's
/// energy, solid angle and gradient are its bits, for any block and thread count. The arrays
/// are restrict: the loops run in vector registers only where the compiler knows that they do
/// not overlap.
template <bool WithGradient>
int param_detail::face_block(const Vertices& points, const Faces& faces,
                             const Eigen::VectorXd& area,
                             const Eigen::Matrix<double, Eigen::Dynamic, 3>& cot, double mu,
                             Eigen::Index begin, int n, double* __restrict energy,
                             double* __restrict omega, double* __restrict corner) {
    const Eigen::Index np = points.rows();
    const double* px = points.data();
    const double* py = px + np;
    const double* pz = py + np;
    const double* A = area.data() + begin;
    const double* c0 = cot.data() + begin;
    const double* c1 = c0 + cot.rows();
    const double* c2 = c1 + cot.rows();
    alignas(64) double ax[kFaceBlock], ay[kFaceBlock], az[kFaceBlock], bx[kFaceBlock],
        by[kFaceBlock], bz[kFaceBlock], cx[kFaceBlock], cy[kFaceBlock], cz[kFaceBlock];
    alignas(64) double det[kFaceBlock], denom[kFaceBlock], norm_n[kFaceBlock], lr[kFaceBlock];
    // Whether face_energy admits face i. (Every step below is computed for every face and the
    // refused ones' results dropped by selects: a loop with a branch, or with a division only
    // on one side of a select, is not put in vector registers.)
    const auto admitted = [&](int i) { return det[i] > kMinChordPlaneDistance * norm_n[i]; };
    for (int i = 0; i < n; ++i) {
        const Eigen::Index f = begin + i;
        const int va = faces(f, 0), vb = faces(f, 1), vc = faces(f, 2);
        ax[i] = px[va], ay[i] = py[va], az[i] = pz[va];
        bx[i] = px[vb], by[i] = py[vb], bz[i] = pz[vb];
        cx[i] = px[vc], cy[i] = py[vc], cz[i] = pz[vc];
    }
    // The chord normal n = (b - a) x (c - a), det = a . n, |n|, and the solid angle by its series
    // (solid_angle_series), taken again below where it does not hold.
    for (int i = 0; i < n; ++i) {
        const double abx = bx[i] - ax[i], aby = by[i] - ay[i], abz = bz[i] - az[i];
        const double acx = cx[i] - ax[i], acy = cy[i] - ay[i], acz = cz[i] - az[i];
        const double nx = aby * acz - abz * acy, ny = abz * acx - abx * acz,
                     nz = abx * acy - aby * acx;
        det[i] = ax[i] * nx + ay[i] * ny + az[i] * nz;
        norm_n[i] = std::sqrt(nx * nx + ny * ny + nz * nz);
        denom[i] = 1.0 + (ax[i] * bx[i] + ay[i] * by[i] + az[i] * bz[i]) +
                   (bx[i] * cx[i] + by[i] * cy[i] + bz[i] * cz[i]) +
                   (cx[i] * ax[i] + cy[i] * ay[i] + cz[i] * az[i]);
        omega[i] = solid_angle_series(det[i] / denom[i]);
    }
    int folded = 0;
    for (int i = 0; i < n; ++i) {
        if (!admitted(i)) {
            ++folded;
            omega[i] = 0.0;
        } else if (!(denom[i] > 0.0) || !(std::abs(det[i] / denom[i]) <= kSolidAngleSeriesLimit)) {
            omega[i] = solid_angle(det[i], denom[i]);
        }
    }
    for (int i = 0; i < n; ++i) lr[i] = admitted(i) ? std::log(omega[i] / A[i]) : 0.0;
    for (int i = 0; i < n; ++i) {
        const double abx = bx[i] - ax[i], aby = by[i] - ay[i], abz = bz[i] - az[i];
        const double acx = cx[i] - ax[i], acy = cy[i] - ay[i], acz = cz[i] - az[i];
        const double bcx = cx[i] - bx[i], bcy = cy[i] - by[i], bcz = cz[i] - bz[i];
        const double a = A[i], w = omega[i], log_ratio = lr[i], nn = norm_n[i];
        const double S = 0.5 * nn;
        const double Q = 0.5 * (c0[i] * (bcx * bcx + bcy * bcy + bcz * bcz) +
                                c1[i] * (acx * acx + acy * acy + acz * acz) +
                                c2[i] * (abx * abx + aby * aby + abz * abz));
        const double mips = Q / S;
        const double weight = 0.5 * (a + w);
        const double plane = det[i] / nn;
        const double over = kBarrierPlaneDistance / plane - 1.0;
        const double excess = plane < kBarrierPlaneDistance ? over : 0.0;
        const bool barrier = excess > 0.0;
        const double e = weight * log_ratio * log_ratio + a * mu * (mips - 2.0);
        const double e_all = e + a * excess * excess;
        energy[i] = admitted(i) ? e_all : 0.0;
        if constexpr (WithGradient) {
            const double dt = det[i], dn = denom[i];
            const double scale = 2.0 / (dt * dt + dn * dn);
            const double d_omega = 0.5 * log_ratio * log_ratio + weight * 2.0 * log_ratio / w;
            const double nx = aby * acz - abz * acy, ny = abz * acx - abx * acz,
                         nz = abx * acy - aby * acx;
            const double hx = nx / nn, hy = ny / nn, hz = nz / nn;  // the unit normal
            const double d_mips = mu * a / S;
            // face_energy's barrier terms, where excess > 0.
            const double k =
                (-2.0 * a * excess * kBarrierPlaneDistance / (plane * plane)) * (1.0 / nn);
            const double p2 = 2.0 * plane;
            // b x c, c x a, a x b: d det / d a, d b, d c.
            const double bcrx = by[i] * cz[i] - bz[i] * cy[i], bcry = bz[i] * cx[i] - bx[i] * cz[i],
                         bcrz = bx[i] * cy[i] - by[i] * cx[i];
            const double carx = cy[i] * az[i] - cz[i] * ay[i], cary = cz[i] * ax[i] - cx[i] * az[i],
                         carz = cx[i] * ay[i] - cy[i] * ax[i];
            const double abrx = ay[i] * bz[i] - az[i] * by[i], abry = az[i] * bx[i] - ax[i] * bz[i],
                         abrz = ax[i] * by[i] - ay[i] * bx[i];
            // d S / d a, b, c: 1/2 nhat x bc, nhat x (-ac), nhat x ab.
            const double sax = 0.5 * (hy * bcz - hz * bcy), say = 0.5 * (hz * bcx - hx * bcz),
                         saz = 0.5 * (hx * bcy - hy * bcx);
            const double sbx = 0.5 * (hy * -acz - hz * -acy), sby = 0.5 * (hz * -acx - hx * -acz),
                         sbz = 0.5 * (hx * -acy - hy * -acx);
            const double scx = 0.5 * (hy * abz - hz * aby), scy = 0.5 * (hz * abx - hx * abz),
                         scz = 0.5 * (hx * aby - hy * abx);
            // Corner a: solid_angle_derivative(b, c) and d Q / d a = -cot1 ac - cot2 ab; b:
            // (c, a) and cot2 ab - cot0 bc; c: (a, b) and cot0 bc + cot1 ac.
            const double g0 = d_omega * (scale * (dn * bcrx - dt * (bx[i] + cx[i]))) +
                              d_mips * ((-c1[i] * acx - c2[i] * abx) - mips * sax);
            const double g1 = d_omega * (scale * (dn * bcry - dt * (by[i] + cy[i]))) +
                              d_mips * ((-c1[i] * acy - c2[i] * aby) - mips * say);
            const double g2 = d_omega * (scale * (dn * bcrz - dt * (bz[i] + cz[i]))) +
                              d_mips * ((-c1[i] * acz - c2[i] * abz) - mips * saz);
            const double g3 = d_omega * (scale * (dn * carx - dt * (cx[i] + ax[i]))) +
                              d_mips * ((c2[i] * abx - c0[i] * bcx) - mips * sbx);
            const double g4 = d_omega * (scale * (dn * cary - dt * (cy[i] + ay[i]))) +
                              d_mips * ((c2[i] * aby - c0[i] * bcy) - mips * sby);
            const double g5 = d_omega * (scale * (dn * carz - dt * (cz[i] + az[i]))) +
                              d_mips * ((c2[i] * abz - c0[i] * bcz) - mips * sbz);
            const double g6 = d_omega * (scale * (dn * abrx - dt * (ax[i] + bx[i]))) +
                              d_mips * ((c0[i] * bcx + c1[i] * acx) - mips * scx);
            const double g7 = d_omega * (scale * (dn * abry - dt * (ay[i] + by[i]))) +
                              d_mips * ((c0[i] * bcy + c1[i] * acy) - mips * scy);
            const double g8 = d_omega * (scale * (dn * abrz - dt * (az[i] + bz[i]))) +
                              d_mips * ((c0[i] * bcz + c1[i] * acz) - mips * scz);
            // d h = d det / |n| - h d|n| / |n|, with d|n| = 2 dS.
            const double h0 = g0 + k * (bcrx - p2 * sax);
            const double h1 = g1 + k * (bcry - p2 * say);
            const double h2 = g2 + k * (bcrz - p2 * saz);
            const double h3 = g3 + k * (carx - p2 * sbx);
            const double h4 = g4 + k * (cary - p2 * sby);
            const double h5 = g5 + k * (carz - p2 * sbz);
            const double h6 = g6 + k * (abrx - p2 * scx);
            const double h7 = g7 + k * (abry - p2 * scy);
            const double h8 = g8 + k * (abrz - p2 * scz);
            corner[0 * kFaceBlock + i] = barrier ? h0 : g0;
            corner[1 * kFaceBlock + i] = barrier ? h1 : g1;
            corner[2 * kFaceBlock + i] = barrier ? h2 : g2;
            corner[3 * kFaceBlock + i] = barrier ? h3 : g3;
            corner[4 * kFaceBlock + i] = barrier ? h4 : g4;
            corner[5 * kFaceBlock + i] = barrier ? h5 : g5;
            corner[6 * kFaceBlock + i] = barrier ? h6 : g6;
            corner[7 * kFaceBlock + i] = barrier ? h7 : g7;
            corner[8 * kFaceBlock + i] = barrier ? h8 : g8;
        }
    }
    return folded;
}

template int param_detail::face_block<true>(const Vertices&, const Faces&, const Eigen::VectorXd&,
                                            const Eigen::Matrix<double, Eigen::Dynamic, 3>&, double,
                                            Eigen::Index, int, double*, double*, double*);
template int param_detail::face_block<false>(const Vertices&, const Faces&, const Eigen::VectorXd&,
                                             const Eigen::Matrix<double, Eigen::Dynamic, 3>&,
                                             double, Eigen::Index, int, double*, double*, double*);

template <bool WithGradient>
double AuthalicEnergy::evaluate(const Vertices& points, Vertices* gradient,
                                double shape_weight) const {
    constexpr double infinity = std::numeric_limits<double>::infinity();
    if (points.rows() != vertices_) {
        throw InvalidArgumentError("AuthalicEnergy: a map of " + std::to_string(points.rows()) +
                                   " points for an object of " + std::to_string(vertices_) +
                                   " vertices");
    }
    const Eigen::Index nf = faces_.rows();
    // The faces go in chunks: each chunk's terms go to their own slots, in parallel, in blocks
    // (face_block); then the chunk's sums run in face order, and its gather to the vertices in
    // face order for each vertex (the threads take ranges of vertices), so the result is the
    // same for any thread count, and the slots take a chunk's memory rather than the mesh's (at
    // 2M faces the gradient's slots for all faces were 144 MB). Each thread scans the chunk's
    // faces for its vertices: twice the index reads on two threads. The gradient's zeros (before
    // the first chunk) and its projection onto the tangent planes (after the last) are made in
    // the same parallel region, by the thread that owns the vertex.
    using param_detail::kFaceBlock;
    constexpr Eigen::Index chunk = 1 << 15;
    static_assert(chunk % kFaceBlock == 0);
    const Eigen::Index slot_blocks = (std::min(nf, chunk) + kFaceBlock - 1) / kFaceBlock;
    Eigen::VectorXd energy(slot_blocks * kFaceBlock), omega(slot_blocks * kFaceBlock);
    Eigen::VectorXd corner(WithGradient ? 9 * slot_blocks * kFaceBlock : 0);
    const auto slot = [&](Eigen::Index r, int component) -> double {
        return corner((r / kFaceBlock) * 9 * kFaceBlock + component * kFaceBlock + r % kFaceBlock);
    };
    double total_energy = 0.0, total_area = 0.0;
    for (Eigen::Index begin = 0; begin < nf; begin += chunk) {
        const Eigen::Index end = std::min(nf, begin + chunk);
        const Eigen::Index blocks = (end - begin + kFaceBlock - 1) / kFaceBlock;
        int folded = 0;
#pragma omp parallel
        {
            const auto threads = static_cast<Eigen::Index>(omp_get_num_threads());
            const auto t = static_cast<Eigen::Index>(omp_get_thread_num());
            const Eigen::Index first = vertices_ * t / threads;
            const Eigen::Index last = vertices_ * (t + 1) / threads;
            if constexpr (WithGradient) {
                if (begin == 0) gradient->middleRows(first, last - first).setZero();
            }
#pragma omp for schedule(static) reduction(+ : folded)
            for (Eigen::Index k = 0; k < blocks; ++k) {
                const Eigen::Index from = begin + k * kFaceBlock;
                const auto n = static_cast<int>(std::min<Eigen::Index>(kFaceBlock, end - from));
                const Eigen::Index at = k * kFaceBlock;
                folded += param_detail::face_block<WithGradient>(
                    points, faces_, area_, cot_, shape_weight, from, n, energy.data() + at,
                    omega.data() + at, WithGradient ? corner.data() + 9 * at : nullptr);
            }
            // The gather to the vertices: each thread takes a range of vertices and adds their
            // corners in face order, as one thread would, so the sums are the same bits for any
            // thread count.
            if constexpr (WithGradient) {
                if (folded == 0) {
                    for (Eigen::Index f = begin; f < end; ++f) {
                        for (int k = 0; k < 3; ++k) {
                            const int v = faces_(f, k);
                            if (v >= first && v < last) {
                                for (int j = 0; j < 3; ++j) {
                                    (*gradient)(v, j) += slot(f - begin, 3 * k + j);
                                }
                            }
                        }
                    }
                    if (end == nf) {
                        for (Eigen::Index i = first; i < last; ++i) {
                            const Eigen::RowVector3d x = points.row(i);
                            gradient->row(i) -= gradient->row(i).dot(x) * x;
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
    // An admitted face's term is finite on a checked object; a NaN would not pass for a value.
    return std::isfinite(total_energy) ? total_energy : infinity;
}

}  // namespace cald
