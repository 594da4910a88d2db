#include "json_report.h"

#include <cmath>

namespace cald::app {

nlohmann::ordered_json to_json(const MeshReport& r) {
    nlohmann::ordered_json j;
    j["can_map_to_sphere"] = r.can_map_to_sphere;
    j["vertices"] = r.vertices;
    j["edges"] = r.edges;
    j["faces"] = r.faces;
    j["components"] = r.components;
    j["boundary_edges"] = r.boundary_edges;
    j["boundary_loops"] = r.boundary_loops;
    j["non_manifold_edges"] = r.non_manifold_edges;
    j["non_manifold_vertices"] = r.non_manifold_vertices;
    j["duplicate_faces"] = r.duplicate_faces;
    j["degenerate_faces"] = r.degenerate_faces;
    j["unreferenced_vertices"] = r.unreferenced_vertices;
    j["non_finite_vertices"] = r.non_finite_vertices;
    j["coincident_vertices"] = r.coincident_vertices;
    j["consistently_oriented"] = r.consistently_oriented;
    j["inconsistently_oriented_edges"] = r.inconsistently_oriented_edges;
    j["signed_volume"] = std::isfinite(r.signed_volume) ? nlohmann::ordered_json(r.signed_volume)
                                                        : nlohmann::ordered_json(nullptr);
    j["orientation"] = r.orientation;
    j["euler_characteristic"] = r.euler_characteristic;
    j["genus"] = r.genus ? nlohmann::ordered_json(*r.genus) : nlohmann::ordered_json(nullptr);
    j["component_genus"] = r.component_genus;
    j["triangulated_polygons"] = r.triangulated_polygons;
    nlohmann::ordered_json problems = nlohmann::ordered_json::array();
    for (const MeshProblem& p : r.problems) {
        problems.push_back({{"check", p.check},
                            {"count", p.count},
                            {"element", p.element},
                            {"first", p.first},
                            {"message", p.message}});
    }
    j["problems"] = problems;
    j["notes"] = r.notes;
    return j;
}

nlohmann::ordered_json to_json(const ReadInfo& info) {
    return {{"format", format_name(info.format)},
            {"gzipped", info.gzipped},
            {"polygons_triangulated", info.polygons_triangulated},
            {"largest_polygon", info.largest_polygon},
            {"vertices_welded", info.vertices_welded},
            {"notes", info.notes}};
}

std::string dump(const nlohmann::ordered_json& json) { return json.dump(2) + "\n"; }

}  // namespace cald::app
