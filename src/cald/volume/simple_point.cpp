// Topological numbers by flood fill on 27-bit masks (see simple_point.h for the definition).

#include "cald/volume/simple_point.h"

#include <array>
#include <bit>
#include <cstdlib>

namespace cald {
namespace {

constexpr int centre = 13;

struct Tables {
    std::array<std::uint32_t, 27> adjacent6{};   ///< 6-neighbours inside the 18-neighbourhood
    std::array<std::uint32_t, 27> adjacent26{};  ///< 26-neighbours inside the 26-neighbourhood
    std::uint32_t n18 = 0;                       ///< the 18-neighbourhood without the centre
    std::uint32_t n26 = 0;                       ///< the 26-neighbourhood without the centre
    std::uint32_t n6 = 0;                        ///< the 6 face neighbours
};

Tables make_tables() {
    Tables t;
    const auto coords = [](int n) {
        return std::array<int, 3>{n % 3 - 1, n / 3 % 3 - 1, n / 9 - 1};
    };
    const auto l1 = [](const std::array<int, 3>& c) {
        return std::abs(c[0]) + std::abs(c[1]) + std::abs(c[2]);
    };
    for (int a = 0; a < 27; ++a) {
        if (a == centre) continue;
        const auto ca = coords(a);
        if (l1(ca) <= 2) t.n18 |= 1u << a;
        if (l1(ca) == 1) t.n6 |= 1u << a;
        t.n26 |= 1u << a;
        for (int b = 0; b < 27; ++b) {
            if (b == centre || b == a) continue;
            const auto cb = coords(b);
            const std::array<int, 3> d{cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]};
            if (std::abs(d[0]) > 1 || std::abs(d[1]) > 1 || std::abs(d[2]) > 1) continue;
            t.adjacent26[a] |= 1u << b;
            if (l1(d) == 1 && l1(cb) <= 2) t.adjacent6[a] |= 1u << b;
        }
    }
    return t;
}

const Tables& tables() {
    static const Tables t = make_tables();
    return t;
}

/// Number of components of `set` (under `adjacent`) that contain a bit of `seeds`.
int count_components(std::uint32_t set, std::uint32_t seeds,
                     const std::array<std::uint32_t, 27>& adjacent) {
    int count = 0;
    while ((seeds & set) != 0) {
        std::uint32_t component = 1u << std::countr_zero(seeds & set);
        std::uint32_t frontier = component;
        while (frontier != 0) {
            std::uint32_t grown = 0;
            for (std::uint32_t f = frontier; f != 0; f &= f - 1)
                grown |= adjacent[std::countr_zero(f)];
            frontier = grown & set & ~component;
            component |= frontier;
        }
        set &= ~component;
        ++count;
    }
    return count;
}

}  // namespace

int t6_object(Neighbourhood object) {
    const Tables& t = tables();
    return count_components(object & t.n18, t.n6, t.adjacent6);
}

int t26_background(Neighbourhood object) {
    const Tables& t = tables();
    const std::uint32_t background = ~object & t.n26;
    return count_components(background, background, t.adjacent26);
}

bool is_simple_6_26(Neighbourhood object) {
    return t6_object(object) == 1 && t26_background(object) == 1;
}

}  // namespace cald
