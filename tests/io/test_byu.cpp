#include <gtest/gtest.h>

#include <string>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "support/read_error.h"
#include "support/test_data.h"

namespace cald {
namespace {

LoadedMesh read_byu_text(const std::string& text) {
    return read_mesh_from_memory(text, MeshFormat::byu, "x.byu");
}

/// The message of the IoError that reading `text` throws; checks it names reader and source.
std::string io_error(const std::string& text) {
    const std::string what = test::read_error(text, MeshFormat::byu, "x.byu");
    EXPECT_EQ(what.rfind("read_byu: x.byu: ", 0), 0u) << what;
    return what;
}

void expect_io_error(const std::string& text, const std::string& fragment) {
    const std::string what = io_error(text);
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
    EXPECT_NE(what.find("line "), std::string::npos) << what;
}

// A square pyramid: one part of four triangles and a quad base.
const char* pyramid =
    "1 5 5 16\n"
    "1 5\n"
    "0 0 0  1 0 0  1 1 0\n"
    "0 1 0  0.5 0.5 1\n"
    "1 2 -5 2 3 -5 3 4 -5 4 1 -5\n"
    "1 4 3 -2\n";

TEST(ByuTest, ReadsOnePartWithAQuad) {
    const LoadedMesh m = read_byu_text(pyramid);
    EXPECT_EQ(m.mesh.num_vertices(), 5);
    EXPECT_EQ(m.mesh.num_faces(), 6);
    EXPECT_EQ(m.mesh.F.row(0), Eigen::RowVector3i(0, 1, 4));
    EXPECT_EQ(m.mesh.V(4, 2), 1.0);
    EXPECT_EQ(m.info.format, MeshFormat::byu);
    EXPECT_EQ(m.info.polygons_triangulated, 1u);
    EXPECT_EQ(m.info.largest_polygon, 4u);
}

TEST(ByuTest, SeveralPartsAreOneMesh) {
    const LoadedMesh m =
        read_byu_text("2 4 4 12\n1 2\n3 4\n0 0 0 1 0 0 0 1 0 0 0 1\n1 3 -2 1 2 -4 1 4 -3 2 3 -4\n");
    EXPECT_EQ(m.mesh.num_faces(), 4);
    EXPECT_EQ(m.mesh.F.row(3), Eigen::RowVector3i(1, 2, 3));
}

TEST(ByuTest, FreeFormatAllowsAnyLineBreaks) {
    const LoadedMesh m = read_byu_text(
        "1\n4 4\n12 1\n4 0 0 0 1\n0 0 0 1 0 0 0 1 1 3\n-2 1 2 -4\n1 "
        "4 -3 2 3 -4");
    EXPECT_EQ(m.mesh.num_faces(), 4);
}

TEST(ByuTest, RoundTripIsExact) {
    for (const TriMesh& mesh : {icosphere(2), cube(2), tetrahedron()}) {
        const std::string bytes = write_mesh_to_memory(mesh, MeshFormat::byu);
        const LoadedMesh back = read_byu_text(bytes);
        EXPECT_EQ(back.mesh.V, mesh.V);
        EXPECT_EQ(back.mesh.F, mesh.F);
        EXPECT_TRUE(back.info.notes.empty());
    }
}

TEST(ByuTest, MeshWithoutFacesRoundTripsWithNoParts) {
    TriMesh points;
    points.V = tetrahedron().V;
    const std::string bytes = write_mesh_to_memory(points, MeshFormat::byu);
    EXPECT_EQ(bytes.rfind("0 4 0 0\n", 0), 0u) << bytes;
    EXPECT_EQ(read_byu_text(bytes).mesh.V, points.V);
}

TEST(ByuTest, WriterUsesOnePartAndOneBasedIndices) {
    const std::string bytes = write_mesh_to_memory(tetrahedron(), MeshFormat::byu);
    EXPECT_EQ(bytes.rfind("1 4 4 12\n1 4\n", 0), 0u) << bytes;
    const LoadedMesh back = read_byu_text(bytes);
    EXPECT_EQ(back.mesh.F.minCoeff(), 0);  // 1-based in the file, 0-based in memory
}

TEST(ByuTest, RealFileMatchesItsOffTwin) {
    CALD_REQUIRE_SHARED_DATA();
    const auto root = *test::shared_data();
    const LoadedMesh byu = read_mesh(root / "formats" / "hippocampus_01_surface.byu");
    const LoadedMesh off = read_mesh(root / "meshes" / "med_hippocampus_01_byu.off");
    EXPECT_EQ(byu.mesh.num_vertices(), 625);
    EXPECT_EQ(byu.mesh.num_faces(), 1246);
    EXPECT_EQ(byu.info.format, MeshFormat::byu);
    ASSERT_EQ(byu.mesh.V.rows(), off.mesh.V.rows());
    EXPECT_LT((byu.mesh.V - off.mesh.V).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_EQ(byu.mesh.F, off.mesh.F);
}

TEST(ByuTest, EmptyFileIsRefused) {
    expect_io_error("", "empty");
    expect_io_error(" \n\n", "empty");
}

TEST(ByuTest, TruncationAtEveryOffsetIsRefused) {
    const std::string bytes = write_mesh_to_memory(tetrahedron(), MeshFormat::byu);
    ASSERT_EQ(bytes.back(), '\n');
    for (std::size_t n = 0; n + 1 < bytes.size(); ++n) {
        const std::string what = io_error(bytes.substr(0, n));
        EXPECT_NE(what.find("line "), std::string::npos) << n << ": " << what;
    }
    EXPECT_EQ(read_byu_text(bytes.substr(0, bytes.size() - 1)).mesh.num_faces(), 4);
}

TEST(ByuTest, GarbageIsRefused) {
    expect_io_error("solid cube\nfacet normal 0 0 1\n", "the part count");
    expect_io_error("1 3 1 3\n1 1\n0 0 0 1 0 0 x 1 0\n1 2 -3\n", "line 3");
}

TEST(ByuTest, HugeCountsFailWithoutAllocating) {
    expect_io_error("1 4000000000 4 12\n1 4\n0 0 0\n", "4000000000");
    expect_io_error("1 5 1 3\n1 1\n0 0 0 1 0 0\n", "header says 5 vertices, found 2");
    expect_io_error("1 3 4000000000 4000000000\n", "outside");
}

TEST(ByuTest, IndexOutOfRangeNamesPolygonAndLine) {
    expect_io_error("1 3 2 6\n1 2\n0 0 0 1 0 0 0 1 0\n1 2 -3\n1 2 -4\n", "line 5");
    expect_io_error("1 3 2 6\n1 2\n0 0 0 1 0 0 0 1 0\n1 2 -3\n1 2 -4\n",
                    "polygon 2 uses vertex -4, but the file has 3 vertices");
    expect_io_error("1 3 1 3\n1 1\n0 0 0 1 0 0 0 1 0\n1 9 -3\n", "uses vertex 9");
}

TEST(ByuTest, ZeroIndexIsRefusedAsOneBased) {
    expect_io_error("1 3 1 3\n1 1\n0 0 0 1 0 0 0 1 0\n0 1 -2\n", "indices run from 1 to 3");
}

TEST(ByuTest, UnclosedLastPolygonIsRefused) {
    expect_io_error("1 3 1 3\n1 1\n0 0 0 1 0 0 0 1 0\n1 2 3\n", "not closed");
}

TEST(ByuTest, PolygonCountMustMatchTheHeader) {
    expect_io_error("1 3 2 6\n1 2\n0 0 0 1 0 0 0 1 0\n1 2 -3 1 2 3\n", "not closed");
    expect_io_error("1 3 2 6\n1 2\n0 0 0 1 0 0 0 1 0\n1 2 -3 1 -2 -3\n", "has 2 corners");
    expect_io_error("1 3 1 6\n1 1\n0 0 0 1 0 0 0 1 0\n1 2 -3 1 2 -3\n", "more polygons");
    expect_io_error("1 3 3 6\n1 3\n0 0 0 1 0 0 0 1 0\n1 2 -3 1 2 -3\n", "at least 3");
}

TEST(ByuTest, BadPartRangeIsRefused) {
    expect_io_error("1 3 1 3\n0 1\n0 0 0 1 0 0 0 1 0\n1 2 -3\n", "part 1 covers polygons 0 to 1");
    expect_io_error("1 3 1 3\n1 2\n0 0 0 1 0 0 0 1 0\n1 2 -3\n", "last <= 1");
}

TEST(ByuTest, TrailingDataIsNoted) {
    const LoadedMesh m = read_byu_text("1 3 1 3\n1 1\n0 0 0 1 0 0 0 1 0\n1 2 -3\nextra\n");
    ASSERT_EQ(m.info.notes.size(), 1u);
    EXPECT_NE(m.info.notes[0].find("line 5"), std::string::npos);
}

TEST(ByuTest, NonFiniteCoordinatesAreDataNotErrors) {
    const LoadedMesh m = read_byu_text("1 3 1 3\n1 1\nnan 0 0 1 inf 0 0 1 0\n1 2 -3\n");
    EXPECT_FALSE(m.mesh.V.allFinite());
}

}  // namespace
}  // namespace cald
