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
//    positive, else to a point in the wedge found by halving the distance from u; then a few
//    descent steps of the authalic energy of v's faces (authalic_energy.h) centre it, each
//    step refused if it would fold one. Where earlier splits have squeezed the fan so far
//    that rounding leaves no such point, the split is undone, the level optimised as a whole
//    (which opens squeezed regions), and the split tried again, up to three times.
// 4. Whenever the mesh has grown by `level_growth`, the whole level is optimised by the authalic
//    descent (authalic.h), which keeps the certificate at every step; the level within one
//    growth step of the full mesh is left to the caller's descent of the full mesh.
// So the map is a bijection at every split, and the result carries the certificate of
// bijectivity.h without any embedding whose rounding could crowd a limb below double precision.

#include <cstddef>

#include "cald/core/genus_zero_mesh.h"
#include "cald/param/bijectivity.h"

namespace cald {

struct ProgressiveMapOptions {
    double shape_weight = 0.01;  ///< mu of the energy (authalic_energy.h)
    /// The first level optimised as a whole, in vertices; then every `level_growth` (>= 1.1)
    /// times more, up to the full mesh's vertices / level_growth.
    Eigen::Index first_level = 200;
    double level_growth = 2.0;
    /// Descent iterations at each level below the full mesh (the full mesh is left to the
    /// caller).
    int level_iterations = 50;
    /// Descent steps on each vertex after it is put back.
    int placement_steps = 10;
};

struct ProgressiveMap {
    Vertices points;  ///< one unit vector per vertex
    MapCertificate certificate;
    Eigen::Index base_vertices = 0;  ///< vertices of the coarsest mesh (4: a tetrahedron)
    int forced_collapses = 0;        ///< collapses made without the geometric test
    int levels = 0;                  ///< levels optimised as a whole
    /// Levels optimised because a vertex could not be put back without folding a face (its
    /// fan squeezed below rounding by earlier splits); the split is then tried again.
    int rescues = 0;
    int level_iterations = 0;  ///< descent iterations summed over those levels
    double seconds_hierarchy = 0.0, seconds_refine = 0.0;
};

/// \throw InvalidArgumentError if an option is out of range
/// \throw NumericalError if a vertex cannot be put back without folding a face even after three
/// rescues (rounding), or a level's factorization fails
[[nodiscard]] ProgressiveMap progressive_sphere_map(const GenusZeroMesh& mesh,
                                                    const ProgressiveMapOptions& options = {});

}  // namespace cald
