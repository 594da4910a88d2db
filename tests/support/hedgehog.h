#pragma once
// A closed genus-zero mesh that defeats the Tutte start (tutte_map.h): a sphere with long thin
// spikes. A Tutte embedding squeezes a tube that its cut does not open exponentially in the
// tube's length over its girth, so the far end of a spike some seven girths long is drawn below
// double precision and its triangles fold. With six such spikes no attempt of tutte_sphere_map
// is certified, and it throws NumericalError.

#include <Eigen/Core>
#include <array>
#include <map>
#include <set>
#include <vector>

#include "cald/core/shapes.h"
#include "cald/core/trimesh.h"

namespace cald::test {

/// The icosphere of 162 vertices with `spikes` of its vertices (greedily, in index order, whose
/// stars share no vertex) pulled out into tubes: each vertex's link, shrunk to 0.3 of its size,
/// repeated `segments` times 0.1 apart along the vertex's direction, the vertex itself the tip.
inline TriMesh hedgehog(int spikes = 6, int segments = 40) {
    const TriMesh base = icosphere(2);
    const Eigen::Index nv = base.num_vertices(), nf = base.num_faces();
    std::vector<std::vector<Eigen::Index>> star(static_cast<std::size_t>(nv));
    for (Eigen::Index f = 0; f < nf; ++f) {
        for (int k = 0; k < 3; ++k) star[static_cast<std::size_t>(base.F(f, k))].push_back(f);
    }
    std::vector<int> sites;
    std::set<int> used;
    for (int v = 0; v < nv && static_cast<int>(sites.size()) < spikes; ++v) {
        std::set<int> touched;
        for (const Eigen::Index f : star[static_cast<std::size_t>(v)]) {
            for (int k = 0; k < 3; ++k) touched.insert(base.F(f, k));
        }
        bool free = true;
        for (const int u : touched) free = free && used.count(u) == 0;
        if (!free) continue;
        sites.push_back(v);
        used.insert(touched.begin(), touched.end());
    }

    std::vector<Eigen::RowVector3d> points;
    for (Eigen::Index v = 0; v < nv; ++v) points.emplace_back(base.V.row(v));
    std::vector<std::array<int, 3>> faces;
    std::vector<char> removed(static_cast<std::size_t>(nf), 0);
    for (const int v : sites) {
        // The link of v counter-clockwise: each face (v, p, q) of its star steps from p to q.
        std::map<int, int> next;
        for (const Eigen::Index f : star[static_cast<std::size_t>(v)]) {
            int k = 0;
            while (base.F(f, k) != v) ++k;
            next[base.F(f, (k + 1) % 3)] = base.F(f, (k + 2) % 3);
            removed[static_cast<std::size_t>(f)] = 1;
        }
        std::vector<std::vector<int>> rings(1);
        rings[0].push_back(next.begin()->first);
        while (next[rings[0].back()] != rings[0].front()) rings[0].push_back(next[rings[0].back()]);
        const Eigen::RowVector3d centre = points[static_cast<std::size_t>(v)];
        for (int i = 1; i <= segments; ++i) {
            rings.emplace_back();
            for (const int p : rings[0]) {
                rings.back().push_back(static_cast<int>(points.size()));
                points.push_back(centre + 0.3 * (points[static_cast<std::size_t>(p)] - centre) +
                                 0.1 * i * centre);
            }
        }
        points[static_cast<std::size_t>(v)] = centre * (1.0 + 0.1 * (segments + 1));
        const auto k = rings[0].size();
        for (std::size_t i = 0; i + 1 < rings.size(); ++i) {
            for (std::size_t j = 0; j < k; ++j) {
                const int p = rings[i][j], q = rings[i][(j + 1) % k];
                const int p1 = rings[i + 1][j], q1 = rings[i + 1][(j + 1) % k];
                faces.push_back({p, q, q1});
                faces.push_back({p, q1, p1});
            }
        }
        for (std::size_t j = 0; j < k; ++j) {
            faces.push_back({rings.back()[j], rings.back()[(j + 1) % k], v});
        }
    }
    for (Eigen::Index f = 0; f < nf; ++f) {
        if (!removed[static_cast<std::size_t>(f)]) {
            faces.push_back({base.F(f, 0), base.F(f, 1), base.F(f, 2)});
        }
    }
    TriMesh m;
    m.V.resize(static_cast<Eigen::Index>(points.size()), 3);
    for (std::size_t i = 0; i < points.size(); ++i)
        m.V.row(static_cast<Eigen::Index>(i)) = points[i];
    m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
    for (std::size_t f = 0; f < faces.size(); ++f) {
        for (int k = 0; k < 3; ++k) {
            m.F(static_cast<Eigen::Index>(f), k) = faces[f][static_cast<std::size_t>(k)];
        }
    }
    return m;
}

}  // namespace cald::test
