// Based on: Shen & Makedon 2006, Algorithm 1; Brechbuehler, Gerig & Kuebler 1995, Section 3
// (latitude and longitude from Laplace equations, the date line and its 2 pi offsets). The
// mechanics the paper leaves to its references are written out in ../shared/notes.

#include "cald/param/initial_map.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>

#include "cald/core/errors.h"
#include "cald/core/sphere.h"
#include "cald/param/harmonic.h"
#include "cald/param/metrics.h"

namespace cald {
namespace {

using param_detail::Role;
constexpr double pi = std::numbers::pi;

/// Step 1: the two vertices whose projections on the first principal axis lie furthest apart.
std::pair<int, int> choose_poles(const TriMesh& mesh) {
    const Eigen::RowVector3d mean = mesh.V.colwise().mean();
    const Eigen::MatrixX3d centred = mesh.V.rowwise() - mean;
    const Eigen::Matrix3d covariance = centred.transpose() * centred;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);
    const Eigen::Vector3d axis = eig.eigenvectors().col(2);  // largest eigenvalue
    const Eigen::VectorXd t = centred * axis;
    Eigen::Index lo = 0, hi = 0;
    t.minCoeff(&lo);
    t.maxCoeff(&hi);
    return {static_cast<int>(lo), static_cast<int>(hi)};
}

/// A path of vertices from north to south along which theta rises: steepest ascent of theta
/// per unit edge length, ties broken by index. Theta is harmonic with its extrema at the poles,
/// so a neighbour with larger theta exists at every other vertex up to rounding; should rounding
/// leave none, the path continues along a breadth-first route to the south pole.
std::vector<int> date_line(const Topology& topology, const TriMesh& mesh,
                           const Eigen::VectorXd& theta, int north, int south) {
    const auto nv = static_cast<std::size_t>(mesh.num_vertices());
    std::vector<char> on_path(nv, 0);
    std::vector<int> path = {north};
    on_path[north] = 1;
    int v = north;
    while (v != south) {
        int best = -1;
        double best_slope = 0.0;
        for (const int w : topology.vertex_neighbors()[v]) {
            if (on_path[w] || theta(w) <= theta(v)) continue;
            const double slope = (theta(w) - theta(v)) / (mesh.V.row(w) - mesh.V.row(v)).norm();
            if (best < 0 || slope > best_slope) {
                best = w;
                best_slope = slope;
            }
        }
        if (best < 0) {
            // Breadth-first from here to the south pole through vertices not yet on the path.
            std::vector<int> parent(nv, -1);
            std::queue<int> queue;
            queue.push(v);
            parent[v] = v;
            while (!queue.empty() && parent[south] < 0) {
                const int u = queue.front();
                queue.pop();
                for (const int w : topology.vertex_neighbors()[u]) {
                    if (parent[w] >= 0 || on_path[w]) continue;
                    parent[w] = u;
                    queue.push(w);
                }
            }
            if (parent[south] < 0) {
                throw NumericalError("initial_map: no date line from vertex " + std::to_string(v) +
                                     " to the south pole " + std::to_string(south));
            }
            std::vector<int> tail;
            for (int u = south; u != v; u = parent[u]) tail.push_back(u);
            std::reverse(tail.begin(), tail.end());
            path.insert(path.end(), tail.begin(), tail.end());
            return path;
        }
        path.push_back(best);
        on_path[best] = 1;
        v = best;
    }
    return path;
}

/// Step 2: colatitude and longitude from the Laplace systems.
Vertices latitude_longitude_map(const GenusZeroMesh& g, const Eigen::VectorXd& weights, int north,
                                int south, std::size_t& date_line_length) {
    const TriMesh& mesh = g.mesh();
    const Topology& topo = g.topology();
    const auto nv = static_cast<std::size_t>(mesh.num_vertices());

    std::vector<Role> role(nv, Role::free);
    Eigen::VectorXd value = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(nv));
    role[north] = role[south] = Role::fixed;
    value(south) = pi;
    const Eigen::VectorXd theta = param_detail::solve_harmonic(
        topo, weights, role, value, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(nv)));

    const std::vector<int> line = date_line(topo, mesh, theta, north, south);
    date_line_length = line.size();

    // Longitude: poles dropped, date line fixed at 0, and every west neighbour of a date-line
    // vertex sees it at 2 pi instead (the jump across the cut), which moves 2 pi w_ij to the
    // right-hand side. West is the side swept counter-clockwise (seen from outside) from the
    // previous date-line vertex to the next one; longitude then rises eastward, as it must for
    // (theta, phi) to keep the mesh's outward orientation.
    std::fill(role.begin(), role.end(), Role::free);
    role[north] = role[south] = Role::dropped;
    value.setZero();
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(nv));
    for (std::size_t k = 1; k + 1 < line.size(); ++k) role[line[k]] = Role::fixed;
    for (std::size_t k = 1; k + 1 < line.size(); ++k) {
        const int d = line[k];
        const auto ring = g.one_rings().neighbors[d];
        const auto at = [&](int u) {
            return static_cast<std::size_t>(std::find(ring.begin(), ring.end(), u) - ring.begin());
        };
        const std::size_t from = at(line[k - 1]), to = at(line[k + 1]);
        for (std::size_t i = (from + 1) % ring.size(); i != to; i = (i + 1) % ring.size()) {
            const int w = ring[i];
            if (role[w] != Role::free) continue;
            rhs(w) += 2.0 * pi * weights(topo.find_edge(w, d));
        }
    }
    const Eigen::VectorXd phi = param_detail::solve_harmonic(topo, weights, role, value, rhs);

    Vertices points(static_cast<Eigen::Index>(nv), 3);
    for (std::size_t v = 0; v < nv; ++v) {
        const auto i = static_cast<Eigen::Index>(v);
        points.row(i) = from_spherical(theta(i), phi(i)).transpose();
    }
    return points;
}

/// Steps 3 and 4: in the frame turned by `rotation`, keep each colatitude and re-solve the
/// longitudes harmonically, holding fixed the vertices of the edges where the longitude of the
/// turned map jumps by more than pi (the cut), then turn back.
Vertices recompute_longitude(const GenusZeroMesh& g, const Eigen::VectorXd& weights,
                             const Vertices& points, const Eigen::Matrix3d& rotation) {
    const Topology& topo = g.topology();
    const Eigen::Index nv = points.rows();
    const Vertices turned = points * rotation.transpose();
    Eigen::VectorXd theta(nv), phi(nv);
    for (Eigen::Index v = 0; v < nv; ++v) {
        const Eigen::Vector2d s = to_spherical(turned.row(v).transpose());
        theta(v) = s(0);
        phi(v) = s(1);
    }
    std::vector<Role> role(static_cast<std::size_t>(nv), Role::free);
    const auto& edges = topo.edges();
    bool any_fixed = false;
    for (Eigen::Index e = 0; e < edges.rows(); ++e) {
        const int a = edges(e, 0), b = edges(e, 1);
        if (std::abs(phi(a) - phi(b)) > pi) {
            role[a] = role[b] = Role::fixed;
            any_fixed = true;
        }
    }
    // A map so coarse that no edge crosses the turned date line has nothing to hold the
    // longitudes: this variant is then the map itself.
    if (!any_fixed) return points;
    const Eigen::VectorXd new_phi =
        param_detail::solve_harmonic(topo, weights, role, phi, Eigen::VectorXd::Zero(nv));
    Vertices out(nv, 3);
    for (Eigen::Index v = 0; v < nv; ++v) {
        out.row(v) = from_spherical(theta(v), new_phi(v)).transpose();
    }
    return out * rotation;  // rows times R undo the turn (R orthogonal)
}

}  // namespace

InitialMap initial_map(const GenusZeroMesh& mesh, const InitialMapOptions& options) {
    const Eigen::VectorXd weights =
        param_detail::inverse_length_weights(mesh.mesh(), mesh.topology());
    InitialMap result;
    std::tie(result.north_pole, result.south_pole) = choose_poles(mesh.mesh());

    std::array<Vertices, 3> maps;
    maps[0] = latitude_longitude_map(mesh, weights, result.north_pole, result.south_pole,
                                     result.date_line_vertices);
    const auto measure = [&](int k) {
        const DistortionMetrics m =
            distortion_metrics(mesh.mesh(), maps[k], {.angle_distortion = false});
        result.area_distortion[k] = m.area_distortion;
        result.length_distortion[k] = m.length_distortion;
    };
    measure(0);
    int count = 1;
    if (options.rotations) {
        const Eigen::Matrix3d about_x(Eigen::AngleAxisd(pi / 2, Eigen::Vector3d::UnitX()));
        const Eigen::Matrix3d about_y(Eigen::AngleAxisd(pi / 2, Eigen::Vector3d::UnitY()));
        // A variant whose system cannot be solved (a coarse map whose turned cut leaves a free
        // part without a fixed vertex) is left out of the choice.
        maps[1] = maps[0];
        maps[2] = maps[0];
        count = 1;
        try {
            maps[1] = recompute_longitude(mesh, weights, maps[0], about_x);
            count = 2;
            maps[2] = recompute_longitude(mesh, weights, maps[1], about_y);
            count = 3;
        } catch (const NumericalError&) {
        }
        for (int k = 1; k < count; ++k) {
            measure(k);
        }
    }
    result.chosen = 0;
    const std::array<double, 3>& score =
        options.choice == InitialChoice::length ? result.length_distortion : result.area_distortion;
    for (int k = 1; k < count && options.choice != InitialChoice::first; ++k) {
        if (score[k] < score[result.chosen]) result.chosen = k;
    }
    result.points = maps[result.chosen];
    result.variants = std::move(maps);
    return result;
}

const char* to_string(InitialChoice choice) {
    switch (choice) {
        case InitialChoice::area:
            return "area";
        case InitialChoice::length:
            return "length";
        case InitialChoice::first:
            return "first";
    }
    return "unknown";
}

}  // namespace cald
