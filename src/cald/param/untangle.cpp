// Based on: Tutte 1963 (barycentric embedding), applied in gnomonic charts of the sphere.

#include "cald/param/untangle.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <vector>

#include "cald/core/sphere.h"

namespace cald {
namespace {

std::vector<char> folded_faces(const TriMesh& mesh, const Vertices& points) {
    const Eigen::VectorXd area = spherical_face_areas(points, mesh.F);
    std::vector<char> bad(static_cast<std::size_t>(mesh.num_faces()));
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) bad[f] = !(area(f) > 0.0);
    return bad;
}

std::size_t count(const std::vector<char>& flags) {
    return static_cast<std::size_t>(std::count(flags.begin(), flags.end(), 1));
}

/// Folded faces among those incident to the marked vertices.
std::size_t folded_near(const GenusZeroMesh& mesh, const Vertices& points,
                        const std::vector<int>& vertices) {
    std::vector<int> faces;
    for (const int v : vertices) {
        for (const int f : mesh.topology().vertex_faces()[v]) faces.push_back(f);
    }
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    std::size_t n = 0;
    for (const int f : faces) {
        n += !(spherical_triangle_area(points.row(mesh.mesh().F(f, 0)).transpose(),
                                       points.row(mesh.mesh().F(f, 1)).transpose(),
                                       points.row(mesh.mesh().F(f, 2)).transpose()) > 0.0);
    }
    return n;
}

/// Tutte re-embedding of `region` (interior vertices) with its neighbours held fixed, in the
/// gnomonic chart centred on the region. Returns false (points untouched) if the region does
/// not fit in a chart.
bool reembed(const GenusZeroMesh& mesh, Vertices& points, const std::vector<int>& region) {
    const Adjacency& nb = mesh.topology().vertex_neighbors();
    std::vector<int> local(static_cast<std::size_t>(points.rows()), -1);
    for (std::size_t i = 0; i < region.size(); ++i) local[region[i]] = static_cast<int>(i);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const int v : region) centre += points.row(v).transpose();
    if (centre.norm() == 0.0) return false;
    centre.normalize();
    const Eigen::Vector3d e1 = centre.unitOrthogonal(), e2 = centre.cross(e1);
    const auto chart = [&](int v, Eigen::Vector2d& xy) {
        const Eigen::Vector3d p = points.row(v).transpose();
        const double h = p.dot(centre);
        if (h < 0.3) return false;  // beyond ~72 degrees the chart stretches too much
        xy = Eigen::Vector2d(p.dot(e1), p.dot(e2)) / h;
        return true;
    };

    const auto n = static_cast<Eigen::Index>(region.size());
    std::vector<Eigen::Triplet<double>> triplets;
    Eigen::MatrixX2d rhs = Eigen::MatrixX2d::Zero(n, 2);
    Eigen::Vector2d xy;
    for (Eigen::Index i = 0; i < n; ++i) {
        const int v = region[static_cast<std::size_t>(i)];
        if (!chart(v, xy)) return false;
        const auto ring = nb[static_cast<std::size_t>(v)];
        triplets.emplace_back(i, i, static_cast<double>(ring.size()));
        for (const int w : ring) {
            if (local[w] >= 0) {
                triplets.emplace_back(i, local[w], -1.0);
            } else {
                if (!chart(w, xy)) return false;
                rhs.row(i) += xy.transpose();
            }
        }
    }
    Eigen::SparseMatrix<double> A(n, n);
    A.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
    if (solver.info() != Eigen::Success) return false;
    const Eigen::MatrixX2d solution = solver.solve(rhs);
    if (!solution.allFinite()) return false;
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector3d p = (solution(i, 0) * e1 + solution(i, 1) * e2 + centre).normalized();
        points.row(region[static_cast<std::size_t>(i)]) = p.transpose();
    }
    return true;
}

}  // namespace

UntangleStats untangle(const GenusZeroMesh& mesh, Vertices& points) {
    const TriMesh& m = mesh.mesh();
    const Adjacency& nb = mesh.topology().vertex_neighbors();
    UntangleStats stats;
    std::vector<char> bad = folded_faces(m, points);
    stats.folded_before = count(bad);
    const auto nv = static_cast<std::size_t>(m.num_vertices());

    for (int round = 0; round < 20 && count(bad) > 0; ++round) {
        bool progress = false;
        // Seeds: vertices of folded faces, grouped into connected clusters.
        std::vector<char> seed(nv, 0);
        for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
            if (bad[f]) {
                for (int k = 0; k < 3; ++k) seed[m.F(f, k)] = 1;
            }
        }
        std::vector<char> done(nv, 0);
        for (std::size_t s = 0; s < nv; ++s) {
            if (!seed[s] || done[s]) continue;
            std::vector<int> cluster = {static_cast<int>(s)};
            done[s] = 1;
            for (std::size_t i = 0; i < cluster.size(); ++i) {
                for (const int w : nb[cluster[i]]) {
                    if (seed[w] && !done[w]) {
                        done[w] = 1;
                        cluster.push_back(w);
                    }
                }
            }
            // Grow the region ring by ring until a re-embedding removes folds.
            std::vector<char> in(nv, 0);
            std::vector<int> region = cluster;
            for (const int v : region) in[v] = 1;
            for (int rings = 1; rings <= 8; ++rings) {
                const std::size_t before_size = region.size();
                for (std::size_t i = 0; i < before_size; ++i) {
                    for (const int w : nb[region[i]]) {
                        if (!in[w]) {
                            in[w] = 1;
                            region.push_back(w);
                        }
                    }
                }
                if (region.size() * 2 > nv) break;
                const std::size_t folded = folded_near(mesh, points, region);
                const Vertices saved = points;
                if (reembed(mesh, points, region) && folded_near(mesh, points, region) < folded) {
                    ++stats.regions;
                    progress = true;
                    break;
                }
                points = saved;
            }
        }
        bad = folded_faces(m, points);
        if (!progress) break;
    }
    stats.folded_after = count(bad);
    return stats;
}

}  // namespace cald
