#pragma once
// The initial spherical map of CALD.
//
// Based on: Shen & Makedon 2006, Section 2.1, Algorithm 1, which extends the initial map of
// Brechbuehler, Gerig & Kuebler 1995 to triangle meshes: colatitude and longitude from two
// inverse-distance-weighted Laplace systems (longitude cut along a pole-to-pole date line), then
// the same longitude recomputed after rotating the map a quarter turn about x, and then about y;
// the map with the least area distortion Ca (eq. 3) wins.

#include <array>

#include "cald/core/genus_zero_mesh.h"
#include "cald/core/trimesh.h"

namespace cald {

/// Step 5 of Algorithm 1: which of the three maps to keep.
enum class InitialChoice {
    area,    ///< the least Ca (eq. 3), as the paper says
    length,  ///< the least Cs (eq. 4)
    first,   ///< always the map of step 2, as the original implementation does
};

/// "area", "length" or "first".
[[nodiscard]] const char* to_string(InitialChoice choice);

struct InitialMapOptions {
    /// Steps 3 and 4 of Algorithm 1 (recompute longitude in frames turned about x, then y).
    bool rotations = true;
    InitialChoice choice = InitialChoice::area;
};

struct InitialMap {
    Vertices points;  ///< one unit vector per vertex
    /// Which map won: 0 from step 2, 1 after the turn about x (step 3), 2 about y (step 4).
    int chosen = 0;
    /// Ca (eq. 3) of each of the three maps (0 where not computed).
    std::array<double, 3> area_distortion{};
    /// Cs (eq. 4) of each of the three maps (0 where not computed).
    std::array<double, 3> length_distortion{};
    /// The three maps (those not computed are copies of the first, with area_distortion 0), so
    /// that a caller can start again from another.
    std::array<Vertices, 3> variants;
    int north_pole = -1;                 ///< theta = 0
    int south_pole = -1;                 ///< theta = pi
    std::size_t date_line_vertices = 0;  ///< path length, poles included
};

/// \throw NumericalError if a linear system cannot be solved
[[nodiscard]] InitialMap initial_map(const GenusZeroMesh& mesh,
                                     const InitialMapOptions& options = {});

}  // namespace cald
