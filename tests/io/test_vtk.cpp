// Legacy VTK POLYDATA: ASCII and binary, both cell layouts (before and from 5.0), strips,
// POINT_DATA arrays as vertex attributes (read, written back), and the rejection paths with the
// line or byte they name.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "support/read_error.h"
#include "support/test_data.h"

namespace cald {
namespace {

LoadedMesh read_vtk_bytes(const std::string& bytes) {
    return read_mesh_from_memory(bytes, MeshFormat::vtk, "x.vtk");
}

/// The message of the IoError that reading `bytes` throws; checks it names the reader, the
/// source and a place.
std::string io_error(const std::string& bytes) {
    const std::string what = test::read_error(bytes, MeshFormat::vtk, "x.vtk");
    EXPECT_EQ(what.rfind("read_vtk: x.vtk: ", 0), 0u) << what;
    EXPECT_TRUE(what.find(": line ") != std::string::npos ||
                what.find(": byte ") != std::string::npos)
        << what;
    return what;
}

void expect_io_error(const std::string& bytes, const std::string& fragment) {
    const std::string what = io_error(bytes);
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
}

void put_be(std::string& out, std::uint64_t value, int bytes) {
    for (int shift = 8 * (bytes - 1); shift >= 0; shift -= 8) {
        out += static_cast<char>((value >> shift) & 0xFF);
    }
}
void put_i32(std::string& out, std::int32_t v) { put_be(out, static_cast<std::uint32_t>(v), 4); }
void put_i64(std::string& out, std::int64_t v) { put_be(out, static_cast<std::uint64_t>(v), 8); }
void put_f32(std::string& out, float v) { put_be(out, std::bit_cast<std::uint32_t>(v), 4); }
void put_f64(std::string& out, double v) { put_be(out, std::bit_cast<std::uint64_t>(v), 8); }

const std::string header3 = "# vtk DataFile Version 3.0\nvtk output\nASCII\nDATASET POLYDATA\n";
const std::string tetra_points = "POINTS 4 float\n0 0 0 1 0 0\n0 1 0 0 0 1\n";
const std::string tetra_polygons = "POLYGONS 4 16\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

TEST(VtkTest, ReadsAsciiPolygons) {
    const LoadedMesh m = read_vtk_bytes(header3 + tetra_points + tetra_polygons);
    EXPECT_EQ(m.mesh.num_vertices(), 4);
    EXPECT_EQ(m.mesh.num_faces(), 4);
    EXPECT_EQ(m.mesh.F.row(0), Eigen::RowVector3i(0, 2, 1));
    EXPECT_EQ(m.mesh.V(3, 2), 1.0);
    EXPECT_EQ(m.info.format, MeshFormat::vtk);
    EXPECT_TRUE(m.info.notes.empty());
}

TEST(VtkTest, KeywordsAreCaseInsensitiveAndTitleMayBeEmpty) {
    const LoadedMesh m = read_vtk_bytes(
        "# vtk DataFile Version 2.0\n\nascii\ndataset polydata\npoints 3 double\n0 0 0\n1 0 "
        "0\n0 1 0\npolygons 1 4\n3 0 1 2\n");
    EXPECT_EQ(m.mesh.num_faces(), 1);
}

TEST(VtkTest, RoundTripBinaryIsExact) {
    for (const TriMesh& mesh : {icosphere(2), cube(2), tetrahedron()}) {
        const std::string bytes = write_mesh_to_memory(mesh, MeshFormat::vtk);
        const LoadedMesh back = read_vtk_bytes(bytes);
        EXPECT_EQ(back.mesh.V, mesh.V);
        EXPECT_EQ(back.mesh.F, mesh.F);
    }
}

TEST(VtkTest, RoundTripAsciiIsExact) {
    WriteOptions ascii;
    ascii.binary = false;
    for (const TriMesh& mesh : {icosphere(2), cube(2), tetrahedron()}) {
        const std::string bytes = write_mesh_to_memory(mesh, MeshFormat::vtk, ascii);
        const LoadedMesh back = read_vtk_bytes(bytes);
        EXPECT_EQ(back.mesh.V, mesh.V);
        EXPECT_EQ(back.mesh.F, mesh.F);
    }
}

TEST(VtkTest, WriterIsLegacy42BigEndianDoubles) {
    const std::string bytes = write_mesh_to_memory(tetrahedron(), MeshFormat::vtk);
    EXPECT_EQ(bytes.rfind("# vtk DataFile Version 4.2\n", 0), 0u);
    const std::string head = "BINARY\nDATASET POLYDATA\nPOINTS 4 double\n";
    const std::size_t at = bytes.find(head);
    ASSERT_NE(at, std::string::npos);
    // The first coordinate, big-endian.
    std::uint64_t bits = 0;
    for (int k = 0; k < 8; ++k) {
        bits = (bits << 8) | static_cast<unsigned char>(bytes[at + head.size() + k]);
    }
    EXPECT_EQ(std::bit_cast<double>(bits), tetrahedron().V(0, 0));
    EXPECT_NE(bytes.find("\nPOLYGONS 4 16\n"), std::string::npos);
    WriteOptions ascii;
    ascii.binary = false;
    EXPECT_NE(write_mesh_to_memory(tetrahedron(), MeshFormat::vtk, ascii).find("ASCII\n"),
              std::string::npos);
}

TEST(VtkTest, ReadsBinaryFloatPointsAndInt32Cells) {
    std::string bytes = "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOINTS 3 float\n";
    for (const float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.5f, 0.f}) put_f32(bytes, c);
    bytes += "\nPOLYGONS 1 4\n";
    for (const std::int32_t i : {3, 0, 1, 2}) put_i32(bytes, i);
    bytes += "\n";
    const LoadedMesh m = read_vtk_bytes(bytes);
    EXPECT_EQ(m.mesh.num_faces(), 1);
    EXPECT_EQ(m.mesh.V(2, 1), 1.5);
}

TEST(VtkTest, ReadsVersion51OffsetsAndConnectivityAscii) {
    const LoadedMesh m = read_vtk_bytes(
        "# vtk DataFile Version 5.1\nvtk output\nASCII\nDATASET POLYDATA\n" + tetra_points +
        "POLYGONS 5 12\nOFFSETS vtktypeint64\n0 3 6 9 12\nCONNECTIVITY vtktypeint64\n"
        "0 2 1 0 1 3 0 3 2 1 2 3\n");
    EXPECT_EQ(m.mesh.num_faces(), 4);
    EXPECT_EQ(m.mesh.F.row(3), Eigen::RowVector3i(1, 2, 3));
}

TEST(VtkTest, ReadsVersion51BinaryWithMetadata) {
    std::string bytes = "# vtk DataFile Version 5.1\nvtk output\nBINARY\nDATASET POLYDATA\n";
    bytes += "POINTS 4 float\n";
    for (const float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f}) {
        put_f32(bytes, c);
    }
    bytes += "\nMETADATA\nINFORMATION 1\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 0 1\n\n";
    bytes += "POLYGONS 3 7\nOFFSETS vtktypeint64\n";
    for (const std::int64_t o : {0, 3, 7}) put_i64(bytes, o);
    bytes += "\nCONNECTIVITY vtktypeint64\n";
    for (const std::int64_t i : {0, 2, 1, 0, 1, 2, 3}) put_i64(bytes, i);
    bytes += "\n";
    const LoadedMesh m = read_vtk_bytes(bytes);
    EXPECT_EQ(m.mesh.num_faces(), 3);  // a triangle and a split quad
    EXPECT_EQ(m.mesh.F.row(0), Eigen::RowVector3i(0, 2, 1));
    EXPECT_EQ(m.info.polygons_triangulated, 1u);
}

TEST(VtkTest, TriangleStripsAlternateOrientation) {
    const LoadedMesh m = read_vtk_bytes(
        header3 +
        "POINTS 5 float\n0 0 0 1 0 0 0 1 0 1 1 0 0 2 0\nTRIANGLE_STRIPS 1 6\n5 0 1 2 3 4\n");
    ASSERT_EQ(m.mesh.num_faces(), 3);
    EXPECT_EQ(m.mesh.F.row(0), Eigen::RowVector3i(0, 1, 2));
    EXPECT_EQ(m.mesh.F.row(1), Eigen::RowVector3i(2, 1, 3));
    EXPECT_EQ(m.mesh.F.row(2), Eigen::RowVector3i(2, 3, 4));
    ASSERT_EQ(m.info.notes.size(), 1u);
    EXPECT_NE(m.info.notes[0].find("strips"), std::string::npos);
}

TEST(VtkTest, TriangleStripsInVersion51) {
    const LoadedMesh m = read_vtk_bytes(
        "# vtk DataFile Version 5.1\nt\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n0 0 0 1 0 0 0 1 "
        "0 1 1 0\nTRIANGLE_STRIPS 2 4\nOFFSETS vtktypeint64\n0 4\nCONNECTIVITY vtktypeint64\n0 1 "
        "2 3\n");
    ASSERT_EQ(m.mesh.num_faces(), 2);
    EXPECT_EQ(m.mesh.F.row(1), Eigen::RowVector3i(2, 1, 3));
}

TEST(VtkTest, VerticesAndLinesAreSkippedWithANote) {
    const LoadedMesh m = read_vtk_bytes(header3 + tetra_points + "VERTICES 2 4\n1 0\n1 3\n" +
                                        "LINES 1 3\n2 0 1\n" + tetra_polygons);
    EXPECT_EQ(m.mesh.num_faces(), 4);
    ASSERT_EQ(m.info.notes.size(), 1u);
    EXPECT_NE(m.info.notes[0].find("2 VERTICES cells and 1 LINES cells"), std::string::npos);
}

// Point data

std::vector<std::string> attribute_names(const LoadedMesh& m) {
    std::vector<std::string> names;
    for (const VertexAttribute& a : m.attributes) names.push_back(a.name);
    return names;
}

/// Equal names, shapes and values, NaN equal to NaN.
void expect_same_attributes(const std::vector<VertexAttribute>& expected,
                            const std::vector<VertexAttribute>& actual) {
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

Eigen::MatrixXd rows(int n, int k, std::initializer_list<double> values) {
    Eigen::MatrixXd m(n, k);
    auto it = values.begin();
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < k; ++j) m(i, j) = *it++;
    }
    return m;
}

/// Every kind of POINT_DATA array SPHARM-PDM, SlicerSALT and ParaView write, in ASCII.
const std::string ascii_point_data =
    "POINT_DATA 4\n"
    "SCALARS thickness float\nLOOKUP_TABLE default\n0.5 1.5\n2.5 3.5\n"
    "SCALARS rgb unsigned_char 3\nLOOKUP_TABLE my_table\n255 0 0 0 255 0 0 0 255 9 9 9\n"
    "LOOKUP_TABLE my_table 2\n0 0 0 1 1 1 1 1\n"
    "VECTORS displacement double\n1 2 3 4 5 6 7 8 9 10 11 12\n"
    "NORMALS Normals float\n0 0 1 0 1 0 1 0 0 -1 0 0\n"
    "TEXTURE_COORDINATES TCoords 2 float\n0 0 1 0 0 1 0.5 0.5\n"
    "COLOR_SCALARS paint 4\n0 0.5 1 1 0 0 0 1 1 1 1 1 0.25 0.25 0.25 0\n"
    "FIELD FieldData 3\nMean%20Curvature 1 4 double\n-1 0 1 nan\nNULL_ARRAY\n"
    "labels 2 4 int\n1 2\n3 4\n5 6\n7 8\n"
    "TENSORS stress float\n1 0 0 0 1 0 0 0 1\n2 0 0 0 2 0 0 0 2\n3 0 0 0 3 0 0 0 3\n"
    "4 0 0 0 4 0 0 0 4\n"
    "GLOBAL_IDS ids int\n10 11 12 13\n";

void expect_point_data(const LoadedMesh& m, double color_scale) {
    EXPECT_EQ(m.mesh.num_faces(), 4);
    EXPECT_EQ(attribute_names(m),
              (std::vector<std::string>{"thickness", "rgb", "displacement", "Normals", "TCoords",
                                        "paint", "Mean Curvature", "labels", "stress"}));
    ASSERT_EQ(m.attributes.size(), 9u);
    EXPECT_EQ(m.attributes[0].values, rows(4, 1, {0.5, 1.5, 2.5, 3.5}));
    EXPECT_EQ(m.attributes[1].values, rows(4, 3, {255, 0, 0, 0, 255, 0, 0, 0, 255, 9, 9, 9}));
    EXPECT_EQ(m.attributes[2].values, rows(4, 3, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}));
    EXPECT_EQ(m.attributes[3].values, rows(4, 3, {0, 0, 1, 0, 1, 0, 1, 0, 0, -1, 0, 0}));
    EXPECT_EQ(m.attributes[4].values, rows(4, 2, {0, 0, 1, 0, 0, 1, 0.5, 0.5}));
    Eigen::MatrixXd paint = rows(4, 4, {0, 0.5, 1, 1, 0, 0, 0, 1, 1, 1, 1, 1, 0.25, 0.25, 0.25, 0});
    if (color_scale != 1.0) paint = (paint * 255).array().round().matrix() * color_scale;
    EXPECT_TRUE(m.attributes[5].values.isApprox(paint, 1e-15)) << m.attributes[5].values;
    const Eigen::MatrixXd& curvature = m.attributes[6].values;
    ASSERT_EQ(curvature.rows(), 4);
    EXPECT_EQ(curvature.topRows(3), rows(3, 1, {-1, 0, 1}));
    EXPECT_TRUE(std::isnan(curvature(3, 0)));
    EXPECT_EQ(m.attributes[7].values, rows(4, 2, {1, 2, 3, 4, 5, 6, 7, 8}));
    ASSERT_EQ(m.attributes[8].values.cols(), 9);
    EXPECT_EQ(m.attributes[8].values(3, 8), 4.0);
    ASSERT_EQ(m.info.notes.size(), 1u);
    EXPECT_EQ(m.info.notes[0],
              "POINT_DATA entries skipped (not values to interpolate): LOOKUP_TABLE 'my_table' "
              "GLOBAL_IDS 'ids'");
}

TEST(VtkTest, PointDataArraysAreReadAsNamedAttributes) {
    expect_point_data(read_vtk_bytes(header3 + tetra_points + tetra_polygons + ascii_point_data),
                      1.0);
}

TEST(VtkTest, BinaryPointDataMatchesAscii) {
    std::string b = "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOINTS 4 float\n";
    for (const float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f}) {
        put_f32(b, c);
    }
    b += "\nPOLYGONS 4 16\n";
    for (const std::int32_t i : {3, 0, 2, 1, 3, 0, 1, 3, 3, 0, 3, 2, 3, 1, 2, 3}) put_i32(b, i);
    b += "\nPOINT_DATA 4\nSCALARS thickness float\nLOOKUP_TABLE default\n";
    for (const float v : {0.5f, 1.5f, 2.5f, 3.5f}) put_f32(b, v);
    b += "\nSCALARS rgb unsigned_char 3\nLOOKUP_TABLE my_table\n";
    for (const int v : {255, 0, 0, 0, 255, 0, 0, 0, 255, 9, 9, 9}) b += static_cast<char>(v);
    b += "\nLOOKUP_TABLE my_table 2\n" + std::string(8, '\x7F');
    b += "\nVECTORS displacement double\n";
    for (int v = 1; v <= 12; ++v) put_f64(b, v);
    b += "\nNORMALS Normals float\n";
    for (const float v : {0.f, 0.f, 1.f, 0.f, 1.f, 0.f, 1.f, 0.f, 0.f, -1.f, 0.f, 0.f}) {
        put_f32(b, v);
    }
    b += "\nTEXTURE_COORDINATES TCoords 2 float\n";
    for (const float v : {0.f, 0.f, 1.f, 0.f, 0.f, 1.f, 0.5f, 0.5f}) put_f32(b, v);
    b += "\nCOLOR_SCALARS paint 4\n";  // bytes in binary files
    for (const int v : {0, 128, 255, 255, 0, 0, 0, 255, 255, 255, 255, 255, 64, 64, 64, 0}) {
        b += static_cast<char>(v);
    }
    b += "\nFIELD FieldData 3\nMean%20Curvature 1 4 double\n";
    for (const double v : {-1.0, 0.0, 1.0, std::numeric_limits<double>::quiet_NaN()}) {
        put_f64(b, v);
    }
    b += "\nNULL_ARRAY\nlabels 2 4 int\n";
    for (int v = 1; v <= 8; ++v) put_i32(b, v);
    b += "\nTENSORS stress float\n";
    for (int v = 0; v < 4; ++v) {
        for (int k = 0; k < 9; ++k) put_f32(b, k % 4 == 0 ? static_cast<float>(v + 1) : 0.f);
    }
    b += "\nGLOBAL_IDS ids int\n";
    for (int v = 10; v < 14; ++v) put_i32(b, v);
    b += "\n";
    expect_point_data(read_vtk_bytes(b), 1.0 / 255.0);
}

TEST(VtkTest, BitArraysAreUnpackedHighBitFirst) {
    const std::string data = "POINT_DATA 4\nSCALARS on bit 1\nLOOKUP_TABLE default\n";
    const LoadedMesh ascii =
        read_vtk_bytes(header3 + tetra_points + tetra_polygons + data + "1 0 1 1\n");
    ASSERT_EQ(ascii.attributes.size(), 1u);
    EXPECT_EQ(ascii.attributes[0].values, rows(4, 1, {1, 0, 1, 1}));
    // Binary: packed eight a byte, as vtkBitArray stores them.
    const std::string bits = std::string(1, static_cast<char>(0xB0)) + "\n";  // 1011 0000
    const LoadedMesh binary =
        read_vtk_bytes(write_mesh_to_memory(tetrahedron(), MeshFormat::vtk) + data + bits);
    ASSERT_EQ(binary.attributes.size(), 1u);
    EXPECT_EQ(binary.attributes[0].values, ascii.attributes[0].values);
}

TEST(VtkTest, CellDataIsSkippedWithANoteBeforeOrAfterPointData) {
    const std::string cells =
        "CELL_DATA 4\nSCALARS region int 1\nLOOKUP_TABLE default\n1 2 3 4\n"
        "FIELD FieldData 1\narea 1 4 float\n0.5 0.5 0.5 0.5\nNORMALS n float\n"
        "0 0 1 0 0 1 0 0 1 0 0 1\n";
    const std::string points = "POINT_DATA 4\nSCALARS s float 1\nLOOKUP_TABLE default\n1 2 3 4\n";
    // vtkDataWriter writes CELL_DATA first.
    for (const std::string& data : {cells + points, points + cells}) {
        const LoadedMesh m = read_vtk_bytes(header3 + tetra_points + tetra_polygons + data);
        EXPECT_EQ(m.mesh.num_faces(), 4);
        EXPECT_EQ(attribute_names(m), std::vector<std::string>{"s"});
        EXPECT_EQ(m.attributes[0].values, rows(4, 1, {1, 2, 3, 4}));
        ASSERT_EQ(m.info.notes.size(), 1u);
        EXPECT_EQ(m.info.notes[0],
                  "CELL_DATA skipped (3 arrays): per-cell values are not vertex attributes");
    }
    // Point data with no arrays at all, and arrays with VTK 9 METADATA after them.
    EXPECT_TRUE(read_vtk_bytes(header3 + tetra_points + tetra_polygons + "POINT_DATA 4\n")
                    .attributes.empty());
    const LoadedMesh meta = read_vtk_bytes(
        header3 + tetra_points + tetra_polygons + points +
        "METADATA\nINFORMATION 1\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 1 4\n\n" +
        "VECTORS v float\n0 0 0 0 0 0 0 0 0 0 0 0\n");
    EXPECT_EQ(attribute_names(meta), (std::vector<std::string>{"s", "v"}));
}

TEST(VtkTest, PointDataBeforeTheCellsIsRead) {
    const LoadedMesh m = read_vtk_bytes(header3 + tetra_points +
                                        "POINT_DATA 4\nSCALARS s float 1\nLOOKUP_TABLE default\n"
                                        "1 2 3 4\n" +
                                        tetra_polygons);
    EXPECT_EQ(m.mesh.num_faces(), 4);
    EXPECT_EQ(attribute_names(m), std::vector<std::string>{"s"});
}

/// Attributes of every shape, with names that need escaping and values that are not finite.
std::vector<VertexAttribute> sample_attributes(Eigen::Index n) {
    Eigen::MatrixXd thickness(n, 1);
    Eigen::MatrixXd normal(n, 3);
    Eigen::MatrixXd feature(n, 7);
    Eigen::MatrixXd label(n, 1);
    for (Eigen::Index v = 0; v < n; ++v) {
        const double t = static_cast<double>(v);
        thickness(v, 0) = 1.0 / (3.0 + t);
        normal.row(v) << std::cos(t), std::sin(t), 1e-300 * t;
        for (int c = 0; c < 7; ++c) feature(v, c) = t * 7 + c - 20;
        label(v, 0) = static_cast<double>(v % 4);
    }
    thickness(0, 0) = std::numeric_limits<double>::quiet_NaN();
    thickness(1, 0) = std::numeric_limits<double>::infinity();
    return {{"Mean Curvature", thickness}, {"normal", normal},
            {"NULL_ARRAY", feature},       {"100%", label},
            {"metadata", normal},          {"thickness", thickness}};
}

TEST(VtkTest, AttributesRoundTripExactlyInBothEncodings) {
    const TriMesh mesh = icosphere(1);
    const std::vector<VertexAttribute> attributes = sample_attributes(mesh.num_vertices());
    for (const bool binary : {false, true}) {
        SCOPED_TRACE(binary ? "binary" : "ascii");
        WriteOptions options;
        options.binary = binary;
        const std::string bytes = write_mesh_to_memory(mesh, attributes, MeshFormat::vtk, options);
        const LoadedMesh back = read_vtk_bytes(bytes);
        EXPECT_EQ(back.mesh.V, mesh.V);
        EXPECT_EQ(back.mesh.F, mesh.F);
        EXPECT_TRUE(back.info.notes.empty());
        expect_same_attributes(attributes, back.attributes);
        EXPECT_EQ(write_mesh_to_memory(back.mesh, back.attributes, MeshFormat::vtk, options),
                  bytes);
    }
    // A file from elsewhere: read, write, read keeps every attribute.
    const LoadedMesh read =
        read_vtk_bytes(header3 + tetra_points + tetra_polygons + ascii_point_data);
    for (const bool binary : {false, true}) {
        WriteOptions options;
        options.binary = binary;
        expect_same_attributes(read.attributes,
                               read_vtk_bytes(write_mesh_to_memory(read.mesh, read.attributes,
                                                                   MeshFormat::vtk, options))
                                   .attributes);
    }
}

TEST(VtkTest, WriterUsesScalarsForOneColumnAndFieldArraysForMore) {
    WriteOptions ascii;
    ascii.binary = false;
    const TriMesh mesh = tetrahedron();
    const std::string text =
        write_mesh_to_memory(mesh, sample_attributes(4), MeshFormat::vtk, ascii);
    const std::string data = text.substr(text.find("POINT_DATA"));
    EXPECT_EQ(data.rfind("POINT_DATA 4\nSCALARS Mean%20Curvature double 1\nLOOKUP_TABLE "
                         "default\nnan\ninf\n",
                         0),
              0u)
        << data;
    EXPECT_NE(data.find("\nFIELD FieldData 2\nnormal 3 4 double\n"), std::string::npos) << data;
    EXPECT_NE(data.find("\n%4EULL_ARRAY 7 4 double\n"), std::string::npos) << data;
    EXPECT_NE(data.find("\nSCALARS 100%25 double 1\n"), std::string::npos) << data;
    EXPECT_NE(data.find("\nFIELD FieldData 1\n%6Detadata 3 4 double\n"), std::string::npos) << data;
    // Without attributes nothing changes.
    EXPECT_EQ(write_mesh_to_memory(mesh, {}, MeshFormat::vtk, ascii),
              write_mesh_to_memory(mesh, MeshFormat::vtk, ascii));
}

TEST(VtkTest, MalformedPointDataIsRefusedWithThePlace) {
    const std::string head = header3 + tetra_points + tetra_polygons;  // 12 lines
    struct Case {
        std::string data;
        std::string expected;
    };
    const Case cases[] = {
        {"POINT_DATA 5\n", "line 13: POINT_DATA says 5 values, but POINTS says 4 points"},
        {"POINT_DATA 4\nSCALARS s float 5\nLOOKUP_TABLE default\n",
         "line 14: SCALARS 's': expected a component count from 1 to 4 or LOOKUP_TABLE, found "
         "'5'"},
        {"POINT_DATA 4\nSCALARS s float\n1 2 3 4\n",
         "line 15: SCALARS 's': expected LOOKUP_TABLE (e.g. 'LOOKUP_TABLE default'), found '2'"},
        {"POINT_DATA 4\nSCALARS s float 1\n1 2 3 4\n",
         "line 15: SCALARS 's': expected LOOKUP_TABLE (e.g. 'LOOKUP_TABLE default'), found '1'"},
        {"POINT_DATA 4\nSCALARS s complex 1\n",
         "line 14: SCALARS 's': unknown data type 'complex'"},
        {"POINT_DATA 4\nSCALARS s float 1\nLOOKUP_TABLE default\n1 2 3\n",
         "line 17: file ends early: SCALARS 's' says 4 values, found 3"},
        {"POINT_DATA 4\nSCALARS s float 1\nLOOKUP_TABLE default\n1 2 x 4\n",
         "line 16: SCALARS 's': expected a number (value 2 of 4), found 'x'"},
        {"POINT_DATA 4\nVECTORS v float\n1 2 3 4 5 6 7 8 9 10 11\n",
         "line 16: file ends early: VECTORS 'v' says 12 values, found 11"},
        {"POINT_DATA 4\nTEXTURE_COORDINATES t 4 float\n",
         "line 14: TEXTURE_COORDINATES 't': expected a component count from 1 to 3, found '4'"},
        {"POINT_DATA 4\nFIELD FieldData 1\nf 1 3 float\n1 2 3\n",
         "line 15: FIELD array 'f' has 3 tuples, but POINT_DATA says 4"},
        {"POINT_DATA 4\nFIELD FieldData 1\nf 0 4 float\n",
         "line 15: FIELD array 'f' has no components"},
        {"POINT_DATA 4\nFIELD FieldData 1\nf 1 4 string\na b c d\n",
         "line 15: FIELD array 'f' has type 'string', which cannot be read"},
        {"POINT_DATA 4\nFIELD FieldData 2\nf 1 4 float\n1 2 3 4\n",
         "line 17: file ends early: FIELD says 2 arrays, found 1"},
        {"POINT_DATA 4\nFIELD FieldData 1\nf 4000000000 4 float\n1\n",
         "line 15: FIELD array 'f' says the component count is 4000000000, but only 11 bytes are "
         "left in the file"},
        {"POINT_DATA 4\nVECTORS v float\n1 2\n",
         "line 14: file ends early: VECTORS 'v' says 12 values, but 5 bytes are left"},
        {"POINT_DATA 4\nLOOKUP_TABLE t 4000000000\n",
         "line 14: LOOKUP_TABLE 't' says the colour count is 4000000000, but only 1 bytes are "
         "left"},
        {"POINT_DATA 4\nCOLOR_SCALARS c 0\n",
         "line 14: COLOR_SCALARS 'c': expected a component count from 1 to 4, found '0'"},
        {"POINT_DATA 4\nWEIGHTS w float\n",
         "line 14: POINT_DATA: expected SCALARS, COLOR_SCALARS, VECTORS, NORMALS, "
         "TEXTURE_COORDINATES, TENSORS, FIELD, LOOKUP_TABLE, GLOBAL_IDS, PEDIGREE_IDS or "
         "CELL_DATA, found 'WEIGHTS'"},
        {"POINT_DATA 4\nPOINT_DATA 4\n", "line 14: a second POINT_DATA section"},
        {"POINT_DATA -4\n",
         "line 13: POINT_DATA: expected the value count (an integer >= 0), found '-4'"},
        {"CELL_DATA 4\nSCALARS s float 1\nLOOKUP_TABLE default\n1 2\n",
         "line 15: file ends early: SCALARS 's' says 4 values, but 5 bytes are left"},
        {"CELL_DATA 4\nSCALARS s float 1\nLOOKUP_TABLE default\n1 2 3 x\n",
         "line 16: SCALARS 's': expected a number (value 3 of 4), found 'x'"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.data);
        expect_io_error(head + c.data, "read_vtk: x.vtk: " + c.expected);
    }
    // Point data before the points: the counts are compared once both are known.
    expect_io_error(header3 + "POINT_DATA 3\n" + tetra_points + tetra_polygons,
                    "read_vtk: x.vtk: line 5: POINT_DATA says 3 values, but POINTS says 4 points");
}

TEST(VtkTest, MalformedBinaryPointDataNamesTheByte) {
    const std::string mesh = write_mesh_to_memory(tetrahedron(), MeshFormat::vtk);
    std::string b = mesh + "POINT_DATA 4\nSCALARS s double 1\nLOOKUP_TABLE default\n";
    const std::size_t values = b.size();
    for (int v = 0; v < 3; ++v) put_f64(b, v);
    expect_io_error(b, "byte " + std::to_string(values) +
                           ": file ends early: SCALARS 's' says 4 values (4 x 8 bytes), 24 "
                           "bytes left");
    std::string field = mesh + "POINT_DATA 4\nFIELD FieldData 1\nf 2 4 int\n";
    put_i32(field, 1);
    expect_io_error(field, "FIELD array 'f' says 2 x 4 values, more than the file holds");
    std::string after = mesh + "POINT_DATA 4\nSCALARS s double 1\nLOOKUP_TABLE default junk\n";
    for (int v = 0; v < 4; ++v) put_f64(after, v);
    expect_io_error(after, "SCALARS 's': expected the binary data on the next line, found ' junk'");
}

TEST(VtkTest, TruncatedPointDataNeverCrashesAndKeepsRowsWithPoints) {
    const TriMesh mesh = icosphere(0);
    for (const bool binary : {false, true}) {
        WriteOptions options;
        options.binary = binary;
        const std::string bytes = write_mesh_to_memory(mesh, sample_attributes(mesh.num_vertices()),
                                                       MeshFormat::vtk, options);
        for (std::size_t n = bytes.find("POINT_DATA"); n < bytes.size(); ++n) {
            try {
                const LoadedMesh m = read_vtk_bytes(bytes.substr(0, n));
                for (const VertexAttribute& a : m.attributes) {
                    EXPECT_EQ(a.values.rows(), m.mesh.num_vertices()) << n;
                }
            } catch (const IoError& e) {
                EXPECT_EQ(std::string(e.what()).rfind("read_vtk: x.vtk: ", 0), 0u) << e.what();
            }
        }
    }
}

TEST(VtkTest, FieldDataBeforePointsIsSkipped) {
    const LoadedMesh ascii = read_vtk_bytes(header3 +
                                            "FIELD FieldData 2\nTIME 1 1 double\n2.5\n"
                                            "names 2 1 int\n7 8\n" +
                                            tetra_points + tetra_polygons);
    EXPECT_EQ(ascii.mesh.num_faces(), 4);

    std::string binary = "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\n";
    binary += "FIELD FieldData 1\nTIME 1 1 float\n";
    put_f32(binary, 2.5f);
    binary += "\nPOINTS 3 float\n";
    for (const float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put_f32(binary, c);
    binary += "\nPOLYGONS 1 4\n";
    for (const std::int32_t i : {3, 0, 1, 2}) put_i32(binary, i);
    EXPECT_EQ(read_vtk_bytes(binary).mesh.num_faces(), 1);
}

TEST(VtkTest, QuadPolygonsAreSplit) {
    const LoadedMesh m = read_vtk_bytes(
        header3 + "POINTS 4 float\n0 0 0 1 0 0 1 1 0 0 1 0\nPOLYGONS 1 5\n4 0 1 2 3\n");
    EXPECT_EQ(m.mesh.num_faces(), 2);
    EXPECT_EQ(m.info.polygons_triangulated, 1u);
}

TEST(VtkTest, RealSpharmPdmFileMatchesItsOffTwin) {
    CALD_REQUIRE_SHARED_DATA();
    const auto root = *test::shared_data();
    const LoadedMesh vtk = read_mesh(root / "formats" / "hippocampus_spharmpdm.vtk");
    const LoadedMesh off = read_mesh(root / "meshes" / "med_hippocampus_spharmpdm_1002v.off");
    EXPECT_EQ(vtk.mesh.num_vertices(), 1002);
    EXPECT_EQ(vtk.mesh.num_faces(), 2000);
    ASSERT_EQ(vtk.mesh.V.rows(), off.mesh.V.rows());
    EXPECT_LT((vtk.mesh.V - off.mesh.V).cwiseAbs().maxCoeff(), 1e-4);
    EXPECT_EQ(vtk.mesh.F, off.mesh.F);
    // This SPHARM-PDM output carries no POINT_DATA: nothing is invented.
    EXPECT_TRUE(vtk.attributes.empty());
}

TEST(VtkTest, OtherDatasetsAreRefusedClearly) {
    expect_io_error(
        "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\n",
        "DATASET UNSTRUCTURED_GRID is not supported");
    expect_io_error("# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\n",
                    "only DATASET POLYDATA");
}

TEST(VtkTest, EmptyAndGarbageAreRefused) {
    expect_io_error("", "empty");
    expect_io_error("OFF\n3 1 0\n", "expected '# vtk DataFile Version x.y'");
    expect_io_error("# vtk DataFile Version x\nt\nASCII\n", "version number");
    expect_io_error("# vtk DataFile Version 3.0\nt\nTEXT\nDATASET POLYDATA\n",
                    "expected ASCII or BINARY");
    expect_io_error(header3 + tetra_points + "POLYGONZ 4 16\n", "found 'POLYGONZ'");
    expect_io_error(header3, "without a POINTS section");
    expect_io_error(header3 + "POINTS 3 quaternion\n", "unknown data type 'quaternion'");
    expect_io_error(header3 + "POINTS 3 float\n0 0 0\n1 0 0\n0 x 0\n", "line 8");
}

TEST(VtkTest, BinaryTruncationAtEveryOffsetIsRefused) {
    const std::string bytes = write_mesh_to_memory(tetrahedron(), MeshFormat::vtk);
    const std::size_t polygons = bytes.find("POLYGONS");
    ASSERT_NE(polygons, std::string::npos);
    for (std::size_t n = 0; n + 1 < bytes.size(); ++n) {
        if (n == polygons - 1 || n == polygons) {
            // Cut between sections: a valid file of points only.
            EXPECT_EQ(read_vtk_bytes(bytes.substr(0, n)).mesh.num_faces(), 0);
        } else {
            (void)io_error(bytes.substr(0, n));
        }
    }
    EXPECT_EQ(read_vtk_bytes(bytes.substr(0, bytes.size() - 1)).mesh.num_faces(), 4);
}

TEST(VtkTest, AsciiTruncationNeverCrashes) {
    WriteOptions ascii;
    ascii.binary = false;
    const std::string bytes = write_mesh_to_memory(cube(1), MeshFormat::vtk, ascii);
    for (std::size_t n = 0; n < bytes.size(); ++n) {
        try {
            (void)read_vtk_bytes(bytes.substr(0, n));
        } catch (const IoError& e) {
            EXPECT_EQ(std::string(e.what()).rfind("read_vtk: x.vtk: ", 0), 0u) << e.what();
        }
    }
}

TEST(VtkTest, TruncatedBinaryPointsNameTheCounts) {
    std::string bytes =
        "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOINTS 3 double\n";
    put_i64(bytes, 0);
    expect_io_error(bytes, "POINTS says 9 coordinates (9 x 8 bytes), 8 bytes left");
}

TEST(VtkTest, HugeCountsFailWithoutAllocating) {
    expect_io_error(header3 + "POINTS 4000000000 float\n0 0 0\n",
                    "POINTS says the point count is 4000000000, but only");
    expect_io_error(header3 + tetra_points + "POLYGONS 4000000000 4000000000\n3 0 1 2\n",
                    "4000000000");
    expect_io_error(header3 + "POINTS 4 float\n0 0 0\n", "POINTS says 4 points, found 1");
    expect_io_error(header3 + tetra_points + "POLYGONS 1 4000\n3 0 1 2\n", "4000");
    expect_io_error(header3 + tetra_points + "POLYGONS 1 4\n4000000000 0 1 2\n",
                    "cell 0 says 4000000000 points");
}

TEST(VtkTest, IndexOutOfRangeNamesTheCellAndPlace) {
    expect_io_error(header3 + tetra_points + "POLYGONS 2 8\n3 0 1 2\n3 0 1 4\n",
                    "line 10: POLYGONS: cell 1 uses point 4, but the file has 4 points");
    expect_io_error(header3 + tetra_points + "POLYGONS 1 4\n3 0 -1 2\n", "uses point -1");
    std::string binary = write_mesh_to_memory(tetrahedron(), MeshFormat::vtk);
    binary[binary.size() - 2] = 9;  // last index of the last face
    expect_io_error(binary, "cell 3 uses point 9");
}

TEST(VtkTest, CellCountsMustAddUp) {
    expect_io_error(header3 + tetra_points + "POLYGONS 1 5\n3 0 1 2\n", "use 4 values");
    expect_io_error(header3 + tetra_points + "POLYGONS 5 4\n3 0 1 2\n", "each cell needs");
    expect_io_error(header3 + tetra_points + "POLYGONS 3 8\n3 0 1 2\n3 0 1 3\nPOINT_DATA 4\n",
                    "the values end after 2 cells");
    std::string binary = "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOLYGONS 2 4\n";
    for (const std::int32_t i : {3, 0, 1, 2, 2000000000}) put_i32(binary, i);
    expect_io_error(binary, "byte 82: POLYGONS: the header says 2 cells in 4 values");
    expect_io_error(header3 + tetra_points + "POLYGONS 1 3\n2 0 1\n", "a polygon needs at least 3");
    expect_io_error(header3 + tetra_points + "TRIANGLE_STRIPS 1 3\n2 0 1\n",
                    "a strip needs at least 3");
}

TEST(VtkTest, BadOffsetsAreRefused) {
    const std::string head =
        "# vtk DataFile Version 5.1\nt\nASCII\nDATASET POLYDATA\n" + tetra_points;
    expect_io_error(head + "POLYGONS 2 3\nOFFSETS vtktypeint64\n1 3\n", "offsets start at 0");
    expect_io_error(head + "POLYGONS 3 6\nOFFSETS vtktypeint64\n0 4 3\n", "offset 2 is 3");
    expect_io_error(head + "POLYGONS 2 6\nOFFSETS vtktypeint64\n0 3\n", "the last offset is 3");
    expect_io_error(head + "POLYGONS 2 3\nCONNECTIVITY vtktypeint64\n0 1 2\n", "expected OFFSETS");
    expect_io_error(head + "POLYGONS 2 3\nOFFSETS float\n0 3\n", "integer type");
    expect_io_error(
        head + "POLYGONS 2 3\nOFFSETS vtktypeint64\n0 3\nCONNECTIVITY vtktypeint64\n0 1\n",
        "file ends early");
}

TEST(VtkTest, SecondPointsSectionIsRefused) {
    expect_io_error(header3 + tetra_points + tetra_points, "a second POINTS section");
}

TEST(VtkTest, NonFiniteCoordinatesAreDataNotErrors) {
    const LoadedMesh m = read_vtk_bytes(header3 + "POINTS 3 float\nnan 0 0 1 inf 0 0 1 0\n" +
                                        "POLYGONS 1 4\n3 0 1 2\n");
    EXPECT_FALSE(m.mesh.V.allFinite());
}

}  // namespace
}  // namespace cald
