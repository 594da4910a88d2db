// Based on: farthest-point sampling in geodesic distance (Eldar et al. 1997, as used for cut
// graphs by Erickson & Har-Peled 2002 and Sheffer 2002). See cut_tree.h.

#include "cald/param/cut_tree.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace cald::param_detail {
namespace {

/// Dijkstra from every vertex with in_tree set; returns distances and predecessors.
void distances_from_tree(const TriMesh& mesh, const Adjacency& neighbors,
                         const std::vector<char>& in_tree, std::vector<double>& dist,
                         std::vector<int>& pred) {
    const auto n = static_cast<std::size_t>(mesh.num_vertices());
    dist.assign(n, std::numeric_limits<double>::infinity());
    pred.assign(n, -1);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (std::size_t v = 0; v < n; ++v) {
        if (in_tree[v]) {
            dist[v] = 0.0;
            queue.emplace(0.0, static_cast<int>(v));
        }
    }
    while (!queue.empty()) {
        const auto [d, v] = queue.top();
        queue.pop();
        if (d > dist[static_cast<std::size_t>(v)]) continue;
        for (const int w : neighbors[static_cast<std::size_t>(v)]) {
            const double nd = d + (mesh.V.row(v) - mesh.V.row(w)).norm();
            if (nd < dist[static_cast<std::size_t>(w)]) {
                dist[static_cast<std::size_t>(w)] = nd;
                pred[static_cast<std::size_t>(w)] = v;
                queue.emplace(nd, w);
            }
        }
    }
}

/// The ordered boundary of the faces that touch no tree vertex, if those faces form a disk
/// that every off-tree vertex belongs to; empty otherwise.
std::vector<int> complement_loop(const GenusZeroMesh& mesh, const std::vector<char>& in_tree) {
    const TriMesh& m = mesh.mesh();
    const Topology& topology = mesh.topology();
    const auto nf = static_cast<std::size_t>(m.num_faces());
    std::vector<char> outside(nf, 0);
    std::size_t faces = 0;
    for (std::size_t f = 0; f < nf; ++f) {
        const auto fi = static_cast<Eigen::Index>(f);
        outside[f] = !in_tree[static_cast<std::size_t>(m.F(fi, 0))] &&
                     !in_tree[static_cast<std::size_t>(m.F(fi, 1))] &&
                     !in_tree[static_cast<std::size_t>(m.F(fi, 2))];
        faces += outside[f];
    }
    if (faces == 0) return {};
    // next[a] = b for each boundary edge a -> b as its outside face runs it.
    const auto n = static_cast<std::size_t>(m.num_vertices());
    std::vector<int> next(n, -1);
    std::size_t boundary_edges = 0, edges = 0;
    const auto& edge_faces = topology.edge_faces();
    for (Eigen::Index e = 0; e < topology.num_edges(); ++e) {
        int count = 0, face = -1;
        for (const int f : edge_faces[static_cast<std::size_t>(e)]) {
            if (outside[static_cast<std::size_t>(f)]) ++count, face = f;
        }
        if (count == 0) continue;
        ++edges;
        if (count == 2) continue;
        ++boundary_edges;
        const int a = topology.edges()(e, 0), b = topology.edges()(e, 1);
        // Orient a -> b as the face runs it.
        int from = a, to = b;
        for (int k = 0; k < 3; ++k) {
            if (m.F(face, k) == b && m.F(face, (k + 1) % 3) == a) from = b, to = a;
        }
        if (next[static_cast<std::size_t>(from)] != -1) return {};  // pinched: two loops meet
        next[static_cast<std::size_t>(from)] = to;
    }
    std::size_t vertices = 0;
    for (std::size_t v = 0; v < n; ++v) {
        if (in_tree[v]) continue;
        bool used = false;
        for (const int f : topology.vertex_faces()[v])
            used = used || outside[static_cast<std::size_t>(f)];
        if (!used) return {};  // an off-tree vertex with no outside face
        ++vertices;
    }
    // A disk: Euler characteristic 1 and one boundary loop through every boundary edge.
    if (static_cast<long>(vertices) - static_cast<long>(edges) + static_cast<long>(faces) != 1)
        return {};
    int start = -1;
    for (std::size_t v = 0; v < n && start < 0; ++v) {
        if (next[v] != -1) start = static_cast<int>(v);
    }
    std::vector<int> loop;
    for (int v = start; loop.size() <= boundary_edges;) {
        loop.push_back(v);
        v = next[static_cast<std::size_t>(v)];
        if (v == -1) return {};
        if (v == start) break;
    }
    if (loop.size() != boundary_edges || loop.size() < 3) return {};
    return loop;
}

/// Takes into the tree every off-tree vertex whose outside faces do not form exactly one fan
/// (none: the vertex would be left out of both disks; two or more: it would pinch the outer
/// disk), until none is left; then returns the loop as complement_loop does.
std::vector<int> close_tree(const GenusZeroMesh& mesh, std::vector<char>& in_tree) {
    const TriMesh& m = mesh.mesh();
    const Adjacency& ring_faces = mesh.one_rings().faces;
    const auto n = static_cast<std::size_t>(m.num_vertices());
    const auto touches_tree = [&](int f) {
        return in_tree[static_cast<std::size_t>(m.F(f, 0))] ||
               in_tree[static_cast<std::size_t>(m.F(f, 1))] ||
               in_tree[static_cast<std::size_t>(m.F(f, 2))];
    };
    for (int round = 0; round < 1000; ++round) {
        std::vector<std::size_t> add;
        for (std::size_t v = 0; v < n; ++v) {
            if (in_tree[v]) continue;
            const auto faces = ring_faces[v];
            int fans = 0;
            for (std::size_t i = 0; i < faces.size(); ++i) {
                const bool out = !touches_tree(faces[i]);
                const bool previous_out =
                    !touches_tree(faces[(i + faces.size() - 1) % faces.size()]);
                if (out && !previous_out) ++fans;
            }
            const bool all_out = std::none_of(faces.begin(), faces.end(), touches_tree);
            if (!all_out && fans != 1) add.push_back(v);
        }
        if (add.empty()) break;
        for (const std::size_t v : add) in_tree[v] = 1;
    }
    return complement_loop(mesh, in_tree);
}

}  // namespace

CutTree cut_tree(const GenusZeroMesh& mesh, const CutTreeOptions& options) {
    const TriMesh& m = mesh.mesh();
    const auto n = static_cast<std::size_t>(m.num_vertices());
    const Adjacency& neighbors = mesh.topology().vertex_neighbors();
    CutTree tree;
    tree.in_tree.assign(n, 0);
    tree.in_tree[static_cast<std::size_t>(options.root)] = 1;
    tree.loop = complement_loop(mesh, tree.in_tree);
    std::vector<double> dist;
    std::vector<int> pred;
    double first_reach = -1.0;
    std::vector<char> refused(n, 0);  // tips whose branch would pinch the disk
    for (int attempt = 0;
         attempt < 4 * options.max_branches && tree.branches < options.max_branches; ++attempt) {
        distances_from_tree(m, neighbors, tree.in_tree, dist, pred);
        std::size_t far = 0;
        for (std::size_t v = 0; v < n; ++v) {
            if (!refused[v] && dist[v] > dist[far]) far = v;
        }
        if (first_reach < 0.0) first_reach = dist[far];
        if (refused[far] || !(dist[far] > options.reach * first_reach)) break;
        std::vector<char> grown = tree.in_tree;
        for (int v = static_cast<int>(far); v != -1 && !grown[static_cast<std::size_t>(v)];
             v = pred[static_cast<std::size_t>(v)]) {
            grown[static_cast<std::size_t>(v)] = 1;
        }
        std::vector<int> loop = close_tree(mesh, grown);
        if (loop.empty()) {
            // This branch would pinch the disk: leave its tip (and its neighbours) out.
            refused[far] = 1;
            for (const int w : neighbors[far]) refused[static_cast<std::size_t>(w)] = 1;
            continue;
        }
        tree.in_tree = std::move(grown);
        tree.loop = std::move(loop);
        ++tree.branches;
    }
    // Ears: faces off the tree with all three corners on the loop. The loop goes on a circle of
    // latitude south of the equator, where a great-circle arc bulges towards the pole: an
    // ear's middle corner would fall on the wrong side of its outer edge. Taking a corner into
    // the tree turns the ear into a face of the star, which is drawn exactly.
    // One pass over the faces, and again while a pass takes an ear away; the loop flags are
    // renewed after each change (the loop moves only where the tree grew).
    std::vector<char> on_loop(n, 0);
    const auto mark_loop = [&] {
        std::fill(on_loop.begin(), on_loop.end(), 0);
        for (const int v : tree.loop) on_loop[static_cast<std::size_t>(v)] = 1;
    };
    mark_loop();
    for (bool changed = true; changed;) {
        changed = false;
        for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
            const auto a = static_cast<std::size_t>(m.F(f, 0));
            const auto b = static_cast<std::size_t>(m.F(f, 1));
            const auto c = static_cast<std::size_t>(m.F(f, 2));
            if (!(on_loop[a] && on_loop[b] && on_loop[c])) continue;
            if (tree.in_tree[a] || tree.in_tree[b] || tree.in_tree[c]) continue;
            for (const std::size_t v : {a, b, c}) {
                std::vector<char> grown = tree.in_tree;
                grown[v] = 1;
                std::vector<int> loop = close_tree(mesh, grown);
                if (loop.empty()) continue;
                tree.in_tree = std::move(grown);
                tree.loop = std::move(loop);
                mark_loop();
                changed = true;
                break;
            }
        }
    }
    return tree;
}

}  // namespace cald::param_detail
