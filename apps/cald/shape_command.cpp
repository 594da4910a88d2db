// cald shape MESH -o MODEL.json: from a mesh file to a shape descriptor in one go: check, CALD
// map (Shen & Makedon 2006, Section 2), SPHARM expansion (Section 3.1) and FOE normalisation.
// A label map (.nii, .nii.gz) is first turned into a surface as `cald surface` does.

#include <fmt/format.h>

#include <chrono>
#include <iostream>

#include "cald/core/errors.h"
#include "cald/io/mesh_io.h"
#include "commands.h"
#include "json_report.h"
#include "map_runner.h"
#include "model_builder.h"
#include "surface_runner.h"

namespace cald::app {
namespace {

struct ShapeCommand {
    MapRequest map;
    ModelRequest model;
    SurfaceRequest surface;
    std::string surface_output;
};

int run_shape(ShapeCommand& c) {
    const auto start = std::chrono::steady_clock::now();
    check_model_outputs(c.model);
    if (!c.map.output.empty()) (void)format_from_path(c.map.output);
    if (!c.surface_output.empty()) (void)format_from_path(c.surface_output);
    c.map.quiet = c.map.quiet || c.model.quiet;
    std::string surface_report;
    if (is_label_map_path(c.map.mesh)) {
        // A segmentation: its repaired, extracted surface is what gets mapped.
        VolumeReadOptions read;
        read.threshold = c.surface.threshold;
        const LoadedLabelMap loaded = read_label_map(c.map.mesh, read);
        SurfaceRun surface =
            extract_surface(loaded, default_labels(loaded, c.surface, c.map.mesh), c.surface);
        if (!c.model.quiet) std::cout << surface.summary;
        if (!c.surface_output.empty()) write_mesh(c.surface_output, surface.mesh);
        surface_report = surface.report.dump();
        c.map.surface = std::move(surface.mesh);
    } else if (!c.surface_output.empty()) {
        throw InvalidArgumentError("--surface-out is for label-map input (.nii, .nii.gz); " +
                                   c.map.mesh + " is already a mesh");
    }
    const MapRun run = run_map(c.map);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!c.map.output.empty()) write_mesh(c.map.output, run.sphere);
    if (!c.model.quiet) {
        const DistortionMetrics& m = run.written_metrics;
        std::cout << fmt::format(
            "{}: mapped in {:.2f} s, {} iterations: Ca {:.4f}  Cs {:.4f}  flips {}\n", c.map.mesh,
            seconds, run.iterations, m.area_distortion, m.length_distortion, m.flipped_triangles);
    }
    SpharmProvenance provenance;
    provenance.mesh = c.map.mesh;
    provenance.sphere = c.map.output;
    nlohmann::ordered_json map_json = map_report(c.map, run, seconds);
    if (!surface_report.empty())
        map_json["surface"] = nlohmann::ordered_json::parse(surface_report);
    provenance.map_report_json = map_json.dump();
    return build_model(c.model, run.object, run.sphere.V, std::move(provenance), seconds);
}

}  // namespace

void add_shape_command(CLI::App& app, Action& action) {
    auto c = std::make_shared<ShapeCommand>();
    CLI::App* cmd = app.add_subcommand(
        "shape", "Mesh to shape descriptor: check, spherical map, SPHARM expansion, normalisation");
    cmd->add_option("mesh", c->map.mesh,
                    "Input mesh (any format cald reads), or a label map (.nii, .nii.gz) whose "
                    "surface cald surface would extract")
        ->required();
    add_surface_options(*cmd, c->surface, "surface-");
    cmd->add_option("--surface-out", c->surface_output,
                    "Label-map input: also write the extracted surface here");
    cmd->add_option("--sphere-out", c->map.output, "Also write the spherical map here");
    cmd->add_option("--method", c->map.method, "Mapping method (as cald map --method)")
        ->check(CLI::IsMember({"authalic", "cald"}))
        ->capture_default_str();
    cmd->add_option("--max-edge", c->map.cald.max_edge,
                    "Subdivide until no edge is longer than this (object scaled to area 4 pi)")
        ->check(CLI::PositiveNumber);
    add_model_options(*cmd, c->model);
    cmd->callback([c, &action] { action = [c] { return run_shape(*c); }; });
}

}  // namespace cald::app
