// STL (3D Systems, "StereoLithography Interface Specification", 1988/1989). Binary: an 80-byte
// header, a uint32 triangle count, then per triangle a normal and three corners as float32
// little-endian and a uint16 attribute (50 bytes). ASCII: "solid NAME", facets of the form
// "facet normal nx ny nz / outer loop / vertex x y z (three times) / endloop / endfacet", then
// "endsolid NAME"; several solids may follow each other.
//
// A file is binary when its size is exactly 84 + 50 * count, even if its header starts with
// "solid" (many exporters write that); otherwise it must be ASCII. STL stores each triangle's
// corners on their own, so identical points are welded into shared vertices, numbered in the
// order they first appear; the stored normals are ignored (they follow from the corner order).

#include <algorithm>
#include <bit>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/io/detail/mesh_builder.h"
#include "cald/io/formats/formats.h"

namespace cald::io_detail {
namespace {

constexpr std::size_t header_bytes = 80;
constexpr std::size_t triangle_bytes = 50;

struct PointKey {
    std::uint64_t bits[3];
    bool operator==(const PointKey&) const = default;
};

struct PointHash {
    static std::uint64_t mix(std::uint64_t z) {  // splitmix64 finaliser
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
    }
    std::size_t operator()(const PointKey& k) const {
        return static_cast<std::size_t>(mix(k.bits[0] ^ mix(k.bits[1] ^ mix(k.bits[2]))));
    }
};

/// Gives each distinct point one vertex, in order of first appearance. Points are equal when
/// their coordinates are (+0 and -0 alike); NaN coordinates are compared by their bits, so the
/// map stays a map (a NaN key equal to nothing would pile every NaN point into one bucket).
class Welder {
  public:
    explicit Welder(MeshBuilder& builder) : builder_(builder) {}
    void reserve(std::size_t corners) { index_.reserve(corners / 4); }
    long long vertex(double x, double y, double z) {
        ++corners_;
        const PointKey key{{bits(x), bits(y), bits(z)}};
        const auto [it, inserted] =
            index_.try_emplace(key, static_cast<long long>(builder_.num_vertices()));
        if (inserted) builder_.add_vertex(x, y, z);
        return it->second;
    }
    [[nodiscard]] std::size_t corners() const { return corners_; }

  private:
    static std::uint64_t bits(double value) {
        return std::bit_cast<std::uint64_t>(value == 0.0 ? 0.0 : value);
    }
    MeshBuilder& builder_;
    std::unordered_map<PointKey, long long, PointHash> index_;
    std::size_t corners_ = 0;
};

bool iequals(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const auto lower = [](char c) {
            return c >= 'A' && c <= 'Z' ? static_cast<char>(c + 32) : c;
        };
        if (lower(a[i]) != lower(b[i])) return false;
    }
    return true;
}

bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

/// "solid" (any case) as the first word.
bool starts_with_solid(std::string_view bytes) {
    std::size_t i = 0;
    while (i < bytes.size() && is_space(bytes[i])) ++i;
    return bytes.size() - i >= 5 && iequals(bytes.substr(i, 5), "solid") &&
           (bytes.size() - i == 5 || is_space(bytes[i + 5]));
}

/// True if some byte is a control character no text file holds.
bool holds_binary(std::string_view bytes) {
    return std::any_of(bytes.begin(), bytes.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return u == 0x7f || (u < 0x20 && !is_space(c));
    });
}

void add_note(MeshBuilder& builder, const Welder& welder) {
    ReadInfo& info = builder.info();
    info.vertices_welded = welder.corners() - builder.num_vertices();
    info.notes.push_back("welded " + std::to_string(welder.corners()) + " triangle corners into " +
                         std::to_string(builder.num_vertices()) +
                         " shared vertices (points with equal coordinates)");
}

LoadedMesh read_binary(std::string_view bytes, const Place& place, std::size_t count) {
    MeshBuilder builder(place, MeshFormat::stl);
    builder.reserve(count, count, bytes.size() - header_bytes - 4, triangle_bytes);
    if (count == 0) fail_at_byte(place, header_bytes, "binary STL: the header says 0 triangles");
    Welder welder(builder);
    welder.reserve(3 * count);
    ByteReader in(bytes, place, header_bytes + 4);
    for (std::size_t t = 0; t < count; ++t) {
        in.skip(12, "a facet normal");
        long long corner[3];
        for (long long& c : corner) {
            const float x = in.read<float>(std::endian::little, "a corner coordinate");
            const float y = in.read<float>(std::endian::little, "a corner coordinate");
            const float z = in.read<float>(std::endian::little, "a corner coordinate");
            c = welder.vertex(x, y, z);
        }
        in.skip(2, "the attribute byte count");
        builder.add_triangle(corner[0], corner[1], corner[2]);
    }
    add_note(builder, welder);
    return std::move(builder).finish();
}

void expect_word(TokenStream& in, std::string_view word) {
    std::string quoted(1, '\'');  // built by appending: "'" + std::string trips GCC 12's -Wrestrict
    quoted += word;
    quoted += '\'';
    const std::string_view token = in.expect(quoted.c_str());
    if (!iequals(token, word)) {
        in.fail("expected '" + std::string(word) + "', found '" + shown_token(token) + "'");
    }
}

LoadedMesh read_ascii(std::string_view bytes, const Place& place) {
    MeshBuilder builder(place, MeshFormat::stl);
    Welder welder(builder);
    TokenStream in(bytes, place);
    std::vector<long long> corners;
    while (!in.at_end()) {
        const std::string_view solid = in.next();
        if (!iequals(solid, "solid")) {
            in.fail("expected 'solid' (or the end of the file), found '" + shown_token(solid) +
                    "'");
        }
        in.rest_of_line();  // the name of the solid
        for (;;) {
            const std::string_view token = in.expect("'facet' or 'endsolid'");
            if (iequals(token, "endsolid")) {
                in.rest_of_line();
                break;
            }
            if (!iequals(token, "facet")) {
                in.fail("expected 'facet' or 'endsolid', found '" + shown_token(token) + "'");
            }
            const std::size_t line = in.line();
            expect_word(in, "normal");
            for (int k = 0; k < 3; ++k) in.read_double("a facet normal coordinate");
            expect_word(in, "outer");
            expect_word(in, "loop");
            corners.clear();
            for (;;) {
                const std::string_view word = in.expect("'vertex' or 'endloop'");
                if (iequals(word, "endloop")) break;
                if (!iequals(word, "vertex")) {
                    in.fail("expected 'vertex' or 'endloop', found '" + shown_token(word) + "'");
                }
                const double x = in.read_double("a vertex coordinate");
                const double y = in.read_double("a vertex coordinate");
                const double z = in.read_double("a vertex coordinate");
                corners.push_back(welder.vertex(x, y, z));
            }
            builder.add_polygon(corners, line);
            expect_word(in, "endfacet");
        }
    }
    if (builder.num_polygons() == 0) in.fail("the file has no facets");
    add_note(builder, welder);
    return std::move(builder).finish();
}

}  // namespace

LoadedMesh read_stl(std::string_view bytes, std::string_view source) {
    const Place place{"read_stl", source};
    const bool solid = starts_with_solid(bytes);
    if (bytes.size() >= header_bytes + 4) {
        ByteReader in(bytes, place, header_bytes);
        const std::size_t count = in.read<std::uint32_t>(std::endian::little, "the triangle count");
        const std::size_t expected = header_bytes + 4 + triangle_bytes * count;
        if (bytes.size() == expected) return read_binary(bytes, place, count);
        if (!solid || holds_binary(bytes)) {
            fail_at_byte(place, header_bytes,
                         "binary STL: the header says " + std::to_string(count) +
                             " triangles, which take 84 + 50 * " + std::to_string(count) + " = " +
                             std::to_string(expected) + " bytes, but the file has " +
                             std::to_string(bytes.size()) + " bytes" +
                             (solid ? " (it starts with 'solid' but holds binary data, so it is "
                                      "not ASCII STL either)"
                                    : " (and it does not start with 'solid', so it is not ASCII "
                                      "STL either)"));
        }
    } else if (!solid || holds_binary(bytes)) {
        fail_at_byte(place, 0,
                     "expected ASCII STL (starting with 'solid') or binary STL (an 80-byte header "
                     "and a triangle count), but the file has only " +
                         std::to_string(bytes.size()) + " bytes" +
                         (solid ? " and holds binary data" : ""));
    }
    return read_ascii(bytes, place);
}

std::string write_stl(const TriMesh& mesh, const WriteOptions& options) {
    const Eigen::Matrix<double, Eigen::Dynamic, 3> normals = face_normals(mesh);
    const auto nf = static_cast<std::size_t>(mesh.num_faces());
    std::string out;
    if (options.binary) {
        if (nf > std::numeric_limits<std::uint32_t>::max()) {
            throw IoError("write_stl: the mesh has " + std::to_string(nf) +
                          " faces; binary STL holds at most 4294967295");
        }
        out.reserve(header_bytes + 4 + triangle_bytes * nf);
        // Not "solid ...": a binary header that starts so misleads readers that go by it.
        out = "binary STL written by cald";
        out.resize(header_bytes, ' ');
        append_binary(out, static_cast<std::uint32_t>(nf), std::endian::little);
        for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
            for (int k = 0; k < 3; ++k) {
                append_binary(out, static_cast<float>(normals(f, k)), std::endian::little);
            }
            for (int c = 0; c < 3; ++c) {
                for (int k = 0; k < 3; ++k) {
                    append_binary(out, static_cast<float>(mesh.V(mesh.F(f, c), k)),
                                  std::endian::little);
                }
            }
            append_binary(out, std::uint16_t{0}, std::endian::little);
        }
        return out;
    }
    out.reserve(nf * 260 + 32);
    out += "solid cald\n";
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        out += "  facet normal " + format_double(normals(f, 0)) + " " +
               format_double(normals(f, 1)) + " " + format_double(normals(f, 2)) +
               "\n    outer loop\n";
        for (int c = 0; c < 3; ++c) {
            const Eigen::Index v = mesh.F(f, c);
            out += "      vertex " + format_double(mesh.V(v, 0)) + " " +
                   format_double(mesh.V(v, 1)) + " " + format_double(mesh.V(v, 2)) + "\n";
        }
        out += "    endloop\n  endfacet\n";
    }
    out += "endsolid cald\n";
    return out;
}

}  // namespace cald::io_detail
