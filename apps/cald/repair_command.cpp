// cald repair MESH -o OUT: welds, cleans, splits, orients, keeps the largest component, fills
// holes and drops isolated vertices (CGAL Polygon Mesh Processing), says what it changed, and
// writes the result if it can be mapped to the sphere.

#include <fmt/format.h>

#include <iostream>
#include <limits>

#include "cald/core/errors.h"
#include "cald/io/files.h"
#include "cald/io/mesh_io.h"
#include "cald/repair/mesh_repair.h"
#include "commands.h"
#include "json_report.h"

namespace cald::app {
namespace {

struct RepairCommandOptions {
    std::string mesh;
    std::string output;
    std::string report;
    bool json = false;
    bool quiet = false;
    RepairOptions repair;
};

nlohmann::ordered_json steps_json(const RepairReport& r) {
    nlohmann::ordered_json j;
    j["weld"] = {{"enabled", r.weld.enabled},
                 {"tolerance", r.weld.tolerance},
                 {"vertices_welded", r.weld.vertices_welded},
                 {"first_vertex", r.weld.first_vertex}};
    const DegenerateStep& d = r.degenerate;
    j["degenerate"] = {{"enabled", d.enabled},
                       {"repeated_corner_faces", d.repeated_corner_faces},
                       {"first_repeated_corner_face", d.first_repeated_corner_face},
                       {"duplicate_faces", d.duplicate_faces},
                       {"first_duplicate_face", d.first_duplicate_face},
                       {"zero_area_faces", d.zero_area_faces},
                       {"first_zero_area_face", d.first_zero_area_face},
                       {"zero_area_faces_left", d.zero_area_faces_left}};
    const NonManifoldStep& n = r.non_manifold;
    j["non_manifold"] = {
        {"enabled", n.enabled},           {"non_manifold_edges", n.non_manifold_edges},
        {"first_edge", n.first_edge},     {"non_manifold_vertices", n.non_manifold_vertices},
        {"first_vertex", n.first_vertex}, {"vertices_duplicated", n.vertices_duplicated}};
    const OrientStep& o = r.orientation;
    j["orientation"] = {{"enabled", o.enabled},
                        {"inconsistent_edges", o.inconsistent_edges},
                        {"faces_reversed", o.faces_reversed},
                        {"first_face", o.first_face},
                        {"components_turned_outward", o.components_turned_outward}};
    const ComponentStep& c = r.components;
    j["components"] = {{"enabled", c.enabled},
                       {"components", c.components},
                       {"components_dropped", c.components_dropped},
                       {"faces_dropped", c.faces_dropped},
                       {"first_face", c.first_face}};
    const HoleStep& h = r.holes;
    j["holes"] = {{"enabled", h.enabled},
                  {"holes", h.holes},
                  {"holes_filled", h.holes_filled},
                  {"holes_left", h.holes_left},
                  {"fan_filled", h.fan_filled},
                  {"largest_hole_edges", h.largest_hole_edges},
                  {"faces_added", h.faces_added},
                  {"vertices_added", h.vertices_added},
                  {"fairing_failed", h.fairing_failed},
                  {"first_vertex", h.first_vertex}};
    j["unreferenced"] = {{"enabled", r.unreferenced.enabled},
                         {"vertices", r.unreferenced.vertices},
                         {"first_vertex", r.unreferenced.first_vertex}};
    return j;
}

int run_repair(const RepairCommandOptions& options) {
    // Fail on the output name before any work.
    (void)format_from_path(options.output);
    const LoadedMesh loaded = read_mesh(options.mesh);
    RepairResult result = repair_mesh(loaded.mesh, options.repair);
    RepairReport& report = result.report;
    report.before.triangulated_polygons = loaded.info.polygons_triangulated;
    const bool mappable = report.after.can_map_to_sphere;
    // A surface with handles is refused outright; one that fails for a step switched off (or a
    // hole over --max-hole-edges) is written, as asked, and the exit code still says 3.
    const bool has_handles = !mappable && report.after.genus && *report.after.genus > 0;
    const bool write = mappable || !has_handles;

    nlohmann::ordered_json json;
    json["file"] = options.mesh;
    json["output"] = options.output;
    json["written"] = write;
    json["can_map_to_sphere"] = mappable;
    json["refusal"] = report.refusal;
    json["read"] = to_json(loaded.info);
    json["steps"] = steps_json(report);
    json["notes"] = report.notes;
    json["before"] = to_json(report.before);
    json["after"] = to_json(report.after);

    if (write) write_mesh(options.output, result.mesh);
    if (!options.report.empty()) write_file_atomically(options.report, dump(json));
    if (options.json) {
        std::cout << dump(json);
    } else if (!options.quiet) {
        std::string out = fmt::format("{}: {} vertices, {} faces\n", options.mesh,
                                      loaded.mesh.num_vertices(), loaded.mesh.num_faces());
        if (loaded.info.polygons_triangulated > 0) {
            out += fmt::format("  read: {} polygons split into triangles\n",
                               loaded.info.polygons_triangulated);
        }
        out += describe_repair(report);
        const MeshReport& a = report.after;
        out += fmt::format(
            "result: {} vertices, {} faces, {} component{}, genus {}, {}\n", a.vertices, a.faces,
            a.components, a.components == 1 ? "" : "s", a.genus ? std::to_string(*a.genus) : "n/a",
            mappable ? "can be mapped to the sphere" : "cannot be mapped to the sphere");
        out += write ? fmt::format("wrote {}\n", options.output)
                     : fmt::format("{} not written\n", options.output);
        std::cout << out;
    }
    require_mappable(report);  // the refusal, through main's exit code 3
    return exit_ok;
}

}  // namespace

void add_repair_command(CLI::App& app, Action& action) {
    auto options = std::make_shared<RepairCommandOptions>();
    RepairOptions& r = options->repair;
    CLI::App* cmd = app.add_subcommand(
        "repair",
        "Repair a surface mesh for mapping: weld, drop degenerate and duplicate faces, split "
        "non-manifold edges and vertices, orient outward, keep the largest component, fill holes, "
        "drop isolated vertices (exit 0 if the result can be mapped, 3 if not: a surface with "
        "handles is not written)");
    cmd->add_option("mesh", options->mesh, "Input mesh (any format cald reads)")->required();
    cmd->add_option("-o,--output", options->output, "Repaired mesh to write")->required();
    cmd->add_flag(
        "--no-weld", [&r](std::int64_t) { r.weld = false; }, "Do not merge coincident vertices");
    cmd->add_option("--weld-tolerance", r.weld_tolerance,
                    "Weld vertices closer than this fraction of the bounding-box diagonal (0: "
                    "exactly coincident only)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    cmd->add_flag(
        "--no-degenerate", [&r](std::int64_t) { r.remove_degenerate = false; },
        "Keep degenerate (repeated-corner, zero-area) and duplicate faces");
    cmd->add_flag(
        "--no-split-nonmanifold", [&r](std::int64_t) { r.split_non_manifold = false; },
        "Do not split non-manifold edges and pinched vertices");
    cmd->add_flag(
        "--no-orient", [&r](std::int64_t) { r.orient = false; },
        "Keep each face's orientation as given");
    cmd->add_flag(
        "--keep-all-components", [&r](std::int64_t) { r.keep_largest_component = false; },
        "Keep every connected component, not only the largest");
    cmd->add_flag(
        "--no-fill-holes", [&r](std::int64_t) { r.fill_holes = false; }, "Leave holes open");
    cmd->add_option("--max-hole-edges", r.max_hole_edges,
                    "Leave holes with more boundary edges than this open (default: no limit)")
        ->check(CLI::PositiveNumber);
    cmd->add_flag(
        "--keep-unreferenced", [&r](std::int64_t) { r.remove_unreferenced = false; },
        "Keep vertices no face uses");
    cmd->add_option("--report", options->report, "Also write the JSON report to this file");
    cmd->add_flag("--json", options->json, "Print the report as JSON instead of text");
    cmd->add_flag("-q,--quiet", options->quiet, "Print nothing but errors");
    cmd->callback([options, &action] { action = [options] { return run_repair(*options); }; });
}

}  // namespace cald::app
