// cald spharm MESH SPHERE -o MODEL.json: the SPHARM model of a mesh over a given spherical map
// (Shen & Makedon 2006, Section 3.1, eq. 17), normalised by its first-order ellipsoid.

#include <chrono>
#include <nlohmann/json.hpp>

#include "cald/core/errors.h"
#include "cald/io/files.h"
#include "cald/io/mesh_io.h"
#include "commands.h"
#include "model_builder.h"

namespace cald::app {
namespace {

struct SpharmCommand {
    std::string mesh;
    std::string sphere;
    std::string map_report;
    ModelRequest model;
};

int run_spharm(const SpharmCommand& c) {
    const auto start = std::chrono::steady_clock::now();
    check_model_outputs(c.model);
    const LoadedMesh object = read_mesh(c.mesh);
    const LoadedMesh sphere = read_mesh(c.sphere);
    if (sphere.mesh.num_vertices() != object.mesh.num_vertices()) {
        throw InvalidArgumentError(
            "spharm: " + c.sphere + " has " + std::to_string(sphere.mesh.num_vertices()) +
            " vertices but " + c.mesh + " has " + std::to_string(object.mesh.num_vertices()) +
            "; the sphere must be the map of this mesh, vertex for vertex (cald map writes one)");
    }
    SpharmProvenance provenance;
    provenance.mesh = c.mesh;
    provenance.sphere = c.sphere;
    if (!c.map_report.empty()) {
        // Checked before the fit, so that a wrong file costs nothing.
        const std::string text = read_file_bytes(c.map_report);
        const auto report = nlohmann::json::parse(text, nullptr, false);
        if (report.is_discarded() || !report.is_object()) {
            throw IoError("spharm: --map-report " + c.map_report +
                          " is not a JSON object (give the file cald map --report wrote)");
        }
        provenance.map_report_json = text;
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return build_model(c.model, object.mesh, sphere.mesh.V, std::move(provenance), seconds);
}

}  // namespace

void add_spharm_command(CLI::App& app, Action& action) {
    auto c = std::make_shared<SpharmCommand>();
    CLI::App* cmd = app.add_subcommand(
        "spharm", "SPHARM model of a mesh over its spherical map (least squares, eq. 17)");
    cmd->add_option("mesh", c->mesh, "Object mesh")->required();
    cmd->add_option("sphere", c->sphere,
                    "Its spherical map: same vertices in the same order, on the unit sphere")
        ->required();
    cmd->add_option("--map-report", c->map_report,
                    "The map's JSON report (cald map --report), stored in the model file");
    add_model_options(*cmd, c->model);
    cmd->callback([c, &action] { action = [c] { return run_spharm(*c); }; });
}

}  // namespace cald::app
