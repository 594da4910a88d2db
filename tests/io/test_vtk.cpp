#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <string>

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

TEST(VtkTest, AttributesStopReadingWithANote) {
    const LoadedMesh m = read_vtk_bytes(header3 + tetra_points + tetra_polygons +
                                        "POINT_DATA 4\nSCALARS s float 1\nLOOKUP_TABLE default\n"
                                        "1 2 3 4\nCELL_DATA 4\nbroken stuff that is never read");
    EXPECT_EQ(m.mesh.num_faces(), 4);
    ASSERT_EQ(m.info.notes.size(), 1u);
    EXPECT_NE(m.info.notes[0].find("POINT_DATA"), std::string::npos);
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
