#include "cald/io/detail/mesh_builder.h"

#include <algorithm>
#include <limits>

#include "cald/core/polygon.h"

namespace cald::io_detail {

void MeshBuilder::reserve(std::size_t vertices, std::size_t faces, std::size_t bytes_left,
                          std::size_t min_bytes_per_item) {
    const std::size_t most = bytes_left / std::max<std::size_t>(min_bytes_per_item, 1);
    coords_.reserve(3 * std::min(vertices, most));
    const std::size_t f = std::min(faces, most);
    corners_.reserve(3 * f);
    polygon_start_.reserve(f + 1);
    polygon_line_.reserve(f);
}

void MeshBuilder::add_polygon(std::span<const long long> corners, std::size_t line) {
    if (corners.size() < 3) {
        const std::string what = "face " + std::to_string(num_polygons()) + " has " +
                                 std::to_string(corners.size()) +
                                 " corners; a face needs at least 3";
        if (line) fail_at_line(place_, line, what);
        fail(place_, what);
    }
    corners_.insert(corners_.end(), corners.begin(), corners.end());
    polygon_start_.push_back(corners_.size());
    polygon_line_.push_back(line);
}

LoadedMesh MeshBuilder::finish() && {
    LoadedMesh out;
    const std::size_t nv = num_vertices();
    const std::size_t np = num_polygons();
    if (nv > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
        fail(place_,
             "the file has " + std::to_string(nv) + " vertices; at most 2^31 - 1 are supported");
    }
    out.mesh.V.resize(static_cast<Eigen::Index>(nv), 3);
    for (std::size_t v = 0; v < nv; ++v) {
        for (int k = 0; k < 3; ++k)
            out.mesh.V(static_cast<Eigen::Index>(v), k) = coords_[3 * v + k];
    }
    coords_ = {};

    std::size_t triangles = 0;
    for (std::size_t p = 0; p < np; ++p) {
        const std::size_t n = polygon_start_[p + 1] - polygon_start_[p];
        for (std::size_t k = polygon_start_[p]; k < polygon_start_[p + 1]; ++k) {
            const long long index = corners_[k];
            if (index < 0 || static_cast<std::size_t>(index) >= nv) {
                const std::string what = "face " + std::to_string(p) + " uses vertex " +
                                         std::to_string(index) + ", but the file has " +
                                         std::to_string(nv) + " vertices (valid: 0 to " +
                                         std::to_string(nv == 0 ? 0 : nv - 1) + ")";
                if (polygon_line_[p]) fail_at_line(place_, polygon_line_[p], what);
                fail(place_, what);
            }
        }
        triangles += n - 2;
        info_.largest_polygon = std::max(info_.largest_polygon, n);
        if (n > 3) ++info_.polygons_triangulated;
    }
    if (triangles > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
        fail(place_, "too many faces (" + std::to_string(triangles) + ")");
    }

    out.mesh.F.resize(static_cast<Eigen::Index>(triangles), 3);
    Eigen::Index row = 0;
    std::vector<int> loop;
    for (std::size_t p = 0; p < np; ++p) {
        loop.assign(corners_.begin() + static_cast<std::ptrdiff_t>(polygon_start_[p]),
                    corners_.begin() + static_cast<std::ptrdiff_t>(polygon_start_[p + 1]));
        if (loop.size() == 3) {
            out.mesh.F.row(row++) << loop[0], loop[1], loop[2];
            continue;
        }
        for (const auto& t : triangulate_polygon(out.mesh.V, loop)) {
            out.mesh.F.row(row++) << t[0], t[1], t[2];
        }
    }
    if (info_.polygons_triangulated > 0) {
        info_.notes.push_back(std::to_string(info_.polygons_triangulated) + " polygons (up to " +
                              std::to_string(info_.largest_polygon) +
                              " corners) were split into triangles");
    }
    out.info = std::move(info_);
    return out;
}

}  // namespace cald::io_detail
