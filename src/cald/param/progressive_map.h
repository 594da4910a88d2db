#pragma once
// A spherical map built coarse to fine, one-to-one at every step: the start of the authalic
// method for meshes whose Tutte embedding rounding defeats (thin, branching, sponge-like
// surfaces), and a cheaper start for large meshes.
//
// Based on: Praun & Hoppe 2003 ("Spherical parametrization and remeshing"), who map the base of
// a progressive mesh to the sphere and put the vertices back one by one, each inside the
// spherical kernel of its one-ring; Shapiro & Tal 1998 for the same idea with a convex base.
//
// 1. Half-edge collapses take the mesh down to a tetrahedron (collapse_hierarchy.h).
// 2. The tetrahedron goes onto the sphere as the regular one: a bijection.
// 3. Each vertex split puts a vertex v back beside u, the vertex it was merged into. Before the
//    split, u's faces were positively oriented; v's new faces are those faces with v in u's
//    place, plus the two on edge uv. Each of them is positive for v close enough to u inside
//    the wedge of the two new faces, so in exact arithmetic a position that keeps the
//    certificate always exists. v goes to the centroid of its ring if that keeps every face
//    positive; if it does not, or leaves a face squeezed (below relax_ratio of its share of
//    the sphere), the centre of the ring's kernel (vertex_fan.h) replaces it where that has the
//    lower energy (on the coarse levels the centroid can fall on u itself); failing both, v
//    goes to a point in the wedge found by halving the distance from u. Then a few quasi-Newton
//    steps of the authalic energy of v's faces (authalic_energy.h; its angle weight is
//    placement_shape_weight) take it to their minimum, each step refused if it folds one.
//    If a face of v is still squeezed, v's ring vertices and v move the
//    same way on their own faces, each step also refused if it lowers the smallest area ratio
//    of the faces it moves (the energy, only log^2 in that ratio, would trade one squeezed face
//    for several better ones): a squeeze left in place compounds with every split inside it.
//    Where earlier splits have squeezed the fan so far that rounding leaves no valid point, the
//    split is undone, the vertices within 1, 2, then 4 rings of u moved, then the level
//    optimised as a whole (twice), and the split tried again after each.
//    Consecutive splits whose rings hold none of each other's vertices (the hierarchy's epochs
//    make runs of them, collapse_hierarchy.h) are placed at once, on OpenMP's threads, and
//    written in order; the first that needs its ring moved or a rescue ends the batch, the later
//    ones are undone, and it is settled alone. Each placement reads only its ring, which no other
//    in the batch writes, so the map is the one-at-a-time map, bit for bit.
// 4. Whenever the mesh has grown by `level_growth`, the whole level is optimised by the authalic
//    descent (authalic.h), which keeps the certificate at every step; the levels within two
//    growth steps of the full mesh (the first level: within one) are left to the caller's
//    descent of the full mesh.
// So the map is a bijection at every split, and the result carries the certificate of
// bijectivity.h without any embedding whose rounding could crowd a limb below double precision.

#include <cstddef>

#include "cald/core/genus_zero_mesh.h"
#include "cald/param/bijectivity.h"

namespace cald {

struct ProgressiveMapOptions {
    double shape_weight = 0.01;  ///< mu of the energy (authalic_energy.h)
    /// The first level optimised as a whole, in vertices; then every `level_growth` (>= 1.1)
    /// times more, up to the full mesh's vertices / level_growth^2: the full mesh's descent
    /// redoes a level's work closer to it (session 19: on 49 shared meshes up to 15k vertices
    /// the same time, best of three, for 12% more final iterations; the 1M hippocampus 0.7x
    /// the time, the same 10 final iterations). The first level comes up to the
    /// full mesh's vertices / level_growth: on a mesh of a few hundred vertices it is the only
    /// one, and cheap.
    Eigen::Index first_level = 200;
    double level_growth = 2.0;
    /// Descent iterations at each level below the full mesh (the full mesh is left to the
    /// caller).
    int level_iterations = 50;
    /// The weight of the angle term in the energy of a vertex's fan, where it is put back and
    /// where its ring moves (the map's own is shape_weight). Each vertex goes to its fan's
    /// minimum, and with the map's weight, 0.01, that minimum skews the faces to match their
    /// areas: the 776k-vertex brain's start had Cs 1.66, against 1.37 from the 10 steepest-descent
    /// steps of session 18 that stopped short of it, and its final descent ran past 300
    /// iterations (0.03: 155 iterations to Cs 1.62); with 0.05, 72 iterations, with 0.1, 102, both
    /// to Cs 1.345 (session 18: 132). 0.1 keeps a margin from that edge.
    double placement_shape_weight = 0.1;
    /// Most descent steps (quasi-Newton, vertex_fan.h) on each vertex after it is put back; it
    /// ends sooner where it has converged (6 steps on average on the shared meshes, 5 at 1M).
    int placement_steps = 10;
    /// A split whose fan keeps a face below this ratio of sphere to object area moves its ring
    /// too: `relax_sweeps` sweeps of `placement_steps` steps on each ring vertex's own fan. A
    /// centroid below it is also measured against the kernel's centre. 0 turns both off, and
    /// relax_sweeps = 0 the moves of rings (in rescues too).
    double relax_ratio = 0.2;
    int relax_sweeps = 2;
    /// Each level's mesh, energy and factored metric, which depend on the collapses and the
    /// object alone, are made on a second thread while the splits and the descent before it
    /// run, where OpenMP's thread count is above one at the call (threads.h, as
    /// AuthalicOptions::work_ahead). false, or no thread to spare: on the calling thread, when
    /// the level comes (the map is the same, bit for bit).
    bool prepare_levels_ahead = true;
    /// Consecutive splits whose rings hold none of each other's vertices are placed at once on
    /// OpenMP's threads, and written in order; the first that needs a rescue or a move of its
    /// ring ends the batch and is settled alone. false: one at a time (the map is the same,
    /// bit for bit).
    bool parallel_splits = true;
};

struct ProgressiveMap {
    Vertices points;  ///< one unit vector per vertex
    MapCertificate certificate;
    Eigen::Index base_vertices = 0;  ///< vertices of the coarsest mesh (4: a tetrahedron)
    int forced_collapses = 0;        ///< collapses made without the geometric test
    int levels = 0;                  ///< levels optimised as a whole
    /// Rescue attempts for vertices that could not be put back without folding a face (their
    /// fans squeezed below rounding by earlier splits), up to 5 per split; the split is then
    /// tried again.
    int rescues = 0;
    int level_iterations = 0;  ///< descent iterations summed over those levels
    int relaxed_splits = 0;    ///< splits whose ring was moved too (relax_ratio)
    int batched_splits = 0;    ///< splits placed together with others (parallel_splits)
    double seconds_hierarchy = 0.0, seconds_refine = 0.0;
    double seconds_levels = 0.0;  ///< the part of seconds_refine spent optimising levels
    /// The part of seconds_refine spent waiting for a level's mesh, energy and metric: all of
    /// their making where they are made in turn (prepare_levels_ahead).
    double seconds_level_preparation = 0.0;
    bool levels_prepared_ahead = false;  ///< on a second thread (prepare_levels_ahead)
};

/// \throw InvalidArgumentError if an option is out of range
/// \throw NumericalError if a vertex cannot be put back without folding a face even after five
/// rescues (rounding), or a level's factorization fails
[[nodiscard]] ProgressiveMap progressive_sphere_map(const GenusZeroMesh& mesh,
                                                    const ProgressiveMapOptions& options = {});

}  // namespace cald
