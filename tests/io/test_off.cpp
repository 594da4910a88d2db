#include <gtest/gtest.h>

#include "cald/core/errors.h"
#include "cald/io/mesh_io.h"

namespace cald {
namespace {

LoadedMesh read_off_text(const std::string& text) {
    return read_mesh_from_memory(text, MeshFormat::off, "t.off");
}

void expect_io_error(const std::string& text, const std::string& fragment) {
    try {
        (void)read_off_text(text);
        FAIL() << "expected IoError containing '" << fragment << "'";
    } catch (const IoError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("read_off: t.off"), std::string::npos) << what;
        EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
}

const char* tetra = "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

TEST(OffTest, ReadsPlainTriangles) {
    const LoadedMesh m = read_off_text(tetra);
    EXPECT_EQ(m.mesh.num_vertices(), 4);
    EXPECT_EQ(m.mesh.num_faces(), 4);
    EXPECT_EQ(m.mesh.F.row(0), Eigen::RowVector3i(0, 2, 1));
    EXPECT_EQ(m.mesh.V(1, 0), 1.0);
    EXPECT_EQ(m.info.format, MeshFormat::off);
    EXPECT_EQ(m.info.polygons_triangulated, 0u);
}

TEST(OffTest, CommentsColoursAndCountsOnTheHeaderLineAreAccepted) {
    const LoadedMesh m = read_off_text(
        "# made by hand\nCOFF 4 4 0 # counts here\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
        "0 1 0 1 1 1 1\n0 0 1 1 1 1 1\n3 0 2 1 0.5 0.5 0.5\n3 0 1 3\n3 0 3 2\r\n3 1 2 3");
    EXPECT_EQ(m.mesh.num_faces(), 4);
    EXPECT_EQ(m.mesh.F.row(3), Eigen::RowVector3i(1, 2, 3));
}

TEST(OffTest, HeaderKeywordMayBeMissing) {
    const LoadedMesh m = read_off_text("3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    EXPECT_EQ(m.mesh.num_faces(), 1);
}

TEST(OffTest, QuadIsSplitAndCounted) {
    const LoadedMesh m = read_off_text("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
    EXPECT_EQ(m.mesh.num_faces(), 2);
    EXPECT_EQ(m.info.polygons_triangulated, 1u);
    EXPECT_EQ(m.info.largest_polygon, 4u);
    EXPECT_FALSE(m.info.notes.empty());
}

TEST(OffTest, TruncatedVertexListNamesTheCounts) {
    expect_io_error("OFF\n4 4 6\n0 0 0\n1 0 0\n", "header says 4 vertices, found 2");
}

TEST(OffTest, TruncatedFaceListNamesTheCounts) {
    expect_io_error("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "header says 2 faces, found 1");
}

TEST(OffTest, HugeCountInHeaderFailsWithoutAllocating) {
    expect_io_error("OFF\n4000000000 4000000000 0\n0 0 0\n", "outside");
    expect_io_error("OFF\n40 4 0\n0 0 0\n", "vertex count is 40");
    expect_io_error("OFF\n4 4 0\n0 0 0\n" + std::string(40, ' '), "header says 4 vertices");
}

TEST(OffTest, BadNumberNamesTheLine) {
    expect_io_error("OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", "line 4");
}

TEST(OffTest, IndexOutOfRangeNamesTheFace) {
    expect_io_error("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 3\n", "face 1 uses vertex 3");
    expect_io_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", "uses vertex -1");
}

TEST(OffTest, FaceWithTwoCornersIsRefused) {
    expect_io_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "has 2 corners");
}

TEST(OffTest, UnsupportedVariantsAreRefusedClearly) {
    expect_io_error("OFF BINARY\n", "binary OFF");
    expect_io_error("4OFF\n1 0 0\n0 0 0 0\n", "3-D");
    expect_io_error("", "expected the OFF header");
    expect_io_error("OFF\n-3 1 0\n", "outside");
}

TEST(OffTest, NonFiniteCoordinatesAreDataNotErrors) {
    const LoadedMesh m = read_off_text("OFF\n3 1 0\nnan 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n");
    EXPECT_FALSE(m.mesh.V.allFinite());
}

}  // namespace
}  // namespace cald
