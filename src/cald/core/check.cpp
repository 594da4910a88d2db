#include "cald/core/check.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

#include "cald/core/disjoint_sets.h"
#include "cald/core/geometry.h"
#include "cald/core/topology.h"

namespace cald {
namespace {

std::string plural(std::size_t n, const std::string& one, const std::string& many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string format_examples(const std::string& element, const std::vector<std::vector<int>>& first,
                            std::size_t count) {
    std::ostringstream out;
    out << (first.size() == 1 ? "first: " : "first " + std::to_string(first.size()) + ": ");
    for (std::size_t i = 0; i < first.size(); ++i) {
        if (i) out << ", ";
        out << element << ' ';
        if (first[i].size() == 1) {
            out << first[i][0];
        } else {
            out << '(';
            for (std::size_t k = 0; k < first[i].size(); ++k) out << (k ? ", " : "") << first[i][k];
            out << ')';
        }
    }
    if (count > first.size()) out << ", ...";
    return out.str();
}

class ProblemList {
  public:
    ProblemList(std::vector<MeshProblem>& out, std::size_t max_examples)
        : out_(out), max_(max_examples) {}

    /// Adds a problem when count > 0; `what` says what is wrong, `advice` what to do.
    void add(const std::string& check, std::size_t count, const std::string& element,
             std::vector<std::vector<int>> first, const std::string& what,
             const std::string& advice) {
        if (count == 0) return;
        if (first.size() > max_) first.resize(max_);
        MeshProblem p;
        p.check = check;
        p.count = count;
        p.element = element;
        p.message = what +
                    (first.empty() ? "" : " (" + format_examples(element, first, count) + ")") +
                    ". " + advice;
        p.first = std::move(first);
        out_.push_back(std::move(p));
    }

  private:
    std::vector<MeshProblem>& out_;
    std::size_t max_;
};

}  // namespace

namespace {

MeshReport check_on(const TriMesh& mesh, const Topology& topo, const CheckOptions& options) {
    MeshReport r;
    const auto nv = static_cast<std::size_t>(mesh.num_vertices());
    const auto nf = static_cast<std::size_t>(mesh.num_faces());
    r.vertices = nv;
    r.faces = nf;
    const std::size_t max_examples = std::max<std::size_t>(options.max_examples, 1);
    ProblemList problems(r.problems, max_examples);
    const auto keep = [&](std::vector<std::vector<int>>& list, std::vector<int> item) {
        if (list.size() < max_examples) list.push_back(std::move(item));
    };

    r.edges = static_cast<std::size_t>(topo.num_edges());

    if (nf == 0) {
        problems.add("faces", 1, "component", {{0}}, "the mesh has no faces",
                     "Check that the file holds a surface and not only points.");
    }

    // Coordinates.
    std::vector<std::vector<int>> non_finite;
    for (std::size_t v = 0; v < nv; ++v) {
        if (!mesh.V.row(static_cast<Eigen::Index>(v)).allFinite()) {
            ++r.non_finite_vertices;
            keep(non_finite, {static_cast<int>(v)});
        }
    }
    problems.add("non_finite_vertices", r.non_finite_vertices, "vertex", non_finite,
                 plural(r.non_finite_vertices, "vertex has", "vertices have") +
                     " a NaN or infinite coordinate",
                 "Fix or remove these vertices in the tool that wrote the file.");

    // Vertices used by no face.
    std::vector<std::vector<int>> unreferenced;
    for (std::size_t v = 0; v < nv; ++v) {
        if (topo.vertex_faces().size(v) == 0) {
            ++r.unreferenced_vertices;
            keep(unreferenced, {static_cast<int>(v)});
        }
    }
    problems.add("unreferenced_vertices", r.unreferenced_vertices, "vertex", unreferenced,
                 plural(r.unreferenced_vertices, "vertex is", "vertices are") + " used by no face",
                 "Remove the isolated vertices (they cannot be placed on the sphere) and renumber "
                 "the faces.");

    // Faces: repeated indices, zero area, duplicates.
    std::vector<std::vector<int>> degenerate;
    std::size_t repeated_index_faces = 0;
    for (std::size_t f = 0; f < nf; ++f) {
        const auto fi = static_cast<Eigen::Index>(f);
        const int a = mesh.F(fi, 0), b = mesh.F(fi, 1), c = mesh.F(fi, 2);
        bool bad = a == b || b == c || c == a;
        repeated_index_faces += bad;
        if (!bad) {
            const Eigen::Vector3d pa = mesh.V.row(a), pb = mesh.V.row(b), pc = mesh.V.row(c);
            const double twice_area = (pb - pa).cross(pc - pa).norm();
            const double longest = std::max(
                {(pb - pa).squaredNorm(), (pc - pb).squaredNorm(), (pa - pc).squaredNorm()});
            // A NaN coordinate is reported above; here it would compare false and pass.
            bad = std::isfinite(twice_area) && twice_area <= options.degenerate_tolerance * longest;
        }
        if (bad) {
            ++r.degenerate_faces;
            keep(degenerate, {static_cast<int>(f)});
        }
    }
    {
        std::vector<std::pair<std::array<int, 3>, int>> keyed(nf);
        for (std::size_t f = 0; f < nf; ++f) {
            const auto fi = static_cast<Eigen::Index>(f);
            std::array<int, 3> key = {mesh.F(fi, 0), mesh.F(fi, 1), mesh.F(fi, 2)};
            std::sort(key.begin(), key.end());
            keyed[f] = {key, static_cast<int>(f)};
        }
        std::sort(keyed.begin(), keyed.end());
        std::vector<std::vector<int>> duplicates;
        for (std::size_t i = 1; i < keyed.size(); ++i) {
            if (keyed[i].first == keyed[i - 1].first) {
                ++r.duplicate_faces;
                keep(duplicates, {keyed[i].second});
            }
        }
        std::sort(duplicates.begin(), duplicates.end());
        problems.add("duplicate_faces", r.duplicate_faces, "face", duplicates,
                     plural(r.duplicate_faces, "face repeats", "faces repeat") +
                         " the three vertices of an earlier face",
                     "Remove the repeated faces.");
    }
    problems.add("degenerate_faces", r.degenerate_faces, "face", degenerate,
                 plural(r.degenerate_faces, "face has", "faces have") +
                     " zero area (a repeated vertex or three collinear points)",
                 "Collapse or remove these faces (for example by merging the short edges) before "
                 "mapping.");

    // Edges: boundary and non-manifold.
    const Adjacency& ef = topo.edge_faces();
    std::vector<std::vector<int>> boundary, non_manifold;
    DisjointSets loops(nv);
    std::vector<char> on_boundary(nv, 0);
    for (Eigen::Index e = 0; e < topo.num_edges(); ++e) {
        const int a = topo.edges()(e, 0), b = topo.edges()(e, 1);
        const std::size_t used = ef.size(static_cast<std::size_t>(e));
        if (used == 1) {
            ++r.boundary_edges;
            keep(boundary, {a, b});
            loops.unite(a, b);
            on_boundary[a] = on_boundary[b] = 1;
        } else if (used > 2) {
            ++r.non_manifold_edges;
            keep(non_manifold, {a, b});
        }
    }
    for (std::size_t v = 0; v < nv; ++v) {
        if (on_boundary[v] && loops.find(v) == v) ++r.boundary_loops;
    }

    // Vertices whose incident faces split into several fans (joined across edges at the vertex).
    std::vector<std::vector<int>> pinched;
    {
        const Adjacency& vf = topo.vertex_faces();
        for (std::size_t v = 0; v < nv; ++v) {
            const auto faces = vf[v];
            if (faces.size() < 2) continue;
            DisjointSets fans(faces.size());
            std::vector<std::pair<int, std::size_t>> other;  // (other vertex of an edge at v, fan)
            other.reserve(2 * faces.size());
            for (std::size_t i = 0; i < faces.size(); ++i) {
                for (int k = 0; k < 3; ++k) {
                    const int w = mesh.F(faces[i], k);
                    if (w != static_cast<int>(v)) other.emplace_back(w, i);
                }
            }
            std::sort(other.begin(), other.end());
            for (std::size_t i = 1; i < other.size(); ++i) {
                if (other[i].first == other[i - 1].first)
                    fans.unite(other[i].second, other[i - 1].second);
            }
            std::size_t count = 0;
            for (std::size_t i = 0; i < faces.size(); ++i) count += fans.find(i) == i;
            if (count > 1) {
                ++r.non_manifold_vertices;
                keep(pinched, {static_cast<int>(v)});
            }
        }
    }
    problems.add(
        "non_manifold_edges", r.non_manifold_edges, "edge", non_manifold,
        plural(r.non_manifold_edges, "edge is", "edges are") + " shared by three or more faces",
        "Separate the sheets that meet at these edges or remove the extra faces.");
    problems.add("non_manifold_vertices", r.non_manifold_vertices, "vertex", pinched,
                 plural(r.non_manifold_vertices, "vertex is", "vertices are") +
                     " pinched (the faces around each form more than one fan)",
                 "Split each pinched vertex into one vertex per fan, or repair the surface.");
    problems.add("boundary_edges", r.boundary_edges, "edge", boundary,
                 "the surface is open: " + plural(r.boundary_edges, "edge is", "edges are") +
                     " used by one face only, in " + plural(r.boundary_loops, "loop", "loops"),
                 "Close the holes (hole filling) so that the surface encloses a volume.");

    // Components through shared vertices.
    DisjointSets parts(nv);
    for (std::size_t f = 0; f < nf; ++f) {
        const auto fi = static_cast<Eigen::Index>(f);
        parts.unite(mesh.F(fi, 0), mesh.F(fi, 1));
        parts.unite(mesh.F(fi, 0), mesh.F(fi, 2));
    }
    std::vector<int> component_of(nv, -1);
    std::vector<std::size_t> comp_faces, comp_vertices, comp_edges, comp_loops;
    std::vector<double> comp_volume;
    for (std::size_t v = 0; v < nv; ++v) {
        if (topo.vertex_faces().size(v) == 0) continue;
        const std::size_t root = parts.find(v);
        if (component_of[root] < 0) {
            component_of[root] = static_cast<int>(comp_faces.size());
            comp_faces.push_back(0);
            comp_vertices.push_back(0);
            comp_edges.push_back(0);
            comp_loops.push_back(0);
            comp_volume.push_back(0.0);
        }
        component_of[v] = component_of[root];
        ++comp_vertices[component_of[v]];
        if (on_boundary[v] && loops.find(v) == v) ++comp_loops[component_of[v]];
    }
    r.components = comp_faces.size();
    for (std::size_t f = 0; f < nf; ++f) {
        const auto fi = static_cast<Eigen::Index>(f);
        const int c = component_of[mesh.F(fi, 0)];
        ++comp_faces[c];
        const Eigen::Vector3d pa = mesh.V.row(mesh.F(fi, 0)), pb = mesh.V.row(mesh.F(fi, 1)),
                              pc = mesh.V.row(mesh.F(fi, 2));
        comp_volume[c] += pa.dot(pb.cross(pc)) / 6.0;
    }
    for (Eigen::Index e = 0; e < topo.num_edges(); ++e)
        ++comp_edges[component_of[topo.edges()(e, 0)]];
    if (r.components > 1) {
        // Name the pieces by size, and one face in each piece other than the largest.
        std::vector<std::size_t> order(r.components);
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
            return comp_faces[x] > comp_faces[y];
        });
        std::vector<int> a_face(r.components, -1);
        for (std::size_t f = 0; f < nf; ++f) {
            int& slot = a_face[component_of[mesh.F(static_cast<Eigen::Index>(f), 0)]];
            if (slot < 0) slot = static_cast<int>(f);
        }
        std::string sizes;
        std::vector<std::vector<int>> faces_of_smaller;
        for (std::size_t i = 0; i < order.size(); ++i) {
            if (i < 8) sizes += (i ? ", " : "") + std::to_string(comp_faces[order[i]]);
            if (i > 0) faces_of_smaller.push_back({a_face[order[i]]});
        }
        if (order.size() > 8) sizes += ", ...";
        problems.add("components", r.components, "face", faces_of_smaller,
                     "the mesh has " + std::to_string(r.components) + " separate pieces (" + sizes +
                         " faces); a sphere map needs exactly one. A face in each smaller piece",
                     "Keep the largest component, or map each piece on its own.");
    }

    // Orientation: across each manifold edge the two faces must run in opposite directions.
    std::vector<std::vector<int>> inconsistent;
    for (Eigen::Index e = 0; e < topo.num_edges(); ++e) {
        const auto faces = ef[static_cast<std::size_t>(e)];
        if (faces.size() != 2) continue;
        const int a = topo.edges()(e, 0), b = topo.edges()(e, 1);
        const auto runs_a_to_b = [&](int f) {
            for (int k = 0; k < 3; ++k) {
                if (mesh.F(f, k) == a && mesh.F(f, (k + 1) % 3) == b) return true;
            }
            return false;
        };
        if (runs_a_to_b(faces[0]) == runs_a_to_b(faces[1])) {
            ++r.inconsistently_oriented_edges;
            keep(inconsistent, {a, b});
        }
    }
    r.consistently_oriented = r.inconsistently_oriented_edges == 0;
    problems.add("inconsistently_oriented_edges", r.inconsistently_oriented_edges, "edge",
                 inconsistent,
                 "the faces are not consistently oriented: across " +
                     plural(r.inconsistently_oriented_edges, "edge", "edges") +
                     " both faces run the same way",
                 "Reorient the faces consistently (all counter-clockwise seen from outside).");

    // Euler characteristic and genus (meaningful for manifold meshes only).
    const std::size_t referenced = nv - r.unreferenced_vertices;
    r.euler_characteristic =
        static_cast<long>(referenced) - static_cast<long>(r.edges) + static_cast<long>(nf);
    // Zero-area faces do not change the topology; repeated indices and extra sheets do.
    const bool manifold = r.non_manifold_edges == 0 && r.non_manifold_vertices == 0 &&
                          repeated_index_faces == 0 && r.duplicate_faces == 0;
    if (manifold) {
        int total = 0;
        std::vector<std::pair<std::size_t, int>> sized;
        for (std::size_t c = 0; c < r.components; ++c) {
            const long chi = static_cast<long>(comp_vertices[c]) -
                             static_cast<long>(comp_edges[c]) + static_cast<long>(comp_faces[c]);
            const int g = static_cast<int>((2 - chi - static_cast<long>(comp_loops[c])) / 2);
            sized.emplace_back(comp_faces[c], g);
            total += g;
        }
        std::stable_sort(sized.begin(), sized.end(),
                         [](const auto& x, const auto& y) { return x.first > y.first; });
        for (const auto& [size, g] : sized) r.component_genus.push_back(g);
        r.genus = total;
        if (total != 0) {
            problems.add("genus", static_cast<std::size_t>(total), "component", {},
                         "the surface has genus " + std::to_string(total) + " (" +
                             plural(static_cast<std::size_t>(total), "handle", "handles") +
                             "); only genus-zero surfaces map one-to-one onto the sphere",
                         "Cut or fill the handles (topology correction) before mapping.");
        }
    }

    // Sign of the enclosed volume, for a closed, consistently oriented surface.
    r.signed_volume = signed_volume(mesh);
    if (r.boundary_edges == 0 && r.consistently_oriented && manifold &&
        std::isfinite(r.signed_volume)) {
        const double scale = bounding_box_diagonal(mesh);
        if (std::abs(r.signed_volume) > 1e-12 * scale * scale * scale) {
            r.orientation = r.signed_volume > 0.0 ? "outward" : "inward";
        }
    }
    if (r.orientation == "inward") {
        r.notes.push_back(
            "the faces point inward (negative volume); cald reverses them before "
            "mapping and writes results with the faces as given");
    }

    // Coincident vertices: legal (they stay distinct on the sphere) but worth knowing.
    {
        std::vector<int> order(nv);
        std::iota(order.begin(), order.end(), 0);
        const auto less = [&](int x, int y) {
            for (int k = 0; k < 3; ++k) {
                if (mesh.V(x, k) != mesh.V(y, k)) return mesh.V(x, k) < mesh.V(y, k);
            }
            return x < y;
        };
        if (r.non_finite_vertices == 0) {
            std::sort(order.begin(), order.end(), less);
            for (std::size_t i = 1; i < nv; ++i) {
                if (mesh.V.row(order[i]) == mesh.V.row(order[i - 1])) ++r.coincident_vertices;
            }
        }
        if (r.coincident_vertices > 0) {
            r.notes.push_back(plural(r.coincident_vertices, "vertex lies", "vertices lie") +
                              " exactly on an earlier vertex (kept distinct)");
        }
    }

    // Most fundamental first: what makes the surface not a closed sphere-like sheet, then the
    // hygiene problems that are usually quick to fix.
    static const std::array<const char*, 12> rank = {"faces",
                                                     "non_finite_vertices",
                                                     "non_manifold_edges",
                                                     "non_manifold_vertices",
                                                     "boundary_edges",
                                                     "components",
                                                     "inconsistently_oriented_edges",
                                                     "genus",
                                                     "degenerate_faces",
                                                     "duplicate_faces",
                                                     "unreferenced_vertices",
                                                     ""};
    const auto rank_of = [&](const MeshProblem& p) {
        return std::find_if(rank.begin(), rank.end(), [&](const char* n) { return p.check == n; }) -
               rank.begin();
    };
    std::stable_sort(
        r.problems.begin(), r.problems.end(),
        [&](const MeshProblem& x, const MeshProblem& y) { return rank_of(x) < rank_of(y); });
    r.can_map_to_sphere = r.problems.empty();
    return r;
}

}  // namespace

MeshReport check_mesh(const TriMesh& mesh, const CheckOptions& options) {
    return check_on(mesh, Topology(mesh), options);  // Topology throws on an out-of-range index
}

CheckedMesh check_mesh_with_topology(const TriMesh& mesh, const CheckOptions& options) {
    Topology topology(mesh);
    MeshReport report = check_on(mesh, topology, options);
    return {std::move(report), std::move(topology)};
}

std::string describe_problems(const MeshReport& report) {
    if (report.problems.empty()) return "the mesh can be mapped to the sphere";
    std::string text = "the mesh cannot be mapped to the sphere:";
    for (const MeshProblem& p : report.problems) text += "\n  " + p.check + ": " + p.message;
    return text;
}

}  // namespace cald
