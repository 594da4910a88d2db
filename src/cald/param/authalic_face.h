#pragma once
// One face's term of the authalic energy (authalic_energy.h), shared by the energy of the whole
// map and by the placement of single vertices in the coarse-to-fine start (progressive_map.h).
// The whole map's energy runs it over blocks of faces in a structure-of-arrays form of its own
// (face_block, below), operation for operation the same: a change here goes there too
// (AuthalicEnergyTest.EveryFaceKeepsItsOwnBitsWhateverPathItsTermTakes compares the two face by
// face, bit for bit). Both are the same bits only where the compiler fuses no multiply and add
// into one instruction: the project builds with -ffp-contract=off (CMakeLists.txt).

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "cald/core/sphere.h"
#include "cald/core/trimesh.h"

namespace cald::param_detail {

/// det / |n|, with det = a . (b x c) and n the chord triangle's normal, is the distance from the
/// sphere's centre to the chord triangle's plane: the cosine of the angular radius of the face's
/// circumscribed cap. Near zero the three corners are (nearly) on one great circle, two of them
/// (nearly) antipodal: the solid angle is then atan2 of two numbers near zero, decided by
/// rounding, the orientation turns under any move of a corner, and no vertex split can enter the
/// fan round such a face (colin27 label 110 once had one at 5e-13, reached through sliver faces
/// whose MIPS term does not mind a half-great-circle edge). So the energy grows without bound
/// below kBarrierPlaneDistance, and is infinite at kMinChordPlaneDistance, far above rounding.
/// Faces of maps of more than a handful of vertices are far from it: the regular tetrahedron's
/// are at 1/3.
inline constexpr double kMinChordPlaneDistance = 1e-9;
inline constexpr double kBarrierPlaneDistance = 0.05;

/// The derivative of the solid angle of the unit corners (p, q, r) in p, with det = p . (q x r),
/// denom = 1 + p . q + q . r + r . p and scale = 2 / (det^2 + denom^2): tan(omega / 2) =
/// det / denom, d det / d p = q x r and d denom / d p = q + r. The other corners' follow
/// cyclically: (q; r, p) and (r; p, q).
inline Eigen::Vector3d solid_angle_derivative(const Eigen::Vector3d& q, const Eigen::Vector3d& r,
                                              double det, double denom, double scale) {
    return scale * (denom * q.cross(r) - det * (q + r));
}

/// x . y summed as (x0 y0 + x1 y1) + x2 y2, whatever Eigen's reductions do on the target:
/// face_block (authalic_energy.cpp) sums in this order too.
inline double dot3(const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
    return x.x() * y.x() + x.y() * y.y() + x.z() * y.z();
}

/// (A + omega) / 2 log^2(omega / A) + mu A (Q / S - 2) + A max(0, h0 / h - 1)^2, with h = det / |n|
/// and h0 = kBarrierPlaneDistance (above), for the spherical triangle (a, b, c),
/// whose object triangle has area `area` (scaled to total 4 pi) and corner cotangents `cot` at
/// (a, b, c). Returns +infinity, and leaves `omega` 0, if the triangle is not positively
/// oriented with its chord plane at least kMinChordPlaneDistance from the centre. With
/// WithGradient, gradient[0..2] get the derivatives in a, b and c (in R^3, not projected onto the
/// sphere).
/// Corners: 3 for the whole map's energy; 1 for a vertex's fan, whose faces move at their first
/// corner only (the same gradient[0], bit for bit, without the other two).
template <bool WithGradient, int Corners = 3>
inline double face_energy(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c, double area, const double* cot, double mu,
                          double& omega, Eigen::Vector3d* gradient) {
    const Eigen::Vector3d ab = b - a, ac = c - a, bc = c - b;
    const Eigen::Vector3d n = ab.cross(ac);  // chord normal, |n| = 2 S
    const double det = dot3(a, n);           // a . (b x c) without cancellation
    const double norm_n = std::sqrt(dot3(n, n));
    if (!(det > kMinChordPlaneDistance * norm_n)) {
        omega = 0.0;
        return std::numeric_limits<double>::infinity();
    }
    const double denom = 1.0 + dot3(a, b) + dot3(b, c) + dot3(c, a);
    omega = solid_angle(det, denom);
    const double A = area;
    const double log_ratio = std::log(omega / A);
    const double S = 0.5 * norm_n;
    const double Q = 0.5 * (cot[0] * dot3(bc, bc) + cot[1] * dot3(ac, ac) + cot[2] * dot3(ab, ab));
    const double mips = Q / S;
    // The area term weighted by the mean of object and sphere area: weighted by object area
    // alone, a region that the map inflates (little object, much sphere) costs almost nothing,
    // and Ca (eq. 3, sphere-area weights) stays high while Ca_obj is 1.02.
    const double weight = 0.5 * (A + omega);
    double energy = weight * log_ratio * log_ratio + A * mu * (mips - 2.0);
    const double plane = det / norm_n;
    const double excess = plane < kBarrierPlaneDistance ? kBarrierPlaneDistance / plane - 1.0 : 0.0;
    energy += A * excess * excess;
    if constexpr (WithGradient) {
        // d omega = 2 (denom d det - det d denom) / (det^2 + denom^2), with
        // d det / d a = b x c and d denom / d a = b + c (and cyclically).
        const double scale = 2.0 / (det * det + denom * denom);
        const double d_omega = 0.5 * log_ratio * log_ratio + weight * 2.0 * log_ratio / omega;
        static_assert(Corners == 1 || Corners == 3);
        // d S / d p_i = 1/2 nhat x (opposite edge, counter-clockwise);
        // d Q / d a = cot_b (a - c) + cot_c (a - b), and cyclically.
        const Eigen::Vector3d nhat = n / norm_n;
        const double d_mips = mu * A / S;
        const double d_plane =
            excess > 0.0 ? -2.0 * A * excess * kBarrierPlaneDistance / (plane * plane) : 0.0;
        const double inv = 1.0 / norm_n;
        const Eigen::Vector3d ga = solid_angle_derivative(b, c, det, denom, scale);
        const Eigen::Vector3d sa = 0.5 * nhat.cross(bc);
        const Eigen::Vector3d qa = -cot[1] * ac - cot[2] * ab;
        gradient[0] = d_omega * ga + d_mips * (qa - mips * sa);
        // d h = d det / |n| - h d|n| / |n|, with d|n| = 2 dS and d det / d a = b x c (and
        // cyclically).
        if (excess > 0.0) gradient[0] += d_plane * inv * (b.cross(c) - 2.0 * plane * sa);
        if constexpr (Corners == 3) {
            const Eigen::Vector3d gb = solid_angle_derivative(c, a, det, denom, scale);
            const Eigen::Vector3d gc = solid_angle_derivative(a, b, det, denom, scale);
            const Eigen::Vector3d sb = 0.5 * nhat.cross(-ac);
            const Eigen::Vector3d sc = 0.5 * nhat.cross(ab);
            const Eigen::Vector3d qb = cot[2] * ab - cot[0] * bc;
            const Eigen::Vector3d qc = cot[0] * bc + cot[1] * ac;
            gradient[1] = d_omega * gb + d_mips * (qb - mips * sb);
            gradient[2] = d_omega * gc + d_mips * (qc - mips * sc);
            if (excess > 0.0) {
                gradient[1] += d_plane * inv * (c.cross(a) - 2.0 * plane * sb);
                gradient[2] += d_plane * inv * (a.cross(b) - 2.0 * plane * sc);
            }
        }
    }
    return energy;
}

/// The faces of a block in face_energy's form, structure of arrays (authalic_energy.cpp).
inline constexpr int kFaceBlock = 128;

/// face_energy for faces [begin, begin + n) of a map, n <= kFaceBlock, all at once: energy[i]
/// and omega[i] (both 0 for a face face_energy refuses; the return value counts them) and, with
/// WithGradient, corner[(3 k + j) kFaceBlock + i], component j of corner k's gradient (not
/// meaningful where a face is refused). The three arrays must not overlap. Each value is
/// face_energy's, bit for bit. `area` and `cot` are the object's, as in face_energy.
template <bool WithGradient>
int face_block(const Vertices& points, const Faces& faces, const Eigen::VectorXd& area,
               const Eigen::Matrix<double, Eigen::Dynamic, 3>& cot, double mu, Eigen::Index begin,
               int n, double* energy, double* omega, double* corner);

}  // namespace cald::param_detail
