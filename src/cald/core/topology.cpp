#include "cald/core/topology.h"

#include <algorithm>
#include <array>
#include <numeric>
#include <string>

#include "cald/core/errors.h"

namespace cald {
namespace {

Adjacency build_adjacency(std::size_t rows, const std::vector<std::pair<int, int>>& row_item) {
    Adjacency a;
    a.offsets.assign(rows + 1, 0);
    for (const auto& [row, item] : row_item) ++a.offsets[row + 1];
    std::partial_sum(a.offsets.begin(), a.offsets.end(), a.offsets.begin());
    a.items.resize(row_item.size());
    std::vector<int> fill(a.offsets.begin(), a.offsets.end() - 1);
    for (const auto& [row, item] : row_item) a.items[fill[row]++] = item;
    return a;
}

}  // namespace

Topology::Topology(const TriMesh& mesh) {
    const auto nv = static_cast<int>(mesh.num_vertices());
    const auto nf = static_cast<int>(mesh.num_faces());
    for (int f = 0; f < nf; ++f) {
        for (int k = 0; k < 3; ++k) {
            const int v = mesh.F(f, k);
            if (v < 0 || v >= nv) {
                throw InvalidArgumentError("Topology: face " + std::to_string(f) +
                                           " has vertex index " + std::to_string(v) +
                                           ", outside [0, " + std::to_string(nv) + ")");
            }
        }
    }

    // Half-edges keyed by their undirected endpoints; sorting groups the copies of each edge.
    struct HalfEdge {
        int a, b, face, corner;
    };
    std::vector<HalfEdge> half(static_cast<std::size_t>(nf) * 3);
    for (int f = 0; f < nf; ++f) {
        for (int k = 0; k < 3; ++k) {
            const int u = mesh.F(f, k), w = mesh.F(f, (k + 1) % 3);
            half[3 * f + k] = {std::min(u, w), std::max(u, w), f, k};
        }
    }
    std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
        return std::tie(x.a, x.b, x.face, x.corner) < std::tie(y.a, y.b, y.face, y.corner);
    });

    face_edges_.resize(nf, 3);
    std::vector<std::array<int, 2>> edge_list;
    std::vector<std::pair<int, int>> edge_face_pairs;
    edge_face_pairs.reserve(half.size());
    for (std::size_t i = 0; i < half.size(); ++i) {
        if (i == 0 || half[i].a != half[i - 1].a || half[i].b != half[i - 1].b) {
            edge_list.push_back({half[i].a, half[i].b});
        }
        const int e = static_cast<int>(edge_list.size()) - 1;
        face_edges_(half[i].face, half[i].corner) = e;
        edge_face_pairs.emplace_back(e, half[i].face);
    }
    edges_.resize(static_cast<Eigen::Index>(edge_list.size()), 2);
    for (std::size_t e = 0; e < edge_list.size(); ++e) {
        edges_(static_cast<Eigen::Index>(e), 0) = edge_list[e][0];
        edges_(static_cast<Eigen::Index>(e), 1) = edge_list[e][1];
    }
    edge_faces_ = build_adjacency(edge_list.size(), edge_face_pairs);

    std::vector<std::pair<int, int>> vf;
    vf.reserve(static_cast<std::size_t>(nf) * 3);
    for (int f = 0; f < nf; ++f) {
        for (int k = 0; k < 3; ++k) vf.emplace_back(mesh.F(f, k), f);
    }
    std::sort(vf.begin(), vf.end());
    vf.erase(std::unique(vf.begin(), vf.end()), vf.end());
    vertex_faces_ = build_adjacency(static_cast<std::size_t>(nv), vf);

    std::vector<std::pair<int, int>> vv;
    vv.reserve(edge_list.size() * 2);
    for (const auto& [a, b] : edge_list) {
        if (a == b) continue;  // a face with a repeated index; check_mesh reports it
        vv.emplace_back(a, b);
        vv.emplace_back(b, a);
    }
    std::sort(vv.begin(), vv.end());
    vertex_neighbors_ = build_adjacency(static_cast<std::size_t>(nv), vv);
}

int Topology::find_edge(int a, int b) const {
    if (a > b) std::swap(a, b);
    if (a < 0 || static_cast<std::size_t>(a) >= vertex_neighbors_.rows()) return -1;
    // Edges are sorted by (a, b): binary search the block of rows that start at a.
    int lo = 0, hi = static_cast<int>(edges_.rows());
    while (lo < hi) {
        const int mid = (lo + hi) / 2;
        if (edges_(mid, 0) < a || (edges_(mid, 0) == a && edges_(mid, 1) < b)) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    return (lo < edges_.rows() && edges_(lo, 0) == a && edges_(lo, 1) == b) ? lo : -1;
}

OrderedOneRings ordered_one_rings(const TriMesh& mesh, const Topology& topology) {
    const auto nv = static_cast<std::size_t>(mesh.num_vertices());
    OrderedOneRings rings;
    rings.neighbors.offsets.assign(nv + 1, 0);
    rings.faces.offsets.assign(nv + 1, 0);
    const Adjacency& vf = topology.vertex_faces();
    rings.neighbors.items.reserve(vf.items.size());
    rings.faces.items.reserve(vf.items.size());

    for (std::size_t v = 0; v < nv; ++v) {
        const auto faces = vf[v];
        const auto fail = [&](const std::string& why) {
            throw InvalidMeshError("ordered_one_rings: vertex " + std::to_string(v) + " " + why);
        };
        if (faces.empty()) fail("is used by no face");
        // In each face (v, a, b) counter-clockwise, neighbour a is followed by neighbour b.
        std::vector<std::pair<int, std::pair<int, int>>> step;  // a -> (b, face)
        step.reserve(faces.size());
        for (const int f : faces) {
            int k = 0;
            while (mesh.F(f, k) != static_cast<int>(v)) ++k;
            step.push_back({mesh.F(f, (k + 1) % 3), {mesh.F(f, (k + 2) % 3), f}});
        }
        std::sort(step.begin(), step.end());
        for (std::size_t i = 1; i < step.size(); ++i) {
            if (step[i].first == step[i - 1].first)
                fail("has a neighbour used twice in one direction");
        }
        const auto find = [&](int a) {
            auto it = std::lower_bound(step.begin(), step.end(), a,
                                       [](const auto& s, int key) { return s.first < key; });
            return (it != step.end() && it->first == a) ? it : step.end();
        };
        // Walk from the smallest neighbour so the order does not depend on face order.
        int a = step.front().first;
        const int start = a;
        for (std::size_t count = 0; count < step.size(); ++count) {
            auto it = find(a);
            if (it == step.end()) fail("lies on a boundary (its faces do not close around it)");
            rings.neighbors.items.push_back(a);
            rings.faces.items.push_back(it->second.second);
            a = it->second.first;
            if (a == start && count + 1 != step.size()) {
                fail("is non-manifold (its faces form more than one fan)");
            }
        }
        if (a != start) fail("lies on a boundary (its faces do not close around it)");
        rings.neighbors.offsets[v + 1] = static_cast<int>(rings.neighbors.items.size());
        rings.faces.offsets[v + 1] = static_cast<int>(rings.faces.items.size());
    }
    return rings;
}

}  // namespace cald
