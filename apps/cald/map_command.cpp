// cald map MESH -o SPHERE: the CALD spherical map (Shen & Makedon 2006) with a quality report.

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <iostream>
#include <map>
#include <optional>
#include <string>

#include "cald/core/errors.h"
#include "cald/core/sphere.h"
#include "cald/io/files.h"
#include "cald/io/mesh_io.h"
#include "commands.h"
#include "json_report.h"
#include "map_runner.h"

namespace cald::app {
namespace {

/// The values of an option's enum by the names its to_string() gives, for CheckedTransformer.
template <class Enum>
std::map<std::string, Enum> by_name(std::initializer_list<Enum> values) {
    std::map<std::string, Enum> names;
    for (const Enum v : values) names.emplace(to_string(v), v);
    return names;
}

struct MapOptions {
    MapRequest request;
    std::string report;
    std::string coordinates;
    std::string object_output;
    std::optional<int> max_iterations;
};

std::string coordinates_csv(const Vertices& points) {
    std::string out = "vertex,theta,phi\n";
    for (Eigen::Index v = 0; v < points.rows(); ++v) {
        const Eigen::Vector2d s = to_spherical(points.row(v).transpose());
        out += fmt::format("{},{:.17g},{:.17g}\n", v, s(0), s(1));
    }
    return out;
}

int run_map_command(MapOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    const auto elapsed = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    MapRequest& request = options.request;
    // Fail on the output names before any work.
    (void)format_from_path(request.output);
    if (!options.object_output.empty()) (void)format_from_path(options.object_output);
    if (request.method == "authalic") {
        if (!request.cald.global_smoothing || !request.cald.local_smoothing) {
            throw InvalidArgumentError(
                "cald map: --no-global and --no-local are ablations of --method cald (the "
                "paper's algorithm); the authalic method has no such steps");
        }
        if (options.max_iterations) request.authalic.max_iterations = *options.max_iterations;
        if (request.cald.init_only) request.authalic.max_iterations = 0;
    } else if (options.max_iterations) {
        request.cald.max_iterations = *options.max_iterations;
    }
    const MapRun run = run_map(request);

    if (!options.object_output.empty()) write_mesh(options.object_output, run.object);
    write_mesh(request.output, run.sphere);
    if (!options.coordinates.empty()) {
        write_file_atomically(options.coordinates, coordinates_csv(run.sphere.V));
    }
    if (!options.report.empty()) {
        write_file_atomically(options.report, dump(map_report(request, run, elapsed())));
    }

    const DistortionMetrics& a = run.initial_metrics;
    const DistortionMetrics& b = run.written_metrics;
    std::cout << fmt::format(
        "{}: {} vertices, {} faces, {} iterations{}\n"
        "  initial  Ca {:.4f}  Ca_obj {:.4f}  Cs {:.4f}  Cws {:.3f}  flips {}\n"
        "  final    Ca {:.4f}  Ca_obj {:.4f}  Cs {:.4f}  Cws {:.3f}  flips {}\n"
        "  wrote {} in {:.2f} s\n",
        request.mesh, run.input_vertices, run.input_faces, run.iterations,
        run.converged ? " (converged)" : "", a.area_distortion, a.area_distortion_object_weighted,
        a.length_distortion, a.worst_length_distortion, a.flipped_triangles, b.area_distortion,
        b.area_distortion_object_weighted, b.length_distortion, b.worst_length_distortion,
        b.flipped_triangles, request.output, elapsed());
    const AuthalicResult& au = run.authalic;
    const double target = request.authalic.area_target;
    if (request.method == "authalic" && target > 0.0 && !request.cald.init_only) {
        const double worst = worst_area_distortion(au.final_metrics);
        if (au.area_target_rounds > 0) {
            std::cout << fmt::format(
                "  --area-target {}: met, shape weight lowered to {:.4g} in {} round{}\n", target,
                au.shape_weight, au.area_target_rounds, au.area_target_rounds == 1 ? "" : "s");
        } else if (au.area_target_rounds_undone > 0) {
            std::cout << fmt::format(
                "  --area-target {}: not met in {} round{} of a lighter angle term; the map "
                "keeps its angles (Ca and Ca_obj as above)\n",
                target, au.area_target_rounds_undone, au.area_target_rounds_undone == 1 ? "" : "s");
        } else if (worst > target) {
            // No round was tried: say why.
            std::string why;
            if (request.authalic.area_target_rounds == 0) {
                why = "--area-target-rounds is 0";
            } else if (!(au.shape_weight > 0.0)) {
                why = "--shape-weight 0 leaves no angle term to lighten";
            } else if (au.stop_reason == "max_iterations") {
                why =
                    "the descent did not converge within --max-iterations; a larger one lets "
                    "the rounds run";
            } else if (!au.converged) {
                why = "the descent did not converge (" + au.stop_reason + ")";
            } else {
                why = "the descent used all of --max-iterations";
            }
            std::cout << fmt::format("  --area-target {}: not met, and no round tried: {}\n",
                                     target, why);
        }
    }
    return exit_ok;
}

}  // namespace

void add_map_command(CLI::App& app, Action& action) {
    auto options = std::make_shared<MapOptions>();
    CaldOptions& c = options->request.cald;
    CLI::App* cmd = app.add_subcommand(
        "map", "Map a closed genus-zero mesh one-to-one onto the unit sphere (authalic or CALD)");
    cmd->add_option("mesh", options->request.mesh, "Input mesh (any format cald reads)")
        ->required();
    cmd->add_option("-o,--output", options->request.output,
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
    cmd->add_option("--method", options->request.method,
                    "authalic: bijective by construction, near area-preserving (default); "
                    "cald: the paper's algorithm, as published")
        ->check(CLI::IsMember({"authalic", "cald"}))
        ->capture_default_str();
    AuthalicOptions& au = options->request.authalic;
    cmd->add_option("--shape-weight", au.shape_weight,
                    "authalic: weight of the angle (conformal) term against the area term; "
                    "larger keeps Cs lower, smaller keeps Ca lower")
        ->check(CLI::Range(0.0, 1e3))
        ->capture_default_str();
    const auto starts = by_name({AuthalicStart::progressive, AuthalicStart::tutte});
    cmd->add_option("--start", au.start_method,
                    "authalic: the certified start. progressive (default): coarse to fine, one "
                    "vertex split at a time; tutte: a Tutte embedding cut along a tree, which "
                    "rounding defeats on thin branching limbs")
        ->transform(CLI::CheckedTransformer(starts, CLI::ignore_case))
        ->default_str("progressive");
    cmd->add_option("--tolerance", au.tolerance,
                    "authalic: stop when the energy falls by less than this fraction over "
                    "--window iterations")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    cmd->add_option("--window", au.window, "authalic: iterations over which --tolerance is judged")
        ->check(CLI::Range(1, 100000))
        ->capture_default_str();
    cmd->add_option("--gauss-newton-after", au.gauss_newton_after,
                    "authalic: after this many iterations, precondition with the energy's "
                    "Gauss-Newton Hessian, refactored as the map moves, instead of the object's "
                    "Laplacian; sooner where --gauss-newton-early-after says (meshes up to 20k "
                    "vertices; a value at or above --max-iterations keeps the Laplacian)")
        ->check(CLI::Range(0, 1000000))
        ->capture_default_str();
    cmd->add_option("--gauss-newton-early-after", au.gauss_newton_early_after,
                    "authalic: the iteration after which a descent whose energy is still above "
                    "0.3 changes to the Gauss-Newton Hessian early, where it is cheap to factor "
                    "(at or above --gauss-newton-after: off)")
        ->check(CLI::Range(0, 1000000))
        ->capture_default_str();
    cmd->add_option("--area-target", au.area_target,
                    "authalic: if the map's area distortion (the larger of Ca and Ca_obj) is "
                    "above this, go on with a third of --shape-weight, up to "
                    "--area-target-rounds times: area before angles (0: off)")
        ->check(CLI::Validator(
            [](const std::string& value) -> std::string {
                char* end = nullptr;
                const double v = std::strtod(value.c_str(), &end);
                const bool number = !value.empty() && end == value.c_str() + value.size();
                return number && (v == 0.0 || (v >= 1.0 && std::isfinite(v)))
                           ? ""
                           : "must be 0 (off) or a number at least 1, not '" + value + "'";
            },
            "0 or >= 1"))
        ->capture_default_str();
    cmd->add_option("--area-target-rounds", au.area_target_rounds,
                    "authalic: most rounds --area-target may add")
        ->check(CLI::Range(0, 20))
        ->capture_default_str();
    cmd->add_flag(
        "--no-global", [&c](std::int64_t) { c.global_smoothing = false; },
        "Ablation: no global smoothing (Algorithm 3)");
    cmd->add_flag(
        "--no-local", [&c](std::int64_t) { c.local_smoothing = false; },
        "Ablation: no local smoothing (Algorithm 2)");
    cmd->add_flag("--init-only", c.init_only,
                  "Stop after the initial map (cald: Algorithm 1; authalic: its --start)");
    cmd->add_option("--local-steps", c.local_steps, "Local sweeps per iteration (paper: 10)")
        ->check(CLI::Range(0, 1000))
        ->capture_default_str();
    cmd->add_option("--max-iterations", options->max_iterations,
                    "Most iterations (cald: " + std::to_string(c.max_iterations) +
                        ", authalic: " + std::to_string(au.max_iterations) + ")")
        ->check(CLI::Range(0, 1000000));
    const auto stops = by_name({CaldStop::average_distortion, CaldStop::mean_stretch});
    cmd->add_option("--stop", c.stop,
                    "cald: the stop test. cf (paper): C_F has not decreased for --patience "
                    "iterations; mean-stretch (the original implementation's): Cs below 1.001 "
                    "or not down by 0.001 for --patience iterations")
        ->transform(CLI::CheckedTransformer(stops, CLI::ignore_case))
        ->default_str("cf");
    cmd->add_option("--patience", c.patience,
                    "Stop when C_F (or Cs) has not decreased for this many iterations (paper: 3)")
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
    const auto choices =
        by_name({InitialChoice::area, InitialChoice::length, InitialChoice::first});
    cmd->add_option("--initial-choice", c.initial.choice,
                    "Initial map: which of Algorithm 1's three maps to keep. area (paper): the "
                    "least Ca; length: the least Cs; first: the map of step 2, as the original "
                    "implementation does")
        ->transform(CLI::CheckedTransformer(choices, CLI::ignore_case))
        ->default_str("area");
    cmd->add_flag(
        "--no-fold-guard", [&c](std::int64_t) { c.global_fold_guard = false; },
        "Take every global step even if it folds triangles (as the paper does); "
        "folds are swept after the local steps");
    cmd->add_flag("-q,--quiet", options->request.quiet, "No progress line on stderr");
    cmd->callback([options, &action] { action = [options] { return run_map_command(*options); }; });
}

}  // namespace cald::app
