#pragma once
// Digital topology of a voxel object: connected components, cavities and the Euler number.
//
// cald reads a mask with the foreground 6-connected and the background 26-connected (the "(6,26)"
// pair of Kong & Rosenfeld 1989, "Digital topology: introduction and survey", CVGIP 48). Voxels
// that touch only along an edge or at a corner belong to different parts of the object; this is
// the reading in which the voxel-face surface of Shen & Makedon's Figure 1 is a closed manifold
// (see voxel_surface.h), so that the surface and these numbers always agree.

#include <cstdint>
#include <vector>

#include "cald/volume/label_map.h"

namespace cald {

enum class Connectivity : int { face6 = 6, edge18 = 18, vertex26 = 26 };

/// Connected components of the voxels whose value equals `value` in `inside` (0 or 1).
struct VoxelComponents {
    std::vector<std::int32_t> component;  ///< per voxel: component index, or -1
    std::vector<std::int64_t> sizes;      ///< voxels per component, largest first
    /// Per component: whether it touches the border of the grid (for the background, the
    /// components that do not are the cavities of the object).
    std::vector<bool> touches_border;
};

/// Components of the voxels with inside[v] == value under the given connectivity. Components
/// are numbered from the largest (ties: lowest first voxel index), so numbering is deterministic.
[[nodiscard]] VoxelComponents connected_components(const VoxelGrid& grid,
                                                   const std::vector<std::uint8_t>& inside,
                                                   std::uint8_t value, Connectivity connectivity);

/// The topology of a mask read as (6,26): Betti numbers and Euler number.
struct MaskTopology {
    std::int64_t voxels = 0;
    int components = 0;  ///< 6-connected pieces of the object
    int cavities = 0;    ///< 26-connected background pieces that do not reach the border
    int handles = 0;     ///< tunnels through the object (first Betti number, the genus sum)
    /// components - handles + cavities, counted directly on the cubical complex of voxel
    /// centres (vertices - edges + squares - cubes).
    std::int64_t euler_number = 0;
};

/// Counts voxels, components, cavities and the Euler number of a mask; handles follow from
/// them. The grid's outside counts as background.
[[nodiscard]] MaskTopology mask_topology(const BinaryMask& mask);

}  // namespace cald
