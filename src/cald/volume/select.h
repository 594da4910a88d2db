#pragma once
// From a label map to the mask of one object: which labels occur, the voxels of the chosen ones,
// and the box around them.

#include <array>
#include <cstdint>
#include <vector>

#include "cald/volume/label_map.h"

namespace cald {

struct LabelCount {
    std::int32_t label = 0;
    std::int64_t voxels = 0;
};

/// The labels other than 0 that occur in the map, in increasing order, with their voxel counts.
[[nodiscard]] std::vector<LabelCount> label_counts(const LabelMap& map);

/// The voxels whose label is one of `labels`.
/// \throw InvalidArgumentError naming the first label that does not occur, and the labels that
///        do (with counts), if any requested label is absent; or if `labels` is empty
[[nodiscard]] BinaryMask select_labels(const LabelMap& map,
                                       const std::vector<std::int32_t>& labels);

/// The voxels whose label is not 0.
/// \throw InvalidArgumentError if every voxel is 0
[[nodiscard]] BinaryMask select_nonzero(const LabelMap& map);

/// A mask cut down to the bounding box of its object plus `margin` voxels on each side (the box
/// may reach past the image: voxels outside it are background), and where it sits in the input.
struct CroppedMask {
    BinaryMask mask;              ///< index_to_world shifted so physical positions are kept
    std::array<int, 3> offset{};  ///< input index of the box's voxel (0, 0, 0)
};

/// \throw InvalidMeshError if the mask is empty
[[nodiscard]] CroppedMask crop_to_object(const BinaryMask& mask, int margin);

}  // namespace cald
