#pragma once
// Simple points of a (6,26) voxel object: voxels that can be added to or removed from the object
// without changing its topology (components, tunnels, cavities).
//
// Based on: G. Bertrand & G. Malandain, "A new characterization of three-dimensional simple
// points", Pattern Recognition Letters 15 (1994) 169-175. With X the object and p a voxel, p is
// simple iff T6(p, X) = 1 and T26(p, complement of X) = 1, where T6 counts the 6-components of
// X in the 18-neighbourhood of p (without p) that are 6-adjacent to p, and T26 the 26-components
// of the background in the 26-neighbourhood of p (without p). The test only reads the 26
// neighbours, so it answers the same whether p itself is in X or not.

#include <cstdint>

namespace cald {

/// The 26 neighbours of a voxel as bits: bit (di+1) + 3 (dj+1) + 9 (dk+1) for offsets in
/// {-1,0,1}^3 is set when that neighbour is in the object; bit 13 (the voxel itself) is ignored.
using Neighbourhood = std::uint32_t;

/// Topological numbers of Bertrand & Malandain for the (6,26) pair.
[[nodiscard]] int t6_object(Neighbourhood object);
[[nodiscard]] int t26_background(Neighbourhood object);

/// Whether the centre voxel is simple for the object given by its 26 neighbours.
[[nodiscard]] bool is_simple_6_26(Neighbourhood object);

}  // namespace cald
