#pragma once
// MeshBuilder: what every reader fills. It checks each face index against the vertex count,
// splits polygons into triangles and records what it did in ReadInfo, so no reader repeats that.
// Internal to cald::io.

#include <span>
#include <vector>

#include "cald/io/detail/parse.h"
#include "cald/io/mesh_io.h"

namespace cald::io_detail {

class MeshBuilder {
  public:
    MeshBuilder(Place place, MeshFormat format) : place_(place) { info_.format = format; }

    /// Reserves room for at most `vertices` and `faces`, clamped to what `bytes_left` could hold
    /// at `min_bytes_per_item` each, so a header that lies about its counts costs no memory.
    void reserve(std::size_t vertices, std::size_t faces, std::size_t bytes_left,
                 std::size_t min_bytes_per_item);

    void add_vertex(double x, double y, double z) {
        coords_.push_back(x);
        coords_.push_back(y);
        coords_.push_back(z);
    }
    [[nodiscard]] std::size_t num_vertices() const { return coords_.size() / 3; }

    /// Adds a face with zero-based corner indices. `line` (0 if unknown) is used in messages.
    /// \throw IoError if it has fewer than three corners
    void add_polygon(std::span<const long long> corners, std::size_t line = 0);
    void add_triangle(long long a, long long b, long long c, std::size_t line = 0) {
        const long long t[3] = {a, b, c};
        add_polygon(t, line);
    }
    [[nodiscard]] std::size_t num_polygons() const { return polygon_start_.size() - 1; }

    ReadInfo& info() { return info_; }
    [[nodiscard]] const Place& place() const { return place_; }

    /// Checks every index, triangulates, and hands over the mesh.
    /// \throw IoError naming the first face with an index outside [0, #V)
    LoadedMesh finish() &&;

  private:
    Place place_;
    ReadInfo info_;
    std::vector<double> coords_;
    std::vector<long long> corners_;
    std::vector<std::size_t> polygon_start_{0};
    std::vector<std::size_t> polygon_line_;
};

}  // namespace cald::io_detail
