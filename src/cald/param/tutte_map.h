#pragma once
// A spherical map that is one-to-one by construction: a start of the authalic method
// (`--start tutte`; the default is progressive_map.h).
//
// Based on: Tutte 1963 and Floater 2003 ("One-to-one piecewise linear mappings over
// triangulations"): a disk whose boundary is held on a convex polygon, each interior vertex a
// positive-weight average of its neighbours, is embedded in the plane without folds. The mesh
// minus the star of one vertex v is such a disk; its boundary (the link of v) goes on the unit
// circle, spaced by edge length, and the weights are the cotangent weights raised to be
// positive, so the disk is drawn close to conformally (Pinkall & Polthier 1993).
//
// The disk is carried to the sphere by the inverse stereographic projection, scaled so that the
// cap left for the star of v has that star's share of the surface area; v goes to the south
// pole. The projection keeps angles but bends straight edges, so a nearly degenerate triangle
// may still turn over; the result is checked (bijectivity.h). If it is not a bijection, the
// disk is carried instead by the central projection from the plane z = 1, which takes straight
// segments to great-circle arcs and so keeps every triangle's orientation exactly; with v at the
// south pole the star then closes the sphere and the map is a bijection (up to rounding in the
// solve), but that star covers more than a hemisphere, so it is only the fallback.

#include <cstddef>
#include <string>

#include "cald/core/genus_zero_mesh.h"
#include "cald/param/bijectivity.h"

namespace cald {

struct TutteMapOptions {
    int puncture = -1;  ///< the vertex whose star is removed; -1: an end of the principal axis
    /// Cotangent weights below this fraction of the mean are raised to it.
    double weight_floor = 1e-2;
    /// Branches of the cut tree beyond the puncture (cut_tree.h); 0 cuts around its star only.
    int max_branches = 16;
    /// Area rounds after the first embedding (see tutte_map.cpp), and the power of the area
    /// ratio that scales each face's weights in each round.
    int area_rounds = 10;
    double area_exponent = 0.5;
};

struct TutteMap {
    Vertices points;    ///< one unit vector per vertex
    int puncture = -1;  ///< the root of the cut tree (at the south pole for "central")
    int branches = 0;   ///< branches of the cut tree used
    /// Faces that the stereographic projection folded and a local re-embedding (untangle.h)
    /// set right before the start was certified (0 when the projection folded none).
    std::size_t untangled_faces = 0;
    int moebius_steps = 0;   ///< steps of Moebius balancing kept (each certified)
    std::string projection;  ///< "stereographic" or "central"
    MapCertificate certificate;
};

/// \throw NumericalError if the linear system fails, or if neither projection gives a
/// bijection (the solve lost the embedding to rounding)
[[nodiscard]] TutteMap tutte_sphere_map(const GenusZeroMesh& mesh,
                                        const TutteMapOptions& options = {});

}  // namespace cald
