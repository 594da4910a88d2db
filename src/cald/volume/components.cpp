// Connected components by breadth-first flood fill, and the Euler number of a (6,26) voxel
// object counted on its cubical complex: for 6-connectivity the object is homotopy equivalent
// to the complex with a vertex per voxel, an edge per 6-adjacent pair, a square per 2x2 block in
// a coordinate plane and a cube per 2x2x2 block (Kong & Rosenfeld 1989, Section 7).

#include "cald/volume/components.h"

#include <algorithm>
#include <array>
#include <numeric>

#include "cald/core/errors.h"

namespace cald {
namespace {

std::vector<std::array<int, 3>> neighbour_offsets(Connectivity connectivity) {
    std::vector<std::array<int, 3>> offsets;
    for (int dk = -1; dk <= 1; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
                const int n = std::abs(di) + std::abs(dj) + std::abs(dk);
                if (n == 0) continue;
                if (connectivity == Connectivity::face6 && n > 1) continue;
                if (connectivity == Connectivity::edge18 && n > 2) continue;
                offsets.push_back({di, dj, dk});
            }
    return offsets;
}

}  // namespace

VoxelComponents connected_components(const VoxelGrid& grid, const std::vector<std::uint8_t>& inside,
                                     std::uint8_t value, Connectivity connectivity) {
    const std::int64_t n = grid.num_voxels();
    if (static_cast<std::int64_t>(inside.size()) != n)
        throw InvalidArgumentError("connected_components: the mask has " +
                                   std::to_string(inside.size()) + " voxels, the grid " +
                                   std::to_string(n));
    const auto offsets = neighbour_offsets(connectivity);
    const auto [nx, ny, nz] = grid.size;

    std::vector<std::int32_t> raw(static_cast<std::size_t>(n), -1);
    std::vector<std::int64_t> sizes;
    std::vector<bool> border;
    std::vector<std::int64_t> queue;
    for (std::int64_t seed = 0; seed < n; ++seed) {
        if (inside[seed] != value || raw[seed] >= 0) continue;
        const auto id = static_cast<std::int32_t>(sizes.size());
        std::int64_t count = 0;
        bool touches = false;
        queue.clear();
        queue.push_back(seed);
        raw[seed] = id;
        for (std::size_t head = 0; head < queue.size(); ++head) {
            const std::int64_t v = queue[head];
            ++count;
            const int i = static_cast<int>(v % nx);
            const int j = static_cast<int>((v / nx) % ny);
            const int k = static_cast<int>(v / (std::int64_t{nx} * ny));
            if (i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1)
                touches = true;
            for (const auto& o : offsets) {
                const int a = i + o[0], b = j + o[1], c = k + o[2];
                if (!grid.contains(a, b, c)) continue;
                const std::int64_t w = grid.index(a, b, c);
                if (inside[w] != value || raw[w] >= 0) continue;
                raw[w] = id;
                queue.push_back(w);
            }
        }
        sizes.push_back(count);
        border.push_back(touches);
    }

    // Renumber from the largest; the stable sort keeps discovery order (lowest first voxel) for
    // ties, so the numbering does not depend on anything but the mask.
    std::vector<std::int32_t> order(sizes.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::int32_t a, std::int32_t b) { return sizes[a] > sizes[b]; });
    std::vector<std::int32_t> rank(sizes.size());
    for (std::size_t r = 0; r < order.size(); ++r) rank[order[r]] = static_cast<std::int32_t>(r);

    VoxelComponents out;
    out.component = std::move(raw);
    for (auto& c : out.component)
        if (c >= 0) c = rank[c];
    out.sizes.resize(sizes.size());
    out.touches_border.resize(sizes.size());
    for (std::size_t r = 0; r < order.size(); ++r) {
        out.sizes[r] = sizes[order[r]];
        out.touches_border[r] = border[order[r]];
    }
    return out;
}

MaskTopology mask_topology(const BinaryMask& mask) {
    const VoxelGrid& g = mask.grid;
    if (static_cast<std::int64_t>(mask.inside.size()) != g.num_voxels())
        throw InvalidArgumentError("mask_topology: the mask has " +
                                   std::to_string(mask.inside.size()) + " voxels, the grid " +
                                   std::to_string(g.num_voxels()));
    MaskTopology t;
    const auto at = [&](int i, int j, int k) -> bool {
        return g.contains(i, j, k) && mask.inside[g.index(i, j, k)] != 0;
    };
    std::int64_t vertices = 0, edges = 0, squares = 0, cubes = 0;
    for (int k = 0; k < g.size[2]; ++k)
        for (int j = 0; j < g.size[1]; ++j)
            for (int i = 0; i < g.size[0]; ++i) {
                if (!at(i, j, k)) continue;
                ++vertices;
                const bool x = at(i + 1, j, k), y = at(i, j + 1, k), z = at(i, j, k + 1);
                edges += int{x} + int{y} + int{z};
                const bool xy = x && y && at(i + 1, j + 1, k);
                const bool xz = x && z && at(i + 1, j, k + 1);
                const bool yz = y && z && at(i, j + 1, k + 1);
                squares += int{xy} + int{xz} + int{yz};
                if (xy && xz && yz && at(i + 1, j + 1, k + 1)) ++cubes;
            }
    t.voxels = vertices;
    t.euler_number = vertices - edges + squares - cubes;

    // Normalise to 0/1 so that any non-zero value counts as inside.
    std::vector<std::uint8_t> binary(mask.inside.size());
    std::transform(mask.inside.begin(), mask.inside.end(), binary.begin(),
                   [](std::uint8_t v) { return std::uint8_t{v != 0}; });
    const VoxelComponents fg = connected_components(g, binary, 1, Connectivity::face6);
    t.components = static_cast<int>(fg.sizes.size());
    const VoxelComponents bg = connected_components(g, binary, 0, Connectivity::vertex26);
    t.cavities =
        static_cast<int>(std::count(bg.touches_border.begin(), bg.touches_border.end(), false));
    t.handles = static_cast<int>(t.components + t.cavities - t.euler_number);
    return t;
}

}  // namespace cald
