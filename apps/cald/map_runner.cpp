#include "map_runner.h"

#include <fmt/format.h>
#include <omp.h>

#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <numbers>
#include <optional>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/core/subdivide.h"

#include "cald/io/mesh_io.h"

namespace cald::app {

nlohmann::ordered_json to_json(const DistortionMetrics& m) {
    return {{"area_distortion", m.area_distortion},
            {"area_distortion_object_weighted", m.area_distortion_object_weighted},
            {"length_distortion", m.length_distortion},
            {"worst_length_distortion", m.worst_length_distortion},
            {"flipped_triangles", m.flipped_triangles},
            {"mean_abs_log_area_ratio", m.mean_abs_log_area_ratio},
            {"angle_distortion_deg", m.angle_distortion_deg}};
}

namespace {

template <class Elapsed>
void map_cald(MapRequest& request, const GenusZeroMesh& mesh, MapRun& run, const Elapsed& elapsed) {
    if (!request.quiet) {
        request.cald.progress = [&](const CaldProgress& p) {
            if (elapsed() < 1.0) return;
            std::cerr << fmt::format("\rcald: {} {:>3}  C_F {:.4f}  {:.1f} s   ", p.stage,
                                     p.iteration, p.average_distortion, elapsed())
                      << std::flush;
        };
    }
    run.result = cald_map(mesh, request.cald);
    request.cald.progress = nullptr;
    if (!request.quiet && elapsed() >= 1.0) std::cerr << "\n";

    // With --max-edge the refined mesh is the result (the input's vertices first); a refinement
    // made only because the input was coarse is restricted back to the input's vertices.
    const CaldResult& result = run.result;
    run.initial_metrics = result.initial_metrics;
    run.iterations = result.iterations;
    run.converged = result.converged;
    run.refined_output = request.cald.max_edge > 0.0 && result.refined_object.num_faces() > 0;
    if (run.refined_output) {
        run.sphere.V = result.refined_points;
        run.sphere.F = result.refined_object.F;
        if (mesh.reoriented()) run.sphere.F.col(1).swap(run.sphere.F.col(2));
        run.object = result.refined_object;
    } else {
        run.sphere.V = result.points;
        run.sphere.F = mesh.input_faces();
        run.object = mesh.mesh();
    }
    run.written_metrics = run.refined_output ? result.final_metrics : result.final_input_metrics;
}

template <class Elapsed>
void map_authalic(MapRequest& request, const GenusZeroMesh& mesh, MapRun& run,
                  const Elapsed& elapsed) {
    if (!request.quiet) {
        request.authalic.progress = [&](const AuthalicProgress& p) {
            if (elapsed() < 1.0) return;
            std::cerr << fmt::format("\rcald: authalic {:>5}  energy {:.6g}  {:.1f} s   ",
                                     p.iteration, p.energy, elapsed())
                      << std::flush;
        };
    }
    // --max-edge: map the refined mesh and write it (the input's vertices first). The
    // authalic method needs no refinement of coarse meshes.
    const double max_edge = request.cald.max_edge;
    std::optional<GenusZeroMesh> refined;
    if (max_edge > 0.0) {
        const double scale = std::sqrt(4.0 * std::numbers::pi / surface_area(mesh.mesh()));
        TriMesh fine = refine_mesh(mesh.mesh(), max_edge / scale, 0);
        if (fine.num_vertices() > mesh.mesh().num_vertices()) refined.emplace(std::move(fine));
    }
    const GenusZeroMesh& target = refined ? *refined : mesh;
    try {
        run.authalic = authalic_map(target, request.authalic);
    } catch (const NumericalError& e) {
        // No certified start (with --start tutte, or rounding beat the progressive start
        // too): say what the user can do rather than only what failed.
        throw NumericalError(std::string(e.what()) +
                             ". `--method cald` maps it without the certificate of "
                             "bijectivity; smoothing or coarsening the surface may also help");
    }
    request.authalic.progress = nullptr;
    if (!request.quiet && elapsed() >= 1.0) std::cerr << "\n";

    const AuthalicResult& result = run.authalic;
    run.initial_metrics = result.initial_metrics;
    run.iterations = result.iterations;
    run.converged = result.converged;
    run.refined_output = refined.has_value();
    run.sphere.V = result.points;
    if (run.refined_output) {
        run.sphere.F = target.mesh().F;
        if (mesh.reoriented()) run.sphere.F.col(1).swap(run.sphere.F.col(2));
    } else {
        run.sphere.F = mesh.input_faces();
    }
    run.object = target.mesh();
    run.written_metrics = result.final_metrics;
}

}  // namespace

MapRun run_map(MapRequest& request) {
    const auto start = std::chrono::steady_clock::now();
    const auto elapsed = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    const TriMesh input = request.surface ? *request.surface : read_mesh(request.mesh).mesh;
    MapRun run;
    run.seconds_read = elapsed();
    const GenusZeroMesh mesh(input);  // throws InvalidMeshError: exit 3 before any work
    run.reoriented = mesh.reoriented();
    run.input_vertices = mesh.mesh().num_vertices();
    run.input_faces = mesh.mesh().num_faces();

    if (request.method == "authalic") {
        map_authalic(request, mesh, run, elapsed);
    } else {
        map_cald(request, mesh, run, elapsed);
    }
    run.object.F = run.sphere.F;
    return run;
}

nlohmann::ordered_json map_report(const MapRequest& request, const MapRun& run,
                                  double seconds_total) {
    const CaldResult& result = run.result;
    nlohmann::ordered_json j;
    j["method"] = request.method;
    j["input"] = request.mesh;
    j["output"] = request.output;
    j["vertices"] = run.input_vertices;
    j["faces"] = run.input_faces;
    j["reoriented"] = run.reoriented;
    j["threads"] = omp_get_max_threads();
    if (request.method == "authalic") {
        const AuthalicResult& a = run.authalic;
        j["seconds"] = {{"read", run.seconds_read},       {"initial", a.seconds_start},
                        {"factor", a.seconds_factor},     {"factor_wait", a.seconds_factor_wait},
                        {"optimise", a.seconds_optimise}, {"gauss_newton", a.seconds_gauss_newton},
                        {"total", seconds_total}};
        // Whether the metric was factored on a second thread beside the start (not with
        // --threads 1: AuthalicOptions::work_ahead).
        j["worked_ahead"] = a.worked_ahead;
        j["iterations"] = a.iterations;
        j["converged"] = a.converged;
        j["stop_reason"] = a.stop_reason;
        if (a.start_projection == "progressive") {
            j["initial_map"] = {{"chosen_name", "progressive"},
                                {"levels", a.start_levels},
                                {"level_iterations", a.start_level_iterations},
                                {"rescues", a.start_rescues},
                                {"relaxed_splits", a.start_relaxed_splits},
                                {"batched_splits", a.start_batched_splits},
                                {"seconds",
                                 {{"hierarchy", a.start_seconds_hierarchy},
                                  {"splits", a.start_seconds_splits},
                                  {"level_preparation", a.start_seconds_level_preparation},
                                  {"levels", a.start_seconds_levels}}}};
        } else {
            j["initial_map"] = {{"chosen_name", "tutte_" + a.start_projection},
                                {"puncture_vertex", a.puncture},
                                {"cut_tree_branches", a.start_branches}};
        }
        j["initial"] = to_json(a.initial_metrics);
        j["final"] = to_json(a.final_metrics);
        j["refined_vertices"] = run.object.num_vertices();
        j["final_input"] = to_json(run.written_metrics);
        j["bijectivity"] = {{"certified", a.certificate.bijective()},
                            {"folded_faces", a.certificate.folded_faces},
                            {"degree", a.certificate.degree},
                            {"total_area", a.certificate.total_area}};
        j["gauss_newton_updates"] = a.gauss_newton_updates;
        // "met" is null where the target is off.
        const double target = request.authalic.area_target;
        const double worst = worst_area_distortion(a.final_metrics);
        j["area_target"] = {{"target", target},
                            {"rounds", a.area_target_rounds},
                            {"rounds_undone", a.area_target_rounds_undone},
                            {"rounds_carried", a.area_target_rounds_carried},
                            {"shape_weight", a.shape_weight},
                            {"met", target > 0.0 ? nlohmann::ordered_json(worst <= target)
                                                 : nlohmann::ordered_json()}};
        if (!a.gauss_newton_refused.empty()) j["gauss_newton_refused"] = a.gauss_newton_refused;
        j["guards"] = {{"folding_steps_refused", a.folding_steps_refused},
                       {"restarts", a.restarts},
                       {"start_faces_untangled", a.start_untangled_faces}};
        nlohmann::ordered_json history = nlohmann::ordered_json::array();
        for (const AuthalicIteration& it : a.history) {
            history.push_back(
                {{"iteration", it.iteration}, {"energy", it.energy}, {"step", it.step}});
        }
        j["history"] = history;
        const auto& o = request.authalic;
        j["options"] = {{"start", to_string(o.start_method)},
                        {"shape_weight", o.shape_weight},
                        {"max_iterations", o.max_iterations},
                        {"tolerance", o.tolerance},
                        {"window", o.window},
                        {"memory", o.memory},
                        {"max_step", o.max_step},
                        {"preconditioner_shift", o.preconditioner_shift},
                        {"gauss_newton_after", o.gauss_newton_after},
                        {"gauss_newton_refresh", o.gauss_newton_refresh},
                        {"gauss_newton_max_vertices", o.gauss_newton_max_vertices},
                        {"gauss_newton_early_after", o.gauss_newton_early_after},
                        {"gauss_newton_early_energy", o.gauss_newton_early_energy},
                        {"area_target", o.area_target},
                        {"area_target_rounds", o.area_target_rounds},
                        {"max_edge", request.cald.max_edge}};
        return j;
    }
    j["seconds"] = {{"read", run.seconds_read},
                    {"initial", result.seconds_initial},
                    {"smoothing", result.seconds_smoothing},
                    {"untangle", result.seconds_untangle},
                    {"total", seconds_total}};
    j["iterations"] = result.iterations;
    j["converged"] = result.converged;
    j["best_iteration"] = result.best_iteration;
    j["initial_map"] = {
        {"chosen", result.initial.chosen},
        {"chosen_name", std::array{"latitude_longitude", "rotated_x",
                                   "rotated_y"}[static_cast<std::size_t>(result.initial.chosen)]},
        {"area_distortion", result.initial.area_distortion},
        {"length_distortion", result.initial.length_distortion},
        {"first_choice", result.first_initial_choice},
        {"north_pole", result.initial.north_pole},
        {"south_pole", result.initial.south_pole},
        {"date_line_vertices", result.initial.date_line_vertices}};
    j["initial"] = to_json(result.initial_metrics);
    j["final"] = to_json(result.final_metrics);
    j["refined_vertices"] = result.refined_object.num_vertices() > 0
                                ? result.refined_object.num_vertices()
                                : run.input_vertices;
    j["final_input"] = to_json(result.final_input_metrics);
    j["guards"] = {{"local_moves_refused", result.guard_rejections},
                   {"global_steps_shortened", result.global_steps_shortened},
                   {"global_steps_skipped", result.global_steps_skipped},
                   {"flips_untangled", result.untangled_flips},
                   {"regions_reembedded", result.untangle_regions},
                   {"kernel_moves", result.kernel_moves},
                   {"initial_restarts", result.initial_restarts}};
    nlohmann::ordered_json history = nlohmann::ordered_json::array();
    for (const CaldIteration& it : result.history) {
        history.push_back({{"iteration", it.iteration},
                           {"average_distortion", it.average_distortion},
                           {"area_distortion", it.area_distortion},
                           {"length_distortion", it.length_distortion},
                           {"flipped_triangles", it.flipped_triangles}});
    }
    j["history"] = history;
    const auto& o = request.cald;
    j["options"] = {{"global_smoothing", o.global_smoothing},
                    {"local_smoothing", o.local_smoothing},
                    {"init_only", o.init_only},
                    {"local_steps", o.local_steps},
                    {"max_iterations", o.max_iterations},
                    {"stop", to_string(o.stop)},
                    {"patience", o.patience},
                    {"cf_tolerance", o.cf_tolerance},
                    {"cf_log_fit", o.cf_log_fit},
                    {"degree", o.global.degree},
                    {"clamp", o.global.clamp},
                    {"grid", o.global.grid},
                    {"cf_grid", o.cf_grid},
                    {"global_fold_guard", o.global_fold_guard},
                    {"initial_rotations", o.initial.rotations},
                    {"initial_choice", to_string(o.initial.choice)},
                    {"max_edge", o.max_edge},
                    {"min_vertices", o.min_vertices}};
    return j;
}

}  // namespace cald::app
