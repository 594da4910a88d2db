// Felzenszwalb & Huttenlocher 2012, Section 2 (the one-dimensional lower envelope), applied
// along i, then j, then k.

#include "cald/volume/distance_transform.h"

#include <cmath>
#include <limits>
#include <string>

#include "cald/core/errors.h"

namespace cald {
namespace {

/// In place: f[q] <- min_p f[p] + weight (q - p)^2 over one line of n samples.
void envelope_1d(std::vector<double>& f, std::vector<double>& out, std::vector<int>& v,
                 std::vector<double>& z, int n, double weight) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    int k = -1;
    for (int q = 0; q < n; ++q) {
        if (!std::isfinite(f[q])) continue;
        double s = -inf;
        while (k >= 0) {
            const int p = v[k];
            s = ((f[q] + weight * q * q) - (f[p] + weight * p * p)) / (2.0 * weight * (q - p));
            if (s > z[k]) break;
            --k;
        }
        ++k;
        v[k] = q;
        z[k] = k == 0 ? -inf : s;
    }
    if (k < 0) {
        for (int q = 0; q < n; ++q) out[q] = inf;
        return;
    }
    z[k + 1] = inf;
    int j = 0;
    for (int q = 0; q < n; ++q) {
        while (z[j + 1] < q) ++j;
        const double d = q - v[j];
        out[q] = f[v[j]] + weight * d * d;
    }
}

}  // namespace

std::array<double, 3> voxel_spacing(const VoxelGrid& grid) {
    std::array<double, 3> s{};
    for (int a = 0; a < 3; ++a) s[a] = grid.index_to_world.block<3, 1>(0, a).norm();
    return s;
}

std::vector<float> squared_distance_transform(const VoxelGrid& grid,
                                              const std::vector<std::uint8_t>& sites,
                                              const std::array<double, 3>& spacing) {
    if (static_cast<std::int64_t>(sites.size()) != grid.num_voxels())
        throw InvalidArgumentError("squared_distance_transform: " + std::to_string(sites.size()) +
                                   " sites for a grid of " + std::to_string(grid.num_voxels()) +
                                   " voxels");
    for (int a = 0; a < 3; ++a)
        if (!(spacing[a] > 0.0) || !std::isfinite(spacing[a]))
            throw InvalidArgumentError("squared_distance_transform: spacing along axis " +
                                       std::to_string(a) + " is " + std::to_string(spacing[a]) +
                                       ", not a positive length");
    constexpr double inf = std::numeric_limits<double>::infinity();
    const std::int64_t n = grid.num_voxels();
    std::vector<double> d(static_cast<std::size_t>(n));
    for (std::int64_t v = 0; v < n; ++v) d[v] = sites[v] != 0 ? 0.0 : inf;

    const int longest = std::max({grid.size[0], grid.size[1], grid.size[2]});
    std::vector<double> line(longest), out(longest), z(longest + 1);
    std::vector<int> hull(longest);
    const std::int64_t stride[3] = {1, grid.size[0], std::int64_t{grid.size[0]} * grid.size[1]};
    for (int axis = 0; axis < 3; ++axis) {
        const int len = grid.size[axis];
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        const double weight = spacing[axis] * spacing[axis];
        for (int u = 0; u < grid.size[a1]; ++u)
            for (int w = 0; w < grid.size[a2]; ++w) {
                const std::int64_t base = u * stride[a1] + w * stride[a2];
                for (int q = 0; q < len; ++q) line[q] = d[base + q * stride[axis]];
                envelope_1d(line, out, hull, z, len, weight);
                for (int q = 0; q < len; ++q) d[base + q * stride[axis]] = out[q];
            }
    }
    std::vector<float> result(static_cast<std::size_t>(n));
    for (std::int64_t v = 0; v < n; ++v) result[v] = static_cast<float>(d[v]);
    return result;
}

}  // namespace cald
