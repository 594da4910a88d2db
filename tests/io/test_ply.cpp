// Stanford PLY: round trips in both encodings, the real CGAL file, every numeric type and byte
// order, the elements and properties a mesh reader must step over, triangle strips, and every
// rejection path with the place it names.

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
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

cald::LoadedMesh read_ply_bytes(std::string_view bytes) {
    return cald::read_mesh_from_memory(bytes, MeshFormat::ply, "x.ply");
}

std::string read_error(std::string_view bytes) {
    return cald::test::read_error(bytes, MeshFormat::ply, "x.ply");
}

bool contains(const std::string& text, std::string_view part) {
    return text.find(part) != std::string::npos;
}

/// Binary values in one byte order.
class Bin {
  public:
    explicit Bin(std::endian order) : order_(order) {}
    template <class T>
    Bin& put(T value) {
        unsigned char bytes[sizeof(T)];
        std::memcpy(bytes, &value, sizeof(T));
        if (order_ != std::endian::native) std::reverse(bytes, bytes + sizeof(T));
        out.append(reinterpret_cast<const char*>(bytes), sizeof(T));
        return *this;
    }
    std::string out;

  private:
    std::endian order_;
};

/// The tetrahedron (0,0,0), (1,0,0), (0,1,0), (0,0,1), faces pointing outward.
const double tet_points[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const int tet_faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

void expect_tetrahedron(const cald::TriMesh& m) {
    ASSERT_EQ(m.num_vertices(), 4);
    ASSERT_EQ(m.num_faces(), 4);
    for (int v = 0; v < 4; ++v) {
        for (int k = 0; k < 3; ++k) EXPECT_EQ(m.V(v, k), tet_points[v][k]) << v;
    }
    for (int f = 0; f < 4; ++f) {
        for (int k = 0; k < 3; ++k) EXPECT_EQ(m.F(f, k), tet_faces[f][k]) << f;
    }
}

/// The tetrahedron as ASCII PLY with the given header lines for vertex and face.
std::string ascii_tetrahedron(
    const std::string& vertex_header =
        "property float x\nproperty "
        "float y\nproperty float z\n",
    const std::string& face_header = "property list uchar int vertex_indices\n") {
    std::string out = "ply\nformat ascii 1.0\nelement vertex 4\n" + vertex_header +
                      "element face 4\n" + face_header + "end_header\n";
    out += "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    return out;
}

/// The tetrahedron as binary PLY: float coordinates, uchar counts, int indices.
std::string binary_tetrahedron(std::endian order) {
    std::string out =
        std::string("ply\nformat ") +
        (order == std::endian::little ? "binary_little_endian" : "binary_big_endian") +
        " 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float "
        "z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n";
    Bin bin(order);
    for (const auto& p : tet_points) {
        for (double c : p) bin.put(static_cast<float>(c));
    }
    for (const auto& f : tet_faces) {
        bin.put(std::uint8_t{3});
        for (int i : f) bin.put(static_cast<std::int32_t>(i));
    }
    return out + bin.out;
}

// ---------------------------------------------------------------------------------------------

TEST(PlyTest, RoundTripBinaryAndAsciiIsExact) {
    for (const cald::TriMesh& mesh : {cald::icosphere(2), cald::cube(2), cald::tetrahedron()}) {
        for (const bool binary : {true, false}) {
            const std::string bytes =
                cald::write_mesh_to_memory(mesh, MeshFormat::ply, cald::WriteOptions{binary});
            const cald::LoadedMesh back = read_ply_bytes(bytes);
            EXPECT_EQ(back.info.format, MeshFormat::ply);
            EXPECT_EQ(back.mesh.V, mesh.V) << binary;
            EXPECT_EQ(back.mesh.F, mesh.F) << binary;
            EXPECT_TRUE(back.info.notes.empty());
        }
    }
}

TEST(PlyTest, WriterDeclaresDoublesAndUcharIntFaces) {
    const cald::TriMesh mesh = cald::tetrahedron();
    const std::string binary = cald::write_mesh_to_memory(mesh, MeshFormat::ply);
    EXPECT_EQ(binary.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
    EXPECT_TRUE(contains(binary, "property double x\n"));
    EXPECT_TRUE(contains(binary, "property list uchar int vertex_indices\nend_header\n"));
    const std::size_t body = binary.find("end_header\n") + 11;
    EXPECT_EQ(binary.size() - body, 4u * 24 + 4u * 13);
    const std::string ascii =
        cald::write_mesh_to_memory(mesh, MeshFormat::ply, cald::WriteOptions{false});
    EXPECT_EQ(ascii.rfind("ply\nformat ascii 1.0\n", 0), 0u);
}

TEST(PlyTest, RealCgalSphereIsReadWithEveryPointOnTheSphere) {
    CALD_REQUIRE_SHARED_DATA();
    const cald::LoadedMesh m =
        cald::read_mesh(*cald::test::shared_data() / "formats/sphere_cgal.ply");
    ASSERT_EQ(m.mesh.num_vertices(), 162);
    ASSERT_EQ(m.mesh.num_faces(), 320);
    const Eigen::VectorXd radii = m.mesh.V.rowwise().norm();
    EXPECT_NEAR(radii.minCoeff(), 0.5, 1e-4);
    EXPECT_NEAR(radii.maxCoeff(), 0.5, 1e-4);
    EXPECT_NE(cald::signed_volume(m.mesh), 0.0);
}

TEST(PlyTest, AsciiAndBothByteOrdersGiveTheSameMesh) {
    expect_tetrahedron(read_ply_bytes(ascii_tetrahedron()).mesh);
    expect_tetrahedron(read_ply_bytes(binary_tetrahedron(std::endian::little)).mesh);
    expect_tetrahedron(read_ply_bytes(binary_tetrahedron(std::endian::big)).mesh);
}

TEST(PlyTest, CoordinatesOfEveryNumericTypeAreRead) {
    const char* names[] = {"char",   "int8",    "uchar",  "uint8",  "short", "int16",
                           "ushort", "uint16",  "int",    "int32",  "uint",  "uint32",
                           "float",  "float32", "double", "float64"};
    for (const char* name : names) {
        for (const std::endian order : {std::endian::little, std::endian::big}) {
            const std::string type = name;
            std::string text =
                std::string("ply\nformat ") +
                (order == std::endian::little ? "binary_little_endian" : "binary_big_endian") +
                " 1.0\nelement vertex 4\n";
            for (const char* axis : {"x", "y", "z"}) text += "property " + type + " " + axis + "\n";
            text += "element face 4\nproperty list uint8 uint32 vertex_indices\nend_header\n";
            Bin bin(order);
            for (const auto& p : tet_points) {
                for (const double c : p) {
                    if (type == "char" || type == "int8") bin.put(static_cast<std::int8_t>(c));
                    if (type == "uchar" || type == "uint8") bin.put(static_cast<std::uint8_t>(c));
                    if (type == "short" || type == "int16") bin.put(static_cast<std::int16_t>(c));
                    if (type == "ushort" || type == "uint16") {
                        bin.put(static_cast<std::uint16_t>(c));
                    }
                    if (type == "int" || type == "int32") bin.put(static_cast<std::int32_t>(c));
                    if (type == "uint" || type == "uint32") bin.put(static_cast<std::uint32_t>(c));
                    if (type == "float" || type == "float32") bin.put(static_cast<float>(c));
                    if (type == "double" || type == "float64") bin.put(c);
                }
            }
            for (const auto& f : tet_faces) {
                bin.put(std::uint8_t{3});
                for (const int i : f) bin.put(static_cast<std::uint32_t>(i));
            }
            SCOPED_TRACE(type);
            expect_tetrahedron(read_ply_bytes(text + bin.out).mesh);
        }
    }
}

TEST(PlyTest, NegativeAndLargeIntegerCoordinatesKeepTheirValue) {
    std::string text =
        "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty short x\nproperty uint "
        "y\nproperty char z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    Bin bin(std::endian::big);
    bin.put(std::int16_t{-300}).put(std::uint32_t{4000000000u}).put(std::int8_t{-128});
    bin.put(std::int16_t{1}).put(std::uint32_t{0}).put(std::int8_t{0});
    bin.put(std::int16_t{0}).put(std::uint32_t{1}).put(std::int8_t{127});
    bin.put(std::uint8_t{3}).put(std::int32_t{0}).put(std::int32_t{1}).put(std::int32_t{2});
    const cald::LoadedMesh m = read_ply_bytes(text + bin.out);
    EXPECT_EQ(m.mesh.V.row(0), Eigen::RowVector3d(-300, 4000000000.0, -128));
    EXPECT_EQ(m.mesh.V.row(2), Eigen::RowVector3d(0, 1, 127));
}

TEST(PlyTest, ExtraVertexAndFacePropertiesAreSkipped) {
    const std::string vertex_header =
        "property uchar red\nproperty float x\nproperty list uchar float texcoord\nproperty "
        "float y\nproperty double nx\nproperty float z\nproperty ushort label\n";
    const std::string face_header =
        "property uchar flags\nproperty list uchar int vertex_indices\nproperty list int double "
        "weights\nproperty float quality\n";
    // ASCII
    {
        std::string text = "ply\nformat ascii 1.0\nelement vertex 4\n" + vertex_header +
                           "element face 4\n" + face_header + "end_header\n";
        for (const auto& p : tet_points) {
            text += "255 " + std::to_string(p[0]) + " 2 0.5 0.25 " + std::to_string(p[1]) +
                    " 0.1 " + std::to_string(p[2]) + " 7\n";
        }
        for (const auto& f : tet_faces) {
            text += "1 3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " +
                    std::to_string(f[2]) + " 0 0.5\n";
        }
        expect_tetrahedron(read_ply_bytes(text).mesh);
    }
    // binary
    for (const std::endian order : {std::endian::little, std::endian::big}) {
        std::string text =
            std::string("ply\nformat ") +
            (order == std::endian::little ? "binary_little_endian" : "binary_big_endian") +
            " 1.0\nelement vertex 4\n" + vertex_header + "element face 4\n" + face_header +
            "end_header\n";
        Bin bin(order);
        for (const auto& p : tet_points) {
            bin.put(std::uint8_t{255}).put(static_cast<float>(p[0]));
            bin.put(std::uint8_t{2}).put(0.5f).put(0.25f);
            bin.put(static_cast<float>(p[1])).put(0.1).put(static_cast<float>(p[2]));
            bin.put(std::uint16_t{7});
        }
        for (const auto& f : tet_faces) {
            bin.put(std::uint8_t{1}).put(std::uint8_t{3});
            for (const int i : f) bin.put(static_cast<std::int32_t>(i));
            bin.put(std::int32_t{2}).put(1.0).put(2.0).put(0.5f);
        }
        expect_tetrahedron(read_ply_bytes(text + bin.out).mesh);
    }
}

TEST(PlyTest, OtherElementsAreSkippedWhereverTheyAre) {
    const std::string header_start = "ply\nformat ";
    const std::string material =
        "element material 2\nproperty uchar r\nproperty list uchar uint name\n";
    const std::string edge = "element edge 3\nproperty int vertex1\nproperty int vertex2\n";
    const std::string empty = "element nothing 4000000000\n";
    const std::string rest =
        "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n" + edge +
        "element face 4\nproperty list uchar int vertex_indices\n" + empty + "end_header\n";
    // ASCII
    {
        std::string text = header_start + "ascii 1.0\n" + material + rest;
        text += "1 2 5 6\n3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 1\n1 2\n2 3\n";
        text += "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
        const cald::LoadedMesh m = read_ply_bytes(text);
        expect_tetrahedron(m.mesh);
        ASSERT_EQ(m.info.notes.size(), 1u);
        EXPECT_TRUE(contains(m.info.notes[0], "'material' (2) 'edge' (3)")) << m.info.notes[0];
    }
    // binary
    Bin bin(std::endian::little);
    bin.put(std::uint8_t{1}).put(std::uint8_t{2}).put(std::uint32_t{5}).put(std::uint32_t{6});
    bin.put(std::uint8_t{3}).put(std::uint8_t{0});
    for (const auto& p : tet_points) {
        for (const double c : p) bin.put(static_cast<float>(c));
    }
    for (int e = 0; e < 3; ++e) bin.put(std::int32_t{e}).put(std::int32_t{e + 1});
    for (const auto& f : tet_faces) {
        bin.put(std::uint8_t{3});
        for (const int i : f) bin.put(static_cast<std::int32_t>(i));
    }
    expect_tetrahedron(
        read_ply_bytes(header_start + "binary_little_endian 1.0\n" + material + rest + bin.out)
            .mesh);
}

TEST(PlyTest, VertexIndexIsAnotherNameForVertexIndices) {
    expect_tetrahedron(
        read_ply_bytes(ascii_tetrahedron("property float x\nproperty float y\nproperty float z\n",
                                         "property list uchar int vertex_index\n"))
            .mesh);
}

TEST(PlyTest, CommentsAndObjInfoMayStandAnywhereInTheHeader) {
    std::string text = ascii_tetrahedron();
    text.insert(4, "comment first\nobj_info made by hand\n");
    text.insert(text.find("element face"), "comment between\n\n");
    expect_tetrahedron(read_ply_bytes(text).mesh);
}

TEST(PlyTest, CrlfHeaderEndsBeforeTheBinaryBody) {
    std::string text = binary_tetrahedron(std::endian::little);
    const std::size_t body = text.find("end_header\n") + 11;
    std::string header = text.substr(0, body);
    std::string crlf;
    for (const char c : header) {
        if (c == '\n') crlf += '\r';
        crlf += c;
    }
    expect_tetrahedron(read_ply_bytes(crlf + text.substr(body)).mesh);
    std::string ascii = ascii_tetrahedron();
    std::string ascii_crlf;
    for (const char c : ascii) {
        if (c == '\n') ascii_crlf += '\r';
        ascii_crlf += c;
    }
    expect_tetrahedron(read_ply_bytes(ascii_crlf).mesh);
}

TEST(PlyTest, PolygonsAreTriangulatedAndCounted) {
    const std::string text =
        "ply\nformat ascii 1.0\nelement vertex 5\nproperty double x\nproperty double y\nproperty "
        "double z\nelement face 5\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n4 3 2 1 0\n3 0 1 4\n3 1 2 4\n3 2 3 4\n3 3 0 4\n";
    const cald::LoadedMesh m = read_ply_bytes(text);
    EXPECT_EQ(m.mesh.num_faces(), 6);
    EXPECT_EQ(m.info.polygons_triangulated, 1u);
    EXPECT_EQ(m.info.largest_polygon, 4u);
    EXPECT_GT(cald::signed_volume(m.mesh), 0.0);
}

TEST(PlyTest, TristripsBecomeConsistentlyOrientedTriangles) {
    // A 3 by 2 grid of points in the plane z = 0, covered by one strip, a restart and a second
    // strip that repeats a corner (a degenerate joining triangle).
    //   3 4 5
    //   0 1 2
    const std::string header =
        "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty "
        "float z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n2 0 0\n0 1 0\n1 1 0\n2 1 0\n";
    const cald::LoadedMesh m = read_ply_bytes(header + "9 0 1 3 4 -1 1 2 4 5\n");
    ASSERT_EQ(m.mesh.num_faces(), 4);
    EXPECT_EQ(m.mesh.F.row(0), Eigen::RowVector3i(0, 1, 3));
    EXPECT_EQ(m.mesh.F.row(1), Eigen::RowVector3i(3, 1, 4));
    EXPECT_EQ(m.mesh.F.row(2), Eigen::RowVector3i(1, 2, 4));
    EXPECT_EQ(m.mesh.F.row(3), Eigen::RowVector3i(4, 2, 5));
    const auto normals = cald::face_normals(m.mesh);
    for (int f = 0; f < 4; ++f) EXPECT_EQ(normals(f, 2), 1.0) << f;
    ASSERT_EQ(m.info.notes.size(), 1u);
    EXPECT_TRUE(contains(m.info.notes[0], "4 triangles were taken from triangle strips"));
    // The same two strips stitched into one by repeated corners: the degenerate joining
    // triangles go, and the parity they carry keeps the second half facing the same way.
    const cald::LoadedMesh stitched = read_ply_bytes(header + "10 0 1 3 4 4 1 1 2 4 5\n");
    EXPECT_EQ(stitched.mesh.F, m.mesh.F);
    ASSERT_EQ(stitched.info.notes.size(), 1u);
    EXPECT_TRUE(contains(stitched.info.notes[0], "4 degenerate")) << stitched.info.notes[0];
    // Binary, with the strip list as uint count and int indices.
    std::string binary = header.substr(0, header.find("end_header\n") + 11);
    binary.replace(binary.find("ascii"), 5, "binary_big_endian");
    binary.replace(binary.find("list int int"), 12, "list uint int");
    Bin bin(std::endian::big);
    for (int v = 0; v < 6; ++v) {
        bin.put(static_cast<float>(v % 3)).put(static_cast<float>(v / 3)).put(0.0f);
    }
    bin.put(std::uint32_t{9});
    for (const int i : {0, 1, 3, 4, -1, 1, 2, 4, 5}) bin.put(std::int32_t{i});
    EXPECT_EQ(read_ply_bytes(binary + bin.out).mesh.F, m.mesh.F);
}

TEST(PlyTest, NonFiniteCoordinatesAreDataNotErrors) {
    std::string text = ascii_tetrahedron();
    text.replace(text.find("1 0 0\n"), 6, "nan inf -inf\n");
    const cald::LoadedMesh m = read_ply_bytes(text);
    EXPECT_TRUE(std::isnan(m.mesh.V(1, 0)));
    EXPECT_TRUE(std::isinf(m.mesh.V(1, 1)));
}

// Rejections

TEST(PlyTest, EmptyFileIsRejected) {
    const std::string msg = read_error("");
    EXPECT_EQ(msg, "read_ply: x.ply: line 1: the file is empty; expected the PLY magic 'ply'");
}

TEST(PlyTest, MissingMagicIsRejected) {
    for (const std::string_view text : {"PLY\nformat ascii 1.0\n", "plyx\n", "solid x\n"}) {
        const std::string msg = read_error(text);
        EXPECT_EQ(msg.rfind("read_ply: x.ply: line 1: expected the PLY magic 'ply'", 0), 0u) << msg;
    }
}

TEST(PlyTest, GarbageIsRejected) {
    std::string garbage = "ply\n";
    for (int i = 0; i < 200; ++i) garbage += static_cast<char>((i * 73 + 5) % 256);
    const std::string msg = read_error(garbage);
    EXPECT_EQ(msg.rfind("read_ply: x.ply: line 2: ", 0), 0u) << msg;
}

TEST(PlyTest, HeaderWithoutEndHeaderIsRejected) {
    std::string text = ascii_tetrahedron();
    text = text.substr(0, text.find("end_header"));
    const std::string msg = read_error(text);
    EXPECT_EQ(msg, "read_ply: x.ply: line 9: the header ends without an 'end_header' line");
}

TEST(PlyTest, UnknownFormatOrVersionIsRejected) {
    std::string text = ascii_tetrahedron();
    text.replace(text.find("ascii"), 5, "binary_middle_endian");
    EXPECT_TRUE(contains(read_error(text), "read_ply: x.ply: line 2: unknown format"));
    text = ascii_tetrahedron();
    text.replace(text.find("1.0"), 3, "2.0");
    EXPECT_TRUE(contains(read_error(text), "read_ply: x.ply: line 2: PLY version '2.0'"));
    text = ascii_tetrahedron();
    text.erase(text.find("format"), 17);
    EXPECT_TRUE(contains(read_error(text), "the header has no 'format' line"));
}

TEST(PlyTest, UnknownHeaderLinesAndTypesAreRejected) {
    std::string text = ascii_tetrahedron();
    text.insert(text.find("element face"), "elephant 3\n");
    std::string msg = read_error(text);
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: line 7: expected a header line")) << msg;
    text = ascii_tetrahedron("property float x\nproperty float128 y\nproperty float z\n");
    msg = read_error(text);
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: line 5: unknown property type 'float128'")) << msg;
    text = "ply\nformat ascii 1.0\nproperty float x\nend_header\n";
    msg = read_error(text);
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: line 3: a property before any 'element'")) << msg;
    text = "ply\nformat ascii 1.0\nelement vertex -3\nend_header\n";
    msg = read_error(text);
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: line 3: element 'vertex': expected a count"))
        << msg;
}

TEST(PlyTest, WrongPropertyTypesAreRejected) {
    const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
    struct Case {
        std::string vertex;
        std::string face;
        std::string expected;
    };
    const Case cases[] = {
        {xyz, "property list float int vertex_indices\n",
         "line 8: list 'vertex_indices' has count type float; expected an integer type"},
        {xyz, "property int vertex_indices\n",
         "line 7: property 'vertex_indices' of element 'face' is a scalar int; expected a list"},
        {xyz, "property list uchar float vertex_indices\n",
         "line 7: list 'vertex_indices' of element 'face' holds float; vertex indices must be "
         "integers"},
        {xyz, "property list uchar int corners\n",
         "line 7: element 'face' has no list property 'vertex_indices'"},
        {"property float x\nproperty list uchar float y\nproperty float z\n",
         "property list uchar int vertex_indices\n",
         "line 3: property 'y' of element 'vertex' is a list; expected a number"},
        {"property float x\nproperty float y\n", "property list uchar int vertex_indices\n",
         "line 3: element 'vertex' has no property 'z'"},
    };
    for (const Case& c : cases) {
        const std::string msg = read_error(ascii_tetrahedron(c.vertex, c.face));
        EXPECT_TRUE(contains(msg, "read_ply: x.ply: " + c.expected)) << msg;
    }
}

TEST(PlyTest, MissingOrDuplicateElementsAreRejected) {
    std::string msg = read_error(
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty "
        "float z\nend_header\n0 0 0\n");
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: line 7: the header declares no 'face'")) << msg;
    msg = read_error("ply\nformat ascii 1.0\nelement face 0\nend_header\n");
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: line 4: the header declares no 'vertex' element"))
        << msg;
    std::string text = ascii_tetrahedron();
    text.insert(text.find("element face"), "element vertex 0\n");
    msg = read_error(text);
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: line 7: element 'vertex' is declared twice"))
        << msg;
}

TEST(PlyTest, FileWithoutFacesIsRejected) {
    std::string text = ascii_tetrahedron();
    text.replace(text.find("element face 4"), 14, "element face 0");
    const std::string msg = read_error(text);
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: line ")) << msg;
    EXPECT_TRUE(contains(msg, "the file has no faces")) << msg;
}

TEST(PlyTest, LyingCountsAreRejectedWithoutAllocating) {
    for (const std::string_view element : {"element vertex 4", "element face 4"}) {
        std::string ascii = ascii_tetrahedron();
        ascii.replace(ascii.find(element), element.size(),
                      std::string(element.substr(0, element.size() - 1)) + "4000000000");
        std::string msg = read_error(ascii);
        EXPECT_TRUE(contains(msg, "read_ply: x.ply: line ")) << msg;
        EXPECT_TRUE(contains(msg, "file ends early")) << msg;
        std::string binary = binary_tetrahedron(std::endian::little);
        binary.replace(binary.find(element), element.size(),
                       std::string(element.substr(0, element.size() - 1)) + "4000000000");
        msg = read_error(binary);
        EXPECT_TRUE(contains(msg, "read_ply: x.ply: byte ")) << msg;
        EXPECT_TRUE(contains(msg, "file ends early")) << msg;
    }
    // A list whose count says four billion items.
    std::string binary = binary_tetrahedron(std::endian::little);
    binary.replace(binary.find("list uchar int"), 14, "list uint int");
    binary.resize(binary.find("end_header\n") + 11 + 48);
    Bin bin(std::endian::little);
    bin.put(std::uint32_t{4000000000u}).put(std::int32_t{0});
    const std::string msg = read_error(binary + bin.out);
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: byte ")) << msg;
    EXPECT_TRUE(contains(msg, "the list of 'face' item 0 has 4000000000 items")) << msg;
}

TEST(PlyTest, NegativeListCountIsRejected) {
    std::string binary = binary_tetrahedron(std::endian::little);
    binary.replace(binary.find("list uchar int"), 14, "list char int");
    binary[binary.find("end_header\n") + 11 + 48] = static_cast<char>(-1);
    const std::string msg = read_error(binary);
    const std::size_t count_byte = binary.find("end_header\n") + 11 + 48;
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: byte " + std::to_string(count_byte) + ": ")) << msg;
    EXPECT_TRUE(contains(msg, "negative length (-1)")) << msg;
}

TEST(PlyTest, IndexOutOfRangeNamesTheLineOrByte) {
    std::string ascii = ascii_tetrahedron();
    ascii.replace(ascii.find("3 1 2 3\n"), 8, "3 1 2 4\n");
    std::string msg = read_error(ascii);
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: line 17: 'face' item 3 uses vertex 4")) << msg;
    std::string binary = binary_tetrahedron(std::endian::big);
    const std::size_t last = binary.size() - 4;
    binary[last + 3] = 9;
    msg = read_error(binary);
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: byte " + std::to_string(last) +
                                  ": 'face' item 3 uses vertex 9, but the file has 4 vertices"))
        << msg;
}

TEST(PlyTest, FacesBeforeVerticesAreCheckedAtTheEnd) {
    const std::string text =
        "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
        "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
        "3 0 1 2\n0 0 0\n1 0 0\n0 1 0\n";
    EXPECT_EQ(read_ply_bytes(text).mesh.num_faces(), 1);
    std::string bad = text;
    bad.replace(bad.find("3 0 1 2"), 7, "3 0 1 3");
    const std::string msg = read_error(bad);
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: line 10: face 0 uses vertex 3")) << msg;
}

TEST(PlyTest, TruncatedBinaryIsRejectedAtEveryOffset) {
    for (const std::endian order : {std::endian::little, std::endian::big}) {
        const std::string bytes = binary_tetrahedron(order);
        const std::size_t body = bytes.find("end_header\n") + 11;
        for (std::size_t n = 0; n < bytes.size(); ++n) {
            const std::string msg = read_error(std::string_view(bytes).substr(0, n));
            const std::string place =
                n < body ? "read_ply: x.ply: line " : "read_ply: x.ply: byte ";
            EXPECT_EQ(msg.rfind(place, 0), 0u) << n << ": " << msg;
        }
    }
}

TEST(PlyTest, TruncatedAsciiIsRejectedAtEveryOffset) {
    const std::string bytes = ascii_tetrahedron();
    for (std::size_t n = 0; n + 1 < bytes.size(); ++n) {
        try {
            (void)read_ply_bytes(std::string_view(bytes).substr(0, n));
            ADD_FAILURE() << "a file cut at byte " << n << " was read";
        } catch (const cald::IoError& e) {
            EXPECT_EQ(std::string(e.what()).rfind("read_ply: x.ply: line ", 0), 0u) << e.what();
        }
    }
}

}  // namespace
