// Topology repair of a voxel mask; the method and its sources are described in
// topology_repair.h. The work is done on the bounding box of the object with a margin of two
// background voxels, so that the outside of the image counts as background and the cost follows
// the object, not the image.

#include "cald/volume/topology_repair.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>
#include <string>

#include "cald/core/errors.h"
#include "cald/volume/distance_transform.h"
#include "cald/volume/select.h"
#include "cald/volume/simple_point.h"

namespace cald {
namespace {

constexpr int margin = 2;

/// Offsets of the 27 voxels of a 3x3x3 block, in the bit order of simple_point.h.
std::array<std::int64_t, 27> block_offsets(const VoxelGrid& g) {
    std::array<std::int64_t, 27> o{};
    for (int n = 0; n < 27; ++n)
        o[n] = (n % 3 - 1) +
               std::int64_t{g.size[0]} * ((n / 3 % 3 - 1) + std::int64_t{g.size[1]} * (n / 9 - 1));
    return o;
}

Neighbourhood neighbourhood(const std::vector<std::uint8_t>& set, std::int64_t v,
                            const std::array<std::int64_t, 27>& offsets) {
    Neighbourhood bits = 0;
    for (int n = 0; n < 27; ++n)
        if (set[v + offsets[n]] != 0) bits |= 1u << n;
    return bits;
}

/// Max-priority by value, then lowest voxel index: a total order, so the growth is
/// deterministic.
struct Entry {
    float priority;
    std::int64_t voxel;
    bool operator<(const Entry& other) const {
        if (priority != other.priority) return priority < other.priority;
        return voxel > other.voxel;
    }
};

bool on_frame(const VoxelGrid& g, std::int64_t v) {
    const int i = static_cast<int>(v % g.size[0]);
    const int j = static_cast<int>((v / g.size[0]) % g.size[1]);
    const int k = static_cast<int>(v / (std::int64_t{g.size[0]} * g.size[1]));
    return i == 0 || j == 0 || k == 0 || i == g.size[0] - 1 || j == g.size[1] - 1 ||
           k == g.size[2] - 1;
}

/// Grows a ball inside `object` from its deepest voxel, adding simple points deepest first.
std::vector<std::uint8_t> grow_object(const VoxelGrid& g, const std::vector<std::uint8_t>& object,
                                      const std::array<double, 3>& spacing) {
    std::vector<std::uint8_t> background(object.size());
    for (std::size_t v = 0; v < object.size(); ++v) background[v] = object[v] == 0;
    const std::vector<float> depth = squared_distance_transform(g, background, spacing);
    const auto offsets = block_offsets(g);

    std::int64_t seed = -1;
    for (std::int64_t v = 0; v < g.num_voxels(); ++v)
        if (object[v] != 0 && (seed < 0 || depth[v] > depth[seed])) seed = v;

    std::vector<std::uint8_t> grown(object.size(), 0), queued(object.size(), 0);
    std::priority_queue<Entry> queue;
    const auto add = [&](std::int64_t v) {
        grown[v] = 1;
        for (int n = 0; n < 27; ++n) {
            const std::int64_t w = v + offsets[n];
            if (object[w] != 0 && grown[w] == 0 && queued[w] == 0) {
                queued[w] = 1;
                queue.push({depth[w], w});
            }
        }
    };
    add(seed);  // a single voxel is a ball
    while (!queue.empty()) {
        const std::int64_t v = queue.top().voxel;
        queue.pop();
        queued[v] = 0;
        if (grown[v] != 0) continue;
        // A voxel that is not simple now waits; a neighbour joining re-queues it.
        if (is_simple_6_26(neighbourhood(grown, v, offsets))) add(v);
    }
    return grown;
}

/// Carves the background out of the solid box, from the border inwards, farthest from the
/// object first, removing simple points only; what is left contains the object.
std::vector<std::uint8_t> carve_background(const VoxelGrid& g,
                                           const std::vector<std::uint8_t>& object,
                                           const std::array<double, 3>& spacing) {
    const std::vector<float> distance = squared_distance_transform(g, object, spacing);
    const auto offsets = block_offsets(g);
    std::vector<std::uint8_t> solid(object.size(), 1), queued(object.size(), 0);
    std::priority_queue<Entry> queue;
    for (std::int64_t v = 0; v < g.num_voxels(); ++v)
        if (on_frame(g, v)) solid[v] = 0;
    const auto push_neighbours = [&](std::int64_t v) {
        for (int n = 0; n < 27; ++n) {
            const std::int64_t w = v + offsets[n];
            if (w < 0 || w >= g.num_voxels()) continue;
            if (solid[w] != 0 && object[w] == 0 && queued[w] == 0) {
                queued[w] = 1;
                queue.push({distance[w], w});
            }
        }
    };
    // Seed with the layer just inside the frame; on_frame voxels are never candidates, so the
    // 3x3x3 block of every candidate lies inside the grid.
    for (std::int64_t v = 0; v < g.num_voxels(); ++v)
        if (!on_frame(g, v) && object[v] == 0) {
            const int i = static_cast<int>(v % g.size[0]);
            const int j = static_cast<int>((v / g.size[0]) % g.size[1]);
            const int k = static_cast<int>(v / (std::int64_t{g.size[0]} * g.size[1]));
            if (i == 1 || j == 1 || k == 1 || i == g.size[0] - 2 || j == g.size[1] - 2 ||
                k == g.size[2] - 2) {
                queued[v] = 1;
                queue.push({distance[v], v});
            }
        }
    while (!queue.empty()) {
        const std::int64_t v = queue.top().voxel;
        queue.pop();
        queued[v] = 0;
        if (solid[v] == 0) continue;
        if (!is_simple_6_26(neighbourhood(solid, v, offsets))) continue;
        solid[v] = 0;
        push_neighbours(v);
    }
    return solid;
}

bool outside_image(const CroppedMask& crop, const VoxelGrid& image,
                   const std::vector<std::uint8_t>& set) {
    const VoxelGrid& w = crop.mask.grid;
    for (int k = 0; k < w.size[2]; ++k)
        for (int j = 0; j < w.size[1]; ++j)
            for (int i = 0; i < w.size[0]; ++i)
                if (set[w.index(i, j, k)] != 0 &&
                    !image.contains(i + crop.offset[0], j + crop.offset[1], k + crop.offset[2]))
                    return true;
    return false;
}

std::int64_t count_difference(const std::vector<std::uint8_t>& a,
                              const std::vector<std::uint8_t>& b) {
    std::int64_t n = 0;
    for (std::size_t v = 0; v < a.size(); ++v) n += (a[v] != 0) != (b[v] != 0);
    return n;
}

}  // namespace

TopologyRepairResult repair_topology(const BinaryMask& mask, const TopologyRepairOptions& options) {
    const VoxelGrid& g = mask.grid;
    if (static_cast<std::int64_t>(mask.inside.size()) != g.num_voxels())
        throw InvalidArgumentError("repair_topology: the mask has " +
                                   std::to_string(mask.inside.size()) + " voxels, its grid " +
                                   std::to_string(g.num_voxels()));
    if (std::none_of(mask.inside.begin(), mask.inside.end(), [](std::uint8_t v) { return v; }))
        throw InvalidMeshError(
            "repair_topology: the mask is empty (no voxel is inside); check "
            "the label or the threshold that selected it");
    const CroppedMask crop = crop_to_object(mask, margin);
    const VoxelGrid& w = crop.mask.grid;
    BinaryMask work = crop.mask;

    TopologyRepairResult result;
    TopologyRepairReport& r = result.report;
    r.before = mask_topology(work);
    const std::vector<std::uint8_t> original = work.inside;

    if (options.keep_largest_component && r.before.components > 1) {
        const VoxelComponents fg = connected_components(w, work.inside, 1, Connectivity::face6);
        for (std::size_t v = 0; v < work.inside.size(); ++v)
            if (work.inside[v] != 0 && fg.component[v] != 0) {
                work.inside[v] = 0;
                ++r.component_voxels_removed;
            }
        r.components_dropped = r.before.components - 1;
    }
    if (options.fill_cavities) {
        const VoxelComponents bg = connected_components(w, work.inside, 0, Connectivity::vertex26);
        for (std::size_t c = 0; c < bg.sizes.size(); ++c)
            if (!bg.touches_border[c]) ++r.cavities_filled;
        if (r.cavities_filled > 0)
            for (std::size_t v = 0; v < work.inside.size(); ++v)
                if (work.inside[v] == 0 && !bg.touches_border[bg.component[v]]) {
                    work.inside[v] = 1;
                    ++r.cavity_voxels_added;
                }
    }

    const MaskTopology middle = mask_topology(work);
    r.handles_found = middle.handles;
    // Handles of several components cannot be repaired one ball at a time; leave them when the
    // user kept every component.
    const bool can_repair_handles = middle.components == 1 && middle.cavities == 0;
    if (middle.handles > 0 && options.handles != HandleRepair::none && can_repair_handles) {
        const std::array<double, 3> spacing = voxel_spacing(w);
        std::vector<std::uint8_t> cut, fill;
        if (options.handles != HandleRepair::fill) {
            cut = grow_object(w, work.inside, spacing);
            r.cut_would_change = count_difference(cut, work.inside);
        }
        if (options.handles != HandleRepair::cut) {
            fill = carve_background(w, work.inside, spacing);
            // Where the object touches the edge of the image, a plug may form in the margin
            // outside it, which the image cannot hold; then only the cut is a repair.
            if (outside_image(crop, g, fill)) {
                r.notes.push_back(
                    "filling would add voxels outside the image (the object touches its "
                    "border), so handles were cut");
                fill.clear();
            } else {
                r.fill_would_change = count_difference(fill, work.inside);
            }
        }
        if (fill.empty() && cut.empty()) {
            cut = grow_object(w, work.inside, spacing);
            r.cut_would_change = count_difference(cut, work.inside);
        }
        const bool use_cut =
            fill.empty() || (!cut.empty() && r.cut_would_change <= r.fill_would_change);
        if (use_cut) {
            r.handle_method = "cut";
            r.handle_voxels_removed = r.cut_would_change;
            work.inside = std::move(cut);
        } else {
            r.handle_method = "fill";
            r.tunnel_voxels_added = r.fill_would_change;
            work.inside = std::move(fill);
        }
    } else if (middle.handles > 0) {
        r.handle_method = "left";
    }

    r.after = mask_topology(work);
    if (r.handle_method == "cut" || r.handle_method == "fill") {
        if (r.after.components != 1 || r.after.cavities != 0 || r.after.handles != 0)
            throw NumericalError("repair_topology: internal error: the " + r.handle_method +
                                 " growth ended with " + std::to_string(r.after.components) +
                                 " components, " + std::to_string(r.after.cavities) +
                                 " cavities and " + std::to_string(r.after.handles) +
                                 " handles instead of a ball");
    }
    for (std::size_t v = 0; v < original.size(); ++v) {
        if (original[v] == 0 && work.inside[v] != 0) ++r.voxels_added;
        if (original[v] != 0 && work.inside[v] == 0) ++r.voxels_removed;
    }

    result.mask.grid = g;
    result.mask.inside.assign(mask.inside.size(), 0);
    for (int k = 0; k < w.size[2]; ++k)
        for (int j = 0; j < w.size[1]; ++j)
            for (int i = 0; i < w.size[0]; ++i) {
                if (work.inside[w.index(i, j, k)] == 0) continue;
                const int a = i + crop.offset[0], b = j + crop.offset[1], c = k + crop.offset[2];
                // Fills outside the image were refused above, so every voxel maps back.
                if (g.contains(a, b, c)) result.mask.inside[g.index(a, b, c)] = 1;
            }
    return result;
}

}  // namespace cald
