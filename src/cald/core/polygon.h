#pragma once
// Splitting a polygon face into triangles, for readers of formats that allow polygons.
//
// Based on: ear clipping (Meisters 1975, "Polygons have ears") in the plane of the polygon's
// Newell normal, which triangulates any simple polygon, convex or not, without new vertices.

#include <array>
#include <span>
#include <vector>

#include "cald/core/trimesh.h"

namespace cald {

/// Triangles covering the polygon `corners` (indices into positions, in order), oriented like
/// the polygon. A polygon that is not simple in its plane (or has non-finite coordinates, or
/// more than 1024 corners) is finished as a fan from its first remaining corner.
/// \pre corners.size() >= 3 and every index is a row of positions
[[nodiscard]] std::vector<std::array<int, 3>> triangulate_polygon(const Vertices& positions,
                                                                  std::span<const int> corners);

}  // namespace cald
