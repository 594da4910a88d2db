#include "cald/core/shapes.h"

#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "cald/core/errors.h"

namespace cald {
namespace {

TriMesh from_lists(const std::vector<Eigen::Vector3d>& points,
                   const std::vector<std::array<int, 3>>& triangles) {
    TriMesh m;
    m.V.resize(static_cast<Eigen::Index>(points.size()), 3);
    for (std::size_t i = 0; i < points.size(); ++i) {
        m.V.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
    }
    m.F.resize(static_cast<Eigen::Index>(triangles.size()), 3);
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        for (int k = 0; k < 3; ++k) m.F(static_cast<Eigen::Index>(i), k) = triangles[i][k];
    }
    return m;
}

}  // namespace

TriMesh icosphere(int subdivisions) {
    if (subdivisions < 0 || subdivisions > 10) {
        throw InvalidArgumentError("icosphere: subdivisions must be in [0, 10], got " +
                                   std::to_string(subdivisions));
    }
    const double t = std::numbers::phi;
    std::vector<Eigen::Vector3d> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                      {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                      {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (auto& q : p) q.normalize();
    std::vector<std::array<int, 3>> f = {
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (int s = 0; s < subdivisions; ++s) {
        std::map<std::pair<int, int>, int> midpoint;
        const auto mid = [&](int a, int b) {
            const auto key = std::minmax(a, b);
            auto [it, inserted] = midpoint.try_emplace({key.first, key.second}, 0);
            if (inserted) {
                it->second = static_cast<int>(p.size());
                p.push_back((p[a] + p[b]).normalized());
            }
            return it->second;
        };
        std::vector<std::array<int, 3>> g;
        g.reserve(f.size() * 4);
        for (const auto& [a, b, c] : f) {
            const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
            g.push_back({a, ab, ca});
            g.push_back({b, bc, ab});
            g.push_back({c, ca, bc});
            g.push_back({ab, bc, ca});
        }
        f = std::move(g);
    }
    return from_lists(p, f);
}

TriMesh ellipsoid(const Eigen::Vector3d& radii, int subdivisions) {
    if (!(radii.array() > 0.0).all() || !radii.allFinite()) {
        throw InvalidArgumentError("ellipsoid: radii must be positive and finite");
    }
    TriMesh m = icosphere(subdivisions);
    m.V = m.V * radii.asDiagonal();
    return m;
}

TriMesh cube(int n) {
    if (n < 1 || n > 1000) {
        throw InvalidArgumentError("cube: n must be in [1, 1000], got " + std::to_string(n));
    }
    // Grid points are keyed by integer coordinates so that the sides share their edge vertices.
    std::map<std::array<int, 3>, int> index;
    std::vector<Eigen::Vector3d> p;
    std::vector<std::array<int, 3>> f;
    const auto vertex = [&](const std::array<int, 3>& key) {
        auto [it, inserted] = index.try_emplace(key, static_cast<int>(p.size()));
        if (inserted) {
            p.emplace_back(2.0 * key[0] / n - 1.0, 2.0 * key[1] / n - 1.0, 2.0 * key[2] / n - 1.0);
        }
        return it->second;
    };
    for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
        for (int side = 0; side <= 1; ++side) {
            for (int i = 0; i < n; ++i) {
                for (int j = 0; j < n; ++j) {
                    std::array<int, 4> q{};
                    const std::array<std::array<int, 2>, 4> uv = {
                        {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}}};
                    for (int c = 0; c < 4; ++c) {
                        std::array<int, 3> key{};
                        key[axis] = side * n;
                        key[u] = uv[c][0];
                        key[w] = uv[c][1];
                        q[c] = vertex(key);
                    }
                    // (u, w, axis) is right-handed, so u-then-w is counter-clockwise seen from
                    // +axis.
                    if (side == 1) {
                        f.push_back({q[0], q[1], q[2]});
                        f.push_back({q[0], q[2], q[3]});
                    } else {
                        f.push_back({q[0], q[2], q[1]});
                        f.push_back({q[0], q[3], q[2]});
                    }
                }
            }
        }
    }
    return from_lists(p, f);
}

TriMesh tetrahedron() {
    const double s = 1.0 / std::sqrt(3.0);
    return from_lists({{s, s, s}, {s, -s, -s}, {-s, s, -s}, {-s, -s, s}},
                      {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}});
}

TriMesh torus(double major_radius, double minor_radius, int rings, int segments) {
    if (rings < 3 || segments < 3 || !(minor_radius > 0.0) || !(major_radius > minor_radius)) {
        throw InvalidArgumentError(
            "torus: need rings >= 3, segments >= 3 and 0 < minor_radius < major_radius");
    }
    std::vector<Eigen::Vector3d> p;
    std::vector<std::array<int, 3>> f;
    const double two_pi = 2.0 * std::numbers::pi;
    for (int i = 0; i < rings; ++i) {
        const double u = two_pi * i / rings;
        for (int j = 0; j < segments; ++j) {
            const double v = two_pi * j / segments;
            const double r = major_radius + minor_radius * std::cos(v);
            p.emplace_back(r * std::cos(u), r * std::sin(u), minor_radius * std::sin(v));
        }
    }
    const auto id = [&](int i, int j) { return (i % rings) * segments + (j % segments); };
    for (int i = 0; i < rings; ++i) {
        for (int j = 0; j < segments; ++j) {
            f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    }
    return from_lists(p, f);
}

TriMesh pinched_spheres(int subdivisions) {
    const TriMesh a = icosphere(subdivisions);
    const auto nv = static_cast<int>(a.num_vertices());
    // Vertex 0 of the second sphere is merged with vertex 0 of the first; the second sphere is
    // moved so that the two touch only there.
    const Eigen::RowVector3d touch = a.V.row(0);
    TriMesh m;
    m.V.resize(2 * nv - 1, 3);
    m.V.topRows(nv) = a.V;
    for (int v = 1; v < nv; ++v) m.V.row(nv + v - 1) = -a.V.row(v) + 2.0 * touch;
    m.F.resize(2 * a.num_faces(), 3);
    m.F.topRows(a.num_faces()) = a.F;
    for (Eigen::Index f = 0; f < a.num_faces(); ++f) {
        // A point reflection reverses orientation: reverse each face so the copy faces outward.
        for (int k = 0; k < 3; ++k) {
            const int v = a.F(f, 2 - k);
            m.F(a.num_faces() + f, k) = v == 0 ? 0 : nv + v - 1;
        }
    }
    return m;
}

TriMesh open_sphere(int subdivisions) {
    TriMesh m = icosphere(subdivisions);
    m.F = m.F.bottomRows(m.num_faces() - 1).eval();
    return m;
}

}  // namespace cald
