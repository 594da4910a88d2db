// STL: round trips (binary to float precision, ASCII exactly), welding of identical points, the
// binary-or-ASCII decision, the real Colin27 file, and every rejection path with its place.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "support/read_error.h"
#include "support/test_data.h"

namespace {

using cald::MeshFormat;

cald::LoadedMesh read_stl_bytes(std::string_view bytes) {
    return cald::read_mesh_from_memory(bytes, MeshFormat::stl, "x.stl");
}

std::string read_error(std::string_view bytes) {
    return cald::test::read_error(bytes, MeshFormat::stl, "x.stl");
}

bool contains(const std::string& text, std::string_view part) {
    return text.find(part) != std::string::npos;
}

/// The mesh with its vertices renumbered in the order the faces first use them: what an STL
/// round trip gives back.
cald::TriMesh by_first_use(const cald::TriMesh& mesh) {
    std::vector<int> index(static_cast<std::size_t>(mesh.num_vertices()), -1);
    cald::TriMesh out;
    out.F.resize(mesh.num_faces(), 3);
    std::vector<int> order;
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k) {
            int& i = index[static_cast<std::size_t>(mesh.F(f, k))];
            if (i < 0) {
                i = static_cast<int>(order.size());
                order.push_back(mesh.F(f, k));
            }
            out.F(f, k) = i;
        }
    }
    out.V.resize(static_cast<Eigen::Index>(order.size()), 3);
    for (std::size_t i = 0; i < order.size(); ++i) {
        out.V.row(static_cast<Eigen::Index>(i)) = mesh.V.row(order[i]);
    }
    return out;
}

void put_u32(std::string& out, std::uint32_t value) {
    for (int b = 0; b < 4; ++b) out += static_cast<char>((value >> (8 * b)) & 0xff);
}

void put_f32(std::string& out, float value) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &value, 4);
    put_u32(out, bits);
}

/// Binary STL of the given triangles (9 coordinates each), normals zero.
std::string binary_stl(const std::vector<std::vector<float>>& triangles,
                       const std::string& header = "made by hand") {
    std::string out = header;
    out.resize(80, ' ');
    put_u32(out, static_cast<std::uint32_t>(triangles.size()));
    for (const auto& t : triangles) {
        for (int k = 0; k < 3; ++k) put_f32(out, 0.0f);
        for (const float c : t) put_f32(out, c);
        out += std::string(2, '\0');
    }
    return out;
}

constexpr std::string_view two_facets =
    "solid pair\n"
    "  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n"
    "      vertex 0 1 0\n    endloop\n  endfacet\n"
    "  facet normal 0 0 1\n    outer loop\n      vertex 0 1 0\n      vertex 1 0 0\n"
    "      vertex 1 1 0\n    endloop\n  endfacet\n"
    "endsolid pair\n";

// ---------------------------------------------------------------------------------------------

TEST(StlTest, RoundTripBinaryIsExactToFloatPrecision) {
    for (const cald::TriMesh& mesh : {cald::icosphere(2), cald::cube(2), cald::tetrahedron()}) {
        const cald::TriMesh expected = by_first_use(mesh);
        const cald::LoadedMesh back =
            read_stl_bytes(cald::write_mesh_to_memory(mesh, MeshFormat::stl));
        EXPECT_EQ(back.info.format, MeshFormat::stl);
        ASSERT_EQ(back.mesh.num_vertices(), mesh.num_vertices());
        EXPECT_EQ(back.mesh.F, expected.F);
        const Eigen::MatrixXd as_float = expected.V.cast<float>().cast<double>();
        EXPECT_EQ(Eigen::MatrixXd(back.mesh.V), as_float);
        EXPECT_LE((back.mesh.V - expected.V).cwiseAbs().maxCoeff(), 1e-7);
    }
}

TEST(StlTest, RoundTripAsciiIsExact) {
    for (const cald::TriMesh& mesh : {cald::icosphere(2), cald::cube(2), cald::tetrahedron()}) {
        const cald::TriMesh expected = by_first_use(mesh);
        const cald::LoadedMesh back = read_stl_bytes(
            cald::write_mesh_to_memory(mesh, MeshFormat::stl, cald::WriteOptions{false}));
        EXPECT_EQ(back.mesh.V, expected.V);
        EXPECT_EQ(back.mesh.F, expected.F);
    }
}

TEST(StlTest, WeldingIsCountedAndNoted) {
    const cald::TriMesh mesh = cald::icosphere(1);
    const cald::LoadedMesh back = read_stl_bytes(cald::write_mesh_to_memory(mesh, MeshFormat::stl));
    EXPECT_EQ(back.info.vertices_welded, 3u * 80 - 42);
    ASSERT_EQ(back.info.notes.size(), 1u);
    EXPECT_TRUE(contains(back.info.notes[0], "welded 240 triangle corners into 42 shared vertices"))
        << back.info.notes[0];
}

TEST(StlTest, BinaryWriterWritesUnitFaceNormalsAndNoSolidHeader) {
    const cald::TriMesh mesh = cald::tetrahedron();
    const std::string bytes = cald::write_mesh_to_memory(mesh, MeshFormat::stl);
    ASSERT_EQ(bytes.size(), 84u + 50 * 4);
    EXPECT_NE(bytes.rfind("solid", 0), 0u);
    const auto normals = cald::face_normals(mesh);
    for (int f = 0; f < 4; ++f) {
        for (int k = 0; k < 3; ++k) {
            std::uint32_t bits = 0;
            for (int b = 3; b >= 0; --b) {
                bits = bits << 8 | static_cast<unsigned char>(bytes[84 + 50 * f + 4 * k + b]);
            }
            float value = 0.0f;
            std::memcpy(&value, &bits, 4);
            EXPECT_EQ(value, static_cast<float>(normals(f, k)));
        }
    }
    const std::string ascii =
        cald::write_mesh_to_memory(mesh, MeshFormat::stl, cald::WriteOptions{false});
    EXPECT_EQ(ascii.rfind("solid cald\n  facet normal ", 0), 0u);
    EXPECT_TRUE(ascii.ends_with("endsolid cald\n"));
}

TEST(StlTest, BinaryWhoseHeaderStartsWithSolidIsReadAsBinary) {
    std::string bytes = cald::write_mesh_to_memory(cald::tetrahedron(), MeshFormat::stl);
    const std::string header = "solid exported by a tool that writes this into binary files";
    bytes.replace(0, header.size(), header);
    const cald::LoadedMesh m = read_stl_bytes(bytes);
    EXPECT_EQ(m.mesh.num_vertices(), 4);
    EXPECT_EQ(m.mesh.num_faces(), 4);
}

TEST(StlTest, IdenticalPointsAreWeldedInFirstAppearanceOrder) {
    const cald::LoadedMesh m = read_stl_bytes(two_facets);
    ASSERT_EQ(m.mesh.num_vertices(), 4);
    EXPECT_EQ(m.mesh.V.row(3), Eigen::RowVector3d(1, 1, 0));
    ASSERT_EQ(m.mesh.num_faces(), 2);
    EXPECT_EQ(m.mesh.F.row(0), Eigen::RowVector3i(0, 1, 2));
    EXPECT_EQ(m.mesh.F.row(1), Eigen::RowVector3i(2, 1, 3));
    EXPECT_EQ(m.info.vertices_welded, 2u);
}

TEST(StlTest, NegativeZeroIsWeldedWithZero) {
    const cald::LoadedMesh m = read_stl_bytes(
        binary_stl({{0.0f, 0.0f, 0.0f, 1, 0, 0, 0, 1, 0}, {-0.0f, 0.0f, -0.0f, 0, 1, 0, 1, 0, 0}}));
    EXPECT_EQ(m.mesh.num_vertices(), 3);
    EXPECT_EQ(m.info.vertices_welded, 3u);
}

TEST(StlTest, NonFiniteCoordinatesAreDataNotErrors) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<std::vector<float>> triangles(100, {nan, nan, nan, inf, 0, 0, 0, nan, 0});
    const cald::LoadedMesh m = read_stl_bytes(binary_stl(triangles));
    // NaN points with the same bits are one point: three distinct vertices in all.
    EXPECT_EQ(m.mesh.num_vertices(), 3);
    EXPECT_EQ(m.mesh.num_faces(), 100);
    EXPECT_TRUE(std::isnan(m.mesh.V(0, 0)));
}

TEST(StlTest, SeveralSolidsAndUppercaseKeywordsAreRead) {
    std::string upper;
    for (const char c : std::string(two_facets)) upper += static_cast<char>(std::toupper(c));
    std::string crlf;
    for (const char c : std::string(two_facets)) {
        if (c == '\n') crlf += '\r';
        crlf += c;
    }
    const std::string text = std::string(two_facets) + upper + "solid\r\n" + crlf.substr(12);
    const cald::LoadedMesh m = read_stl_bytes(text);
    EXPECT_EQ(m.mesh.num_faces(), 6);
    EXPECT_EQ(m.mesh.num_vertices(), 4);
}

TEST(StlTest, LoopsWithMoreCornersAreTriangulatedAndCounted) {
    const cald::LoadedMesh m = read_stl_bytes(
        "solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
        "vertex 0 1 0\nendloop\nendfacet\nendsolid q\n");
    EXPECT_EQ(m.mesh.num_faces(), 2);
    EXPECT_EQ(m.info.polygons_triangulated, 1u);
    EXPECT_EQ(m.info.largest_polygon, 4u);
}

TEST(StlTest, RealColin27GlobusPallidusMatchesItsOffTwin) {
    CALD_REQUIRE_SHARED_DATA();
    const auto root = *cald::test::shared_data();
    const cald::LoadedMesh stl = cald::read_mesh(root / "formats/globus_pallidus_left_colin27.stl");
    const cald::LoadedMesh off =
        cald::read_mesh(root / "meshes/med_globus_pallidus_left_colin27.off");
    ASSERT_EQ(stl.mesh.num_vertices(), 1266);
    ASSERT_EQ(stl.mesh.num_faces(), 2528);
    EXPECT_EQ(stl.info.vertices_welded, 3u * 2528 - 1266);
    // The STL numbers its vertices in the order the faces use them, the OFF file does not:
    // match each vertex to the nearest one of the twin, and the faces through that matching.
    const Eigen::Index n = off.mesh.num_vertices();
    ASSERT_EQ(n, 1266);
    std::vector<int> twin(1266, -1);
    std::vector<int> taken(1266, 0);
    for (Eigen::Index v = 0; v < n; ++v) {
        Eigen::Index nearest = 0;
        const double d =
            (off.mesh.V.rowwise() - stl.mesh.V.row(v)).rowwise().squaredNorm().minCoeff(&nearest);
        EXPECT_LE(std::sqrt(d), 1e-4) << v;
        twin[static_cast<std::size_t>(v)] = static_cast<int>(nearest);
        ++taken[static_cast<std::size_t>(nearest)];
    }
    for (const int t : taken) ASSERT_EQ(t, 1);
    std::vector<std::array<int, 3>> off_faces;
    for (Eigen::Index f = 0; f < off.mesh.num_faces(); ++f) {
        std::array<int, 3> face{off.mesh.F(f, 0), off.mesh.F(f, 1), off.mesh.F(f, 2)};
        std::rotate(face.begin(), std::min_element(face.begin(), face.end()), face.end());
        off_faces.push_back(face);
    }
    std::sort(off_faces.begin(), off_faces.end());
    for (Eigen::Index f = 0; f < stl.mesh.num_faces(); ++f) {
        std::array<int, 3> face;
        for (int k = 0; k < 3; ++k) face[k] = twin[static_cast<std::size_t>(stl.mesh.F(f, k))];
        std::rotate(face.begin(), std::min_element(face.begin(), face.end()), face.end());
        EXPECT_TRUE(std::binary_search(off_faces.begin(), off_faces.end(), face)) << f;
    }
}

// Rejections

TEST(StlTest, EmptyAndTinyFilesAreRejected) {
    for (const std::string_view bytes :
         {std::string_view(""), std::string_view("sol"), std::string_view("\x01\x02\x03", 3)}) {
        const std::string msg = read_error(bytes);
        EXPECT_EQ(msg.rfind("read_stl: x.stl: byte 0: expected ASCII STL", 0), 0u) << msg;
        EXPECT_TRUE(contains(msg, "the file has only " + std::to_string(bytes.size()) + " bytes"))
            << msg;
    }
}

TEST(StlTest, SizeThatDoesNotMatchTheCountIsRejected) {
    std::string bytes = cald::write_mesh_to_memory(cald::tetrahedron(), MeshFormat::stl);
    bytes += '\0';
    const std::string msg = read_error(bytes);
    EXPECT_EQ(msg,
              "read_stl: x.stl: byte 80: binary STL: the header says 4 triangles, which take 84 + "
              "50 * 4 = 284 bytes, but the file has 285 bytes (and it does not start with "
              "'solid', so it is not ASCII STL either)");
}

TEST(StlTest, CountOfFourBillionIsRejectedWithoutAllocating) {
    std::string bytes(80, ' ');
    put_u32(bytes, 4000000000u);
    bytes += std::string(200, '\0');
    const std::string msg = read_error(bytes);
    EXPECT_TRUE(contains(msg,
                         "read_stl: x.stl: byte 80: binary STL: the header says 4000000000 "
                         "triangles"))
        << msg;
}

TEST(StlTest, BinaryWithNoTrianglesIsRejected) {
    const std::string msg = read_error(binary_stl({}));
    EXPECT_EQ(msg, "read_stl: x.stl: byte 80: binary STL: the header says 0 triangles");
}

TEST(StlTest, SolidHeaderWithBinaryDataOfTheWrongSizeNamesBoth) {
    std::string bytes = binary_stl({{0, 0, 0, 1, 0, 0, 0, 1, 0}}, "solid binary really");
    bytes += "xx";
    const std::string msg = read_error(bytes);
    EXPECT_TRUE(contains(msg, "read_stl: x.stl: byte 80: binary STL: the header says 1 triangles"))
        << msg;
    EXPECT_TRUE(contains(msg, "starts with 'solid' but holds binary data")) << msg;
}

TEST(StlTest, TruncatedBinaryIsRejectedAtEveryOffset) {
    const std::string bytes = cald::write_mesh_to_memory(cald::tetrahedron(), MeshFormat::stl);
    for (std::size_t n = 0; n < bytes.size(); ++n) {
        const std::string msg = read_error(std::string_view(bytes).substr(0, n));
        EXPECT_EQ(msg.rfind("read_stl: x.stl: byte ", 0), 0u) << n << ": " << msg;
    }
}

TEST(StlTest, TruncatedAsciiIsRejectedAtEveryOffset) {
    const std::string bytes(two_facets);
    const std::size_t end = bytes.rfind("endsolid") + 8;  // from here on the file is complete
    for (std::size_t n = 0; n < end; ++n) {
        const std::string msg = read_error(std::string_view(bytes).substr(0, n));
        const std::string place = n < 5 ? "read_stl: x.stl: byte 0: " : "read_stl: x.stl: line ";
        EXPECT_EQ(msg.rfind(place, 0), 0u) << n << ": " << msg;
    }
}

TEST(StlTest, AsciiSyntaxErrorsNameTheLine) {
    struct Case {
        std::string from;
        std::string to;
        std::string expected;
    };
    const Case cases[] = {
        {"facet normal 0 0 1\n    outer", "facet 0 0 1\n    outer",
         "line 2: expected 'normal', found '0'"},
        {"outer loop\n      vertex 0 0 0", "outer\n      vertex 0 0 0",
         "line 4: expected 'loop', found 'vertex'"},
        {"vertex 1 0 0", "vertex 1 zero 0", "line 5: expected a vertex coordinate, found 'zero'"},
        {"      vertex 0 1 0\n    endloop", "    endloop", "line 2: face 0 has 2 corners"},
        {"endloop\n  endfacet\n  facet", "endloop\n  facet", "line 8: expected 'endfacet'"},
        {"endsolid pair\n", "", "file ends early: expected 'facet' or 'endsolid'"},
        {"endsolid pair\n", "endsolid pair\nfacet", "line 17: expected 'solid'"},
        {"  facet normal 0 0 1\n    outer loop\n      vertex 0 1 0",
         "  face normal 0 0 1\n    outer loop\n      vertex 0 1 0",
         "line 9: expected 'facet' or 'endsolid', found 'face'"},
    };
    for (const Case& c : cases) {
        std::string text(two_facets);
        const std::size_t at = text.find(c.from);
        ASSERT_NE(at, std::string::npos) << c.from;
        text.replace(at, c.from.size(), c.to);
        const std::string msg = read_error(text);
        EXPECT_TRUE(contains(msg, "read_stl: x.stl: ")) << msg;
        EXPECT_TRUE(contains(msg, c.expected)) << msg;
    }
}

TEST(StlTest, AsciiWithoutFacetsIsRejected) {
    const std::string msg = read_error("solid empty\nendsolid empty\n");
    EXPECT_EQ(msg, "read_stl: x.stl: line 3: the file has no facets");
}

TEST(StlTest, WriterRejectsFacesThatUseMissingVertices) {
    cald::TriMesh mesh = cald::tetrahedron();
    mesh.F(2, 1) = 99;
    for (const bool binary : {true, false}) {
        try {
            (void)cald::write_mesh_to_memory(mesh, MeshFormat::stl, cald::WriteOptions{binary});
            ADD_FAILURE() << "no error";
        } catch (const cald::IoError& e) {
            EXPECT_EQ(std::string(e.what()),
                      "write_mesh: face 2 uses vertex 99, but the mesh has 4 vertices");
        }
    }
}

}  // namespace
