// Edge-collapse decimation. Based on CGAL 5.5 Surface_mesh_simplification (Cacciola, Rouxel-Labbé,
// Şenbaşlar, Komaromy): collapses cheapest edge first with the link condition of Dey et al. 1999
// ("Topology preserving edge contraction"), costs and placements of Garland & Heckbert 1997
// ("Surface simplification using quadric error metrics") or Lindstrom & Turk 1998 ("Fast and
// memory efficient polygonal simplification"), and a placement filter that refuses collapses that
// turn a face normal over (Bounded_normal_change_placement).

#include "cald/repair/decimate.h"

#include <sstream>
#include <string>

#include "cald/core/check.h"
#include "cald/core/errors.h"

#ifndef CGAL_EIGEN3_ENABLED
#define CGAL_EIGEN3_ENABLED  // Garland-Heckbert solves its 4x4 systems with Eigen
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
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Bounded_normal_change_placement.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#pragma GCC diagnostic pop

namespace cald {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
namespace SMS = CGAL::Surface_mesh_simplification;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

/// Stops when the mesh has at most the target number of vertices (CGAL's predicates count
/// edges, which for a closed surface is 3V - 6 + 6g and so depends on the genus).
struct VertexCountStop {
    const Mesh* mesh;
    std::size_t target;
    template <typename Cost, typename Profile>
    bool operator()(const Cost&, const Profile&, std::size_t, std::size_t) const {
        return mesh->number_of_vertices() <= target;
    }
};

void require_decimatable(const TriMesh& mesh) {
    if (mesh.num_faces() == 0) {
        throw InvalidMeshError("decimate: the mesh has no faces (" +
                               std::to_string(mesh.num_vertices()) + " vertices)");
    }
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
        if (a == b || b == c || c == a) {
            std::ostringstream s;
            s << "decimate: face " << f << " = (" << a << ", " << b << ", " << c
              << ") repeats a corner; run repair_mesh (cald repair) first";
            throw InvalidMeshError(s.str());
        }
    }
    const MeshReport report = check_mesh(mesh);
    // Zero-area faces, several components, boundaries and handles are all fine for collapses;
    // these are not representable as a halfedge mesh.
    for (const MeshProblem& p : report.problems) {
        if (p.check == "non_finite_vertices" || p.check == "non_manifold_edges" ||
            p.check == "non_manifold_vertices" || p.check == "inconsistently_oriented_edges" ||
            p.check == "duplicate_faces" || p.check == "unreferenced_vertices") {
            throw InvalidMeshError("decimate: " + p.message + " (run repair_mesh, cald repair)",
                                   std::make_shared<const MeshReport>(report));
        }
    }
}

}  // namespace

TriMesh decimate(const TriMesh& mesh, const DecimateOptions& options) {
    if (options.target_vertices < 4) {
        throw InvalidArgumentError(
            "decimate: target_vertices must be at least 4 (a tetrahedron), "
            "got " +
            std::to_string(options.target_vertices));
    }
    require_decimatable(mesh);
    if (static_cast<std::size_t>(mesh.num_vertices()) <= options.target_vertices) return mesh;

    std::vector<Point> points;
    points.reserve(static_cast<std::size_t>(mesh.num_vertices()));
    for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
        points.emplace_back(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2));
    }
    std::vector<std::array<std::size_t, 3>> faces(static_cast<std::size_t>(mesh.num_faces()));
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k) {
            faces[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)] =
                static_cast<std::size_t>(mesh.F(f, k));
        }
    }
    if (!PMP::is_polygon_soup_a_polygon_mesh(faces)) {
        throw InvalidMeshError(
            "decimate: the faces do not form a manifold, consistently oriented surface "
            "(run repair_mesh, cald repair)");
    }
    Mesh sm;
    PMP::polygon_soup_to_polygon_mesh(points, faces, sm);

    const VertexCountStop stop{&sm, options.target_vertices};
    if (options.placement == DecimatePlacement::garland_heckbert) {
        using Policies = SMS::GarlandHeckbert_plane_policies<Mesh, Kernel>;
        Policies policies(sm);
        const SMS::Bounded_normal_change_placement<Policies::Get_placement> placement(
            policies.get_placement());
        SMS::edge_collapse(
            sm, stop, CGAL::parameters::get_cost(policies.get_cost()).get_placement(placement));
    } else {
        const SMS::Bounded_normal_change_placement<SMS::LindstromTurk_placement<Mesh>> placement;
        SMS::edge_collapse(
            sm, stop,
            CGAL::parameters::get_cost(SMS::LindstromTurk_cost<Mesh>()).get_placement(placement));
    }

    TriMesh out;
    std::vector<int> index(sm.number_of_vertices() + sm.number_of_removed_vertices(), -1);
    out.V.resize(static_cast<Eigen::Index>(sm.number_of_vertices()), 3);
    int next = 0;
    for (Mesh::Vertex_index v : sm.vertices()) {
        const Point& p = sm.point(v);
        out.V.row(next) << p.x(), p.y(), p.z();
        index[v] = next++;
    }
    out.F.resize(static_cast<Eigen::Index>(sm.number_of_faces()), 3);
    Eigen::Index f = 0;
    for (Mesh::Face_index face : sm.faces()) {
        int k = 0;
        for (Mesh::Vertex_index v : sm.vertices_around_face(sm.halfedge(face))) {
            out.F(f, k++) = index[v];
        }
        ++f;
    }
    return out;
}

}  // namespace cald
