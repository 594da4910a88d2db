// cald remesh MESH SPHERE -o OUT: the object resampled on an icosahedral sphere or on a template
// sphere mesh through its spherical map (Shen & Makedon 2006, Section 3.3).

#include <fmt/format.h>

#include <chrono>
#include <iostream>

#include "cald/core/errors.h"
#include "cald/io/files.h"
#include "cald/io/mesh_io.h"
#include "cald/remesh/remesh.h"
#include "commands.h"
#include "json_report.h"
#include "map_inputs.h"

namespace cald::app {
namespace {

struct RemeshCommand {
    std::string mesh, sphere, output, template_path, report;
    int level = 4;
    bool quiet = false;
};

int run_remesh(const RemeshCommand& c) {
    const auto start = std::chrono::steady_clock::now();
    (void)format_from_path(c.output);
    Vertices sphere;
    std::vector<VertexAttribute> attributes;
    const TriMesh object = read_object_and_map(c.mesh, c.sphere, sphere, &attributes);
    const TriMesh templ = template_sphere(c.template_path, c.level);
    const auto t0 = std::chrono::steady_clock::now();
    const Remeshed r = remesh(object, sphere, templ);
    // Per-vertex attributes of the input follow the surface: interpolated at the same places.
    for (VertexAttribute& a : attributes) a.values = interpolate(a.values, object.F, r.hits);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!attributes.empty() && !format_carries_attributes(format_from_path(c.output))) {
        std::string names;
        for (const VertexAttribute& a : attributes) names += (names.empty() ? "" : ", ") + a.name;
        std::cerr << "cald: warning: " << c.output << " cannot hold per-vertex attributes; "
                  << names << " left out (write .ply or .vtk to keep them)\n";
    }
    write_mesh(c.output, r.mesh, attributes);
    if (!c.report.empty()) {
        nlohmann::ordered_json j;
        j["input"] = c.mesh;
        j["sphere"] = c.sphere;
        j["template"] =
            c.template_path.empty() ? fmt::format("icosphere level {}", c.level) : c.template_path;
        j["output"] = c.output;
        j["vertices"] = r.mesh.num_vertices();
        j["faces"] = r.mesh.num_faces();
        nlohmann::ordered_json names = nlohmann::ordered_json::array();
        for (const VertexAttribute& a : attributes) names.push_back(a.name);
        j["attributes"] = names;
        j["seconds"] = {
            {"remesh", seconds},
            {"total",
             std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
        write_file_atomically(c.report, dump(j));
    }
    if (!c.quiet) {
        std::cout << fmt::format("{}: {} vertices, {} faces (remeshed in {:.3f} s)\n", c.output,
                                 r.mesh.num_vertices(), r.mesh.num_faces(), seconds);
    }
    return exit_ok;
}

}  // namespace

void add_remesh_command(CLI::App& app, Action& action) {
    auto c = std::make_shared<RemeshCommand>();
    CLI::App* cmd = app.add_subcommand(
        "remesh", "Resample a mesh on an icosahedral sphere or a template through its map");
    cmd->add_option("mesh", c->mesh, "Object mesh")->required();
    cmd->add_option("sphere", c->sphere, "Its spherical map (same vertices, same order)")
        ->required();
    cmd->add_option("-o,--output", c->output, "Remeshed mesh to write")->required();
    auto* level = cmd->add_option("--level", c->level,
                                  "Icosphere subdivisions: 10 * 4^level + 2 vertices (paper: 4)")
                      ->check(CLI::Range(0, 10))
                      ->capture_default_str();
    cmd->add_option("--template", c->template_path,
                    "A mesh on the unit sphere to resample on instead (shared by subjects)")
        ->excludes(level);
    cmd->add_option("--report", c->report, "Write a JSON report here");
    cmd->add_flag("-q,--quiet", c->quiet, "Print nothing but errors");
    cmd->callback([c, &action] { action = [c] { return run_remesh(*c); }; });
}

}  // namespace cald::app
