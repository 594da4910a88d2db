// Based on: Shen & Makedon 2006, Algorithm 2 and eq. 6.

#include "cald/param/local_smoothing.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

#include "cald/core/geometry.h"
#include "cald/core/sphere.h"
#include "cald/param/metrics.h"

namespace cald {

LocalSmoother::LocalSmoother(const GenusZeroMesh& mesh) : mesh_(mesh) {
    const TriMesh& m = mesh.mesh();
    const Eigen::VectorXd area = face_areas(m);
    const double scale = 4.0 * std::numbers::pi / area.sum();
    object_area_ = area * scale;
    const double length = std::sqrt(scale);
    inverse_frame_.resize(static_cast<std::size_t>(m.num_faces()));
    for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
        const Eigen::Vector3d p0 = m.V.row(m.F(f, 0)).transpose() * length;
        const Eigen::Vector3d p1 = m.V.row(m.F(f, 1)).transpose() * length;
        const Eigen::Vector3d p2 = m.V.row(m.F(f, 2)).transpose() * length;
        inverse_frame_[static_cast<std::size_t>(f)] = planar_frame(p0, p1, p2).inverse();
    }
}

namespace {

/// A point x of the ring's kernel on the sphere: triangle (x, q_k, q_k+1) is positively oriented
/// exactly when x . (q_k x q_k+1) > 0, so the kernel is an intersection of hemispheres, and the
/// perceptron rule (add the normal of the most violated hemisphere) finds a point of it when it
/// is not empty. Starts from the sum of the normals, which lies inside for a convex ring.
bool ring_kernel_point(const Vertices& sphere, std::span<const int> ring, Eigen::Vector3d& out) {
    constexpr int max_steps = 200;
    const std::size_t n = ring.size();
    if (n < 3 || n > 64) return false;
    std::array<Eigen::Vector3d, 64> normal;
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < n; ++k) {
        const Eigen::Vector3d a = sphere.row(ring[k]).transpose();
        const Eigen::Vector3d b = sphere.row(ring[(k + 1) % n]).transpose();
        const Eigen::Vector3d c = a.cross(b);
        const double length = c.norm();
        if (!(length > 0.0)) return false;
        normal[k] = c / length;
        x += normal[k];
    }
    for (int step = 0; step < max_steps; ++step) {
        std::size_t worst = 0;
        double least = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < n; ++k) {
            const double d = x.dot(normal[k]);
            if (d < least) {
                least = d;
                worst = k;
            }
        }
        const double length = x.norm();
        if (length > 0.0 && least > 1e-9 * length) {
            out = x / length;
            return out.allFinite();
        }
        x += normal[worst];
    }
    return false;
}

}  // namespace

void LocalSmoother::gather(const Vertices& sphere, int v, Scratch& scratch) const {
    const TriMesh& m = mesh_.mesh();
    const auto faces = mesh_.one_rings().faces[static_cast<std::size_t>(v)];
    scratch.corners.resize(3 * faces.size());
    scratch.slot.resize(faces.size());
    scratch.area.resize(faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i) {
        for (int k = 0; k < 3; ++k) {
            const int u = m.F(faces[i], k);
            if (u == v) scratch.slot[i] = k;
            scratch.corners[3 * i + static_cast<std::size_t>(k)] = sphere.row(u).transpose();
        }
    }
}

LocalSmoother::Candidate LocalSmoother::evaluate(int v, const Eigen::Vector3d& position,
                                                 double bound, Scratch& scratch) const {
    // The stretch of triangle f needs only the Gram matrix of its sphere edges:
    // with J = T S^-1 (T, S the 2-D frames of target and source), J^T J = S^-T (E^T E) S^-1,
    // E the 3x2 matrix of target edges, so no target frame (no normalisation) is built, and the
    // largest of G^2 and 1/g^2 is compared squared, with one square root per one-ring.
    //
    // Folds are counted first: a folded candidate's worst stretch is infinite whatever its other
    // triangles do, so its stretch is not computed. The stretch loop stops once the running
    // maximum reaches `bound` (the caller's best so far, squared): the candidate cannot win.
    const auto faces = mesh_.one_rings().faces[static_cast<std::size_t>(v)];
    const std::size_t n = faces.size();
    Candidate c{0, 0.0, 0.0, 0.0};
    for (std::size_t i = 0; i < n; ++i) {
        Eigen::Vector3d* q = &scratch.corners[3 * i];
        q[scratch.slot[i]] = position;
        scratch.area[i] = spherical_triangle_area(q[0], q[1], q[2]);
        c.area_sum += scratch.area[i];
        if (!(scratch.area[i] > 0.0)) ++c.folded;
    }
    if (c.folded > 0) {
        c.worst_squared = c.worst_stretch = std::numeric_limits<double>::infinity();
        return c;
    }
    double worst_squared = 0.0;
    for (std::size_t i = 0; i < n && worst_squared < bound; ++i) {
        const Eigen::Vector3d* q = &scratch.corners[3 * i];
        const double spherical = scratch.area[i];
        const Eigen::Vector3d e1 = q[1] - q[0], e2 = q[2] - q[0];
        const double g11 = e1.squaredNorm(), g12 = e1.dot(e2), g22 = e2.squaredNorm();
        const double gram_det = g11 * g22 - g12 * g12;  // (2 chord area)^2
        if (!(gram_det > 0.0)) {
            worst_squared = std::numeric_limits<double>::infinity();
            continue;
        }
        // Rescale the chord triangle to the spherical triangle's area.
        const double scale = spherical / (0.5 * std::sqrt(gram_det));
        const Eigen::Matrix2d& s = inverse_frame_[static_cast<std::size_t>(faces[i])];
        Eigen::Matrix2d gram;
        gram << g11, g12, g12, g22;
        const Eigen::Matrix2d mtm = s.transpose() * gram * s * scale;
        const double trace = mtm(0, 0) + mtm(1, 1);
        const double det = mtm(0, 0) * mtm(1, 1) - mtm(0, 1) * mtm(1, 0);
        const double big = 0.5 * trace + std::sqrt(std::max(0.25 * trace * trace - det, 0.0));
        const double small = big > 0.0 ? det / big : 0.0;
        worst_squared =
            std::max({worst_squared, big,
                      small > 0.0 ? 1.0 / small : std::numeric_limits<double>::infinity()});
    }
    c.worst_squared = worst_squared;
    c.worst_stretch = std::sqrt(worst_squared);
    return c;
}

bool LocalSmoother::relocate(Vertices& sphere, int v, LocalSmoothingStats& stats, Scratch& scratch,
                             bool* refused_out) const {
    const auto ring = mesh_.one_rings().neighbors[static_cast<std::size_t>(v)];
    const auto faces = mesh_.one_rings().faces[static_cast<std::size_t>(v)];
    const std::size_t n = ring.size();
    const Eigen::Vector3d p = sphere.row(v).transpose();
    // Tangent frame at p with e1 x e2 = p: counter-clockwise on the sphere stays so in 2-D.
    const Eigen::Vector3d e1 = p.unitOrthogonal();
    const Eigen::Vector3d e2 = p.cross(e1);

    // Eq. 6 for triangle (c, q_k, q_k+1): 2A = (x2 - x1)(y - y1) - (x - x1)(y2 - y1), linear in
    // the centre c = (x, y). The ring polygon's area does not depend on c, so each triangle's
    // ideal area is its object share of that total.
    double object_total = 0.0;
    for (const int f : faces) object_total += object_area_(f);
    Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
    Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
    double polygon_area = 0.0;
    std::vector<Eigen::Vector2d>& q = scratch.projected;
    q.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const Eigen::Vector3d u = sphere.row(ring[k]).transpose();
        q[k] = Eigen::Vector2d(u.dot(e1), u.dot(e2));
    }
    for (std::size_t k = 0; k < n; ++k) {
        const Eigen::Vector2d& a = q[k];
        const Eigen::Vector2d& b = q[(k + 1) % n];
        polygon_area += 0.5 * (a.x() * b.y() - a.y() * b.x());
    }
    for (std::size_t k = 0; k < n; ++k) {
        const Eigen::Vector2d& a = q[k];
        const Eigen::Vector2d& b = q[(k + 1) % n];
        // 2A = g . c + h with g = (-(b.y - a.y), b.x - a.x), h = a.x (b.y - a.y) - a.y (b.x - a.x).
        const Eigen::Vector2d g(-(b.y() - a.y()), b.x() - a.x());
        const double h = a.x() * (b.y() - a.y()) - a.y() * (b.x() - a.x());
        const double ideal = 2.0 * object_area_(faces[k]) / object_total * polygon_area;
        normal += g * g.transpose();
        rhs += g * (ideal - h);
    }
    const double det = normal.determinant();
    if (!(std::abs(det) > 1e-30) || !std::isfinite(det)) return false;
    const Eigen::Vector2d centre = normal.inverse() * rhs;
    const Eigen::Vector3d target = p + centre.x() * e1 + centre.y() * e2;

    // Algorithm 2, lines 13-18, with the fold guard. A candidate needs its stretch only while
    // the best so far is unfolded (a candidate with fewer folds wins whatever its stretch).
    constexpr double unbounded = std::numeric_limits<double>::infinity();
    gather(sphere, v, scratch);
    const Candidate current = evaluate(v, p, unbounded, scratch);
    Candidate best = current;
    Eigen::Vector3d best_position = p;
    bool refused = false;
    for (const double w : {0.0, 1.0 / 3.0, 2.0 / 3.0}) {
        const Eigen::Vector3d u = (w * p + (1.0 - w) * target).normalized();
        if (!u.allFinite()) continue;
        const Candidate c =
            evaluate(v, u, best.folded == 0 ? best.worst_squared : unbounded, scratch);
        if (c.folded > current.folded) {
            refused = true;
            continue;
        }
        if (c.folded < best.folded ||
            (c.folded == best.folded && c.worst_stretch < best.worst_stretch)) {
            best = c;
            best_position = u;
        }
    }
    if (best.folded > 0) {
        // Still folded: try the spherical centroid of the ring, the classic untangling move,
        // which lies inside the ring whenever the ring is convex on the sphere.
        Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
        for (const int u : ring) centroid += sphere.row(u).transpose();
        if (centroid.norm() > 0.0) {
            centroid.normalize();
            const Candidate c = evaluate(v, centroid, unbounded, scratch);
            if (c.folded < best.folded ||
                (c.folded == best.folded && c.worst_stretch < best.worst_stretch)) {
                best = c;
                best_position = centroid;
            }
        }
    }
    if (best.folded > 0) {
        // Still folded (a ring too twisted or too large for its centroid, e.g. on a coarse
        // mesh): look for a point of the ring's kernel, where every incident triangle is
        // positively oriented.
        // A kernel point can lie on the far side of a ring that wraps round: its triangles are
        // then all positive but cover the sphere again. The move is kept only if it leaves the
        // map's total area no further from 4 pi (it must not change the covering's degree).
        Eigen::Vector3d inside;
        if (ring_kernel_point(sphere, ring, inside)) {
            const Candidate c = evaluate(v, inside, unbounded, scratch);
            if (!scratch.total_known) {
                scratch.total_area = spherical_face_areas(sphere, mesh_.mesh().F).sum();
                scratch.total_known = true;
            }
            constexpr double full = 4.0 * std::numbers::pi;
            const double after = scratch.total_area - current.area_sum + c.area_sum;
            if (c.folded < best.folded &&
                std::abs(after - full) <= std::abs(scratch.total_area - full) + 1e-9) {
                best = c;
                best_position = inside;
                ++stats.kernel_moves;
            }
        }
    }
    if (refused) ++stats.guard_rejections;
    if (refused_out) *refused_out = refused;
    if (best_position == p) return false;
    if (scratch.total_known) scratch.total_area += best.area_sum - current.area_sum;
    sphere.row(v) = best_position.transpose();
    return true;
}

LocalSmoothingStats LocalSmoother::sweep(Vertices& sphere) const {
    LocalSmoothingStats stats;
    Scratch scratch;
    for (Eigen::Index v = 0; v < sphere.rows(); ++v) {
        stats.moved += relocate(sphere, static_cast<int>(v), stats, scratch);
    }
    return stats;
}

LocalSmoothingStats LocalSmoother::sweep(Vertices& sphere, Memory& memory) const {
    const auto nv = static_cast<std::size_t>(sphere.rows());
    if (memory.stale_.size() != nv) {
        memory.stale_.assign(nv, 1);
        memory.refused_.assign(nv, 0);
    }
    LocalSmoothingStats stats;
    Scratch scratch;
    for (std::size_t v = 0; v < nv; ++v) {
        if (!memory.stale_[v]) {
            stats.guard_rejections += memory.refused_[v];
            continue;
        }
        bool refused = false;
        const bool moved = relocate(sphere, static_cast<int>(v), stats, scratch, &refused);
        memory.refused_[v] = refused;
        memory.stale_[v] = moved;
        if (moved) {
            ++stats.moved;
            for (const int u : mesh_.one_rings().neighbors[v]) memory.stale_[u] = 1;
        }
    }
    return stats;
}

LocalSmoothingStats LocalSmoother::sweep(Vertices& sphere, const std::vector<int>& vertices) const {
    LocalSmoothingStats stats;
    Scratch scratch;
    for (const int v : vertices) stats.moved += relocate(sphere, v, stats, scratch);
    return stats;
}

}  // namespace cald
