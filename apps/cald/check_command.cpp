// cald check MESH [--json] [--report FILE]: can this mesh be mapped to the sphere, and if not,
// what exactly is wrong and where.

#include <fmt/format.h>

#include <iostream>

#include "cald/core/check.h"
#include "cald/io/files.h"
#include "cald/io/mesh_io.h"
#include "commands.h"
#include "json_report.h"

namespace cald::app {
namespace {

struct CheckOptions {
    std::string mesh;
    bool json = false;
    std::string report;
};

std::string human_report(const std::string& path, const LoadedMesh& loaded, const MeshReport& r) {
    std::string out = fmt::format("{} ({}{})\n", path, format_name(loaded.info.format),
                                  loaded.info.gzipped ? ", gzip" : "");
    out += fmt::format("  vertices {}, edges {}, faces {}\n", r.vertices, r.edges, r.faces);
    out += fmt::format("  components {}, Euler characteristic {}, genus {}\n", r.components,
                       r.euler_characteristic, r.genus ? std::to_string(*r.genus) : "n/a");
    out += fmt::format("  boundary edges {} in {} loops\n", r.boundary_edges, r.boundary_loops);
    out += fmt::format("  non-manifold edges {}, non-manifold vertices {}\n", r.non_manifold_edges,
                       r.non_manifold_vertices);
    out += fmt::format("  duplicate faces {}, degenerate faces {}\n", r.duplicate_faces,
                       r.degenerate_faces);
    out +=
        fmt::format("  unreferenced vertices {}, non-finite vertices {}, coincident vertices {}\n",
                    r.unreferenced_vertices, r.non_finite_vertices, r.coincident_vertices);
    out += fmt::format("  orientation {} ({}), signed volume {:.6g}\n", r.orientation,
                       r.consistently_oriented ? "consistent" : "inconsistent", r.signed_volume);
    for (const std::string& note : loaded.info.notes) out += "  note: " + note + "\n";
    for (const std::string& note : r.notes) out += "  note: " + note + "\n";
    if (r.can_map_to_sphere) {
        out += "verdict: can be mapped to the sphere\n";
    } else {
        out += fmt::format("verdict: cannot be mapped to the sphere ({} failed {})\n",
                           r.problems.size(), r.problems.size() == 1 ? "check" : "checks");
        for (const MeshProblem& p : r.problems)
            out += fmt::format("  {}: {}\n", p.check, p.message);
    }
    return out;
}

int run_check(const CheckOptions& options) {
    const LoadedMesh loaded = read_mesh(options.mesh);
    MeshReport report = check_mesh(loaded.mesh);
    report.triangulated_polygons = loaded.info.polygons_triangulated;

    nlohmann::ordered_json json;
    if (options.json || !options.report.empty()) {
        json["file"] = options.mesh;
        json["read"] = to_json(loaded.info);
        json["check"] = to_json(report);
    }
    if (!options.report.empty()) write_file_atomically(options.report, dump(json));
    std::cout << (options.json ? dump(json) : human_report(options.mesh, loaded, report));
    return report.can_map_to_sphere ? exit_ok : exit_invalid_mesh;
}

}  // namespace

void add_check_command(CLI::App& app, Action& action) {
    auto options = std::make_shared<CheckOptions>();
    CLI::App* cmd = app.add_subcommand(
        "check",
        "Check whether a mesh can be mapped to the sphere (exit 0 yes, 3 no, 2 unreadable)");
    cmd->add_option("mesh", options->mesh,
                    "Mesh file (.off .obj .ply .stl .vtk .gii .byu, "
                    "FreeSurfer surface; optionally .gz)")
        ->required();
    cmd->add_flag("--json", options->json, "Print the report as JSON instead of text");
    cmd->add_option("--report", options->report, "Also write the JSON report to this file");
    cmd->callback([options, &action] { action = [options] { return run_check(*options); }; });
}

}  // namespace cald::app
