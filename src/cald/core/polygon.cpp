#include "cald/core/polygon.h"

#include <cassert>

#include <Eigen/Geometry>

namespace cald {
namespace {

using Vec2 = Eigen::Vector2d;

double cross2(const Vec2& a, const Vec2& b, const Vec2& c) {
    return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

bool inside_triangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
    return cross2(a, b, p) >= 0.0 && cross2(b, c, p) >= 0.0 && cross2(c, a, p) >= 0.0;
}

}  // namespace

std::vector<std::array<int, 3>> triangulate_polygon(const Vertices& positions,
                                                    std::span<const int> corners) {
    assert(corners.size() >= 3);
    std::vector<std::array<int, 3>> out;
    const std::size_t n = corners.size();
    out.reserve(n - 2);
    if (n == 3) {
        out.push_back({corners[0], corners[1], corners[2]});
        return out;
    }

    // Newell's normal is robust for non-planar and non-convex polygons alike.
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d p = positions.row(corners[i]);
        const Eigen::Vector3d q = positions.row(corners[(i + 1) % n]);
        normal += (p - q).cross(p + q) * 0.5;
    }
    std::vector<int> ring(corners.begin(), corners.end());
    const auto fan = [&] {
        for (std::size_t i = 1; i + 1 < ring.size(); ++i)
            out.push_back({ring[0], ring[i], ring[i + 1]});
    };
    // Ear clipping is quadratic to cubic in the corner count; polygons in meshes are small, and a
    // huge one (only seen in broken or hostile files) is fanned so reading stays fast.
    constexpr std::size_t max_clipped_corners = 1024;
    if (!normal.allFinite() || normal.norm() == 0.0 || n > max_clipped_corners) {
        fan();
        return out;
    }
    normal.normalize();
    // Orthonormal frame of the plane, oriented so the polygon is counter-clockwise in it.
    const Eigen::Vector3d u = normal.unitOrthogonal();
    const Eigen::Vector3d w = normal.cross(u);
    std::vector<Vec2> flat(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d p = positions.row(corners[i]);
        flat[i] = Vec2(p.dot(u), p.dot(w));
    }
    std::vector<std::size_t> idx(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = i;

    while (idx.size() > 3) {
        const std::size_t m = idx.size();
        bool clipped = false;
        for (std::size_t i = 0; i < m && !clipped; ++i) {
            const std::size_t ia = idx[(i + m - 1) % m], ib = idx[i], ic = idx[(i + 1) % m];
            if (cross2(flat[ia], flat[ib], flat[ic]) <= 0.0) continue;  // reflex or flat corner
            bool empty = true;
            for (std::size_t j = 0; j < m && empty; ++j) {
                const std::size_t k = idx[j];
                if (k == ia || k == ib || k == ic) continue;
                empty = !inside_triangle(flat[k], flat[ia], flat[ib], flat[ic]);
            }
            if (!empty) continue;
            out.push_back({corners[ia], corners[ib], corners[ic]});
            idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(i));
            clipped = true;
        }
        if (!clipped) break;  // not simple in its plane: finish with a fan
    }
    ring.clear();
    for (std::size_t k : idx) ring.push_back(corners[k]);
    fan();
    return out;
}

}  // namespace cald
