// FreeSurfer binary surfaces (lh.white, rh.pial, *.sphere, ...), all big-endian:
//   triangle file  FF FF FE, "created by ...\n\n", int32 #V, int32 #F, #V*3 float32, #F*3 int32
//   new quad file  FF FF FD, 3-byte #V and #Q, #V*3 float32, #Q*4 3-byte indices
//   old quad file  FF FF FF, 3-byte #V and #Q, #V*3 int16 (hundredths of a mm), #Q*4 3-byte
// Anything after the faces (FreeSurfer's tags: volume geometry, command lines) is ignored.
//
// Based on: FreeSurfer utils/mrisurf.c (MRISread, mrisReadTriangleFile, mrisReadQuadFile) and
// nibabel.freesurfer.io.read_geometry, whose quad split into two triangles is followed so that
// face numbers agree with those tools.

#include <cstdint>
#include <limits>
#include <span>

#include "cald/core/errors.h"
#include "cald/io/detail/mesh_builder.h"
#include "cald/io/formats/formats.h"

namespace cald::io_detail {
namespace {

constexpr std::uint32_t triangle_magic = 0xFFFFFE;
constexpr std::uint32_t new_quad_magic = 0xFFFFFD;
constexpr std::uint32_t old_quad_magic = 0xFFFFFF;
constexpr std::string_view creator_line = "created by cald\n\n";

/// The float nearest to `value`; beyond the float range that is an infinity (a plain cast would
/// be undefined behaviour there).
float to_float(double value) {
    constexpr double most = std::numeric_limits<float>::max();
    if (value > most) return std::numeric_limits<float>::infinity();
    if (value < -most) return -std::numeric_limits<float>::infinity();
    return static_cast<float>(value);
}

std::uint32_t read3(ByteReader& in, const char* what) {
    in.require(3, what);
    const auto a = in.read<std::uint8_t>(std::endian::big, what);
    const auto b = in.read<std::uint8_t>(std::endian::big, what);
    const auto c = in.read<std::uint8_t>(std::endian::big, what);
    return (std::uint32_t{a} << 16) | (std::uint32_t{b} << 8) | std::uint32_t{c};
}

std::string hex3(std::uint32_t value) {
    static const char digits[] = "0123456789ABCDEF";
    std::string out;
    for (int shift = 16; shift >= 0; shift -= 8) {
        if (!out.empty()) out += ' ';
        out += digits[(value >> (shift + 4)) & 0xF];
        out += digits[(value >> shift) & 0xF];
    }
    return out;
}

/// Fails unless `count` items of `bytes_each` fit in what is left.
void require_items(const ByteReader& in, std::size_t count, std::size_t bytes_each,
                   const char* items) {
    if (count > in.remaining() / bytes_each) {
        in.fail("file ends early: the header says " + std::to_string(count) + " " + items + " (" +
                std::to_string(count * bytes_each) + " bytes), " + std::to_string(in.remaining()) +
                " bytes left");
    }
}

/// Fails at byte `at` unless every corner of face `face` is a vertex; the builder would check
/// too, but could not say where.
void check_corners(const MeshBuilder& builder, std::span<const long long> corners, std::size_t face,
                   const char* kind, std::size_t nv, std::size_t at) {
    for (const long long index : corners) {
        if (index < 0 || static_cast<std::size_t>(index) >= nv) {
            fail_at_byte(builder.place(), at,
                         std::string(kind) + " " + std::to_string(face) + " uses vertex " +
                             std::to_string(index) + ", but the file has " + std::to_string(nv) +
                             " vertices (valid: 0 to " + std::to_string(nv == 0 ? 0 : nv - 1) +
                             ")");
        }
    }
}

void note_trailing(MeshBuilder& builder, const ByteReader& in) {
    if (in.remaining() > 0) {
        builder.info().notes.push_back(std::to_string(in.remaining()) +
                                       " bytes after the faces (FreeSurfer tags) were ignored");
    }
}

void read_triangles(std::string_view bytes, ByteReader& in, MeshBuilder& builder) {
    // The creation line ("created by user on date"), then usually an empty line (as nibabel).
    const std::size_t newline = bytes.find('\n', in.offset());
    if (newline == std::string_view::npos) {
        in.fail(
            "file ends early: expected the creation line ('created by ...') ended by a "
            "newline, then the counts");
    }
    in.skip(newline + 1 - in.offset(), "the creation line");
    if (newline + 1 < bytes.size() && bytes[newline + 1] == '\n') in.skip(1, "the creation line");

    const std::size_t counts_at = in.offset();
    const auto nv = in.read<std::int32_t>(std::endian::big, "the vertex count");
    const auto nf = in.read<std::int32_t>(std::endian::big, "the face count");
    if (nv < 0 || nf < 0) {
        fail_at_byte(builder.place(), counts_at,
                     "the vertex and face counts are " + std::to_string(nv) + " and " +
                         std::to_string(nf) + "; counts cannot be negative");
    }
    require_items(in, static_cast<std::size_t>(nv), 12, "vertices");
    builder.reserve(static_cast<std::size_t>(nv), static_cast<std::size_t>(nf), in.remaining(), 12);
    for (std::int32_t v = 0; v < nv; ++v) {
        const auto x = in.read<float>(std::endian::big, "a vertex");
        const auto y = in.read<float>(std::endian::big, "a vertex");
        const auto z = in.read<float>(std::endian::big, "a vertex");
        builder.add_vertex(x, y, z);
    }
    require_items(in, static_cast<std::size_t>(nf), 12, "faces");
    for (std::int32_t f = 0; f < nf; ++f) {
        const std::size_t at = in.offset();
        long long corner[3];
        for (long long& k : corner) k = in.read<std::int32_t>(std::endian::big, "a face");
        check_corners(builder, corner, static_cast<std::size_t>(f), "face", nv, at);
        builder.add_triangle(corner[0], corner[1], corner[2]);
    }
    note_trailing(builder, in);
}

void read_quads(ByteReader& in, MeshBuilder& builder, bool float_coordinates) {
    const std::size_t nv = read3(in, "the vertex count");
    const std::size_t nq = read3(in, "the quad count");
    const std::size_t coordinate_bytes = float_coordinates ? 4 : 2;
    require_items(in, nv, 3 * coordinate_bytes, "vertices");
    builder.reserve(nv, 2 * nq, in.remaining(), 6);
    for (std::size_t v = 0; v < nv; ++v) {
        double p[3];
        for (double& value : p) {
            value = float_coordinates
                        ? static_cast<double>(in.read<float>(std::endian::big, "a vertex"))
                        : in.read<std::int16_t>(std::endian::big, "a vertex") / 100.0;
        }
        builder.add_vertex(p[0], p[1], p[2]);
    }
    require_items(in, nq, 12, "quads");
    for (std::size_t q = 0; q < nq; ++q) {
        const std::size_t at = in.offset();
        long long c[4];
        for (long long& corner : c) corner = read3(in, "a quad");
        check_corners(builder, c, q, "quad", nv, at);
        // FreeSurfer's split: the diagonal depends on the parity of the first corner.
        if (c[0] % 2 == 0) {
            builder.add_triangle(c[0], c[1], c[3]);
            builder.add_triangle(c[2], c[3], c[1]);
        } else {
            builder.add_triangle(c[0], c[1], c[2]);
            builder.add_triangle(c[0], c[2], c[3]);
        }
    }
    builder.info().notes.push_back(std::string(float_coordinates ? "new" : "old") +
                                   "-style FreeSurfer quad file: " + std::to_string(nq) +
                                   " quads were split into two triangles each (FreeSurfer's rule)");
    note_trailing(builder, in);
}

}  // namespace

LoadedMesh read_freesurfer(std::string_view bytes, std::string_view source) {
    const Place place{"read_freesurfer", source};
    if (bytes.empty())
        fail_at_byte(place, 0, "the file is empty: expected the magic number FF FF FE");
    ByteReader in(bytes, place);
    const std::uint32_t magic = read3(in, "the magic number");
    MeshBuilder builder(place, MeshFormat::freesurfer);
    switch (magic) {
        case triangle_magic:
            read_triangles(bytes, in, builder);
            break;
        case new_quad_magic:
            read_quads(in, builder, true);
            break;
        case old_quad_magic:
            read_quads(in, builder, false);
            break;
        default:
            fail_at_byte(place, 0,
                         "the magic number is " + hex3(magic) +
                             "; expected FF FF FE (a FreeSurfer triangle surface) or FF FF FD / "
                             "FF FF FF (a quad surface)");
    }
    return std::move(builder).finish();
}

std::string write_freesurfer(const TriMesh& mesh, const WriteOptions&) {
    constexpr auto most = static_cast<Eigen::Index>(std::numeric_limits<std::int32_t>::max());
    if (mesh.num_vertices() > most || mesh.num_faces() > most) {
        throw IoError("write_freesurfer: the mesh has " + std::to_string(mesh.num_vertices()) +
                      " vertices and " + std::to_string(mesh.num_faces()) +
                      " faces; the format holds at most 2^31 - 1 of each");
    }
    std::string out = "\xFF\xFF\xFE";
    out += creator_line;  // no date, so equal meshes give equal bytes
    out.reserve(out.size() + 8 + 12 * static_cast<std::size_t>(mesh.num_vertices()) +
                12 * static_cast<std::size_t>(mesh.num_faces()));
    append_binary(out, static_cast<std::int32_t>(mesh.num_vertices()), std::endian::big);
    append_binary(out, static_cast<std::int32_t>(mesh.num_faces()), std::endian::big);
    for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
        for (int k = 0; k < 3; ++k) {
            append_binary(out, to_float(mesh.V(v, k)), std::endian::big);
        }
    }
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k)
            append_binary(out, std::int32_t{mesh.F(f, k)}, std::endian::big);
    }
    return out;
}

}  // namespace cald::io_detail
