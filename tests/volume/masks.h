#pragma once
// Masks built in code for the volume tests.

#include <cmath>
#include <cstdint>
#include <functional>
#include <random>

#include "cald/volume/label_map.h"

namespace cald::test {

inline BinaryMask empty_mask(int nx, int ny, int nz) {
    BinaryMask m;
    m.grid.size = {nx, ny, nz};
    m.inside.assign(static_cast<std::size_t>(m.grid.num_voxels()), 0);
    return m;
}

inline void set(BinaryMask& m, int i, int j, int k, bool value = true) {
    m.inside[m.grid.index(i, j, k)] = value ? 1 : 0;
}

inline bool get(const BinaryMask& m, int i, int j, int k) {
    return m.grid.contains(i, j, k) && m.inside[m.grid.index(i, j, k)] != 0;
}

/// Every voxel whose centre satisfies the predicate.
inline BinaryMask mask_of(int nx, int ny, int nz,
                          const std::function<bool(double, double, double)>& in) {
    BinaryMask m = empty_mask(nx, ny, nz);
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                if (in(i, j, k)) set(m, i, j, k);
    return m;
}

inline void fill_box(BinaryMask& m, int i0, int j0, int k0, int i1, int j1, int k1,
                     bool value = true) {
    for (int k = k0; k <= k1; ++k)
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) set(m, i, j, k, value);
}

/// A ball of radius r voxels around the grid centre.
inline BinaryMask ball_mask(int n, double r) {
    const double c = (n - 1) / 2.0;
    return mask_of(n, n, n, [&](double x, double y, double z) {
        return (x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c) <= r * r;
    });
}

/// A solid torus around the z axis through the grid centre.
inline BinaryMask torus_mask(int n, double major, double minor) {
    const double c = (n - 1) / 2.0;
    return mask_of(n, n, n, [&](double x, double y, double z) {
        const double q = std::hypot(x - c, y - c) - major;
        return q * q + (z - c) * (z - c) <= minor * minor;
    });
}

/// Independent random voxels with the given probability: every touching case occurs.
inline BinaryMask random_mask(int n, double p, unsigned seed) {
    std::mt19937 rng(seed);
    std::bernoulli_distribution coin(p);
    BinaryMask m = empty_mask(n, n, n);
    for (auto& v : m.inside) v = coin(rng) ? 1 : 0;
    return m;
}

}  // namespace cald::test
