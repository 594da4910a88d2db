#pragma once
// The authalic map: a spherical map that is a bijection at every step and close to
// area-preserving, with angles kept by a conformal term. cald's default method.
//
// 1. Start: the coarse-to-fine map of progressive_map.h, one-to-one at every vertex split and
//    optimised level by level; or (start_method) a Tutte embedding of the mesh cut along a tree,
//    carried to the sphere (tutte_map.h). Either is certified one-to-one.
// 2. Minimise the energy of authalic_energy.h over the points on the sphere by L-BFGS (Nocedal
//    1980), preconditioned by the object's positive cotangent Laplacian plus its mass matrix, a
//    Sobolev metric (Neuberger 1997; Kovalsky, Galun & Lipman 2016 use the same proxy). The
//    Laplacian is factored once by CHOLMOD (sparse_cholesky.h; on a second thread while the
//    start is built, since it depends on the object alone, where there is a thread to spare:
//    work_ahead) and each iteration costs one solve
//    with three right-hand sides (P^-1 of the new gradient; the two-loop's P^-1 q and the scale of
//    the initial inverse Hessian follow from the P^-1 y kept with each pair). A descent that has
//    not ended after 80 iterations changes to the Gauss-Newton metric of gauss_newton_metric.h
//    (on meshes up to 20k vertices), which follows the map and is refactored every 80
//    iterations or more.
// 3. Every trial step is retracted to the sphere and accepted only if the energy is finite (no
//    face folds or comes near a great circle, and the faces cover the sphere once) and falls
//    enough (Armijo); otherwise it is halved. So every iterate, and the result, carries the
//    certificate of bijectivity.h, by construction rather than by a final repair.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "cald/core/genus_zero_mesh.h"
#include "cald/param/bijectivity.h"
#include "cald/param/metrics.h"
#include "cald/param/progressive_map.h"
#include "cald/param/tutte_map.h"

namespace cald {

struct AuthalicProgress {
    int iteration = 0;
    double energy = 0.0;
};

/// Which certified start the descent begins from.
enum class AuthalicStart {
    /// Coarse to fine, one vertex split at a time (progressive_map.h): the default. It has no
    /// embedding for rounding to crowd, and its start is close to area-preserving already, so
    /// the descent needs fewer iterations.
    progressive,
    /// A Tutte embedding cut along a tree (tutte_map.h); NumericalError where rounding defeats
    /// it (thin, branching limbs squeezed below double precision).
    tutte,
};

/// "progressive" or "tutte", as `cald map --start` spells them.
[[nodiscard]] const char* to_string(AuthalicStart start);

struct AuthalicOptions {
    /// mu: weight of the conformal term against the area term. Larger keeps angles (and the
    /// length distortion Cs) better at the cost of area distortion Ca.
    double shape_weight = 0.01;
    int max_iterations = 5000;
    /// Stop when the energy has fallen by less than this fraction over `window` iterations and
    /// the area is nearly preserved (mean log^2 area ratio below 0.01; the second condition is
    /// dropped once the whole window ran under the Gauss-Newton metric; but where that metric
    /// is older than the window (a carried one counts as older) and the area is not nearly
    /// preserved, it is updated instead, and the second condition holds again until a whole
    /// window has run on the new metric: the end is judged on it; not where the budget left,
    /// max_iterations, cannot hold that window);
    /// a fall below 1e-6 of the energy stops the descent in any case. (Measured in session 8, with
    /// the Sobolev metric throughout: on the 50 shared meshes up to 15k vertices, 1e-3 instead took
    /// 39% more iterations for a median 0.18% lower Cs and Ca lower by a median 0.001.)
    double tolerance = 3e-3;
    int window = 10;
    int memory = 8;  ///< L-BFGS pairs kept
    /// Largest move of a point in one step, radians (a trust cap on the first steps).
    double max_step = 0.25;
    /// Weight of the mass matrix in the preconditioner L + delta M.
    double preconditioner_shift = 1.0;
    /// After this many iterations, the metric is the Gauss-Newton one of gauss_newton_metric.h,
    /// updated every gauss_newton_refresh iterations, or less often where one factorisation
    /// costs more solves than that, and also where the stop test asks for a fresh one
    /// (tolerance), with the L-BFGS pairs dropped at each update; this on meshes
    /// of at most gauss_newton_max_vertices vertices (0: the Sobolev metric throughout), and not
    /// while a Sobolev descent is near its end (authalic.cpp). Before it, and on larger meshes,
    /// the Sobolev metric. Descents that end within gauss_newton_after iterations (most meshes,
    /// which the start leaves close to the end) never pay for its factorisations, unless the
    /// early change below makes it sooner; the long
    /// ones, where limbs squeezed on the sphere open slowly, take several times fewer
    /// iterations. bench_map on the 50 shared meshes up to 15k vertices, against the Sobolev
    /// metric throughout: 28.12 -> 21.08 s, 17,962 -> 7,023 iterations; faster on 24 of 50
    /// (dino 8.3x, knight 5.4x, camel 2.8x), slower by up to 1.7x on some (the 13k striatum,
    /// whose factor fills in much); Ca and Cs no worse on 47, and on the other three (camel,
    /// dino, knight) Ca up by 0.01. Updating every 20 instead of 80 gave 1.18x instead of 1.33x,
    /// and those three their Sobolev Ca; after 30 or 150 instead of 80, less gain.
    int gauss_newton_after = 80;
    int gauss_newton_refresh = 80;
    long gauss_newton_max_vertices = 20000;
    /// A descent whose energy is still above gauss_newton_early_energy after
    /// gauss_newton_early_after iterations changes to the Gauss-Newton metric then (or at the
    /// next iteration that the near-the-end test above lets through), on meshes where that
    /// metric is cheap to factor (authalic.cpp: the Sobolev factor's flops per entry, a property
    /// of the object). Such descents are the long ones: on the 50 shared meshes up to 15k
    /// vertices at the default shape weight, every descent above 0.3 at iteration 20 (2.4% of
    /// 4 pi, the energy's scale; a larger shape weight raises every energy, and this with it)
    /// took 100-650 iterations, every one below 0.1 at most 120. Without the area target: 6,964
    /// -> 6,272 iterations in all, Cs up by at most 2% (the arm 2.600 -> 2.656), the knight's Ca
    /// 1.083 -> 1.090; with it, 0.98x the time in all, 0.85-0.98x on 14 of the 16 meshes it
    /// changes (scratch driver, session 13). Off where the Gauss-Newton metric is
    /// (gauss_newton_after at or above max_iterations, or a larger mesh), where
    /// gauss_newton_early_after is at or above gauss_newton_after, and in the area target's rounds,
    /// which start from a converged map (session 13: there, on a fresh metric, it stopped camel's
    /// rounds short of the target); a round starts on the metric carried from the descent before
    /// instead, where there is one (area_target).
    int gauss_newton_early_after = 20;
    double gauss_newton_early_energy = 0.3;
    /// Area first. If the converged map's area distortion (the larger of Ca, eq. 3 of Shen &
    /// Makedon 2006, and Ca_obj) is above area_target, the descent goes on from that map with a
    /// third of the shape weight, up to area_target_rounds times, until it is met (a round that
    /// does not converge within what is left of max_iterations, or does not lower it, ends the
    /// rounds). If they end short of it, they are undone: the first descent's map is returned,
    /// its angles not given up for nothing. So a result after rounds has converged. 0 turns
    /// this off. The angle term trades area for angles; where the map cannot be both, area
    /// preservation (what SPHARM's uniform sampling of the sphere needs) comes first, as far as
    /// two rounds (a ninth of the weight) reach the target. On the shared meshes up to 15k
    /// vertices (bench_map, session 13, before the carried metric below): the subiculum
    /// 1.048 -> 1.018, Cs 2.41 -> 2.56 (session 15: 1.029, Cs 2.48, in one round); the corrupted
    /// caudate 1.041 -> 1.028, Cs 1.83 -> 1.92; camel 1.079 -> 1.029, Cs 3.40 -> 3.62; dino and
    /// the knight (1.086, 1.090) undone; 0.90x the time in all.
    /// A round starts on the Gauss-Newton metric of the descent before it, where that descent
    /// had one: its factor as it is (up to one refresh interval old for each descent since its
    /// last update), refreshed on the schedule above, counted from the round's start (and where
    /// the stop test asks), with the round's weight. On the Sobolev metric, a round's energy fell
    /// so slowly that its stop test ended it well short of the optimum of its weight (blub:
    /// Ca 1.030 where that optimum has 1.020), and a second round was often needed. Carried
    /// (session 15, bench_map, the ten meshes with rounds): 3,203 -> 2,646 iterations; their time
    /// over that of the same run's map without the target 1.35x -> 1.15x; the subiculum, blub and
    /// the bull meet the target in one round instead of two (0.65x, 0.74x, 0.84x that ratio); Ca
    /// lower on six of the ten.
    double area_target = 1.03;
    int area_target_rounds = 2;
    AuthalicStart start_method = AuthalicStart::progressive;
    TutteMapOptions start;
    /// Options of the progressive start (its shape_weight, the levels' descents', is this
    /// shape_weight; its placement_shape_weight, the placements', is its own).
    ProgressiveMapOptions progressive;
    /// authalic_map factors the full mesh's metric on a second thread while the start is
    /// built (and the progressive start prepares its levels on one, prepare_levels_ahead), but
    /// only where OpenMP's thread count is above one at the call (threads.h): with one thread
    /// set (`cald --threads 1`, OMP_NUM_THREADS=1: a cohort's many jobs on as many cores),
    /// inside a parallel region whose nested regions are inactive (OpenMP's default: a caller's
    /// parallel loop over many meshes), or with this false, it all runs on the calling thread,
    /// in turn, and the map uses one core (result: worked_ahead). A caller that runs maps on
    /// threads of its own (std::thread, a task pool) sets this false. The map is the same, bit
    /// for bit.
    bool work_ahead = true;
    std::function<void(const AuthalicProgress&)> progress;
};

struct AuthalicIteration {
    int iteration = 0;
    double energy = 0.0;
    double step = 0.0;  ///< accepted step length (fraction of the L-BFGS step)
};

struct AuthalicResult {
    Vertices points;         ///< one unit vector per vertex
    int puncture = -1;       ///< root of the cut tree of the start (tutte_map.h)
    int start_branches = 0;  ///< branches of that tree
    /// "stereographic" or "central" (Tutte starts), "progressive", or "given"
    /// (authalic_descent)
    std::string start_projection;
    std::size_t start_untangled_faces = 0;
    int start_levels = 0;            ///< levels the progressive start optimised as a whole
    int start_level_iterations = 0;  ///< descent iterations spent on them
    int start_rescues = 0;           ///< rescue attempts for squeezed splits (progressive_map.h)
    int start_relaxed_splits = 0;    ///< splits whose ring the start moved too
    int start_batched_splits = 0;    ///< splits the start placed together with others
    /// The progressive start's seconds: its collapse hierarchy, its vertex splits (with the
    /// moves of rings, the rescues' among them), its waits for the levels' meshes, energies and
    /// metrics (all of their making where the start does not work ahead) and its level descents
    /// (a rescue's descent of its level among them); together about seconds_start.
    double start_seconds_hierarchy = 0.0, start_seconds_splits = 0.0, start_seconds_levels = 0.0;
    double start_seconds_level_preparation = 0.0;
    DistortionMetrics initial_metrics;  ///< of the start
    DistortionMetrics final_metrics;
    MapCertificate certificate;  ///< of the result (always bijective)
    /// The iterations of the first descent and of the area target's rounds kept, in order and
    /// numbered on (each round's energy has that round's shape weight). Undone rounds are not
    /// in it, nor in iterations or the counters below; their time is in seconds_optimise.
    std::vector<AuthalicIteration> history;
    int iterations = 0;  ///< of the first descent and the rounds kept
    /// Rounds the area target added to the result (AuthalicOptions::area_target), rounds it
    /// tried and undid (they ended short of it), and the shape weight the result was descended
    /// with last.
    int area_target_rounds = 0;
    int area_target_rounds_undone = 0;
    /// Of area_target_rounds, those that started on the Gauss-Newton metric carried from the
    /// descent before (AuthalicOptions::area_target).
    int area_target_rounds_carried = 0;
    double shape_weight = 0.0;
    bool converged = false;  ///< the tolerance was met, or the descent stalled (stop_reason)
    /// Why the descent stopped: "tolerance" (converged), "stall" (the energy fell by less than
    /// 1e-6 of itself over the window; also converged), "max_iterations", "no_decrease" (the
    /// line search found no lower energy: rounding), "critical_point" (no descent direction), or
    /// "start_not_admitted" (the certified start has a face the energy refuses, authalic_face.h:
    /// returned as it is; only a given or Tutte start can have one).
    std::string stop_reason;
    /// Trial steps that would have folded a face (or put its corners on a great circle), and
    /// were halved instead.
    std::size_t folding_steps_refused = 0;
    std::size_t restarts = 0;      ///< L-BFGS memory dropped after a non-descent direction
    int gauss_newton_updates = 0;  ///< factorisations of the Gauss-Newton metric
    /// Empty, or why the Gauss-Newton metric could not be made (not positive definite, or the
    /// mesh too large for it), after which the descent went on with the Sobolev metric.
    std::string gauss_newton_refused;
    /// Of seconds_optimise, the time spent making the Gauss-Newton metric (its analysis,
    /// assemblies and factorisations).
    double seconds_gauss_newton = 0.0;
    double seconds_start = 0.0, seconds_optimise = 0.0;
    /// The factorisation of the descent's metric. Where authalic_map works ahead (worked_ahead)
    /// it makes it on a second thread while the start is built, so its seconds overlap
    /// seconds_start, and seconds_factor_wait is the part after the start; otherwise it makes it
    /// after the start, and seconds_factor_wait holds all of it (start, factor_wait and optimise
    /// add up to nearly the whole either way).
    double seconds_factor = 0.0, seconds_factor_wait = 0.0;
    /// Whether authalic_map factored the metric on a second thread beside the start
    /// (work_ahead, where there was a thread to spare; the progressive start's levels follow the
    /// same rule, ProgressiveMap::levels_prepared_ahead). False for authalic_descent.
    bool worked_ahead = false;
};

/// \throw InvalidArgumentError if an option is out of range
/// \throw NumericalError if the start or the factorization fails
[[nodiscard]] AuthalicResult authalic_map(const GenusZeroMesh& mesh,
                                          const AuthalicOptions& options = {});

/// Step 2 alone, from a given start (options.start and options.start_method are not used). The
/// object need not have passed check_mesh, but its faces need positive area.
/// \throw InvalidArgumentError if an option is out of range, or the start is not a certified
/// bijection (bijectivity.h) with one point per vertex
/// \throw NumericalError if the factorization fails
[[nodiscard]] AuthalicResult authalic_descent(const TriMesh& object, Vertices start,
                                              const AuthalicOptions& options = {});

}  // namespace cald
