// Based on: Shen & Makedon 2006, Section 2.4.

#include "cald/param/cald.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/core/sphere.h"
#include "cald/core/subdivide.h"
#include "cald/param/area_ratio.h"
#include "cald/param/local_smoothing.h"
#include "cald/param/untangle.h"

namespace cald {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::size_t count_folded(const TriMesh& mesh, const Vertices& sphere) {
    const Eigen::VectorXd area = spherical_face_areas(sphere, mesh.F);
    return static_cast<std::size_t>((area.array() <= 0.0).count());
}

/// Vertices of the triangles folded on the sphere (non-positive spherical area).
std::vector<int> folded_vertices(const TriMesh& mesh, const Vertices& sphere) {
    const Eigen::VectorXd area = spherical_face_areas(sphere, mesh.F);
    std::vector<char> mark(static_cast<std::size_t>(mesh.num_vertices()), 0);
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        if (!(area(f) > 0.0)) {
            for (int k = 0; k < 3; ++k) mark[mesh.F(f, k)] = 1;
        }
    }
    std::vector<int> out;
    for (std::size_t v = 0; v < mark.size(); ++v) {
        if (mark[v]) out.push_back(static_cast<int>(v));
    }
    return out;
}

/// Local sweeps over the vertices of folded triangles until none is left, at most `passes`
/// times (the guarded local moves never add a fold, so this only removes them).
LocalSmoothingStats sweep_folds(const LocalSmoother& local, const TriMesh& mesh, Vertices& points,
                                int passes, const std::function<void(int)>& after_pass = {}) {
    LocalSmoothingStats total;
    for (int pass = 0; pass < passes; ++pass) {
        const std::vector<int> around = folded_vertices(mesh, points);
        if (around.empty()) break;
        const LocalSmoothingStats stats = local.sweep(points, around);
        total.moved += stats.moved;
        total.guard_rejections += stats.guard_rejections;
        total.kernel_moves += stats.kernel_moves;
        if (after_pass) after_pass(pass + 1);
    }
    return total;
}

CaldResult map_mesh(const GenusZeroMesh& mesh, const CaldOptions& options);

}  // namespace

CaldResult cald_map(const GenusZeroMesh& input, const CaldOptions& options) {
    if (options.local_steps < 0 || options.max_iterations < 0 || options.patience < 1 ||
        options.cf_grid < 2 || options.untangle_passes < 0 || options.max_edge < 0.0 ||
        options.min_vertices < 0 || !(options.cf_tolerance >= 0.0 && options.cf_tolerance < 1.0) ||
        !(options.stretch_target >= 1.0) || !(options.stretch_tolerance >= 0.0)) {
        throw InvalidArgumentError(
            "cald_map: need local_steps >= 0, max_iterations >= 0, patience >= 1, cf_grid >= 2, "
            "max_edge >= 0, min_vertices >= 0, 0 <= cf_tolerance < 1, stretch_target >= 1, "
            "stretch_tolerance >= 0");
    }
    // Preprocessing: the edge limit is in units of the object scaled to area 4 pi.
    const double scale = std::sqrt(4.0 * std::numbers::pi / surface_area(input.mesh()));
    const double limit =
        options.max_edge > 0.0 ? options.max_edge / scale : std::numeric_limits<double>::infinity();
    TriMesh refined = refine_mesh(input.mesh(), limit, options.min_vertices);
    if (refined.num_vertices() == input.mesh().num_vertices()) return map_mesh(input, options);

    const GenusZeroMesh fine(std::move(refined));
    CaldResult result = map_mesh(fine, options);
    result.refined_object = fine.mesh();
    result.refined_points = result.points;
    result.points = result.refined_points.topRows(input.mesh().num_vertices());
    // The input's own triangles on the sphere: untangle any that the restriction folds.
    const LocalSmoother local(input);
    if (!options.init_only) {
        result.kernel_moves +=
            sweep_folds(local, input.mesh(), result.points, options.untangle_passes).kernel_moves;
    }
    result.final_input_metrics = distortion_metrics(input.mesh(), result.points);
    return result;
}

namespace {

/// The framework from a given initial map: every field but `initial` and `seconds_initial`.
CaldResult smooth_map(const GenusZeroMesh& mesh, const CaldOptions& options, Vertices points) {
    const TriMesh& object = mesh.mesh();
    const auto report = [&](const char* stage, int iteration, double cf) {
        if (options.progress) options.progress(CaldProgress{stage, iteration, cf});
    };
    CaldResult result;
    result.initial_metrics = distortion_metrics(object, points);
    auto start = std::chrono::steady_clock::now();
    const EqualAreaGrid cf_grid(options.global.degree, options.cf_grid);
    const auto average_distortion = [&](const Vertices& p) {
        const Eigen::VectorXd ratio = area_scaling_ratio(object, mesh.topology(), p);
        if (options.cf_log_fit) {
            return cf_grid.average_log_distortion(
                area_ratio_expansion(p, ratio.array().log().matrix(), options.global.degree));
        }
        return cf_grid.average_distortion(area_ratio_expansion(p, ratio, options.global.degree));
    };
    double best_cf = average_distortion(points);
    result.history.push_back({0, best_cf, result.initial_metrics.area_distortion,
                              result.initial_metrics.length_distortion,
                              result.initial_metrics.flipped_triangles});
    report("initial", 0, best_cf);

    start = std::chrono::steady_clock::now();
    const LocalSmoother local(mesh);
    const GlobalSmoother global(options.global);
    // Folds left by Algorithm 1 are swept away first: the guarded steps never add folds, so
    // folds present at the start would otherwise only be removed at the end.
    if (!options.init_only) {
        result.kernel_moves +=
            sweep_folds(local, object, points, options.untangle_passes).kernel_moves;
    }
    Vertices best = points;
    std::size_t best_folds = count_folded(object, points);
    // The measure of the stop test, and the least value seen of it: C_F (the paper's), or the
    // mean stretch Cs (the original implementation's).
    const bool by_stretch = options.stop == CaldStop::mean_stretch;
    double best_measure = by_stretch ? result.initial_metrics.length_distortion : best_cf;
    double best_kept = best_measure;
    const bool smoothing =
        !options.init_only && (options.global_smoothing || options.local_smoothing);
    int since_better = 0;
    LocalSmoother::Memory memory;
    for (int it = 1; smoothing && it <= options.max_iterations; ++it) {
        if (options.global_smoothing) {
            memory.invalidate();
            // Guard: a global step that folds more triangles than it found is shortened
            // (halved up to three times, then skipped), so it cannot undo the bijectivity the
            // local steps maintain.
            const Vertices moved = global.step(object, mesh.topology(), points);
            const std::size_t folded = count_folded(object, points);
            double step = 1.0;
            Vertices trial = moved;
            while (options.global_fold_guard && count_folded(object, trial) > folded &&
                   step > 0.125) {
                step /= 2.0;
                trial = (1.0 - step) * points + step * moved;
                normalize_rows(trial);
            }
            if (options.global_fold_guard && count_folded(object, trial) > folded) {
                ++result.global_steps_skipped;
            } else {
                if (step < 1.0) ++result.global_steps_shortened;
                points = std::move(trial);
            }
        }
        if (options.local_smoothing) {
            for (int s = 0; s < options.local_steps; ++s) {
                const LocalSmoothingStats stats = local.sweep(points, memory);
                result.guard_rejections += stats.guard_rejections;
                result.kernel_moves += stats.kernel_moves;
            }
        }
        if (!options.global_fold_guard) {
            memory.invalidate();
            result.kernel_moves +=
                sweep_folds(local, object, points, options.untangle_passes).kernel_moves;
        }
        const double cf = average_distortion(points);
        const DistortionMetrics m = distortion_metrics(object, points, {.angle_distortion = false});
        result.history.push_back(
            {it, cf, m.area_distortion, m.length_distortion, m.flipped_triangles});
        result.iterations = it;
        report("iteration", it, cf);
        // The stop test is the paper's (C_F has not decreased for `patience` iterations) or
        // the original's (on Cs); the map kept is the one with the least of that measure among
        // those with the fewest folds.
        const double measure = by_stretch ? m.length_distortion : cf;
        const bool fewer_folds = m.flipped_triangles < best_folds;
        if (fewer_folds || (m.flipped_triangles == best_folds && measure < best_kept)) {
            best = points;
            best_folds = m.flipped_triangles;
            best_kept = measure;
            result.best_iteration = it;
        }
        const bool decreased = by_stretch ? measure < best_measure - options.stretch_tolerance
                                          : measure < best_measure * (1.0 - options.cf_tolerance);
        best_cf = std::min(best_cf, cf);
        if (by_stretch && measure < options.stretch_target) {
            result.converged = true;
            break;
        }
        if (decreased) {
            best_measure = measure;
            since_better = 0;
        } else if (++since_better >= options.patience) {
            result.converged = true;
            break;
        }
    }
    result.seconds_smoothing = seconds_since(start);

    // Bijectivity: sweep around any folded triangle until none is left (local moves never
    // create folds, so this only removes them).
    start = std::chrono::steady_clock::now();
    const std::size_t flips_before = count_folded(object, best);
    if (!options.init_only) {
        result.kernel_moves +=
            sweep_folds(local, object, best, options.untangle_passes, [&](int pass) {
                report("untangle", pass, best_cf);
            }).kernel_moves;
    }
    if (!options.init_only && count_folded(object, best) > 0) {
        // Folds the local moves could not undo: re-embed the regions around them (Tutte, in a
        // gnomonic chart), then let the guarded local steps relax the re-embedded regions.
        result.untangle_regions = untangle(mesh, best).regions;
        for (int s = 0; s < options.local_steps; ++s) {
            result.kernel_moves += local.sweep(best).kernel_moves;
        }
    }
    result.final_metrics = distortion_metrics(object, best);
    result.untangled_flips =
        flips_before - std::min(flips_before, result.final_metrics.flipped_triangles);
    result.seconds_untangle = seconds_since(start);
    result.points = std::move(best);
    result.final_input_metrics = result.final_metrics;
    return result;
}

CaldResult map_mesh(const GenusZeroMesh& mesh, const CaldOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    InitialMap initial = initial_map(mesh, options.initial);
    const double seconds_initial = seconds_since(start);
    CaldResult result = smooth_map(mesh, options, initial.points);
    // Bijectivity, last resort: a run that ends with folds is repeated from the other maps of
    // Algorithm 1 (in order of their Ca), and the run with the fewest folds is kept (then the
    // least Ca). Runs that end unfolded, nearly all of them, never come here.
    if (!options.init_only && result.final_metrics.flipped_triangles > 0) {
        std::vector<int> others;
        for (int k = 0; k < 3; ++k) {
            if (k != initial.chosen && initial.area_distortion[k] > 0.0) others.push_back(k);
        }
        std::sort(others.begin(), others.end(), [&](int a, int b) {
            return initial.area_distortion[a] < initial.area_distortion[b];
        });
        const int first = initial.chosen;
        std::size_t restarts = 0;
        for (const int k : others) {
            if (result.final_metrics.flipped_triangles == 0) break;
            CaldResult other = smooth_map(mesh, options, initial.variants[k]);
            ++restarts;
            other.seconds_smoothing += result.seconds_smoothing;
            other.seconds_untangle += result.seconds_untangle;
            const bool better =
                other.final_metrics.flipped_triangles < result.final_metrics.flipped_triangles ||
                (other.final_metrics.flipped_triangles == result.final_metrics.flipped_triangles &&
                 other.final_metrics.area_distortion < result.final_metrics.area_distortion);
            if (better) {
                result = std::move(other);
                initial.chosen = k;
            } else {
                result.seconds_smoothing = other.seconds_smoothing;
                result.seconds_untangle = other.seconds_untangle;
            }
        }
        result.initial_restarts = restarts;
        result.first_initial_choice = first;
        if (initial.chosen != first) initial.points = initial.variants[initial.chosen];
    }
    result.initial = std::move(initial);
    result.seconds_initial = seconds_initial;
    return result;
}

}  // namespace

}  // namespace cald

namespace cald {

const char* to_string(CaldStop stop) {
    switch (stop) {
        case CaldStop::average_distortion:
            return "cf";
        case CaldStop::mean_stretch:
            return "mean-stretch";
    }
    return "unknown";
}

}  // namespace cald
