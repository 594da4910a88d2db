#pragma once
// repair_topology: from a segmentation mask to a genus-zero object (one 6-connected component,
// no cavity, no tunnel), changing as few voxels as the method can find.
//
// Steps, in order, each switchable:
//   1. keep the largest 6-connected component;
//   2. fill cavities (26-connected background pieces that do not reach the outside);
//   3. remove handles, by whichever of two topology-preserving region growings changes fewer
//      voxels:
//      - cut: grow the object from its deepest voxel, adding only simple points, deepest first,
//        so the growth fronts meet, and stop, at the thinnest place of each handle; the voxels
//        never added are removed (Kriegeskorte & Goebel, "An efficient algorithm for
//        topologically correct segmentation of the cortical sheet in anatomical MR volumes",
//        NeuroImage 14 (2001) 329-346);
//      - fill: the same from the background: start from the whole box and carve the background
//        away from the border inwards, farthest from the object first, removing only simple
//        points; the voxels never carved fill the tunnels at their narrowest section.
//   Both keep a topological ball at every step (Bertrand & Malandain simple points, see
//   simple_point.h), so the result is genus zero by construction; it is verified again at the
//   end. Neither is a global minimum (that problem is NP-hard), but each cut or plug lies
//   where the fronts meet, at the narrowest section of its handle or tunnel.

#include <cstdint>
#include <string>
#include <vector>

#include "cald/volume/components.h"
#include "cald/volume/label_map.h"

namespace cald {

enum class HandleRepair {
    fewest_voxels,  ///< try cutting and filling, keep the one that changes fewer voxels
    cut,            ///< remove voxels from the object
    fill,           ///< add background voxels to the object
    none,           ///< leave handles (the result may then have genus > 0)
};

struct TopologyRepairOptions {
    bool keep_largest_component = true;
    bool fill_cavities = true;
    HandleRepair handles = HandleRepair::fewest_voxels;
};

struct TopologyRepairReport {
    MaskTopology before;  ///< of the input mask
    MaskTopology after;   ///< of the result
    int components_dropped = 0;
    std::int64_t component_voxels_removed = 0;
    int cavities_filled = 0;
    std::int64_t cavity_voxels_added = 0;
    int handles_found = 0;  ///< handles of the kept component once its cavities are filled
    std::string handle_method = "none needed";  ///< "cut", "fill", "none needed", "left"
    std::int64_t handle_voxels_removed = 0;     ///< by cutting
    std::int64_t tunnel_voxels_added = 0;       ///< by filling
    std::int64_t cut_would_change = -1;         ///< voxels the cut changes (-1: not tried)
    std::int64_t fill_would_change = -1;        ///< voxels the fill changes (-1: not tried)
    std::int64_t voxels_added = 0;              ///< in all
    std::int64_t voxels_removed = 0;            ///< in all
    std::vector<std::string> notes;             ///< choices the user should know about
};

struct TopologyRepairResult {
    BinaryMask mask;  ///< same grid as the input
    TopologyRepairReport report;
};

/// Repairs the topology of a mask as described at the top of this file.
/// \throw InvalidMeshError if the mask is empty (no voxel inside)
/// \throw InvalidArgumentError if the mask does not match its grid
[[nodiscard]] TopologyRepairResult repair_topology(const BinaryMask& mask,
                                                   const TopologyRepairOptions& options = {});

}  // namespace cald
