// Based on: Nocedal 1980 (L-BFGS two-loop recursion); Neuberger 1997 (Sobolev gradients);
// Tutte 1963 / Floater 2003 (the start). See authalic.h.

#include "cald/param/authalic.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <future>
#include <memory>
#include <numbers>
#include <string>
#include <thread>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/param/authalic_energy.h"
#include "cald/param/authalic_prepared.h"
#include "cald/param/gauss_newton_metric.h"
#include "cald/param/progressive_map.h"
#include "cald/param/sobolev_metric.h"
#include "cald/param/sparse_cholesky.h"
#include "cald/param/threads.h"

namespace cald {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

double dot(const Vertices& a, const Vertices& b) { return (a.array() * b.array()).sum(); }

void project_to_tangent(const Vertices& points, Vertices& v) {
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
        const Eigen::RowVector3d x = points.row(i);
        v.row(i) -= v.row(i).dot(x) * x;
    }
}

Vertices retract(const Vertices& points, const Vertices& direction, double alpha) {
    Vertices moved = points + alpha * direction;
    for (Eigen::Index i = 0; i < moved.rows(); ++i) moved.row(i).normalize();
    return moved;
}

void check_options(const AuthalicOptions& options, const std::string& function) {
    if (!(options.shape_weight >= 0.0) || options.max_iterations < 0 || options.memory < 0 ||
        !(options.tolerance >= 0.0) || options.window < 1 || !(options.max_step > 0.0) ||
        !(options.preconditioner_shift > 0.0) || options.gauss_newton_after < 0 ||
        options.gauss_newton_refresh < 1 || options.gauss_newton_max_vertices < 0 ||
        options.gauss_newton_early_after < 0 || !(options.gauss_newton_early_energy >= 0.0) ||
        !(options.area_target == 0.0 ||
          (options.area_target >= 1.0 && std::isfinite(options.area_target))) ||
        options.area_target_rounds < 0) {
        throw InvalidArgumentError(
            function +
            ": options out of range (shape_weight >= 0, max_iterations >= 0, "
            "memory >= 0, tolerance >= 0, window >= 1, max_step > 0, preconditioner_shift > 0, "
            "gauss_newton_after >= 0, gauss_newton_refresh >= 1, gauss_newton_max_vertices >= 0, "
            "gauss_newton_early_after >= 0, gauss_newton_early_energy >= 0, "
            "area_target 0 or finite >= 1, area_target_rounds >= 0)");
    }
}

/// The checks every descent makes of its arguments before any work.
void check_start(const TriMesh& object, const Vertices& start, const AuthalicOptions& options,
                 const std::string& function) {
    check_options(options, function);
    if (start.rows() != object.num_vertices()) {
        throw InvalidArgumentError(function + ": the start has " + std::to_string(start.rows()) +
                                   " points for " + std::to_string(object.num_vertices()) +
                                   " vertices");
    }
}

/// Whether the descent changes to the Gauss-Newton metric at some point (authalic.h).
bool uses_gauss_newton(const TriMesh& object, const AuthalicOptions& options) {
    return object.num_vertices() <= options.gauss_newton_max_vertices &&
           options.max_iterations > options.gauss_newton_after;
}

/// A Gauss-Newton metric handed from one descent to the next (the area target's rounds): the
/// last one the descent before had. It refers to the faces and areas of the energy it was made
/// with (gauss_newton_metric.h), which must outlive it.
using CarriedMetric = std::unique_ptr<param_detail::GaussNewtonMetric>;

/// One descent from x. With `carried` not null: a Gauss-Newton metric that *carried holds is
/// used from the first iteration as it is, and updated on a schedule that starts there (with
/// this descent's shape weight); the descent's own Gauss-Newton metric, if it has one at the
/// end, is left in *carried. Returns whether it started on a carried metric.
bool descend(const TriMesh& object, const AuthalicEnergy& energy, Vertices x,
             const AuthalicOptions& options, const param_detail::SparseCholesky& metric,
             AuthalicResult& result, const std::string& function, bool with_metrics = true,
             CarriedMetric* carried = nullptr);

/// The early change to the Gauss-Newton metric (AuthalicOptions::gauss_newton_early_after)
/// only where the Sobolev factor has at most this many flops per entry (the analysis' counts):
/// the Gauss-Newton factor then has about twice as many, and an update costs about as much as
/// 20 iterations. Above it (the 13k striatum 71-80, the 13.8k bear 84, the 10k cortex 132) an
/// update costs 35-65 iterations: with the metric from iteration 20 (refreshed every 20),
/// session 12 measured the two striatums 1.20x and 1.41x slower and the bear 1.14x.
constexpr double kEarlyGaussNewtonFlops = 50.0;

/// descend(), then the area target's rounds (AuthalicOptions::area_target): each from the last
/// map, with a third of the last shape weight, on the Gauss-Newton metric of the descent before
/// where it had one (else on the same Sobolev metric, the object's alone, until the round makes
/// a Gauss-Newton metric of its own after gauss_newton_after iterations), within what is left
/// of max_iterations. Rounds that end short of the target are undone.
void descend_to_area_target(const TriMesh& object, const AuthalicEnergy& energy, Vertices x,
                            const AuthalicOptions& options,
                            const param_detail::SparseCholesky& metric, AuthalicResult& result,
                            const std::string& function) {
    // The rounds' energies live as long as the metric they may have made and handed on.
    std::deque<AuthalicEnergy> lighter;
    CarriedMetric carried;
    descend(object, energy, std::move(x), options, metric, result, function, true, &carried);
    result.shape_weight = options.shape_weight;
    const double target = options.area_target;
    // A descent that did not converge (its budget spent, or rounding) is not taken further, and
    // a weight of 0 has no angle term left to give way.
    if (!(target > 0.0) || options.area_target_rounds == 0 ||
        !(worst_area_distortion(result.final_metrics) > target) || !result.converged ||
        !(result.shape_weight > 0.0)) {
        return;
    }
    AuthalicResult first = result;
    for (int round = 0; round < options.area_target_rounds; ++round) {
        const double before = worst_area_distortion(result.final_metrics);
        const int left = options.max_iterations - result.iterations;
        if (!(before > target) || left <= 0) break;  // every kept descent converged
        AuthalicOptions o = options;
        o.shape_weight = result.shape_weight / 3.0;
        o.max_iterations = left;
        o.gauss_newton_early_after = o.gauss_newton_after;  // authalic.h
        const int offset = result.iterations;
        if (options.progress) {
            o.progress = [&options, offset](const AuthalicProgress& p) {
                options.progress({p.iteration + offset, p.energy});
            };
        }
        // Only the energy of a carried metric is still referred to; without one (meshes above
        // gauss_newton_max_vertices, 44 bytes a face each) the earlier ones go.
        if (!carried) lighter.clear();
        lighter.emplace_back(object, o.shape_weight);
        AuthalicResult next;
        const bool carries = descend(object, lighter.back(), result.points, o, metric, next,
                                     function, true, &carried);
        result.seconds_optimise += next.seconds_optimise;
        result.seconds_gauss_newton += next.seconds_gauss_newton;
        ++result.area_target_rounds;
        result.area_target_rounds_carried += carries ? 1 : 0;
        // A round that does not converge (its share of max_iterations spent, or rounding) or
        // does not lower the area distortion ends the rounds, short of the target.
        if (!next.converged || !(worst_area_distortion(next.final_metrics) < before)) break;
        for (std::size_t k = 1; k < next.history.size(); ++k) {
            AuthalicIteration it = next.history[k];
            it.iteration += offset;
            result.history.push_back(it);
        }
        result.points = std::move(next.points);
        result.final_metrics = next.final_metrics;
        result.certificate = next.certificate;
        result.iterations += next.iterations;
        result.converged = next.converged;
        result.stop_reason = next.stop_reason;
        result.folding_steps_refused += next.folding_steps_refused;
        result.restarts += next.restarts;
        result.gauss_newton_updates += next.gauss_newton_updates;
        if (result.gauss_newton_refused.empty()) {
            result.gauss_newton_refused = next.gauss_newton_refused;
        }
        result.shape_weight = o.shape_weight;
    }
    if (worst_area_distortion(result.final_metrics) <= target) return;
    // Short of the target: the angles are not given up for nothing, and the first descent's
    // map stands (the limbed knight's two rounds once reached Ca 1.046 of 1.083 for Cs 3.085,
    // above the 3.011 of its CALD map).
    const int tried = result.area_target_rounds;
    const double seconds = result.seconds_optimise, seconds_gn = result.seconds_gauss_newton;
    result = std::move(first);
    result.seconds_optimise = seconds;
    result.seconds_gauss_newton = seconds_gn;
    result.area_target_rounds_undone = tried;
}

}  // namespace

AuthalicResult authalic_map(const GenusZeroMesh& mesh, const AuthalicOptions& options) {
    check_options(options, "authalic_map");
    AuthalicResult result;
    const TriMesh& object = mesh.mesh();
    const auto t0 = Clock::now();
    // The metric is factored on a second thread while the start is built: the collapse
    // hierarchy and the vertex splits are serial. (The start factors its levels' metrics on a
    // thread of its own, and its level descents run their energy loops on two threads, so for
    // a while there are four.) With no thread to spare (threads.h), or work_ahead false, it is
    // factored in get(), after the start, on this thread (authalic.h; threads.h's
    // ahead_or_in_turn).
    const bool ahead = options.work_ahead && param_detail::threads_to_spare();
    const AuthalicEnergy energy(object, options.shape_weight);
    const std::thread::id caller = std::this_thread::get_id();
    auto metric = std::async(param_detail::ahead_or_in_turn(ahead), [&] {
        param_detail::FactoredMetric m = param_detail::factor_sobolev_metric(
            object, energy.object_areas(), options.preconditioner_shift, "authalic_map");
        // On a thread of its own, the factorisation's temporaries (the ordering's graphs, the
        // assembly) were freed in that thread's malloc arena, which the descent's thread does
        // not draw on (threads.h). In turn, they are the descent's thread's to reuse.
        if (std::this_thread::get_id() != caller) param_detail::trim_free_memory();
        return m;
    });
    Vertices x;
    if (options.start_method == AuthalicStart::progressive) {
        ProgressiveMapOptions o = options.progressive;
        o.shape_weight = options.shape_weight;
        o.prepare_levels_ahead = o.prepare_levels_ahead && ahead;
        ProgressiveMap start = progressive_sphere_map(mesh, o);
        result.start_projection = "progressive";
        result.start_levels = start.levels;
        result.start_level_iterations = start.level_iterations;
        result.start_rescues = start.rescues;
        result.start_relaxed_splits = start.relaxed_splits;
        result.start_batched_splits = start.batched_splits;
        result.start_seconds_hierarchy = start.seconds_hierarchy;
        result.start_seconds_splits =
            start.seconds_refine - start.seconds_levels - start.seconds_level_preparation;
        result.start_seconds_levels = start.seconds_levels;
        result.start_seconds_level_preparation = start.seconds_level_preparation;
        x = std::move(start.points);
    } else {
        TutteMap start = tutte_sphere_map(mesh, options.start);
        result.puncture = start.puncture;
        result.start_projection = start.projection;
        result.start_branches = start.branches;
        result.start_untangled_faces = start.untangled_faces;
        x = std::move(start.points);
    }
    result.initial_metrics = distortion_metrics(object, x);
    result.seconds_start = seconds_since(t0);
    result.worked_ahead = param_detail::runs_ahead(metric);
    const auto t1 = Clock::now();
    const param_detail::FactoredMetric factored = metric.get();
    result.seconds_factor = factored.seconds;
    result.seconds_factor_wait = seconds_since(t1);
    descend_to_area_target(object, energy, std::move(x), options, *factored.factor, result,
                           "authalic_map");
    return result;
}

AuthalicResult authalic_descent(const TriMesh& object, Vertices start,
                                const AuthalicOptions& options) {
    check_start(object, start, options, "authalic_descent");
    const MapCertificate c = certify_spherical_map(object.F, start);
    if (!c.bijective()) {
        throw InvalidArgumentError("authalic_descent: the start is not a bijection (" +
                                   std::to_string(c.folded_faces) + " folded faces, first face " +
                                   std::to_string(c.first_folded) + ", degree " +
                                   std::to_string(c.degree) + ")");
    }
    AuthalicResult result;
    result.start_projection = "given";
    result.initial_metrics = distortion_metrics(object, start);
    const AuthalicEnergy energy(object, options.shape_weight);
    const param_detail::FactoredMetric factored = param_detail::factor_sobolev_metric(
        object, energy.object_areas(), options.preconditioner_shift, "authalic_descent");
    result.seconds_factor = factored.seconds;
    result.seconds_factor_wait = factored.seconds;
    descend_to_area_target(object, energy, std::move(start), options, *factored.factor, result,
                           "authalic_descent");
    return result;
}

AuthalicResult param_detail::authalic_descent_prepared(const TriMesh& object,
                                                       const AuthalicEnergy& energy,
                                                       const SparseCholesky& metric, Vertices start,
                                                       const AuthalicOptions& options) {
    const std::string function = "authalic_descent_prepared";
    check_start(object, start, options, function);
    AuthalicResult result;
    result.start_projection = "given";
    descend(object, energy, std::move(start), options, metric, result, function, false);
    return result;
}

namespace {

bool descend(const TriMesh& object, const AuthalicEnergy& energy, Vertices x,
             const AuthalicOptions& options, const param_detail::SparseCholesky& metric,
             AuthalicResult& result, const std::string& function, bool with_metrics,
             CarriedMetric* carried) {
    const auto t0 = Clock::now();
    Vertices g;
    double e = energy.value_and_gradient(x, g);
    // The Gauss-Newton metric, from iteration gauss_newton_after + 1 on (authalic.h). It is
    // made when the descent gets there (on a thread beside the start, its analysis slowed the
    // start of the many descents that end before).
    std::unique_ptr<param_detail::GaussNewtonMetric> gauss_newton;
    bool use_gauss_newton = uses_gauss_newton(object, options);
    // Iteration of the next update (long: gauss_newton_after and the refresh may be INT_MAX),
    // and of the first, from which the stop test's window holds only Gauss-Newton iterations.
    long long next_update = static_cast<long long>(options.gauss_newton_after) + 1;
    // And of the last update (-1: none in this descent; a carried metric counts as older than
    // any window), and the iteration from which the stop test's window must run under the
    // Gauss-Newton metric to drop its area clause: first_update, or later where the stop test
    // asked for a fresh metric (below).
    long long first_update = 0, last_update = -1, judged_from = 0;
    int updates = 0;  // this descent's factorisations of the metric
    const bool carries = carried != nullptr && *carried;
    if (carries) {
        // A metric carried from the last descent is used as it is, from the first iteration
        // (authalic.h, area_target), and updated with this descent's weight on a schedule that
        // starts here. (Counting the last descent's iterations since its update, so that a
        // stale one is updated at once, cost one more factorisation on each of the ten shared
        // meshes with rounds: 1.00-1.16x their time, for Ca lower by at most 0.003.)
        gauss_newton = std::move(*carried);
        gauss_newton->set_shape_weight(options.shape_weight);
        use_gauss_newton = true;
        next_update =
            1 + static_cast<long long>(std::max(options.gauss_newton_refresh,
                                                gauss_newton->solves_per_factorisation()));
    }
    // A descent still far from its end after gauss_newton_early_after iterations changes then,
    // where the Gauss-Newton metric is cheap to factor (authalic.h).
    const bool early_gauss_newton =
        use_gauss_newton && options.gauss_newton_early_after < options.gauss_newton_after &&
        metric.factor_flops() <= kEarlyGaussNewtonFlops * metric.factor_entries();
    const auto precondition = [&](const Vertices& v) -> Vertices {
        if (gauss_newton) return gauss_newton->solve(v);
        return metric.solve(v);
    };
    // One solve per iteration: the metric's inverse is linear, so P^-1 of the two-loop's q is
    // P^-1 g minus the pairs' multiples of P^-1 y, and P^-1 y is the difference of the P^-1 g
    // of the pair's two iterates.
    Vertices pg = precondition(g);
    struct Pair {
        Vertices s, y, py;  // step, gradient change, P^-1 of the gradient change
        double rho;         // 1 / s.y
    };
    std::deque<Pair> pairs;
    result.history.push_back({0, e, 0.0});
    // A certified start can still hold a face whose corners are (nearly) on one great circle,
    // which the energy does not admit (authalic_face.h): it is returned as it is, unimproved.
    // The progressive start never makes one.
    const int iterations = std::isfinite(e) ? options.max_iterations : 0;
    result.stop_reason = std::isfinite(e) ? "max_iterations" : "start_not_admitted";
    const auto w = static_cast<std::size_t>(options.window);
    const double nearly_authalic = 0.01 * 4.0 * std::numbers::pi;  // the stop test's area clause
    for (int it = 1; it <= iterations; ++it) {
        if (early_gauss_newton && !gauss_newton && it == options.gauss_newton_early_after + 1 &&
            e > options.gauss_newton_early_energy) {
            next_update = it;
        }
        if (use_gauss_newton && !gauss_newton && it == next_update && result.history.size() > w) {
            // A Sobolev descent near its end (its energy falling by at most twice the tolerance
            // over the window, with the area nearly preserved) is left to end: the first
            // update costs a pattern, an analysis and a factorisation (0.3 s at 10k vertices),
            // more than the few iterations it would save. It is asked again next iteration.
            const double fall = result.history[result.history.size() - 1 - w].energy - e;
            if (fall <= 2.0 * options.tolerance * std::abs(e) &&
                energy.area_value(x) <= nearly_authalic) {
                ++next_update;
            }
        }
        if (use_gauss_newton && it == next_update) {
            // A new metric: the pairs' P^-1 y were made with the old one.
            const auto t_update = Clock::now();
            try {
                if (!gauss_newton) {
                    gauss_newton = std::make_unique<param_detail::GaussNewtonMetric>(
                        object, energy, options.shape_weight, function);
                    first_update = it;
                }
                gauss_newton->update(x);
                last_update = it;
                ++updates;
                next_update =
                    it + static_cast<long long>(std::max(options.gauss_newton_refresh,
                                                         gauss_newton->solves_per_factorisation()));
            } catch (const NumericalError& error) {
                // Not definite (rounding, on faces squeezed far below their object area), or
                // too large: the descent goes on with the Sobolev metric, which is definite by
                // construction, and the result says why.
                gauss_newton.reset();
                use_gauss_newton = false;
                result.gauss_newton_refused = error.what();
            }
            pairs.clear();
            pg = precondition(g);
            result.seconds_gauss_newton += seconds_since(t_update);
        }
        // Two-loop recursion with H0 = gamma P^-1.
        Vertices r = pg;
        std::vector<double> alpha(pairs.size());
        {
            Vertices q = g;  // gone before the line search's points and gradients come
            for (std::size_t j = pairs.size(); j-- > 0;) {
                alpha[j] = pairs[j].rho * dot(pairs[j].s, q);
                q -= alpha[j] * pairs[j].y;
                r -= alpha[j] * pairs[j].py;
            }
        }
        if (!pairs.empty()) {
            // y . P^-1 y is positive in exact arithmetic; P^-1 y as a difference of two solves
            // carries their rounding, so on a tiny step it is checked.
            const Pair& last = pairs.back();
            const double ypy = dot(last.y, last.py);
            if (ypy > 0.0) r *= dot(last.s, last.y) / ypy;
        }
        for (std::size_t j = 0; j < pairs.size(); ++j) {
            const double beta = pairs[j].rho * dot(pairs[j].y, r);
            r += (alpha[j] - beta) * pairs[j].s;
        }
        Vertices d = std::move(r);
        d = -d;
        project_to_tangent(x, d);
        double slope = dot(g, d);
        if (!(slope < 0.0)) {
            ++result.restarts;
            pairs.clear();
            d = -pg;
            project_to_tangent(x, d);
            slope = dot(g, d);
            if (!(slope < 0.0)) {  // no descent direction: a critical point
                result.stop_reason = "critical_point";
                break;
            }
        }
        const double largest = d.rowwise().norm().maxCoeff();
        double step = std::min(1.0, options.max_step / largest);
        // The trial's gradient is computed with its energy: nearly every first trial is
        // accepted, so evaluating the energy alone first would cost a second pass.
        Vertices trial, g_new;
        double e_trial = 0.0;
        bool accepted = false;
        for (int halving = 0; halving < 40; ++halving, step *= 0.5) {
            trial = retract(x, d, step);
            e_trial = energy.value_and_gradient(trial, g_new);
            if (!std::isfinite(e_trial)) {
                ++result.folding_steps_refused;
                continue;
            }
            if (e_trial <= e + 1e-4 * step * slope) {
                accepted = true;
                break;
            }
        }
        if (!accepted) {  // the line search found no decrease: converged to rounding
            result.stop_reason = "no_decrease";
            break;
        }
        Vertices pg_new = precondition(g_new);
        Vertices s = trial - x;
        Vertices y = g_new - g;
        const double sy = dot(s, y);
        if (sy > 1e-300) {
            // The oldest pair goes before the new one comes: at 1M vertices a pair is 72 MB.
            if (static_cast<int>(pairs.size()) >= options.memory && !pairs.empty()) {
                pairs.pop_front();
            }
            if (options.memory > 0) {
                pairs.push_back({std::move(s), std::move(y), pg_new - pg, 1.0 / sy});
            }
        }
        pg = std::move(pg_new);
        x = std::move(trial);
        g = std::move(g_new);
        e = e_trial;
        result.iterations = it;
        result.history.push_back({it, e, step});
        if (options.progress) options.progress({it, e});
        if (result.history.size() > w) {
            // Converged: the energy falls by less than the tolerance over the window, and,
            // unless the whole window ran under the Gauss-Newton metric, the area is nearly
            // preserved (mean log^2 ratio below 0.01, Ca about 1.1 or less), so that the slow
            // opening of a squeezed limb under the Sobolev metric is not taken for the end (the
            // Gauss-Newton metric follows the map, and opens limbs as fast as the rest: camel
            // 2522 iterations with this clause, 300-400 without); or it falls by less than 1e-6
            // of itself: a stall, whatever the map.
            const double before = result.history[result.history.size() - 1 - w].energy;
            const double fall = before - e;
            const bool stall = fall <= 1e-6 * std::abs(e);
            const bool window_gauss_newton =
                gauss_newton &&
                it - std::max(first_update, judged_from) >= static_cast<long long>(w);
            const bool slow = fall <= options.tolerance * std::abs(e);
            // A Gauss-Newton metric older than the window is no proof of the end where the area
            // is still far from preserved: the map has moved away from it, and its steps, cut by
            // the line search to 1/16-1/1000, fall slowly. It is updated at the next iteration,
            // and the area clause comes back until a whole window has run on the new metric:
            // the end is judged on it. (Camel, from a start whose placements stopped early,
            // ended so at Ca 1.158 after 88 iterations on its metric of iteration 21, and its
            // area target's rounds were then undone. The knight ended so at 1.090.) Where the
            // update fails, the descent goes on under the Sobolev metric, with the area clause.
            // Not where the budget cannot hold the window after the update: the descent would
            // then spend it and end unconverged, where it now ends as it did before the rule.
            if (slow && !stall && window_gauss_newton &&
                it + 1 + static_cast<long long>(w) <= iterations &&
                it - last_update > static_cast<long long>(w) &&
                energy.area_value(x) > nearly_authalic) {
                next_update = it + 1;
                judged_from = it + 1;
                continue;
            }
            if (stall ||
                (slow && (window_gauss_newton || energy.area_value(x) <= nearly_authalic))) {
                result.converged = true;
                result.stop_reason = stall ? "stall" : "tolerance";
                break;
            }
        }
    }
    result.seconds_optimise = seconds_since(t0);
    result.gauss_newton_updates = updates;
    if (carried != nullptr) *carried = std::move(gauss_newton);
    result.certificate = certify_spherical_map(object.F, x);
    if (!result.certificate.bijective()) {
        // Every accepted step had a finite energy, which implies the certificate; this would
        // be a bug, not a property of the input.
        throw NumericalError(function + ": internal error: the map lost bijectivity (" +
                             std::to_string(result.certificate.folded_faces) + " folded faces)");
    }
    if (with_metrics) result.final_metrics = distortion_metrics(object, x);
    result.points = std::move(x);
    return carries;
}

}  // namespace
}  // namespace cald

namespace cald {

const char* to_string(AuthalicStart start) {
    switch (start) {
        case AuthalicStart::progressive:
            return "progressive";
        case AuthalicStart::tutte:
            return "tutte";
    }
    return "unknown";
}

}  // namespace cald
