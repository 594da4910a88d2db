// BYU / Movie.BYU polygon files (.byu, .g), free-format text:
//   nparts nverts npolys nconnects
//   nparts pairs "first last"      (1-based, inclusive polygon ranges of each part)
//   nverts * 3 coordinates
//   nconnects 1-based vertex indices; the last index of each polygon is negated.
// Parts only group polygons, so the reader checks their ranges and then reads one mesh.

#include <vector>

#include "cald/io/detail/mesh_builder.h"
#include "cald/io/formats/formats.h"

namespace cald::io_detail {

LoadedMesh read_byu(std::string_view bytes, std::string_view source) {
    const Place place{"read_byu", source};
    TokenStream in(bytes, place);
    if (in.at_end())
        in.fail("the file is empty: expected the header 'parts vertices polygons edges'");
    // Every value needs at least two bytes of text, so no honest count exceeds the file size.
    const std::size_t limit = bytes.size();
    const std::size_t nparts = in.read_count("the part count", limit);
    const std::size_t nv = in.read_count("the vertex count", limit);
    const std::size_t np = in.read_count("the polygon count", limit);
    const std::size_t nc = in.read_count("the connection count", limit);
    if (3 * np > nc) {
        in.fail("the header says " + std::to_string(np) + " polygons but only " +
                std::to_string(nc) + " connections; a polygon needs at least 3");
    }

    for (std::size_t p = 0; p < nparts; ++p) {
        if (in.at_end()) {
            in.fail("file ends early: the header says " + std::to_string(nparts) +
                    " parts, found " + std::to_string(p));
        }
        const long long first = in.read_integer("the first polygon of a part");
        const long long last = in.read_integer("the last polygon of a part");
        if (first < 1 || last < first || static_cast<unsigned long long>(last) > np) {
            in.fail("part " + std::to_string(p + 1) + " covers polygons " + std::to_string(first) +
                    " to " + std::to_string(last) +
                    "; expected 1 <= first <= last <= " + std::to_string(np));
        }
    }

    MeshBuilder builder(place, MeshFormat::byu);
    builder.reserve(nv, np, bytes.size() - in.offset(), 6);
    for (std::size_t v = 0; v < nv; ++v) {
        if (in.at_end()) {
            in.fail("file ends early: the header says " + std::to_string(nv) + " vertices, found " +
                    std::to_string(v));
        }
        const double x = in.read_double("a vertex coordinate");
        const double y = in.read_double("a vertex coordinate");
        const double z = in.read_double("a vertex coordinate");
        builder.add_vertex(x, y, z);
    }

    std::vector<long long> corners;
    std::size_t polygon_line = 0;
    for (std::size_t c = 0; c < nc; ++c) {
        if (in.at_end()) {
            in.fail("file ends early: the header says " + std::to_string(nc) +
                    " connections, found " + std::to_string(c));
        }
        if (corners.empty()) polygon_line = in.line();
        const long long index = in.read_integer("a vertex index");
        // Checked here rather than by the builder, so the message can speak BYU's 1-based indices.
        if (index == 0 || index < -static_cast<long long>(nv) ||
            index > static_cast<long long>(nv)) {
            in.fail("polygon " + std::to_string(builder.num_polygons() + 1) + " uses vertex " +
                    std::to_string(index) + ", but the file has " + std::to_string(nv) +
                    " vertices (BYU indices run from 1 to " + std::to_string(nv) +
                    ", negative to close a polygon)");
        }
        // 1-based in the file; a negative index closes its polygon.
        corners.push_back((index < 0 ? -index : index) - 1);
        if (index < 0) {
            if (builder.num_polygons() == np) {
                in.fail("more polygons than the " + std::to_string(np) + " the header says");
            }
            builder.add_polygon(corners, polygon_line);
            corners.clear();
        }
    }
    if (!corners.empty()) {
        in.fail("the last polygon is not closed: its last index must be negative");
    }
    if (builder.num_polygons() != np) {
        in.fail("the header says " + std::to_string(np) + " polygons, found " +
                std::to_string(builder.num_polygons()));
    }
    if (!in.at_end()) {
        builder.info().notes.push_back("data after the connectivity (from line " +
                                       std::to_string(in.line()) + ") was ignored");
    }
    return std::move(builder).finish();
}

std::string write_byu(const TriMesh& mesh, const WriteOptions&) {
    const auto nv = static_cast<std::size_t>(mesh.num_vertices());
    const auto nf = static_cast<std::size_t>(mesh.num_faces());
    // One part holding every face (no part for a mesh without faces: a part cannot be empty).
    std::string out = (nf > 0 ? "1 " : "0 ") + std::to_string(nv) + " " + std::to_string(nf) + " " +
                      std::to_string(3 * nf) + "\n" +
                      (nf > 0 ? "1 " + std::to_string(nf) + "\n" : "");
    out.reserve(out.size() + nv * 60 + nf * 24);
    for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
        out += format_double(mesh.V(v, 0)) + " " + format_double(mesh.V(v, 1)) + " " +
               format_double(mesh.V(v, 2)) + "\n";
    }
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        out += std::to_string(mesh.F(f, 0) + 1LL) + " " + std::to_string(mesh.F(f, 1) + 1LL) + " " +
               std::to_string(-(mesh.F(f, 2) + 1LL)) + "\n";
    }
    return out;
}

}  // namespace cald::io_detail
