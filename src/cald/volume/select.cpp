#include "cald/volume/select.h"

#include <algorithm>
#include <map>
#include <string>

#include "cald/core/errors.h"

namespace cald {
namespace {

void check_sizes(const LabelMap& map, const char* function) {
    if (static_cast<std::int64_t>(map.labels.size()) != map.grid.num_voxels())
        throw InvalidArgumentError(std::string(function) + ": the label map has " +
                                   std::to_string(map.labels.size()) + " voxels, its grid " +
                                   std::to_string(map.grid.num_voxels()));
}

std::string describe_labels(const std::vector<LabelCount>& counts) {
    if (counts.empty()) return "the map has no label other than 0";
    std::string s = "labels present: ";
    const std::size_t shown = std::min<std::size_t>(counts.size(), 12);
    for (std::size_t i = 0; i < shown; ++i) {
        if (i > 0) s += ", ";
        s += std::to_string(counts[i].label) + " (" + std::to_string(counts[i].voxels) + " voxels)";
    }
    if (shown < counts.size()) s += ", ... (" + std::to_string(counts.size()) + " in all)";
    return s;
}

}  // namespace

std::vector<LabelCount> label_counts(const LabelMap& map) {
    check_sizes(map, "label_counts");
    std::map<std::int32_t, std::int64_t> counts;
    for (const std::int32_t l : map.labels)
        if (l != 0) ++counts[l];
    std::vector<LabelCount> out;
    out.reserve(counts.size());
    for (const auto& [label, n] : counts) out.push_back({label, n});
    return out;
}

BinaryMask select_labels(const LabelMap& map, const std::vector<std::int32_t>& labels) {
    check_sizes(map, "select_labels");
    if (labels.empty()) throw InvalidArgumentError("select_labels: no label was asked for");
    std::vector<std::int32_t> wanted = labels;
    std::sort(wanted.begin(), wanted.end());
    BinaryMask mask{map.grid, std::vector<std::uint8_t>(map.labels.size(), 0)};
    std::vector<std::int64_t> found(wanted.size(), 0);
    for (std::size_t v = 0; v < map.labels.size(); ++v) {
        const auto it = std::lower_bound(wanted.begin(), wanted.end(), map.labels[v]);
        if (it == wanted.end() || *it != map.labels[v]) continue;
        mask.inside[v] = 1;
        ++found[it - wanted.begin()];
    }
    for (std::size_t i = 0; i < wanted.size(); ++i)
        if (found[i] == 0)
            throw InvalidArgumentError("select_labels: label " + std::to_string(wanted[i]) +
                                       " does not occur in the label map; " +
                                       describe_labels(label_counts(map)));
    return mask;
}

BinaryMask select_nonzero(const LabelMap& map) {
    check_sizes(map, "select_nonzero");
    BinaryMask mask{map.grid, std::vector<std::uint8_t>(map.labels.size(), 0)};
    bool any = false;
    for (std::size_t v = 0; v < map.labels.size(); ++v)
        if (map.labels[v] != 0) mask.inside[v] = 1, any = true;
    if (!any) throw InvalidArgumentError("select_nonzero: every voxel of the label map is 0");
    return mask;
}

CroppedMask crop_to_object(const BinaryMask& mask, int margin) {
    const VoxelGrid& g = mask.grid;
    if (static_cast<std::int64_t>(mask.inside.size()) != g.num_voxels())
        throw InvalidArgumentError("crop_to_object: the mask has " +
                                   std::to_string(mask.inside.size()) + " voxels, its grid " +
                                   std::to_string(g.num_voxels()));
    std::array<int, 3> lo{g.size[0], g.size[1], g.size[2]}, hi{-1, -1, -1};
    for (int k = 0; k < g.size[2]; ++k)
        for (int j = 0; j < g.size[1]; ++j)
            for (int i = 0; i < g.size[0]; ++i) {
                if (mask.inside[g.index(i, j, k)] == 0) continue;
                lo = {std::min(lo[0], i), std::min(lo[1], j), std::min(lo[2], k)};
                hi = {std::max(hi[0], i), std::max(hi[1], j), std::max(hi[2], k)};
            }
    if (hi[0] < 0)
        throw InvalidMeshError(
            "crop_to_object: the mask is empty (no voxel is inside); check "
            "the label or the threshold that selected it");
    CroppedMask c;
    VoxelGrid& w = c.mask.grid;
    for (int a = 0; a < 3; ++a) {
        c.offset[a] = lo[a] - margin;
        w.size[a] = hi[a] - lo[a] + 1 + 2 * margin;
    }
    w.index_to_world = g.index_to_world;
    w.index_to_world.topRightCorner<3, 1>() =
        g.to_world(Eigen::Vector3d(c.offset[0], c.offset[1], c.offset[2]));
    c.mask.inside.assign(static_cast<std::size_t>(w.num_voxels()), 0);
    for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
            for (int i = lo[0]; i <= hi[0]; ++i)
                if (mask.inside[g.index(i, j, k)] != 0)
                    c.mask.inside[w.index(i - c.offset[0], j - c.offset[1], k - c.offset[2])] = 1;
    return c;
}

}  // namespace cald
