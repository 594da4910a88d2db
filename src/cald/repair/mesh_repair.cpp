// Mesh repair for surface inputs. Based on CGAL 5.5 Polygon Mesh Processing (Loriot,
// Rouxel-Labbé, Tournois, Yaz): orient_polygon_soup (splits non-manifold edges and pinched
// vertices by duplicating points, then orients each manifold piece consistently),
// remove_degenerate_faces (collapses and flips; Botsch et al., "Polygon Mesh Processing", 2010,
// ch. 6), connected_components, and triangulate_refine_and_fair_hole (hole filling of Liepa,
// "Filling holes in meshes", SGP 2003: minimum-weight triangulation, refinement, then fairing).
// Welding, face clean-up, outward orientation and the bookkeeping of input numbers are ours.

#include "cald/repair/mesh_repair.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include <Eigen/Geometry>

#include "cald/core/errors.h"

// CGAL's fairing solves a sparse system with Eigen, which cald already depends on.
#ifndef CGAL_EIGEN3_ENABLED
#define CGAL_EIGEN3_ENABLED
#endif
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wextra"
#if !defined(__clang__)  // a GCC-only warning group
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/Euler_operations.h>
#pragma GCC diagnostic pop

namespace cald {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using VertexIndex = Mesh::Vertex_index;
using FaceIndex = Mesh::Face_index;
using HalfedgeIndex = Mesh::Halfedge_index;
using Triangle = std::array<std::size_t, 3>;

/// Faces over points, with the input vertex of each point and the input face of each face.
struct Soup {
    std::vector<Point> points;
    std::vector<int> point_origin;
    std::vector<Triangle> faces;
    std::vector<int> face_origin;
};

/// "{}" in `pattern` replaced by the arguments in turn (the library does not link fmt).
template <class... Args>
std::string format(std::string_view pattern, const Args&... args) {
    std::ostringstream out;
    const auto one = [&](const auto& arg) {
        const std::size_t at = pattern.find("{}");
        if (at == std::string_view::npos) return;
        out << pattern.substr(0, at) << arg;
        pattern.remove_prefix(at + 2);
    };
    (one(args), ...);
    out << pattern;
    return out.str();
}

std::string plural(std::size_t n, const char* one, const char* many) {
    return format("{} {}", n, n == 1 ? one : many);
}

bool zero_area(const Point& a, const Point& b, const Point& c, double tolerance) {
    // check_mesh's test, so that what it calls degenerate is what is repaired.
    const Eigen::Vector3d pa(a.x(), a.y(), a.z()), pb(b.x(), b.y(), b.z()), pc(c.x(), c.y(), c.z());
    const double twice_area = (pb - pa).cross(pc - pa).norm();
    const double longest =
        std::max({(pb - pa).squaredNorm(), (pc - pb).squaredNorm(), (pa - pc).squaredNorm()});
    return twice_area <= tolerance * longest;
}

/// Same vertices in the same cyclic order (true), the reverse order (false).
bool same_cycle(const std::array<int, 3>& a, const std::array<int, 3>& b) {
    for (int r = 0; r < 3; ++r) {
        if (a[0] == b[r] && a[1] == b[(r + 1) % 3] && a[2] == b[(r + 2) % 3]) return true;
    }
    return false;
}

std::array<int, 3> sorted(std::array<int, 3> a) {
    std::sort(a.begin(), a.end());
    return a;
}

/// For each vertex, the vertex it is welded to (itself if none). Only `used` vertices take part.
std::vector<int> weld_vertices(const Vertices& V, const std::vector<char>& used, double tolerance) {
    const auto nv = static_cast<int>(V.rows());
    std::vector<int> rep(static_cast<std::size_t>(nv));
    std::iota(rep.begin(), rep.end(), 0);
    std::vector<int> order;
    for (int v = 0; v < nv; ++v) {
        if (used[static_cast<std::size_t>(v)]) order.push_back(v);
    }
    double largest = 0.0;
    for (int v : order) largest = std::max(largest, V.row(v).cwiseAbs().maxCoeff());
    // A cell so small that grid keys would overflow means nothing but exact coincidence welds.
    if (tolerance <= 0.0 || largest / tolerance > 1e15) {
        std::sort(order.begin(), order.end(), [&](int x, int y) {
            for (int k = 0; k < 3; ++k) {
                if (V(x, k) != V(y, k)) return V(x, k) < V(y, k);
            }
            return x < y;
        });
        for (std::size_t i = 1; i < order.size(); ++i) {
            const int v = order[i], u = order[i - 1];
            if (V.row(v) == V.row(u))
                rep[static_cast<std::size_t>(v)] = rep[static_cast<std::size_t>(u)];
        }
        return rep;
    }
    // Greedy clustering in input order on a grid of cells the size of the tolerance: each vertex
    // joins the nearest earlier representative within reach, so the result does not depend on
    // hashing order and no chain of small steps welds far-apart vertices.
    struct KeyHash {
        std::size_t operator()(const std::array<std::int64_t, 3>& k) const {
            std::size_t h = 1469598103934665603ULL;
            for (std::int64_t x : k) h = (h ^ static_cast<std::size_t>(x)) * 1099511628211ULL;
            return h;
        }
    };
    std::unordered_map<std::array<std::int64_t, 3>, std::vector<int>, KeyHash> cells;
    const auto key_of = [&](int v) {
        std::array<std::int64_t, 3> k{};
        for (int c = 0; c < 3; ++c)
            k[c] = static_cast<std::int64_t>(std::floor(V(v, c) / tolerance));
        return k;
    };
    const double reach = tolerance * tolerance;
    for (int v : order) {
        const auto k = key_of(v);
        int best = -1;
        double best_d = reach;
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
            for (std::int64_t dy = -1; dy <= 1; ++dy) {
                for (std::int64_t dz = -1; dz <= 1; ++dz) {
                    const auto it = cells.find({k[0] + dx, k[1] + dy, k[2] + dz});
                    if (it == cells.end()) continue;
                    for (int r : it->second) {
                        const double d = (V.row(v) - V.row(r)).squaredNorm();
                        if (d <= best_d && (best < 0 || d < best_d || r < best)) {
                            best = r;
                            best_d = d;
                        }
                    }
                }
            }
        }
        if (best >= 0) {
            rep[static_cast<std::size_t>(v)] = best;
        } else {
            cells[k].push_back(v);
        }
    }
    return rep;
}

std::size_t count_zero_area(const Mesh& sm, double tolerance, std::vector<FaceIndex>* faces) {
    std::size_t n = 0;
    for (FaceIndex f : sm.faces()) {
        const HalfedgeIndex h = sm.halfedge(f);
        if (zero_area(sm.point(sm.source(h)), sm.point(sm.target(h)),
                      sm.point(sm.target(sm.next(h))), tolerance)) {
            ++n;
            if (faces) faces->push_back(f);
        }
    }
    return n;
}

/// Collapses and flips away the faces check_mesh calls degenerate; returns how many are left.
std::size_t remove_zero_area_faces(Mesh& sm, double tolerance) {
    if (count_zero_area(sm, tolerance, nullptr) == 0) return 0;
    // Exactly degenerate faces first (exact predicates), then the ones that are degenerate only
    // up to check_mesh's tolerance, as caps (an angle of almost 180 degrees) or needles.
    PMP::remove_degenerate_faces(sm);
    std::vector<FaceIndex> left;
    if (count_zero_area(sm, tolerance, &left) > 0) {
        PMP::experimental::remove_almost_degenerate_faces(left, sm, /*cap_threshold=*/-0.999999,
                                                          /*needle_threshold=*/1e5,
                                                          /*collapse_length_threshold=*/0.0);
    }
    return count_zero_area(sm, tolerance, nullptr);
}

Soup soup_of(const Mesh& sm) {
    Soup soup;
    auto vorigin = sm.property_map<VertexIndex, int>("v:origin").first;
    auto forigin = sm.property_map<FaceIndex, int>("f:origin").first;
    std::vector<std::size_t> index(sm.number_of_vertices() + sm.number_of_removed_vertices(),
                                   std::size_t(-1));
    for (VertexIndex v : sm.vertices()) {
        index[v] = soup.points.size();
        soup.points.push_back(sm.point(v));
        soup.point_origin.push_back(vorigin[v]);
    }
    for (FaceIndex f : sm.faces()) {
        Triangle t{};
        std::size_t k = 0;
        for (VertexIndex v : sm.vertices_around_face(sm.halfedge(f))) {
            if (k < 3) t[k] = index[v];
            ++k;
        }
        if (k != 3) continue;  // not produced by the steps above; kept out of a triangle mesh
        soup.faces.push_back(t);
        soup.face_origin.push_back(forigin[f]);
    }
    return soup;
}

std::string genus_message(const MeshReport& after) {
    return format(
        "repair_mesh: the repaired surface has genus {} ({}, {} boundary loop{}); cald maps "
        "genus-zero surfaces only; handles are not removed from meshes — start from the label map "
        "(cald surface) or close the handles in a mesh editor",
        *after.genus,
        after.components == 1 ? std::string("one component")
                              : format("{} components", after.components),
        after.boundary_loops, after.boundary_loops == 1 ? "" : "s");
}

}  // namespace

RepairResult repair_mesh(const TriMesh& mesh, const RepairOptions& options) {
    if (!std::isfinite(options.weld_tolerance) || options.weld_tolerance < 0.0) {
        throw InvalidArgumentError(format(
            "repair_mesh: weld_tolerance must be finite and >= 0, got {}", options.weld_tolerance));
    }
    if (!std::isfinite(options.degenerate_tolerance) || options.degenerate_tolerance < 0.0) {
        throw InvalidArgumentError(
            format("repair_mesh: degenerate_tolerance must be finite and >= 0, got {}",
                   options.degenerate_tolerance));
    }
    const Eigen::Index nv = mesh.V.rows();
    const Eigen::Index nf = mesh.F.rows();
    if (nf == 0) {
        throw InvalidMeshError(
            format("repair_mesh: the mesh has no faces ({} vertices); nothing to repair", nv));
    }
    {
        std::size_t bad = 0;
        Eigen::Index first = -1;
        for (Eigen::Index f = 0; f < nf; ++f) {
            for (int k = 0; k < 3; ++k) {
                if (mesh.F(f, k) < 0 || mesh.F(f, k) >= nv) {
                    if (first < 0) first = f;
                    ++bad;
                    break;
                }
            }
        }
        if (bad > 0) {
            throw InvalidArgumentError(format(
                "repair_mesh: {} use a vertex outside [0, {}) (first: face {} = ({}, {}, {}))",
                plural(bad, "face", "faces"), nv, first, mesh.F(first, 0), mesh.F(first, 1),
                mesh.F(first, 2)));
        }
    }
    const auto unv = static_cast<std::size_t>(nv);
    std::vector<char> used(unv, 0);
    for (Eigen::Index f = 0; f < nf; ++f) {
        for (int k = 0; k < 3; ++k) used[static_cast<std::size_t>(mesh.F(f, k))] = 1;
    }
    {
        std::size_t bad = 0;
        Eigen::Index first = -1;
        for (Eigen::Index v = 0; v < nv; ++v) {
            if (used[static_cast<std::size_t>(v)] && !mesh.V.row(v).allFinite()) {
                if (first < 0) first = v;
                ++bad;
            }
        }
        if (bad > 0) {
            throw InvalidMeshError(format(
                "repair_mesh: {} used by faces {} a NaN or infinite coordinate (first: vertex {}); "
                "positions cannot be guessed, fix them in the tool that wrote the file",
                plural(bad, "vertex", "vertices"), bad == 1 ? "has" : "have", first));
        }
    }

    CheckOptions check_options;
    check_options.degenerate_tolerance = options.degenerate_tolerance;
    RepairResult result;
    RepairReport& report = result.report;
    report.before = check_mesh(mesh, check_options);

    // Step 7 is counted first, on the input: which vertices no face uses.
    report.unreferenced.enabled = options.remove_unreferenced;
    for (std::size_t v = 0; v < unv; ++v) {
        if (!used[v]) {
            if (report.unreferenced.vertices++ == 0) report.unreferenced.first_vertex = int(v);
        }
    }

    // Step 1: weld. Welded vertices point to the lowest input index at their place, so input
    // numbering survives into every later step.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (Eigen::Index v = 0; v < nv; ++v) {
        if (!used[static_cast<std::size_t>(v)]) continue;
        lo = lo.cwiseMin(mesh.V.row(v).transpose());
        hi = hi.cwiseMax(mesh.V.row(v).transpose());
    }
    const double diagonal = (hi - lo).norm();
    report.weld.enabled = options.weld;
    report.weld.tolerance = options.weld_tolerance * diagonal;
    std::vector<int> rep(unv);
    std::iota(rep.begin(), rep.end(), 0);
    {
        const std::vector<int> welded = weld_vertices(mesh.V, used, report.weld.tolerance);
        for (std::size_t v = 0; v < unv; ++v) {
            if (welded[v] != int(v)) {
                if (report.weld.vertices_welded++ == 0) report.weld.first_vertex = int(v);
            }
        }
        if (options.weld) rep = welded;
    }
    const auto corner = [&](Eigen::Index f, int k) {
        return rep[static_cast<std::size_t>(mesh.F(f, k))];
    };
    const auto point_of = [&](int v) { return Point(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2)); };

    // Step 2: faces with a repeated corner, repeated faces, zero-area faces.
    DegenerateStep& deg = report.degenerate;
    deg.enabled = options.remove_degenerate;
    std::vector<Eigen::Index> kept;
    kept.reserve(static_cast<std::size_t>(nf));
    for (Eigen::Index f = 0; f < nf; ++f) {
        const int a = corner(f, 0), b = corner(f, 1), c = corner(f, 2);
        if (a == b || b == c || c == a) {
            if (deg.repeated_corner_faces++ == 0) deg.first_repeated_corner_face = int(f);
            if (options.remove_degenerate) continue;
        }
        kept.push_back(f);
    }
    {
        std::vector<std::pair<std::array<int, 3>, Eigen::Index>> keyed;
        keyed.reserve(kept.size());
        for (Eigen::Index f : kept)
            keyed.push_back({sorted({corner(f, 0), corner(f, 1), corner(f, 2)}), f});
        std::sort(keyed.begin(), keyed.end());
        std::vector<char> repeated(static_cast<std::size_t>(nf), 0);
        for (std::size_t i = 1; i < keyed.size(); ++i) {
            if (keyed[i].first == keyed[i - 1].first) {
                ++deg.duplicate_faces;
                repeated[static_cast<std::size_t>(keyed[i].second)] = 1;
            }
        }
        for (Eigen::Index f : kept) {
            if (repeated[static_cast<std::size_t>(f)]) {
                deg.first_duplicate_face = int(f);
                break;
            }
        }
        if (options.remove_degenerate) {
            std::erase_if(
                kept, [&](Eigen::Index f) { return repeated[static_cast<std::size_t>(f)] != 0; });
        }
    }
    for (Eigen::Index f : kept) {
        const int a = corner(f, 0), b = corner(f, 1), c = corner(f, 2);
        if (a != b && b != c && c != a &&
            zero_area(point_of(a), point_of(b), point_of(c), options.degenerate_tolerance)) {
            if (deg.zero_area_faces++ == 0) deg.first_zero_area_face = int(f);
        }
    }
    if (kept.empty()) {
        throw InvalidMeshError(
            format("repair_mesh: nothing is left after repair: all {} faces have a repeated corner "
                   "({}) or repeat an earlier face ({}) (first: face {})",
                   nf, deg.repeated_corner_faces, deg.duplicate_faces,
                   deg.first_repeated_corner_face >= 0 ? deg.first_repeated_corner_face
                                                       : deg.first_duplicate_face));
    }

    // What steps 3 and 4 are up against, in input numbering.
    {
        TriMesh middle;
        middle.V = mesh.V;
        middle.F.resize(static_cast<Eigen::Index>(kept.size()), 3);
        for (std::size_t i = 0; i < kept.size(); ++i) {
            for (int k = 0; k < 3; ++k) middle.F(Eigen::Index(i), k) = corner(kept[i], k);
        }
        // Unused vertices play no part in the checks below; NaNs there would only add noise.
        for (Eigen::Index v = 0; v < nv; ++v) {
            if (!used[static_cast<std::size_t>(v)]) middle.V.row(v).setZero();
        }
        const MeshReport m = check_mesh(middle, check_options);
        report.non_manifold.non_manifold_edges = m.non_manifold_edges;
        report.non_manifold.non_manifold_vertices = m.non_manifold_vertices;
        report.orientation.inconsistent_edges = m.inconsistently_oriented_edges;
        for (const MeshProblem& p : m.problems) {
            if (p.first.empty()) continue;
            if (p.check == "non_manifold_edges" && p.first[0].size() == 2) {
                report.non_manifold.first_edge = {p.first[0][0], p.first[0][1]};
            } else if (p.check == "non_manifold_vertices" && !p.first[0].empty()) {
                report.non_manifold.first_vertex = p.first[0][0];
            }
        }
    }

    // The soup over the used (representative) vertices only.
    Soup soup;
    {
        std::vector<std::size_t> index(unv, std::size_t(-1));
        for (Eigen::Index f : kept) {
            Triangle t{};
            for (int k = 0; k < 3; ++k) {
                const auto v = static_cast<std::size_t>(corner(f, k));
                if (index[v] == std::size_t(-1)) {
                    index[v] = soup.points.size();
                    soup.points.push_back(point_of(int(v)));
                    soup.point_origin.push_back(int(v));
                }
                t[static_cast<std::size_t>(k)] = index[v];
            }
            soup.faces.push_back(t);
            soup.face_origin.push_back(int(f));
        }
    }

    // Steps 3 and 4a: orient_polygon_soup splits what is non-manifold and orients consistently in
    // one pass; the half that was not asked for is undone.
    report.non_manifold.enabled = options.split_non_manifold;
    report.orientation.enabled = options.orient;
    report.components.enabled = options.keep_largest_component;
    report.holes.enabled = options.fill_holes;
    if (options.split_non_manifold || options.orient) {
        Soup oriented = soup;
        PMP::orient_polygon_soup(oriented.points, oriented.faces);
        assert(oriented.faces.size() == soup.faces.size());
        // New points are copies; each takes the input vertex of the corner it replaced.
        oriented.point_origin.resize(oriented.points.size(), -1);
        for (std::size_t i = 0; i < oriented.faces.size(); ++i) {
            for (std::size_t p : oriented.faces[i]) {
                if (p < soup.points.size()) continue;
                for (std::size_t q : soup.faces[i]) {
                    if (soup.points[q] == oriented.points[p])
                        oriented.point_origin[p] = soup.point_origin[q];
                }
            }
        }
        const std::size_t copies = oriented.points.size() - soup.points.size();
        if (!options.orient) {
            for (std::size_t i = 0; i < oriented.faces.size(); ++i) {
                std::array<int, 3> before{}, after{};
                for (std::size_t k = 0; k < 3; ++k) {
                    before[k] = soup.point_origin[soup.faces[i][k]];
                    after[k] = oriented.point_origin[oriented.faces[i][k]];
                }
                if (!same_cycle(before, after))
                    std::swap(oriented.faces[i][1], oriented.faces[i][2]);
            }
        }
        if (options.split_non_manifold) {
            report.non_manifold.vertices_duplicated = copies;
            soup = std::move(oriented);
        } else if (copies == 0) {
            soup = std::move(oriented);
        } else {
            report.notes.push_back(
                "orientation was not made consistent: it needs the non-manifold edges and "
                "vertices split, and splitting is off");
        }
    }

    const bool manifold = PMP::is_polygon_soup_a_polygon_mesh(soup.faces);
    if (manifold) {
        Mesh sm;
        PMP::polygon_soup_to_polygon_mesh(soup.points, soup.faces, sm);
        assert(sm.number_of_vertices() == soup.points.size());
        auto vorigin = sm.add_property_map<VertexIndex, int>("v:origin", -1).first;
        auto forigin = sm.add_property_map<FaceIndex, int>("f:origin", -1).first;
        for (std::size_t i = 0; i < soup.points.size(); ++i)
            vorigin[VertexIndex(std::uint32_t(i))] = soup.point_origin[i];
        for (std::size_t i = 0; i < soup.faces.size(); ++i)
            forigin[FaceIndex(std::uint32_t(i))] = soup.face_origin[i];

        // Step 2, zero-area faces: collapse or flip on the halfedge mesh (see DegenerateStep).
        if (options.remove_degenerate) remove_zero_area_faces(sm, options.degenerate_tolerance);

        // Step 5: components, through edges.
        ComponentStep& cs = report.components;
        cs.enabled = options.keep_largest_component;
        {
            auto fcc = sm.add_property_map<FaceIndex, std::size_t>("f:component", 0).first;
            cs.components = PMP::connected_components(sm, fcc);
            std::vector<std::size_t> size(cs.components, 0);
            std::vector<int> first(cs.components, std::numeric_limits<int>::max());
            for (FaceIndex f : sm.faces()) {
                ++size[fcc[f]];
                if (forigin[f] >= 0) first[fcc[f]] = std::min(first[fcc[f]], forigin[f]);
            }
            if (cs.components > 1) {
                const auto best = static_cast<std::size_t>(
                    std::max_element(size.begin(), size.end()) - size.begin());
                int first_dropped = std::numeric_limits<int>::max();
                for (std::size_t c = 0; c < cs.components; ++c) {
                    if (c == best) continue;
                    ++cs.components_dropped;
                    cs.faces_dropped += size[c];
                    first_dropped = std::min(first_dropped, first[c]);
                }
                if (first_dropped != std::numeric_limits<int>::max()) cs.first_face = first_dropped;
                if (options.keep_largest_component) {
                    PMP::keep_connected_components(sm, std::vector<std::size_t>{best}, fcc);
                }
            }
            sm.remove_property_map(fcc);
        }

        // Step 6: holes.
        HoleStep& hs = report.holes;
        hs.enabled = options.fill_holes;
        {
            std::vector<HalfedgeIndex> cycles;
            PMP::extract_boundary_cycles(sm, std::back_inserter(cycles));
            hs.holes = cycles.size();
            for (HalfedgeIndex h : cycles) {
                std::size_t edges = 0;
                int first_vertex = -1;
                for (HalfedgeIndex x : sm.halfedges_around_face(h)) {
                    ++edges;
                    const int o = vorigin[sm.target(x)];
                    if (o >= 0 && (first_vertex < 0 || o < first_vertex)) first_vertex = o;
                }
                hs.largest_hole_edges = std::max(hs.largest_hole_edges, edges);
                if (hs.first_vertex < 0) hs.first_vertex = first_vertex;
                if (!options.fill_holes || edges > options.max_hole_edges) {
                    ++hs.holes_left;
                    continue;
                }
                std::vector<FaceIndex> new_faces;
                std::vector<VertexIndex> new_vertices;
                const auto filled = PMP::triangulate_refine_and_fair_hole(
                    sm, h, std::back_inserter(new_faces), std::back_inserter(new_vertices));
                if (new_faces.empty()) {
                    // No triangulation of the boundary alone exists when every candidate
                    // diagonal is already an edge elsewhere (typical where a non-manifold edge
                    // was split). A fan around a new vertex adds only new edges, so it always
                    // closes the hole as a manifold.
                    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
                    for (HalfedgeIndex x : sm.halfedges_around_face(h)) {
                        const Point& q = sm.point(sm.target(x));
                        centroid += Eigen::Vector3d(q.x(), q.y(), q.z());
                    }
                    centroid /= double(edges);
                    CGAL::Euler::fill_hole(h, sm);
                    const HalfedgeIndex spoke = CGAL::Euler::add_center_vertex(h, sm);
                    sm.point(sm.target(spoke)) = Point(centroid.x(), centroid.y(), centroid.z());
                    ++hs.holes_filled;
                    ++hs.fan_filled;
                    hs.faces_added += edges;
                    hs.vertices_added += 1;
                    continue;
                }
                ++hs.holes_filled;
                hs.faces_added += new_faces.size();
                hs.vertices_added += new_vertices.size();
                if (!std::get<0>(filled)) ++hs.fairing_failed;
            }
            if (hs.holes_filled > 0 && options.remove_degenerate) {
                remove_zero_area_faces(sm, options.degenerate_tolerance);
            }
        }
        // Faces that a collapse or flip rebuilt are no longer their input face.
        for (FaceIndex f : sm.faces()) {
            const int o = forigin[f];
            if (o < 0) continue;
            std::array<int, 3> now{};
            std::size_t k = 0;
            for (VertexIndex v : sm.vertices_around_face(sm.halfedge(f))) {
                if (k < 3) now[k] = vorigin[v];
                ++k;
            }
            if (k != 3 || sorted(now) != sorted({corner(o, 0), corner(o, 1), corner(o, 2)}))
                forigin[f] = -1;
        }
        soup = soup_of(sm);
    } else {
        report.notes.push_back(
            "the faces do not form a manifold surface (non-manifold edges or vertices, or "
            "inconsistent orientation, are left because steps are switched off), so zero-area "
            "faces, components and holes were not processed");
    }
    if (soup.faces.empty()) {
        throw InvalidMeshError(
            "repair_mesh: nothing is left after repair (every face was removed)");
    }

    // Step 4b: outward. Each component (through shared vertices) whose enclosed volume is
    // negative is turned over; for a closed component that is exactly "faces inward".
    if (options.orient && manifold) {
        std::vector<std::size_t> parent(soup.points.size());
        std::iota(parent.begin(), parent.end(), 0);
        const auto find = [&](std::size_t x) {
            while (parent[x] != x) x = parent[x] = parent[parent[x]];
            return x;
        };
        for (const Triangle& t : soup.faces) {
            parent[find(t[1])] = find(t[0]);
            parent[find(t[2])] = find(t[0]);
        }
        std::vector<double> volume(soup.points.size(), 0.0);
        for (const Triangle& t : soup.faces) {
            const Point &a = soup.points[t[0]], &b = soup.points[t[1]], &c = soup.points[t[2]];
            const Eigen::Vector3d pa(a.x(), a.y(), a.z()), pb(b.x(), b.y(), b.z()),
                pc(c.x(), c.y(), c.z());
            volume[find(t[0])] += pa.dot(pb.cross(pc)) / 6.0;
        }
        for (std::size_t r = 0; r < volume.size(); ++r) {
            if (find(r) == r && volume[r] < 0.0) ++report.orientation.components_turned_outward;
        }
        for (Triangle& t : soup.faces) {
            if (volume[find(t[0])] < 0.0) std::swap(t[1], t[2]);
        }
    }

    // Step 7 and the output numbering: input order for surviving vertices, added ones last.
    std::vector<std::size_t> keep;
    {
        std::vector<char> referenced(soup.points.size(), 0);
        for (const Triangle& t : soup.faces) {
            for (std::size_t p : t) referenced[p] = 1;
        }
        for (std::size_t p = 0; p < soup.points.size(); ++p) {
            if (referenced[p]) keep.push_back(p);
        }
        if (!options.remove_unreferenced) {
            for (std::size_t v = 0; v < unv; ++v) {
                if (used[v]) continue;
                keep.push_back(soup.points.size());
                soup.points.push_back(point_of(int(v)));
                soup.point_origin.push_back(int(v));
            }
        }
        std::stable_sort(keep.begin(), keep.end(), [&](std::size_t x, std::size_t y) {
            const int ox = soup.point_origin[x], oy = soup.point_origin[y];
            if ((ox < 0) != (oy < 0)) return oy < 0;
            return ox < oy;
        });
    }
    std::vector<int> new_index(soup.points.size(), -1);
    result.mesh.V.resize(static_cast<Eigen::Index>(keep.size()), 3);
    result.vertex_origin.resize(keep.size());
    for (std::size_t i = 0; i < keep.size(); ++i) {
        const Point& p = soup.points[keep[i]];
        result.mesh.V.row(Eigen::Index(i)) << p.x(), p.y(), p.z();
        result.vertex_origin[i] = soup.point_origin[keep[i]];
        new_index[keep[i]] = int(i);
    }
    result.mesh.F.resize(static_cast<Eigen::Index>(soup.faces.size()), 3);
    result.face_origin = soup.face_origin;
    for (std::size_t f = 0; f < soup.faces.size(); ++f) {
        for (std::size_t k = 0; k < 3; ++k) {
            result.mesh.F(Eigen::Index(f), Eigen::Index(k)) = new_index[soup.faces[f][k]];
        }
        const int o = soup.face_origin[f];
        if (o < 0) continue;
        std::array<int, 3> now{};
        for (std::size_t k = 0; k < 3; ++k) now[k] = soup.point_origin[soup.faces[f][k]];
        if (!same_cycle(now, {corner(o, 0), corner(o, 1), corner(o, 2)})) {
            ++report.orientation.faces_reversed;
            if (report.orientation.first_face < 0 || o < report.orientation.first_face) {
                report.orientation.first_face = o;
            }
        }
        // The input's first corner first, so that a face that was right comes back row for row
        // and a reversed one as (c0, c2, c1).
        Triangle t = soup.faces[f];
        for (int turn = 0; turn < 2 && soup.point_origin[t[0]] != corner(o, 0); ++turn) {
            std::rotate(t.begin(), t.begin() + 1, t.end());
        }
        for (std::size_t k = 0; k < 3; ++k) {
            result.mesh.F(Eigen::Index(f), Eigen::Index(k)) = new_index[t[k]];
        }
    }

    report.after = check_mesh(result.mesh, check_options);
    deg.zero_area_faces_left = report.after.degenerate_faces;
    if (!report.after.can_map_to_sphere) {
        if (report.after.genus && *report.after.genus > 0) {
            report.refusal = genus_message(report.after);
        } else {
            report.refusal = "repair_mesh: after repair the mesh still cannot be mapped:";
            for (const MeshProblem& p : report.after.problems) {
                report.refusal += " " + p.check + ": " + p.message;
            }
        }
    }
    return result;
}

void require_mappable(const RepairReport& report) {
    if (report.after.can_map_to_sphere) return;
    throw InvalidMeshError(report.refusal.empty()
                               ? std::string("repair_mesh: the repaired mesh cannot be mapped")
                               : report.refusal,
                           std::make_shared<const MeshReport>(report.after));
}

std::string describe_repair(const RepairReport& r) {
    std::string out;
    const auto line = [&](bool enabled, const std::string& name, const std::string& text) {
        out += format("  {}{}: {}\n", name, enabled ? "" : " (off)", text);
    };
    const auto at = [](const char* what, int i) {
        return i >= 0 ? format(" (first: {} {})", what, i) : std::string();
    };
    if (r.weld.vertices_welded > 0) {
        line(r.weld.enabled, "weld",
             format("{} {}{}", plural(r.weld.vertices_welded, "vertex", "vertices"),
                    r.weld.enabled ? "welded to an earlier one" : "coincide with an earlier one",
                    at("vertex", r.weld.first_vertex)));
    }
    const DegenerateStep& d = r.degenerate;
    if (d.repeated_corner_faces > 0) {
        line(d.enabled, "degenerate faces",
             format("{} with a repeated corner {}{}",
                    plural(d.repeated_corner_faces, "face", "faces"),
                    d.enabled ? "dropped" : "found", at("face", d.first_repeated_corner_face)));
    }
    if (d.duplicate_faces > 0) {
        line(d.enabled, "duplicate faces",
             format("{} repeating an earlier face {}{}", plural(d.duplicate_faces, "face", "faces"),
                    d.enabled ? "dropped" : "found", at("face", d.first_duplicate_face)));
    }
    if (d.zero_area_faces > 0) {
        line(d.enabled, "zero-area faces",
             format("{} found{}{}", plural(d.zero_area_faces, "face", "faces"),
                    at("face", d.first_zero_area_face),
                    d.enabled ? format(", removed by edge collapses and flips, {} left",
                                       d.zero_area_faces_left)
                              : std::string()));
    }
    const NonManifoldStep& n = r.non_manifold;
    if (n.non_manifold_edges > 0 || n.non_manifold_vertices > 0 || n.vertices_duplicated > 0) {
        std::string text =
            format("{} and {} found",
                   plural(n.non_manifold_edges, "non-manifold edge", "non-manifold edges"),
                   plural(n.non_manifold_vertices, "non-manifold vertex", "non-manifold vertices"));
        if (n.first_edge[0] >= 0)
            text += format(" (first edge ({}, {}))", n.first_edge[0], n.first_edge[1]);
        if (n.first_vertex >= 0) text += format(" (first vertex {})", n.first_vertex);
        if (n.enabled)
            text += format(", split by {}",
                           plural(n.vertices_duplicated, "vertex copy", "vertex copies"));
        line(n.enabled, "non-manifold", text);
    }
    const OrientStep& o = r.orientation;
    if (o.inconsistent_edges > 0 || o.faces_reversed > 0 || o.components_turned_outward > 0) {
        line(o.enabled, "orientation",
             format("{} found; {} reversed{}{}",
                    plural(o.inconsistent_edges, "inconsistently oriented edge",
                           "inconsistently oriented edges"),
                    plural(o.faces_reversed, "face", "faces"), at("face", o.first_face),
                    o.components_turned_outward > 0
                        ? format(", {} turned outward",
                                 plural(o.components_turned_outward, "component", "components"))
                        : std::string()));
    }
    const ComponentStep& c = r.components;
    if (c.components > 1) {
        line(c.enabled, "components",
             format("{} found; {} with {} {}{}", c.components,
                    plural(c.components_dropped, "smaller component", "smaller components"),
                    plural(c.faces_dropped, "face", "faces"), c.enabled ? "dropped" : "kept",
                    at("face", c.first_face)));
    }
    const HoleStep& h = r.holes;
    if (h.holes > 0) {
        std::string text = format("{} found (largest {} edges){}", h.holes, h.largest_hole_edges,
                                  at("vertex", h.first_vertex));
        if (h.enabled) {
            text += format("; {} filled with {} and {}", h.holes_filled,
                           plural(h.faces_added, "face", "faces"),
                           plural(h.vertices_added, "new vertex", "new vertices"));
        }
        if (h.holes_left > 0) text += format("; {} left open", h.holes_left);
        if (h.fan_filled > 0) {
            text += format(
                "; {} of them by a fan around a new vertex (no other triangulation "
                "exists)",
                h.fan_filled);
        }
        if (h.fairing_failed > 0) text += format("; {} patches not faired", h.fairing_failed);
        line(h.enabled, "holes", text);
    }
    const UnreferencedStep& u = r.unreferenced;
    if (u.vertices > 0) {
        line(u.enabled, "unreferenced vertices",
             format("{} used by no face {}{}", plural(u.vertices, "vertex", "vertices"),
                    u.enabled ? "dropped" : "kept", at("vertex", u.first_vertex)));
    }
    if (out.empty()) out = "  nothing to repair\n";
    for (const std::string& note : r.notes) out += "  note: " + note + "\n";
    return out;
}

}  // namespace cald
