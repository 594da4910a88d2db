// Object File Format (Geomview OFF): "[ST][C][N]OFF", counts "#V #F #E", then vertices (extra
// per-vertex values such as colours or normals are skipped), then faces "n i0 ... i(n-1)"
// (a trailing colour is skipped). '#' starts a comment.

#include <vector>

#include "cald/io/detail/mesh_builder.h"
#include "cald/io/formats/formats.h"

namespace cald::io_detail {

LoadedMesh read_off(std::string_view bytes, std::string_view source) {
    const Place place{"read_off", source};
    TokenStream in(bytes, place, '#');
    std::string_view token = in.expect("the OFF header");
    if (token.size() >= 3 && token.substr(token.size() - 3) == "OFF") {
        if (token.find('4') != std::string_view::npos ||
            token.find('n') != std::string_view::npos) {
            in.fail("'" + std::string(token) + "': only 3-D OFF files are supported");
        }
        TokenStream peek = in;
        if (peek.next() == "BINARY") {
            in.fail("binary OFF is not supported; convert it to ASCII OFF or PLY");
        }
    } else {
        in = TokenStream(bytes, place, '#');  // no keyword: the counts come first
    }
    const std::size_t nv = in.read_count("the vertex count", bytes.size());
    const std::size_t nf = in.read_count("the face count", bytes.size());
    in.read_integer("the edge count");
    in.rest_of_line();

    MeshBuilder builder(place, MeshFormat::off);
    builder.reserve(nv, nf, bytes.size() - in.offset(), 6);
    for (std::size_t v = 0; v < nv; ++v) {
        if (in.at_end()) {
            in.fail("file ends early: the header says " + std::to_string(nv) + " vertices, found " +
                    std::to_string(v));
        }
        const double x = in.read_double("a vertex coordinate");
        const double y = in.read_double("a vertex coordinate");
        const double z = in.read_double("a vertex coordinate");
        builder.add_vertex(x, y, z);
        in.rest_of_line();
    }
    std::vector<long long> corners;
    for (std::size_t f = 0; f < nf; ++f) {
        if (in.at_end()) {
            in.fail("file ends early: the header says " + std::to_string(nf) + " faces, found " +
                    std::to_string(f));
        }
        const std::size_t line = in.line();
        const std::size_t n =
            in.read_count("the corner count of a face", bytes.size() - in.offset());
        corners.resize(n);
        for (std::size_t k = 0; k < n; ++k) corners[k] = in.read_integer("a vertex index");
        builder.add_polygon(corners, line);
        in.rest_of_line();
    }
    return std::move(builder).finish();
}

std::string write_off(const TriMesh& mesh, const WriteOptions&) {
    std::string out = "OFF\n" + std::to_string(mesh.num_vertices()) + " " +
                      std::to_string(mesh.num_faces()) + " 0\n";
    append_vertex_lines(out, mesh.V, "");
    append_triangle_lines(out, mesh.F, "3 ", 0);
    return out;
}

}  // namespace cald::io_detail
