// cald map MESH -o SPHERE: the CALD spherical map (Shen & Makedon 2006) with a quality report.

#include <fmt/format.h>

#include <chrono>
#include <fstream>
#include <iostream>

#include "cald/core/errors.h"
#include "cald/core/genus_zero_mesh.h"
#include "cald/core/sphere.h"
#include "cald/io/files.h"
#include "cald/io/mesh_io.h"
#include "cald/param/cald.h"
#include "commands.h"
#include "json_report.h"

namespace cald::app {
namespace {

struct MapOptions {
    std::string mesh;
    std::string output;
    std::string report;
    std::string coordinates;
    std::string object_output;
    std::string method = "cald";
    bool quiet = false;
    CaldOptions cald;
};

nlohmann::ordered_json to_json(const DistortionMetrics& m) {
    return {{"area_distortion", m.area_distortion},
            {"area_distortion_object_weighted", m.area_distortion_object_weighted},
            {"length_distortion", m.length_distortion},
            {"worst_length_distortion", m.worst_length_distortion},
            {"flipped_triangles", m.flipped_triangles},
            {"mean_abs_log_area_ratio", m.mean_abs_log_area_ratio},
            {"angle_distortion_deg", m.angle_distortion_deg}};
}

std::string coordinates_csv(const Vertices& points) {
    std::string out = "vertex,theta,phi\n";
    for (Eigen::Index v = 0; v < points.rows(); ++v) {
        const Eigen::Vector2d s = to_spherical(points.row(v).transpose());
        out += fmt::format("{},{:.17g},{:.17g}\n", v, s(0), s(1));
    }
    return out;
}

int run_map(MapOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    const auto elapsed = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    // Fail on the output name before any work.
    (void)format_from_path(options.output);
    const LoadedMesh loaded = read_mesh(options.mesh);
    const double seconds_read = elapsed();
    const GenusZeroMesh mesh(loaded.mesh);  // throws InvalidMeshError: exit 3 before any work

    if (!options.quiet) {
        options.cald.progress = [&](const CaldProgress& p) {
            if (elapsed() < 1.0) return;
            std::cerr << fmt::format("\rcald map: {} {:>3}  C_F {:.4f}  {:.1f} s   ", p.stage,
                                     p.iteration, p.average_distortion, elapsed())
                      << std::flush;
        };
    }
    const CaldResult result = cald_map(mesh, options.cald);
    if (!options.quiet && elapsed() >= 1.0) std::cerr << "\n";

    // With --max-edge the refined mesh is the result (the input's vertices first); a refinement
    // made only because the input was coarse is restricted back to the input's vertices.
    const bool refined_output =
        options.cald.max_edge > 0.0 && result.refined_object.num_faces() > 0;
    TriMesh sphere;
    if (refined_output) {
        sphere.V = result.refined_points;
        sphere.F = result.refined_object.F;
        if (mesh.reoriented()) sphere.F.col(1).swap(sphere.F.col(2));
    } else {
        sphere.V = result.points;
        sphere.F = mesh.input_faces();
    }
    if (!options.object_output.empty()) {
        TriMesh object = refined_output ? result.refined_object : mesh.mesh();
        object.F = sphere.F;
        write_mesh(options.object_output, object);
    }
    write_mesh(options.output, sphere);
    if (!options.coordinates.empty()) {
        write_file_atomically(options.coordinates, coordinates_csv(sphere.V));
    }

    nlohmann::ordered_json j;
    j["method"] = options.method;
    j["input"] = options.mesh;
    j["output"] = options.output;
    j["vertices"] = mesh.mesh().num_vertices();
    j["faces"] = mesh.mesh().num_faces();
    j["reoriented"] = mesh.reoriented();
    j["seconds"] = {{"read", seconds_read},
                    {"initial", result.seconds_initial},
                    {"smoothing", result.seconds_smoothing},
                    {"untangle", result.seconds_untangle},
                    {"total", elapsed()}};
    j["iterations"] = result.iterations;
    j["converged"] = result.converged;
    j["best_iteration"] = result.best_iteration;
    j["initial_map"] = {
        {"chosen", result.initial.chosen},
        {"chosen_name", std::array{"latitude_longitude", "rotated_x",
                                   "rotated_y"}[static_cast<std::size_t>(result.initial.chosen)]},
        {"area_distortion", result.initial.area_distortion},
        {"north_pole", result.initial.north_pole},
        {"south_pole", result.initial.south_pole},
        {"date_line_vertices", result.initial.date_line_vertices}};
    j["initial"] = to_json(result.initial_metrics);
    j["final"] = to_json(result.final_metrics);
    j["refined_vertices"] = result.refined_object.num_vertices() > 0
                                ? result.refined_object.num_vertices()
                                : mesh.mesh().num_vertices();
    j["final_input"] = to_json(result.final_input_metrics);
    j["guards"] = {{"local_moves_refused", result.guard_rejections},
                   {"global_steps_shortened", result.global_steps_shortened},
                   {"global_steps_skipped", result.global_steps_skipped},
                   {"flips_untangled", result.untangled_flips},
                   {"regions_reembedded", result.untangle_regions}};
    nlohmann::ordered_json history = nlohmann::ordered_json::array();
    for (const CaldIteration& it : result.history) {
        history.push_back({{"iteration", it.iteration},
                           {"average_distortion", it.average_distortion},
                           {"area_distortion", it.area_distortion},
                           {"length_distortion", it.length_distortion},
                           {"flipped_triangles", it.flipped_triangles}});
    }
    j["history"] = history;
    const auto& o = options.cald;
    j["options"] = {{"global_smoothing", o.global_smoothing},
                    {"local_smoothing", o.local_smoothing},
                    {"init_only", o.init_only},
                    {"local_steps", o.local_steps},
                    {"max_iterations", o.max_iterations},
                    {"patience", o.patience},
                    {"cf_tolerance", o.cf_tolerance},
                    {"cf_log_fit", o.cf_log_fit},
                    {"degree", o.global.degree},
                    {"clamp", o.global.clamp},
                    {"grid", o.global.grid},
                    {"cf_grid", o.cf_grid},
                    {"global_fold_guard", o.global_fold_guard},
                    {"max_edge", o.max_edge},
                    {"min_vertices", o.min_vertices}};
    if (!options.report.empty()) write_file_atomically(options.report, dump(j));

    const DistortionMetrics& a = result.initial_metrics;
    // What the user gets: the metrics of the map as written.
    const DistortionMetrics& b = refined_output ? result.final_metrics : result.final_input_metrics;
    std::cout << fmt::format(
        "{}: {} vertices, {} faces, {} iterations{}\n"
        "  initial  Ca {:.4f}  Ca_obj {:.4f}  Cs {:.4f}  Cws {:.3f}  flips {}\n"
        "  final    Ca {:.4f}  Ca_obj {:.4f}  Cs {:.4f}  Cws {:.3f}  flips {}\n"
        "  wrote {} in {:.2f} s\n",
        options.mesh, mesh.mesh().num_vertices(), mesh.mesh().num_faces(), result.iterations,
        result.converged ? " (converged)" : "", a.area_distortion,
        a.area_distortion_object_weighted, a.length_distortion, a.worst_length_distortion,
        a.flipped_triangles, b.area_distortion, b.area_distortion_object_weighted,
        b.length_distortion, b.worst_length_distortion, b.flipped_triangles, options.output,
        elapsed());
    return exit_ok;
}

}  // namespace

void add_map_command(CLI::App& app, Action& action) {
    auto options = std::make_shared<MapOptions>();
    CaldOptions& c = options->cald;
    CLI::App* cmd = app.add_subcommand(
        "map", "Map a closed genus-zero mesh onto the unit sphere (CALD, Shen & Makedon 2006)");
    cmd->add_option("mesh", options->mesh, "Input mesh (any format cald reads)")->required();
    cmd->add_option("-o,--output", options->output,
                    "Sphere mesh to write: the input's vertex order and faces, on the unit sphere")
        ->required();
    cmd->add_option("--report", options->report, "Write the JSON quality report here");
    cmd->add_option("--coordinates", options->coordinates,
                    "Write per-vertex (theta, phi) as CSV here");
    cmd->add_option("--max-edge", c.max_edge,
                    "Subdivide until no edge is longer than this (object scaled to area 4 pi); "
                    "the refined sphere is written, input vertices first")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--object-out", options->object_output,
                    "Write the object mesh that matches the sphere (refined with --max-edge)");
    cmd->add_option("--method", options->method, "Mapping method")
        ->check(CLI::IsMember({"cald"}))
        ->capture_default_str();
    cmd->add_flag(
        "--no-global", [&c](std::int64_t) { c.global_smoothing = false; },
        "Ablation: no global smoothing (Algorithm 3)");
    cmd->add_flag(
        "--no-local", [&c](std::int64_t) { c.local_smoothing = false; },
        "Ablation: no local smoothing (Algorithm 2)");
    cmd->add_flag("--init-only", c.init_only, "Stop after the initial map (Algorithm 1)");
    cmd->add_option("--local-steps", c.local_steps, "Local sweeps per iteration (paper: 10)")
        ->check(CLI::Range(0, 1000))
        ->capture_default_str();
    cmd->add_option("--max-iterations", c.max_iterations, "Most iterations")
        ->check(CLI::Range(0, 100000))
        ->capture_default_str();
    cmd->add_option("--patience", c.patience,
                    "Stop when C_F has not decreased for this many iterations (paper: 3)")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    cmd->add_option("--cf-tolerance", c.cf_tolerance,
                    "C_F must fall by more than this fraction to count as decreased (0: the "
                    "paper's literal test)")
        ->check(CLI::Range(0.0, 0.5))
        ->capture_default_str();
    cmd->add_flag(
        "--cf-linear-fit", [&c](std::int64_t) { c.cf_log_fit = false; },
        "Stop test on the expansion of F itself, as eq. 16 (default: of log F)");
    cmd->add_option("--degree", c.global.degree, "Degree of the ASRF expansion (paper: 6)")
        ->check(CLI::Range(0, 30))
        ->capture_default_str();
    cmd->add_option("--clamp", c.global.clamp, "t of the ASRF clamp (paper: 2)")
        ->check(CLI::Range(1.0, 1e6))
        ->capture_default_str();
    cmd->add_option("--grid", c.global.grid, "Integration grid of global smoothing (50)")
        ->check(CLI::Range(4, 2000))
        ->capture_default_str();
    cmd->add_option("--cf-grid", c.cf_grid, "Equal-area grid of the stop test C_F (40)")
        ->check(CLI::Range(2, 2000))
        ->capture_default_str();
    cmd->add_flag(
        "--no-rotations", [&c](std::int64_t) { c.initial.rotations = false; },
        "Initial map: skip steps 3-4 of Algorithm 1");
    cmd->add_flag(
        "--no-fold-guard", [&c](std::int64_t) { c.global_fold_guard = false; },
        "Take every global step even if it folds triangles (as the paper does); "
        "folds are swept after the local steps");
    cmd->add_flag("-q,--quiet", options->quiet, "No progress line on stderr");
    cmd->callback([options, &action] { action = [options] { return run_map(*options); }; });
}

}  // namespace cald::app
