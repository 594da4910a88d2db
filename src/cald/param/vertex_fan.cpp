// Based on: Praun & Hoppe 2003 (placing a vertex inside its ring's kernel; the kernel's centre
// is core/sphere.h's). See vertex_fan.h; the per-face energy is authalic_face.h.

#include "cald/param/vertex_fan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "cald/core/sphere.h"
#include "cald/param/authalic_face.h"

namespace cald::param_detail {

double VertexFan::value(const Eigen::Vector3d& p, Eigen::Vector3d* gradient, double area) const {
    double e = 0.0, omega_sum = 0.0;
    if (gradient != nullptr) gradient->setZero();
    for (const FanFace& f : faces_) {
        const Eigen::Vector3d b = point(f.b), c = point(f.c);
        double omega = 0.0;
        Eigen::Vector3d g;
        const double ef =
            gradient != nullptr
                ? face_energy<true, 1>(p, b, c, f.area, f.cot.data(), mu_, omega, &g)
                : face_energy<false>(p, b, c, f.area, f.cot.data(), mu_, omega, nullptr);
        if (!std::isfinite(ef)) return std::numeric_limits<double>::infinity();
        e += ef;
        omega_sum += omega;
        if (gradient != nullptr) *gradient += g;
    }
    if (std::abs(omega_sum - area) > 0.5 * std::numbers::pi) {
        return std::numeric_limits<double>::infinity();
    }
    if (gradient != nullptr) *gradient -= gradient->dot(p) * p;
    return e;
}

bool VertexFan::positive(const Eigen::Vector3d& p) const {
    for (const FanFace& f : faces_) {
        Eigen::Vector3d x[3];
        x[f.slot] = p;
        x[(f.slot + 1) % 3] = point(f.b);
        x[(f.slot + 2) % 3] = point(f.c);
        if (!(spherical_orientation(x[0], x[1], x[2]) > 0.0)) return false;
    }
    return true;
}

double VertexFan::worst_ratio(const Eigen::Vector3d& p) const {
    double worst = std::numeric_limits<double>::infinity();
    for (const FanFace& f : faces_) {
        worst = std::min(worst, spherical_triangle_area(p, point(f.b), point(f.c)) / f.area);
    }
    return worst;
}

double VertexFan::spherical_area(const Eigen::Vector3d& p) const {
    double area = 0.0;
    for (const FanFace& f : faces_) area += spherical_triangle_area(p, point(f.b), point(f.c));
    return area;
}

Eigen::Vector3d VertexFan::kernel_centre() const {
    std::vector<Eigen::Vector3d> normals;
    normals.reserve(faces_.size());
    for (const FanFace& f : faces_) {
        const Eigen::Vector3d n = point(f.b).cross(point(f.c));
        if (n.norm() > 0.0) normals.push_back(n.normalized());
    }
    return hemispheres_centre(normals);
}

Eigen::Vector3d VertexFan::descend(Eigen::Vector3d p, double area, int steps,
                                   bool keep_worst) const {
    if (faces_.empty() || !positive(p)) return p;
    Eigen::Vector3d g;
    double e = value(p, &g, area);
    if (!std::isfinite(e)) return p;
    double worst = keep_worst ? worst_ratio(p) : 0.0;
    // BFGS in the gnomonic chart of the start, x -> (p0 + E x) / |p0 + E x| with E two unit
    // tangents at p0: two unknowns, a smooth energy, so a few steps reach the fan's minimum
    // where steepest descent zig-zags down its valley (a fixed 10 steps of it, 3.3 trials a
    // step, before). A point within a fan's reach of p0 stays well inside the chart's
    // hemisphere.
    const Eigen::Vector3d p0 = p;
    const Eigen::Vector3d e1 = p0.unitOrthogonal(), e2 = p0.cross(e1);
    // The chart's gradient: the tangent gradient g at q = chart(x), times dq/dx, which is the
    // projection of E onto q's tangent plane over |p0 + E x|.
    const auto lift = [&](const Eigen::Vector2d& x) -> Eigen::Vector3d {
        return p0 + x.x() * e1 + x.y() * e2;  // on the tangent plane; normalised, on the sphere
    };
    const auto chart_gradient = [&](const Eigen::Vector2d& x,
                                    const Eigen::Vector3d& gq) -> Eigen::Vector2d {
        return Eigen::Vector2d(e1.dot(gq), e2.dot(gq)) / lift(x).norm();
    };
    Eigen::Vector2d x = Eigen::Vector2d::Zero();
    Eigen::Vector2d gx = chart_gradient(x, g);
    // The first trial of the first step moves p by half the fan's mean radius (`reach`): a
    // point put in beside a neighbour must be able to leave it in one step. No step is longer.
    double radius = 0.0;
    for (const FanFace& f : faces_) radius += (point(f.b) - p).norm();
    const double reach = 0.5 * radius / static_cast<double>(faces_.size());
    Eigen::Matrix2d h = Eigen::Matrix2d::Identity();  // inverse Hessian, scaled at the first pair
    bool scaled = false;
    double move = 0.0;  // the last accepted move
    for (int step = 0; step < steps; ++step) {
        const double gn = gx.norm();
        if (!(gn > 0.0)) break;
        // Until a pair has scaled the inverse Hessian, steepest descent, each first trial twice
        // the last move, so that a vertex near its best point does not halve its way down from
        // the reach at every step.
        Eigen::Vector2d d = -h * gx;
        if (!scaled || !(d.dot(gx) < 0.0)) {
            d = -((move > 0.0 ? std::min(reach, 2.0 * move) : reach) / gn) * gx;
        }
        const double dn = d.norm();
        if (dn > reach) d *= reach / dn;
        // Plain decrease rather than Armijo's: next to a nearly flat face the barrier's
        // gradient is so large (1e31 was seen) that the linear model asks for more decrease
        // than the energy has, and only a step below the face's height, 60 halvings down,
        // would pass. Folding trials are infinite and halved.
        // With keep_worst, the first trial that lowers the energy but also the worst ratio
        // ends the descent (conservative: a steepest-descent trial from there might not lower
        // it; not tried).
        // Each trial's gradient comes with its energy: most first trials are accepted.
        bool moved = false, lowers_worst = false;
        Eigen::Vector3d gq;
        Eigen::Vector2d s = Eigen::Vector2d::Zero();
        double eq = 0.0;
        for (int halving = 0; halving < 80; ++halving, d *= 0.5) {
            const Eigen::Vector2d xq = x + d;
            const Eigen::Vector3d q = lift(xq).normalized();
            eq = value(q, &gq, area);
            if (!(eq < e) || !positive(q)) continue;
            const double worst_q = keep_worst ? worst_ratio(q) : 0.0;
            if (worst_q < worst) {
                lowers_worst = true;
                break;
            }
            s = d;
            x = xq;
            p = q;
            worst = worst_q;
            moved = true;
            break;
        }
        if (!moved || lowers_worst) break;
        const double fall = e - eq;
        e = eq;
        const Eigen::Vector2d gx_new = chart_gradient(x, gq);
        const Eigen::Vector2d y = gx_new - gx;
        gx = gx_new;
        move = s.norm();
        // Converged: the step moved p by a thousandth of the fan's reach, or the energy by
        // nearly nothing.
        if (move < 1e-3 * reach || fall <= 1e-12 * std::abs(e)) break;
        const double sy = s.dot(y);
        if (sy > 0.0) {
            if (!scaled) {
                h *= sy / y.dot(y);
                scaled = true;
            }
            const double rho = 1.0 / sy;
            const Eigen::Matrix2d v = Eigen::Matrix2d::Identity() - rho * s * y.transpose();
            h = v * h * v.transpose() + rho * s * s.transpose();
        }
    }
    return p;
}

}  // namespace cald::param_detail
