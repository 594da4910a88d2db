#pragma once
// The CALD spherical map: the initial map, then global and local smoothing alternately until the
// average distortion C_F of the area scaling ratio stops decreasing.
//
// Based on: Shen & Makedon 2006, Section 2.4 (the framework; one global step and n = 10 local
// steps per iteration; stop when C_F, eq. 16, has not decreased for three iterations).

#include <functional>
#include <string>
#include <vector>

#include "cald/core/genus_zero_mesh.h"
#include "cald/param/global_smoothing.h"
#include "cald/param/initial_map.h"
#include "cald/param/metrics.h"

namespace cald {

/// Progress of a running map, for a caller that wants to show it (the library never prints).
struct CaldProgress {
    std::string stage;  ///< "initial", "iteration", "untangle"
    int iteration = 0;
    double average_distortion = 0.0;  ///< C_F after this iteration
};

/// The framework's stop test (Section 2.4).
enum class CaldStop {
    /// The paper's: C_F (eq. 16) has not decreased for `patience` iterations; the map kept is
    /// the one with the least C_F.
    average_distortion,
    /// The original implementation's: the mean stretch Cs (eq. 4) is below `stretch_target`,
    /// or has not fallen by `stretch_tolerance` for `patience` iterations; the map kept is the
    /// one with the least Cs. On the 32 shared meshes of the reference table it stops after
    /// 424 iterations in all instead of 906.
    mean_stretch,
};

/// "cf" or "mean-stretch", as `cald map --stop` spells them.
[[nodiscard]] const char* to_string(CaldStop stop);

struct CaldOptions {
    /// Preprocessing: subdivide (1 to 4, repeatedly) until no edge of the object, scaled to
    /// area 4 pi, is longer than this (0: no limit), as the paper does for coarse meshes.
    double max_edge = 0.0;
    /// Subdivide also until the mesh has this many vertices: the degree-6 expansion of the
    /// area ratio needs samples, and the local steps assume small one-rings.
    Eigen::Index min_vertices = 200;
    InitialMapOptions initial;
    GlobalSmoothingOptions global;
    bool global_smoothing = true;  ///< false: the --no-global ablation
    bool local_smoothing = true;   ///< false: the --no-local ablation
    bool init_only = false;        ///< stop after Algorithm 1
    int local_steps = 10;          ///< n: local sweeps per iteration (the paper: 10)
    int max_iterations = 100;
    CaldStop stop = CaldStop::average_distortion;
    int patience = 3;  ///< stop when C_F (or Cs) has not decreased for this many iterations
    double stretch_target = 1.001;    ///< mean_stretch: stop once Cs is below this
    double stretch_tolerance = 1e-3;  ///< mean_stretch: a fall of Cs smaller than this is none
    /// A C_F that falls by less than this fraction of itself counts as not decreased. The paper
    /// notes that C_F "bounces slightly" near the end; counting those 0.1% wobbles as progress
    /// only adds iterations (same Ca and Cs to 3 digits, 1.2-3.6x fewer iterations on the
    /// shared anatomical meshes). 0 gives the paper's literal test.
    double cf_tolerance = 1e-3;
    /// The stop test expands log F instead of F (eq. 16 expands F), so the expansion stays
    /// positive: on maps that squeeze regions to almost nothing the least-squares fit of F dips
    /// below zero, and C_F then counts those grid points (in steps of 1e6 / grid^2) instead of
    /// measuring the distortion, and stops the run while Ca is still falling. The global step
    /// still expands F, as Algorithm 3 says. false: eq. 16 literally.
    bool cf_log_fit = true;
    int cf_grid = 40;          ///< C_F is averaged over a cf_grid by cf_grid equal-area grid
    int untangle_passes = 50;  ///< sweeps around folded triangles left at the end
    /// Shorten (halve up to three times) or skip a global step that folds more triangles than
    /// the map had; off: every global step is taken as the paper does, and the folds it makes
    /// are swept after the iteration's local steps.
    bool global_fold_guard = true;
    std::function<void(const CaldProgress&)> progress;
};

struct CaldIteration {
    int iteration = 0;
    double average_distortion = 0.0;  ///< C_F, eq. 16
    double area_distortion = 0.0;     ///< Ca, eq. 3
    double length_distortion = 0.0;   ///< Cs, eq. 4
    std::size_t flipped_triangles = 0;
};

struct CaldResult {
    Vertices points;  ///< one unit vector per vertex of the input mesh
    /// When the mesh was subdivided: the refined object (input vertices first) and its map.
    /// The metrics and history below are of the refined map, final_input_metrics of `points`.
    TriMesh refined_object;
    Vertices refined_points;
    DistortionMetrics final_input_metrics;
    InitialMap initial;
    DistortionMetrics initial_metrics;
    DistortionMetrics final_metrics;
    std::vector<CaldIteration> history;
    int iterations = 0;
    bool converged = false;            ///< the stop test was met before max_iterations
    int best_iteration = 0;            ///< the iteration whose map is returned (least C_F, or Cs)
    std::size_t guard_rejections = 0;  ///< local moves refused because they would fold
    std::size_t kernel_moves = 0;      ///< folded vertices moved into their ring's kernel
    std::size_t untangled_flips = 0;   ///< flips removed by the final untangling pass
    std::size_t untangle_regions = 0;  ///< regions re-embedded by untangle() at the end
    std::size_t global_steps_shortened = 0;  ///< global steps halved because they folded
    std::size_t global_steps_skipped = 0;    ///< global steps dropped because they folded
    /// Runs repeated from another map of Algorithm 1 because the first run ended with folds
    /// (initial.chosen then names the map the result comes from).
    std::size_t initial_restarts = 0;
    int first_initial_choice = -1;  ///< the map of Algorithm 1 chosen by Ca, when restarted
    double seconds_initial = 0.0, seconds_smoothing = 0.0, seconds_untangle = 0.0;
};

/// \throw InvalidArgumentError if an option is out of range
/// \throw NumericalError if a linear system fails
[[nodiscard]] CaldResult cald_map(const GenusZeroMesh& mesh, const CaldOptions& options = {});

}  // namespace cald
