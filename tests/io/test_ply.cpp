// Stanford PLY: round trips in both encodings, the real CGAL file, every numeric type and byte
// order, the elements and properties a mesh reader must step over, triangle strips, vertex
// attributes (read, grouped, written back), and every rejection path with the place it names.

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <limits>
#include <sstream>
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
            EXPECT_TRUE(back.attributes.empty());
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
    // The CGAL file has x, y, z only: nothing is invented.
    EXPECT_TRUE(m.attributes.empty());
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

// Vertex attributes

/// The attribute of that name; a test failure if there is none.
const cald::VertexAttribute& attribute(const cald::LoadedMesh& m, const std::string& name) {
    for (const cald::VertexAttribute& a : m.attributes) {
        if (a.name == name) return a;
    }
    ADD_FAILURE() << "no attribute '" << name << "'";
    static const cald::VertexAttribute none;
    return none;
}

std::vector<std::string> attribute_names(const cald::LoadedMesh& m) {
    std::vector<std::string> names;
    for (const cald::VertexAttribute& a : m.attributes) names.push_back(a.name);
    return names;
}

/// Equal names, shapes and values, NaN equal to NaN.
void expect_same_attributes(const std::vector<cald::VertexAttribute>& expected,
                            const std::vector<cald::VertexAttribute>& actual) {
    ASSERT_EQ(actual.size(), expected.size());
    for (std::size_t a = 0; a < expected.size(); ++a) {
        SCOPED_TRACE(expected[a].name);
        EXPECT_EQ(actual[a].name, expected[a].name);
        ASSERT_EQ(actual[a].values.rows(), expected[a].values.rows());
        ASSERT_EQ(actual[a].values.cols(), expected[a].values.cols());
        const auto& e = expected[a].values.array();
        const auto& r = actual[a].values.array();
        EXPECT_TRUE(((e == r) || (e.isNaN() && r.isNaN())).all()) << actual[a].values;
    }
}

/// The tetrahedron with properties around x, y, z: a normal, an RGBA colour, a quality, a
/// list, a texture coordinate (s, t) and an integer label.
const std::string attribute_vertex_header =
    "property float x\nproperty float y\nproperty float z\n"
    "property float nx\nproperty float ny\nproperty float nz\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
    "property float quality\nproperty list uchar float extra\n"
    "property float s\nproperty float t\nproperty int label\n";

const double attribute_rows[4][12] = {
    // nx ny nz, r g b a, quality, s t, label
    {-1, -1, -1, 255, 0, 0, 255, 0.5, 0, 0, 1},
    {1, 0, 0, 0, 255, 0, 128, 1.25, 1, 0, 2},
    {0, 1, 0, 0, 0, 255, 0, -2, 0, 1, -3},
    {0, 0, 1, 10, 20, 30, 40, 1e6, 0.25, 0.75, 70000},
};

/// Shortest text of a value (a test helper; the library's format_double is internal).
std::string num(double value) {
    std::ostringstream out;
    out << std::setprecision(17) << value;
    return out.str();
}

std::string ascii_attribute_tetrahedron() {
    std::string text = "ply\nformat ascii 1.0\nelement vertex 4\n" + attribute_vertex_header +
                       "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
    for (int v = 0; v < 4; ++v) {
        const double* r = attribute_rows[v];
        for (int k = 0; k < 3; ++k) text += std::to_string(tet_points[v][k]) + " ";
        for (int k = 0; k < 8; ++k) text += num(r[k]) + " ";
        text += "2 7 8 ";  // the list
        text += num(r[8]) + " " + num(r[9]) + " " + std::to_string(static_cast<int>(r[10])) + "\n";
    }
    for (const auto& f : tet_faces) {
        text += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " +
                std::to_string(f[2]) + "\n";
    }
    return text;
}

std::string binary_attribute_tetrahedron(std::endian order) {
    std::string text =
        std::string("ply\nformat ") +
        (order == std::endian::little ? "binary_little_endian" : "binary_big_endian") +
        " 1.0\nelement vertex 4\n" + attribute_vertex_header +
        "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
    Bin bin(order);
    for (int v = 0; v < 4; ++v) {
        const double* r = attribute_rows[v];
        for (int k = 0; k < 3; ++k) bin.put(static_cast<float>(tet_points[v][k]));
        for (int k = 0; k < 3; ++k) bin.put(static_cast<float>(r[k]));
        for (int k = 3; k < 7; ++k) bin.put(static_cast<std::uint8_t>(r[k]));
        bin.put(static_cast<float>(r[7]));
        bin.put(std::uint8_t{2}).put(7.0f).put(8.0f);
        bin.put(static_cast<float>(r[8])).put(static_cast<float>(r[9]));
        bin.put(static_cast<std::int32_t>(r[10]));
    }
    for (const auto& f : tet_faces) {
        bin.put(std::uint8_t{3});
        for (const int i : f) bin.put(static_cast<std::int32_t>(i));
    }
    return text + bin.out;
}

void expect_attribute_tetrahedron(const cald::LoadedMesh& m) {
    expect_tetrahedron(m.mesh);
    EXPECT_EQ(attribute_names(m),
              (std::vector<std::string>{"normal", "color", "quality", "texcoord", "label"}));
    const int first[] = {0, 3, 7, 8, 10};
    const int width[] = {3, 4, 1, 2, 1};
    for (std::size_t a = 0; a < m.attributes.size() && a < 5; ++a) {
        const Eigen::MatrixXd& values = m.attributes[a].values;
        ASSERT_EQ(values.rows(), 4) << m.attributes[a].name;
        ASSERT_EQ(values.cols(), width[a]) << m.attributes[a].name;
        for (int v = 0; v < 4; ++v) {
            for (int c = 0; c < width[a]; ++c) {
                EXPECT_EQ(values(v, c), attribute_rows[v][first[a] + c])
                    << m.attributes[a].name << " " << v << " " << c;
            }
        }
    }
    ASSERT_EQ(m.info.notes.size(), 1u);
    EXPECT_EQ(m.info.notes[0],
              "vertex list properties skipped (a list is not a per-vertex value): 'extra'");
}

TEST(PlyTest, VertexPropertiesAreReadAsNamedAttributes) {
    expect_attribute_tetrahedron(read_ply_bytes(ascii_attribute_tetrahedron()));
}

TEST(PlyTest, BinaryAttributesMatchAsciiInBothByteOrders) {
    expect_attribute_tetrahedron(read_ply_bytes(binary_attribute_tetrahedron(std::endian::little)));
    expect_attribute_tetrahedron(read_ply_bytes(binary_attribute_tetrahedron(std::endian::big)));
}

TEST(PlyTest, ListPropertiesOnVerticesAreSkippedWithANote) {
    const cald::LoadedMesh m = read_ply_bytes(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty list uchar int neighbours\n"
        "property float x\nproperty float y\nproperty float z\nproperty list int float w\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "2 1 2 0 0 0 0\n0 1 0 0 1 0.5\n1 0 0 1 0 3 1 2 3\n3 0 1 2\n");
    EXPECT_EQ(m.mesh.num_vertices(), 3);
    EXPECT_EQ(m.mesh.V.row(2), Eigen::RowVector3d(0, 1, 0));
    EXPECT_TRUE(m.attributes.empty());
    ASSERT_EQ(m.info.notes.size(), 1u);
    EXPECT_TRUE(contains(m.info.notes[0], "'neighbours' 'w'")) << m.info.notes[0];
}

TEST(PlyTest, PropertiesAreGroupedOnlyWhenTheWholeGroupIsThere) {
    // "name/columns ..." of the attributes read from vertex properties named as in `props`.
    const auto names_of = [](const std::string& props) {
        std::string header = "property float x\nproperty float y\nproperty float z\n";
        std::string row = "0 0 0";
        std::istringstream words(props);
        int n = 0;
        for (std::string word; words >> word;) {
            header += "property float " + word + "\n";
            row += ' ';
            row += std::to_string(++n);
        }
        std::string text = "ply\nformat ascii 1.0\nelement vertex 3\n" + header +
                           "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
        for (int v = 0; v < 3; ++v) text += row + "\n";
        text += "3 0 1 2\n";
        const cald::LoadedMesh m = read_ply_bytes(text);
        std::string out;
        for (const cald::VertexAttribute& a : m.attributes) {
            if (!out.empty()) out += ' ';
            out += a.name + "/" + std::to_string(a.values.cols());
        }
        return out;
    };
    // Incomplete groups stay single properties.
    EXPECT_EQ(names_of("red green"), "red/1 green/1");
    EXPECT_EQ(names_of("nx nz"), "nx/1 nz/1");
    // Columns in their conventional order, wherever the file has them.
    EXPECT_EQ(names_of("blue alpha green red"), "color/4");
    EXPECT_EQ(names_of("u v"), "texcoord/2");
    EXPECT_EQ(names_of("texture_u texture_v"), "texcoord/2");
    // Only one texcoord: the second pair keeps its names.
    EXPECT_EQ(names_of("s t u v"), "texcoord/2 u/1 v/1");
    // A property already called "color" keeps red, green, blue apart: no two of one name.
    EXPECT_EQ(names_of("color red green blue"), "color/1 red/1 green/1 blue/1");
    // NAME_0, NAME_1, ... in a row is one attribute; a lone NAME_0 or a gap is not.
    EXPECT_EQ(names_of("w_0 w_1 w_2 q"), "w/3 q/1");
    EXPECT_EQ(names_of("w_0 q"), "w_0/1 q/1");
    EXPECT_EQ(names_of("w_0 w_2"), "w_0/1 w_2/1");
    EXPECT_EQ(names_of("w w_0 w_1"), "w/1 w_0/1 w_1/1");
    // Attributes are in the order of their first property.
    EXPECT_EQ(names_of("quality nz ny nx label"), "quality/1 normal/3 label/1");
}

TEST(PlyTest, RepeatedVertexPropertiesAreSkippedWithANote) {
    const std::string text =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nproperty float x\nproperty float q\nproperty float q\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0 9 1 8\n1 0 0 9 2 8\n0 1 0 9 3 8\n3 0 1 2\n";
    const cald::LoadedMesh r = read_ply_bytes(text);
    EXPECT_EQ(r.mesh.V.row(1), Eigen::RowVector3d(1, 0, 0));
    EXPECT_EQ(attribute_names(r), std::vector<std::string>{"q"});
    EXPECT_EQ(attribute(r, "q").values(2, 0), 3.0);
    ASSERT_EQ(r.info.notes.size(), 1u);
    EXPECT_TRUE(contains(r.info.notes[0], "the repeats skipped: 'x' 'q'")) << r.info.notes[0];
}

/// Attributes of every kind the writer maps, on the 12 vertices of an icosahedron.
std::vector<cald::VertexAttribute> sample_attributes(Eigen::Index n) {
    std::vector<cald::VertexAttribute> out;
    Eigen::MatrixXd color(n, 3);
    Eigen::MatrixXd rgba(n, 4);
    Eigen::MatrixXd normal(n, 3);
    Eigen::MatrixXd texcoord(n, 2);
    Eigen::MatrixXd thickness(n, 1);
    Eigen::MatrixXd label(n, 1);
    Eigen::MatrixXd feature(n, 5);
    for (Eigen::Index v = 0; v < n; ++v) {
        const double t = static_cast<double>(v);
        color.row(v) << static_cast<double>((v * 37) % 256), 255, 0;
        rgba.row(v) << 0.1 * t, 0.5, 1.0, 0.0;  // float colours in [0, 1]
        normal.row(v) << std::cos(t), std::sin(t), 0.0;
        texcoord.row(v) << 0.5f * static_cast<float>(t), 0.25;
        thickness(v, 0) = 1.0 / (1.0 + t);  // not a float
        label(v, 0) = static_cast<double>(v % 3) - 1.0;
        for (int c = 0; c < 5; ++c) feature(v, c) = t * 10 + c;
    }
    thickness(0, 0) = std::numeric_limits<double>::quiet_NaN();
    thickness(1, 0) = -std::numeric_limits<double>::infinity();
    out.push_back({"color", color});
    out.push_back({"thickness", thickness});
    out.push_back({"normal", normal});
    out.push_back({"texcoord", texcoord});
    out.push_back({"label", label});
    out.push_back({"feature", feature});
    out.push_back({"rgba_0", rgba.col(0)});  // a lone NAME_0 stays a name
    // Longer than messages show a name: kept whole all the same.
    out.push_back({"a_rather_long_attribute_name_from_some_pipeline_stage_7", label});
    return out;
}

TEST(PlyTest, AttributesRoundTripExactlyInBothEncodings) {
    const cald::TriMesh mesh = cald::icosphere(0);
    const std::vector<cald::VertexAttribute> attributes = sample_attributes(mesh.num_vertices());
    for (const bool binary : {false, true}) {
        SCOPED_TRACE(binary ? "binary" : "ascii");
        const std::string bytes = cald::write_mesh_to_memory(mesh, attributes, MeshFormat::ply,
                                                             cald::WriteOptions{binary});
        const cald::LoadedMesh back = read_ply_bytes(bytes);
        EXPECT_EQ(back.mesh.V, mesh.V);
        EXPECT_EQ(back.mesh.F, mesh.F);
        EXPECT_TRUE(back.info.notes.empty());
        expect_same_attributes(attributes, back.attributes);
        // And once more: what was read writes the same bytes.
        EXPECT_EQ(cald::write_mesh_to_memory(back.mesh, back.attributes, MeshFormat::ply,
                                             cald::WriteOptions{binary}),
                  bytes);
    }
    // The read-write-read of a file from elsewhere keeps its attributes too.
    const cald::LoadedMesh read = read_ply_bytes(ascii_attribute_tetrahedron());
    for (const bool binary : {false, true}) {
        const cald::LoadedMesh again = read_ply_bytes(cald::write_mesh_to_memory(
            read.mesh, read.attributes, MeshFormat::ply, cald::WriteOptions{binary}));
        expect_same_attributes(read.attributes, again.attributes);
    }
}

TEST(PlyTest, AttributesAreWrittenInTheNarrowestExactType) {
    const cald::TriMesh mesh = cald::icosphere(0);
    const std::string text = cald::write_mesh_to_memory(
        mesh, sample_attributes(mesh.num_vertices()), MeshFormat::ply, cald::WriteOptions{false});
    const std::string header = text.substr(0, text.find("end_header"));
    EXPECT_TRUE(contains(header,
                         "property double z\nproperty uchar red\nproperty uchar green\n"
                         "property uchar blue\nproperty double thickness\nproperty double nx\n"
                         "property double ny\nproperty double nz\nproperty float s\n"
                         "property float t\nproperty float label\nproperty float feature_0\n"))
        << header;
    EXPECT_TRUE(contains(header,
                         "property float feature_4\nproperty double rgba_0\nproperty float "
                         "a_rather_long_attribute_name_from_some_pipeline_stage_7\nelement face"))
        << header;
    // The first vertex line: position, then the values in attribute order.
    const std::string first = text.substr(text.find("end_header\n") + 11);
    EXPECT_TRUE(contains(first.substr(0, first.find('\n')), " 0 255 0 nan ")) << first;
}

TEST(PlyTest, AttributesThatWouldReadBackDifferentlyAreRefused) {
    const cald::TriMesh mesh = cald::tetrahedron();
    const Eigen::MatrixXd one = Eigen::MatrixXd::Ones(4, 1);
    const Eigen::MatrixXd two = Eigen::MatrixXd::Ones(4, 2);
    struct Case {
        std::vector<cald::VertexAttribute> attributes;
        std::string expected;
    };
    const Case cases[] = {
        {{{"mean curvature", one}},
         "write_ply: attribute 'mean curvature': a PLY property name is printable ASCII without "
         "white space"},
        {{{"x", one}},
         "write_ply: attribute 'x' needs the property 'x', which another attribute "
         "or the position already has"},
        {{{"q", one}, {"q", one}}, "attribute 'q' needs the property 'q'"},
        {{{"w", two}, {"w_1", one}}, "attribute 'w_1' needs the property 'w_1'"},
        {{{"red", one}, {"green", one}, {"blue", one}},
         "write_ply: attribute 'red' (1 column) would read back as attribute 'color' (3 "
         "columns); rename it"},
        {{{"w", two}, {"w_2", one}},
         "attribute 'w' (2 columns) would read back as attribute 'w' "
         "(3 columns)"},
        {{{"color", one}, {"nx", one}, {"ny", one}, {"nz", one}},
         "attribute 'nx' (1 column) would read back as attribute 'normal'"},
    };
    for (const Case& c : cases) {
        try {
            (void)cald::write_mesh_to_memory(mesh, c.attributes, MeshFormat::ply);
            ADD_FAILURE() << "written: " << c.expected;
        } catch (const cald::IoError& e) {
            EXPECT_TRUE(contains(e.what(), c.expected)) << e.what();
        }
    }
    // The same attributes are fine where PLY is not involved.
    EXPECT_NO_THROW((void)cald::write_mesh_to_memory(mesh, cases[0].attributes, MeshFormat::vtk));
}

TEST(PlyTest, MalformedAttributeValuesNameTheLineOrByte) {
    // ASCII: a word where a number stands, and a row cut short.
    std::string text = ascii_attribute_tetrahedron();
    const std::size_t line2 = text.find("end_header\n") + 11;
    const std::size_t row2 = text.find('\n', line2) + 1;  // line 23: the header has 21
    std::string bad = text;
    bad.replace(bad.find(' ', bad.find(' ', bad.find(' ', row2) + 1) + 1) + 1, 1, "one");
    std::string msg = read_error(bad);
    EXPECT_TRUE(contains(msg,
                         "read_ply: x.ply: line 23: expected a vertex attribute value, "
                         "found 'one'"))
        << msg;
    bad = text.substr(0, text.find("3 0 2 1"));
    bad.resize(bad.rfind(' '));  // drop the label of the last vertex and the faces
    msg = read_error(bad);
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: line ")) << msg;
    EXPECT_TRUE(contains(msg, "file ends early: expected a vertex attribute value")) << msg;
    // Binary: cut inside the attributes of the last vertex.
    const std::string binary = binary_attribute_tetrahedron(std::endian::little);
    const std::size_t body = binary.find("end_header\n") + 11;
    const std::size_t row_bytes = 3 * 4 + 3 * 4 + 4 + 4 + 9 + 8 + 4;
    const std::size_t cut = body + 3 * row_bytes + 3 * 4 + 3 * 4 + 2;
    msg = read_error(std::string_view(binary).substr(0, cut));
    EXPECT_TRUE(contains(msg, "read_ply: x.ply: byte " + std::to_string(body + 3 * row_bytes) +
                                  ": file ends early: 'vertex' item 3 of 4 needs"))
        << msg;
    for (std::size_t n = body; n < binary.size(); ++n) {
        msg = read_error(std::string_view(binary).substr(0, n));
        EXPECT_EQ(msg.rfind("read_ply: x.ply: byte ", 0), 0u) << n << ": " << msg;
    }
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
