// Based on: Tutte 1963; Floater 2003 (positive weights, convex boundary: an embedding);
// Pinkall & Polthier 1993 (cotangent weights). See tutte_map.h.

#include "cald/param/tutte_map.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/core/sphere.h"
#include "cald/param/authalic_energy.h"
#include "cald/param/cut_tree.h"
#include "cald/param/harmonic.h"
#include "cald/param/untangle.h"

namespace cald {
namespace {

using param_detail::Role;

/// The vertex furthest along the principal axis of the vertex cloud (ties: the lowest index), or
/// against it for a negative direction.
int principal_end(const TriMesh& mesh, double direction = 1.0) {
    const Eigen::RowVector3d centre = mesh.V.colwise().mean();
    const Eigen::MatrixX3d centred = mesh.V.rowwise() - centre;
    const Eigen::Matrix3d covariance = centred.transpose() * centred;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);
    const Eigen::Vector3d axis = eig.eigenvectors().col(2);
    Eigen::Index best = 0;
    (direction * (centred * axis)).maxCoeff(&best);
    return static_cast<int>(best);
}

/// The two disks of a cut tree drawn in the plane: the faces off the tree in `outer`, the tree's
/// star in `inner`, both with the link on the unit circle at the same angles (spaced by edge
/// length). The outer faces run counter-clockwise and the inner ones clockwise, which the
/// inversion z -> 1 / conj(z) between the two charts turns back.
struct PlanarLayout {
    Eigen::MatrixXd outer, inner;
    std::vector<char> in_tree;
    std::vector<int> loop;
};

PlanarLayout draw(const GenusZeroMesh& genus_zero, param_detail::CutTree tree,
                  const Eigen::VectorXd& weights) {
    const TriMesh& mesh = genus_zero.mesh();
    const auto n = mesh.num_vertices();
    PlanarLayout layout;
    layout.in_tree = std::move(tree.in_tree);
    layout.loop = std::move(tree.loop);
    const auto k = layout.loop.size();
    std::vector<double> along(k + 1, 0.0);
    for (std::size_t i = 0; i < k; ++i) {
        along[i + 1] =
            along[i] + (mesh.V.row(layout.loop[i]) - mesh.V.row(layout.loop[(i + 1) % k])).norm();
    }
    std::vector<Role> outer_role(static_cast<std::size_t>(n)),
        inner_role(static_cast<std::size_t>(n));
    for (Eigen::Index v = 0; v < n; ++v) {
        const bool tree_vertex = layout.in_tree[static_cast<std::size_t>(v)] != 0;
        outer_role[static_cast<std::size_t>(v)] = tree_vertex ? Role::dropped : Role::free;
        inner_role[static_cast<std::size_t>(v)] = tree_vertex ? Role::free : Role::dropped;
    }
    Eigen::MatrixXd circle = Eigen::MatrixXd::Zero(n, 2);
    for (std::size_t i = 0; i < k; ++i) {
        const int v = layout.loop[i];
        const double angle = 2.0 * std::numbers::pi * along[i] / along[k];
        circle(v, 0) = std::cos(angle);
        circle(v, 1) = std::sin(angle);
        outer_role[static_cast<std::size_t>(v)] = Role::fixed;
        inner_role[static_cast<std::size_t>(v)] = Role::fixed;
    }
    const Topology& topology = genus_zero.topology();
    const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(n, 2);
    layout.outer = param_detail::solve_harmonic(topology, weights, outer_role, circle, zero);
    layout.inner = param_detail::solve_harmonic(topology, weights, inner_role, circle, zero);
    return layout;
}

/// The outer disk scaled by s > 1 by the inverse stereographic projection (its centre to the
/// north pole, the unit circle to a circle of latitude in the southern hemisphere); the inner
/// disk by the central projection from the plane tangent at the south pole, scaled so that the
/// unit circle lands on the same circle of latitude. The central projection takes straight
/// edges to great-circle arcs, so the inner disk's embedding carries over to the sphere exactly
/// (however thin its triangles: the star of a tree is a strip of them).
void project(const PlanarLayout& layout, double log_scale, Vertices& points) {
    const double s = std::exp(log_scale);
    // The loop's angle from the south pole is alpha, with tan(alpha) = 2 s / (s^2 - 1).
    const double tan_alpha = 2.0 * s / (s * s - 1.0);
    const auto n = static_cast<Eigen::Index>(layout.in_tree.size());
    points.resize(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
        if (layout.in_tree[static_cast<std::size_t>(i)]) {
            points.row(i) = Eigen::RowVector3d(tan_alpha * layout.inner(i, 0),
                                               tan_alpha * layout.inner(i, 1), -1.0)
                                .normalized();
        } else {
            const double x = layout.outer(i, 0) * s, y = layout.outer(i, 1) * s;
            const double r2 = x * x + y * y;
            points.row(i) << 2.0 * x / (1.0 + r2), 2.0 * y / (1.0 + r2), (1.0 - r2) / (1.0 + r2);
        }
    }
}

/// The scale of project() that minimises the area term of the authalic energy, by a coarse
/// scan and a pattern search, among the scales that fold fewest faces; `points` gets its map.
/// `energy` has no shape term: sum_t (a_t + A_t) / 2 log^2(a_t / A_t) weights object and sphere
/// area alike, so that neither a squeezed region nor an inflated one (the star of the tree can
/// take half the sphere cheaply in object-area weights) is favoured. It is infinite for a fold,
/// and also for a map without one that covers the sphere other than once, which is ranked
/// behind every finite one.
double best_scale(const PlanarLayout& layout, const AuthalicEnergy& energy, Vertices& points,
                  std::optional<double> near = std::nullopt) {
    Vertices trial;
    std::pair<std::size_t, double> best_key{std::numeric_limits<std::size_t>::max(), 0.0};
    double best = 1.0;
    const auto consider = [&](double log_s) {
        project(layout, log_s, trial);
        const double e = energy.value(trial);
        std::pair<std::size_t, double> key{0, e};
        if (!std::isfinite(e)) {
            // Folded: rank by the number of folded faces (then by scale, deterministically).
            key = {certify_spherical_map(energy.faces(), trial).folded_faces,
                   std::numeric_limits<double>::infinity()};
        }
        if (key < best_key) {
            best_key = key;
            best = log_s;
            points = trial;
            return true;
        }
        return false;
    };
    if (near) {
        consider(*near);
    } else {
        for (const double log_s : {0.02, 0.05, 0.1}) consider(log_s);
        for (double log_s = 0.25; log_s <= 8.0; log_s += 0.5) consider(log_s);
    }
    for (double step = near ? 0.0625 : 0.25; step > 1e-2;) {
        const double centre = best;
        bool improved = false;
        for (const double sign : {1.0, -1.0}) {
            if (centre + sign * step <= 1e-3) continue;  // the loop must stay south of the equator
            improved = consider(centre + sign * step) || improved;
        }
        if (!improved) step *= 0.5;
    }
    return best;
}

/// Half-cotangent of each face's corners, raised to at least `floor_fraction` of their mean.
Eigen::Matrix<double, Eigen::Dynamic, 3> positive_half_cotangents(const TriMesh& mesh,
                                                                  double floor_fraction) {
    const Eigen::Matrix<double, Eigen::Dynamic, 3> c = 0.5 * corner_cotangents(mesh);
    const double floor = floor_fraction * c.cwiseAbs().mean();
    return c.cwiseMax(floor);
}

/// Edge weights: the sum over the edge's faces of the half-cotangent opposite it times the
/// face's multiplier.
Eigen::VectorXd edge_weights(const Topology& topology,
                             const Eigen::Matrix<double, Eigen::Dynamic, 3>& half_cot,
                             const Eigen::VectorXd& multiplier) {
    Eigen::VectorXd w = Eigen::VectorXd::Zero(topology.num_edges());
    const Faces& fe = topology.face_edges();
    for (Eigen::Index f = 0; f < fe.rows(); ++f) {
        for (int k = 0; k < 3; ++k) w(fe(f, (k + 1) % 3)) += multiplier(f) * half_cot(f, k);
    }
    return w;
}

/// The Moebius map of the sphere that takes the point a of the open ball to its centre:
/// x -> ((1 - |a|^2)(x - a) - |x - a|^2 a) / |x - a|^2 for unit x.
Eigen::RowVector3d moebius(const Eigen::RowVector3d& x, const Eigen::RowVector3d& a) {
    const Eigen::RowVector3d d = x - a;
    const double d2 = d.squaredNorm();
    return (((1.0 - a.squaredNorm()) * d - d2 * a) / d2).normalized();
}

/// Moebius balancing (as for conformal spherical maps, e.g. Choi, Lam & Lui 2015): move the
/// object-area-weighted centroid of the points to the centre of the sphere, which spreads a
/// region that holds much of the object but little of the sphere. A Moebius map keeps angles
/// and circles, not great-circle arcs, so each step is kept only if the map stays certified;
/// otherwise it is halved. Returns the steps taken.
int balance(const TriMesh& mesh, Vertices& points) {
    Eigen::VectorXd weight = lumped_vertex_areas(mesh);
    weight /= weight.sum();
    int steps = 0;
    for (int round = 0; round < 50; ++round) {
        const Eigen::RowVector3d centroid = weight.transpose() * points;
        if (centroid.norm() < 1e-3) break;
        Eigen::RowVector3d a = centroid;
        bool moved = false;
        for (int halving = 0; halving < 8 && !moved; ++halving, a *= 0.5) {
            Vertices trial(points.rows(), 3);
            for (Eigen::Index i = 0; i < points.rows(); ++i)
                trial.row(i) = moebius(points.row(i), a);
            if (certify_spherical_map(mesh.F, trial).bijective()) {
                points = std::move(trial);
                moved = true;
            }
        }
        if (!moved) break;
        ++steps;
    }
    return steps;
}

}  // namespace

TutteMap tutte_sphere_map(const GenusZeroMesh& genus_zero, const TutteMapOptions& options) {
    const TriMesh& mesh = genus_zero.mesh();
    const auto n = mesh.num_vertices();
    if (options.puncture >= n) {
        throw InvalidArgumentError("tutte_sphere_map: puncture vertex " +
                                   std::to_string(options.puncture) + " is not one of the " +
                                   std::to_string(n) + " vertices");
    }
    TutteMap result;
    result.puncture = options.puncture >= 0 ? options.puncture : principal_end(mesh);
    const Eigen::VectorXd weights =
        param_detail::positive_cotangent_weights(mesh, genus_zero.topology(), options.weight_floor);
    const AuthalicEnergy area_energy(mesh, 0.0);

    // Cut along a tree through the extremities, rooted at either end of the principal axis
    // (each tree draws different triangles near its loop, which the projection may fold), with
    // fewer branches next; last, cut around the puncture's star only.
    const int chosen = result.puncture;
    const int other = options.puncture >= 0 ? chosen : principal_end(mesh, -1.0);
    const std::pair<int, int> attempts[] = {{chosen, options.max_branches},
                                            {other, options.max_branches},
                                            {chosen, std::min(options.max_branches, 4)},
                                            {other, std::min(options.max_branches, 4)},
                                            {chosen, 0}};
    // The first certified tree start and the star start compete: the tree keeps protrusions
    // from crowding, but on a folded surface without long limbs (a cortex) the star start is
    // better balanced. The one with the lower area energy is kept.
    std::optional<TutteMap> tree_start;
    const auto finish = [&](TutteMap candidate) {
        candidate.moebius_steps = balance(mesh, candidate.points);
        if (!tree_start) return candidate;
        return area_energy.value(tree_start->points) <= area_energy.value(candidate.points)
                   ? *tree_start
                   : candidate;
    };
    for (const auto& attempt : attempts) {
        // Plain names rather than a structured binding: the lambdas below capture them, which
        // clang 14 (the fuzzing build) does not allow for bindings.
        const int root = attempt.first, branches = attempt.second;
        if (branches == 0 && root != chosen) continue;
        if (branches > 0 && tree_start) continue;
        result.puncture = root;
        param_detail::CutTreeOptions cut;
        cut.root = root;
        cut.max_branches = branches;
        param_detail::CutTree tree = param_detail::cut_tree(genus_zero, cut);
        result.branches = tree.branches;
        PlanarLayout layout = draw(genus_zero, tree, weights);
        double log_scale = best_scale(layout, area_energy, result.points);
        result.projection = "stereographic";
        result.certificate = certify_spherical_map(mesh.F, result.points);
        if (branches > 0 && options.area_rounds > 0) {
            // Area rounds: Tutte embeddings again with each face's weights scaled by a power of
            // its area ratio on the sphere, which lets squeezed regions open up (a weaker
            // region takes more room). Every round is an embedding of both disks, so only the
            // projection can fold; the round with the least area energy is kept.
            const auto half_cot = positive_half_cotangents(mesh, options.weight_floor);
            const Eigen::VectorXd& object_area = area_energy.object_areas();
            Eigen::VectorXd multiplier = Eigen::VectorXd::Ones(mesh.num_faces());
            Vertices best_points = result.points;
            double best_energy = result.certificate.bijective()
                                     ? area_energy.value(result.points)
                                     : std::numeric_limits<double>::infinity();
            for (int round = 0, stale = 0; round < options.area_rounds && stale < 3; ++round) {
                for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
                    const double omega = std::abs(
                        spherical_triangle_area(result.points.row(mesh.F(f, 0)).transpose(),
                                                result.points.row(mesh.F(f, 1)).transpose(),
                                                result.points.row(mesh.F(f, 2)).transpose()));
                    multiplier(f) = std::clamp(
                        multiplier(f) * std::pow(std::max(omega, 1e-300) / object_area(f),
                                                 options.area_exponent),
                        1e-12, 1e12);
                }
                multiplier /= std::exp(multiplier.array().log().mean());
                layout = draw(genus_zero, tree,
                              edge_weights(genus_zero.topology(), half_cot, multiplier));
                log_scale = best_scale(layout, area_energy, result.points, log_scale);
                const double e = certify_spherical_map(mesh.F, result.points).bijective()
                                     ? area_energy.value(result.points)
                                     : std::numeric_limits<double>::infinity();
                if (e < best_energy) {
                    best_energy = e, best_points = result.points, stale = 0;
                } else if (std::isfinite(e)) {
                    ++stale;  // the rounds oscillate once they have done their work
                }
            }
            result.points = std::move(best_points);
            result.certificate = certify_spherical_map(mesh.F, result.points);
        }
        const auto keep = [&] {
            if (branches > 0) {
                tree_start = result;
                tree_start->moebius_steps = balance(mesh, tree_start->points);
            }
        };
        if (result.certificate.bijective()) {
            if (branches == 0) return finish(result);
            keep();
            continue;
        }
        if (result.certificate.degree == 1 && result.certificate.folded_faces <= 64) {
            // A few nearly degenerate triangles of the outer disk, bent over by the projection
            // (it keeps angles, not straight edges): re-embed the regions around them.
            const UntangleStats stats = untangle(genus_zero, result.points);
            result.certificate = certify_spherical_map(mesh.F, result.points);
            result.untangled_faces = stats.folded_before - stats.folded_after;
            if (result.certificate.bijective()) {
                if (branches == 0) return finish(result);
                keep();
                continue;
            }
        }
        (void)log_scale;
        if (branches == 0) {
            // The star of one vertex: the central projection from the plane z = 1 keeps every
            // straight edge straight, so the outer disk's embedding carries over exactly, and
            // the puncture at the south pole closes the sphere.
            result.points.resize(n, 3);
            for (Eigen::Index i = 0; i < n; ++i) {
                result.points.row(i) =
                    Eigen::RowVector3d(layout.outer(i, 0), layout.outer(i, 1), 1.0).normalized();
            }
            result.points.row(result.puncture) << 0.0, 0.0, -1.0;
            result.projection = "central";
            result.certificate = certify_spherical_map(mesh.F, result.points);
            if (result.certificate.bijective()) return finish(result);
        }
        if (branches == 0) break;
    }
    if (tree_start) return *tree_start;
    throw NumericalError(
        "tutte_sphere_map: the embedding lost " + std::to_string(result.certificate.folded_faces) +
        " triangles to rounding (first: face " + std::to_string(result.certificate.first_folded) +
        "); the mesh has parts too long and thin, or triangles too small, for double precision");
}

}  // namespace cald
