#include "cald/core/topology.h"

#include <algorithm>
#include <array>
#include <numeric>
#include <string>

#include "cald/core/errors.h"

namespace cald {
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

    // Counting sorts throughout (each key is a vertex index), in linear time: the comparison
    // sorts they replace took a third of check_mesh at 1M vertices. The results are the same:
    // edges in lexicographic order, each edge's half-edges in (face, corner) order.
    const auto nvs = static_cast<std::size_t>(nv);
    const std::size_t nh = static_cast<std::size_t>(nf) * 3;

    // Half-edges bucketed by their smaller endpoint, in (face, corner) order within a bucket.
    std::vector<int> bucket(nvs + 1, 0);
    for (int f = 0; f < nf; ++f) {
        for (int k = 0; k < 3; ++k) ++bucket[std::min(mesh.F(f, k), mesh.F(f, (k + 1) % 3)) + 1];
    }
    std::partial_sum(bucket.begin(), bucket.end(), bucket.begin());
    struct HalfEdge {
        int b, half;  // larger endpoint; 3 face + corner
    };
    std::vector<HalfEdge> half(nh);
    {
        std::vector<int> fill(bucket.begin(), bucket.end() - 1);
        for (int f = 0; f < nf; ++f) {
            for (int k = 0; k < 3; ++k) {
                const int u = mesh.F(f, k), w = mesh.F(f, (k + 1) % 3);
                half[static_cast<std::size_t>(fill[std::min(u, w)]++)] = {std::max(u, w),
                                                                          3 * f + k};
            }
        }
    }
    // Within a bucket (a few half-edges), a stable insertion sort by the larger endpoint.
    for (std::size_t a = 0; a < nvs; ++a) {
        const auto first = half.begin() + bucket[a], last = half.begin() + bucket[a + 1];
        for (auto it = first; it != last; ++it) {
            const HalfEdge h = *it;
            auto hole = it;
            for (; hole != first && (hole - 1)->b > h.b; --hole) *hole = *(hole - 1);
            *hole = h;
        }
    }

    face_edges_.resize(nf, 3);
    std::vector<std::array<int, 2>> edge_list;
    edge_list.reserve(nh / 2 + 1);
    edge_faces_.offsets.clear();
    edge_faces_.items.resize(nh);
    for (std::size_t a = 0; a < nvs; ++a) {
        for (int i = bucket[a]; i < bucket[a + 1]; ++i) {
            const HalfEdge& h = half[static_cast<std::size_t>(i)];
            if (i == bucket[a] || h.b != half[static_cast<std::size_t>(i) - 1].b) {
                edge_faces_.offsets.push_back(i);
                edge_list.push_back({static_cast<int>(a), h.b});
            }
            face_edges_(h.half / 3, h.half % 3) = static_cast<int>(edge_list.size()) - 1;
            edge_faces_.items[static_cast<std::size_t>(i)] = h.half / 3;
        }
    }
    edge_faces_.offsets.push_back(static_cast<int>(nh));
    half = {};
    edges_.resize(static_cast<Eigen::Index>(edge_list.size()), 2);
    for (std::size_t e = 0; e < edge_list.size(); ++e) {
        edges_(static_cast<Eigen::Index>(e), 0) = edge_list[e][0];
        edges_(static_cast<Eigen::Index>(e), 1) = edge_list[e][1];
    }

    // Faces of each vertex, once each (a face with a repeated index counts once), in face order.
    const auto first_time = [&](int f, int k) {
        const int v = mesh.F(f, k);
        return (k < 1 || mesh.F(f, 0) != v) && (k < 2 || mesh.F(f, 1) != v);
    };
    vertex_faces_.offsets.assign(nvs + 1, 0);
    for (int f = 0; f < nf; ++f) {
        for (int k = 0; k < 3; ++k) {
            if (first_time(f, k)) ++vertex_faces_.offsets[mesh.F(f, k) + 1];
        }
    }
    std::partial_sum(vertex_faces_.offsets.begin(), vertex_faces_.offsets.end(),
                     vertex_faces_.offsets.begin());
    vertex_faces_.items.resize(static_cast<std::size_t>(vertex_faces_.offsets.back()));
    {
        std::vector<int> fill(vertex_faces_.offsets.begin(), vertex_faces_.offsets.end() - 1);
        for (int f = 0; f < nf; ++f) {
            for (int k = 0; k < 3; ++k) {
                if (first_time(f, k)) vertex_faces_.items[fill[mesh.F(f, k)]++] = f;
            }
        }
    }

    // Neighbours in increasing order: with the edges in lexicographic order, vertex v first
    // meets the edges (a, v), a < v, in increasing a, then the edges (v, b) in increasing b.
    vertex_neighbors_.offsets.assign(nvs + 1, 0);
    for (const auto& [a, b] : edge_list) {
        if (a == b) continue;  // a face with a repeated index; check_mesh reports it
        ++vertex_neighbors_.offsets[a + 1];
        ++vertex_neighbors_.offsets[b + 1];
    }
    std::partial_sum(vertex_neighbors_.offsets.begin(), vertex_neighbors_.offsets.end(),
                     vertex_neighbors_.offsets.begin());
    vertex_neighbors_.items.resize(static_cast<std::size_t>(vertex_neighbors_.offsets.back()));
    std::vector<int> fill(vertex_neighbors_.offsets.begin(), vertex_neighbors_.offsets.end() - 1);
    for (const auto& [a, b] : edge_list) {
        if (a == b) continue;
        vertex_neighbors_.items[fill[a]++] = b;
        vertex_neighbors_.items[fill[b]++] = a;
    }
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
