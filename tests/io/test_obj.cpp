// Wavefront OBJ and MNI BIC OBJ: round trips, the real files of ../shared/data, the quirks of
// both formats, and every rejection path with the place it names.

#include <gtest/gtest.h>

#include <cmath>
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

cald::LoadedMesh read_obj_text(std::string_view text) {
    return cald::read_mesh_from_memory(text, MeshFormat::obj, "x.obj");
}

/// The message of the IoError reading `bytes` throws; a test failure if it throws none.
std::string read_error(std::string_view bytes, MeshFormat format = MeshFormat::obj,
                       std::string_view source = "x.obj") {
    return cald::test::read_error(bytes, format, source);
}

bool contains(const std::string& text, std::string_view part) {
    return text.find(part) != std::string::npos;
}

std::vector<cald::TriMesh> small_meshes() {
    return {cald::icosphere(2), cald::cube(2), cald::tetrahedron()};
}

constexpr std::string_view square_pyramid =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n"
    "f 4 3 2 1\nf 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\n";

// ---------------------------------------------------------------------------------------------
// Wavefront OBJ

TEST(ObjTest, RoundTripIsExact) {
    for (const cald::TriMesh& mesh : small_meshes()) {
        const std::string bytes = cald::write_mesh_to_memory(mesh, MeshFormat::obj);
        const cald::LoadedMesh back = read_obj_text(bytes);
        EXPECT_EQ(back.info.format, MeshFormat::obj);
        EXPECT_EQ(back.mesh.V, mesh.V);
        EXPECT_EQ(back.mesh.F, mesh.F);
        EXPECT_EQ(back.info.polygons_triangulated, 0u);
    }
}

TEST(ObjTest, WriterUsesOneBasedIndices) {
    const cald::TriMesh mesh = cald::tetrahedron();
    std::istringstream in(cald::write_mesh_to_memory(mesh, MeshFormat::obj));
    std::string keyword;
    int vertices = 0;
    int faces = 0;
    for (std::string line; std::getline(in, line);) {
        std::istringstream words(line);
        words >> keyword;
        if (keyword == "v") {
            ++vertices;
            continue;
        }
        ASSERT_EQ(keyword, "f");
        for (int k = 0; k < 3; ++k) {
            int index = 0;
            words >> index;
            EXPECT_EQ(index, mesh.F(faces, k) + 1);
        }
        ++faces;
    }
    EXPECT_EQ(vertices, 4);
    EXPECT_EQ(faces, 4);
}

TEST(ObjTest, RealSpotFileMatchesItsOffTwin) {
    CALD_REQUIRE_SHARED_DATA();
    const auto root = *cald::test::shared_data();
    const cald::LoadedMesh obj = cald::read_mesh(root / "formats/spot_wavefront.obj");
    const cald::LoadedMesh off = cald::read_mesh(root / "meshes/spot_keenan_2930v.off");
    EXPECT_EQ(obj.info.format, MeshFormat::obj);
    ASSERT_EQ(obj.mesh.num_vertices(), 2930);
    ASSERT_EQ(obj.mesh.num_faces(), 5856);
    EXPECT_EQ(obj.mesh.F, off.mesh.F);
    EXPECT_LE((obj.mesh.V - off.mesh.V).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_EQ(obj.info.polygons_triangulated, 0u);
}

TEST(ObjTest, NegativeIndicesCountBackFromTheLastVertexRead) {
    const cald::LoadedMesh m = read_obj_text(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
        "v 0 0 1\nf -4 -1 -3\nf 1 2 -1\n");
    ASSERT_EQ(m.mesh.num_faces(), 3);
    EXPECT_EQ(m.mesh.F.row(0), Eigen::RowVector3i(0, 1, 2));
    EXPECT_EQ(m.mesh.F.row(1), Eigen::RowVector3i(0, 3, 1));
    EXPECT_EQ(m.mesh.F.row(2), Eigen::RowVector3i(0, 1, 3));
}

TEST(ObjTest, CornersWithTextureAndNormalIndicesUseTheVertexIndex) {
    const cald::LoadedMesh m = read_obj_text(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
        "f 1//1 2//1 3//1\nf 1/1 3/3 4/2\nf 2/2/1 4/3/1 3/1/1\nf -3/-1/-1 -1//-1 -4/1\n");
    ASSERT_EQ(m.mesh.num_faces(), 4);
    EXPECT_EQ(m.mesh.F.row(0), Eigen::RowVector3i(0, 1, 2));
    EXPECT_EQ(m.mesh.F.row(1), Eigen::RowVector3i(0, 2, 3));
    EXPECT_EQ(m.mesh.F.row(2), Eigen::RowVector3i(1, 3, 2));
    EXPECT_EQ(m.mesh.F.row(3), Eigen::RowVector3i(1, 3, 0));
}

TEST(ObjTest, CrlfLineEndingsAndTabsAreWhiteSpace) {
    const cald::LoadedMesh m =
        read_obj_text("v 0 0 0\r\nv\t1 0 0\r\nv 0 1 0\r\nv 0 0 1\r\nf 1 2 3\r\nf 1 3 4\r\n");
    EXPECT_EQ(m.mesh.num_vertices(), 4);
    ASSERT_EQ(m.mesh.num_faces(), 2);
    EXPECT_EQ(m.mesh.F.row(1), Eigen::RowVector3i(0, 2, 3));
    EXPECT_EQ(m.mesh.V(1, 0), 1.0);
}

TEST(ObjTest, BackslashContinuesALine) {
    const std::string text = "v 0 0 0\nv 1 \\\n 0 0\nv 0 1 0\nf 1 \\\r\n2 \\\n3\n";
    const cald::LoadedMesh m = read_obj_text(text);
    ASSERT_EQ(m.mesh.num_vertices(), 3);
    EXPECT_EQ(m.mesh.V.row(1), Eigen::RowVector3d(1, 0, 0));
    ASSERT_EQ(m.mesh.num_faces(), 1);
    EXPECT_EQ(m.mesh.F.row(0), Eigen::RowVector3i(0, 1, 2));
    // Continued lines still count: the face after them is on line 8.
    const std::string msg = read_error(text + "f 3 2 99\n");
    EXPECT_TRUE(contains(msg, "read_obj: x.obj: line 8: ")) << msg;
}

TEST(ObjTest, CommentsAreIgnoredWhereverTheyStart) {
    const cald::LoadedMesh m = read_obj_text(
        "# a comment\nv 0 0 0 # origin\nv 1 0 0\nv 0 1 0\n#f 9 9 9\nf 1 2 3# trailing\n");
    EXPECT_EQ(m.mesh.num_vertices(), 3);
    EXPECT_EQ(m.mesh.num_faces(), 1);
}

TEST(ObjTest, GroupsMaterialsAndTextureStatementsAreSkipped) {
    const cald::LoadedMesh m = read_obj_text(
        "mtllib a.mtl\no thing\ng group\ns off\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
        "vt 0 0\nvn 0 0 1\nvp 0.5\nf 1 2 3\n");
    EXPECT_EQ(m.mesh.num_faces(), 1);
    EXPECT_TRUE(m.info.notes.empty());
}

TEST(ObjTest, VertexWeightAndColourAreIgnored) {
    const cald::LoadedMesh m =
        read_obj_text("v 1 2 3 1.0\nv 4 5 6 0.5 0.25 0.125\nv 7 8 9 1 0.5 0.5 0.5\nf 1 2 3\n");
    ASSERT_EQ(m.mesh.num_vertices(), 3);
    EXPECT_EQ(m.mesh.V.row(0), Eigen::RowVector3d(1, 2, 3));
    EXPECT_EQ(m.mesh.V.row(1), Eigen::RowVector3d(4, 5, 6));
    EXPECT_EQ(m.mesh.V.row(2), Eigen::RowVector3d(7, 8, 9));
}

TEST(ObjTest, PolygonsAreTriangulatedAndCounted) {
    const cald::LoadedMesh m = read_obj_text(square_pyramid);
    EXPECT_EQ(m.mesh.num_faces(), 6);
    EXPECT_EQ(m.info.polygons_triangulated, 1u);
    EXPECT_EQ(m.info.largest_polygon, 4u);
    EXPECT_GT(cald::signed_volume(m.mesh), 0.0);
}

TEST(ObjTest, LineAndPointElementsAreIgnoredWithANote) {
    const cald::LoadedMesh m =
        read_obj_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\np 3\nl 1 2 3\nf 1 2 3\n");
    EXPECT_EQ(m.mesh.num_faces(), 1);
    ASSERT_EQ(m.info.notes.size(), 1u);
    EXPECT_TRUE(contains(m.info.notes[0], "3 line and point elements"));
}

TEST(ObjTest, UnknownStatementsAreSkippedWithANote) {
    const cald::LoadedMesh m =
        read_obj_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvc 1 0 0\nfoo bar\nf 1 2 3\n");
    EXPECT_EQ(m.mesh.num_faces(), 1);
    ASSERT_EQ(m.info.notes.size(), 1u);
    EXPECT_TRUE(contains(m.info.notes[0], "2 statements of unknown kind"));
    EXPECT_TRUE(contains(m.info.notes[0], "'vc' on line 4"));
}

TEST(ObjTest, NonFiniteCoordinatesAreDataNotErrors) {
    const cald::LoadedMesh m = read_obj_text("v nan 0 0\nv inf 0 0\nv 0 -inf 0\nf 1 2 3\n");
    EXPECT_TRUE(std::isnan(m.mesh.V(0, 0)));
    EXPECT_TRUE(std::isinf(m.mesh.V(1, 0)));
}

// Rejections

TEST(ObjTest, EmptyFileIsRejected) {
    for (const std::string_view text : {"", "\n\n  \n", "# only a comment\n"}) {
        const std::string msg = read_error(text);
        EXPECT_EQ(msg.rfind("read_obj: x.obj: line ", 0), 0u) << msg;
        EXPECT_TRUE(contains(msg, "no vertex")) << msg;
    }
}

TEST(ObjTest, VerticesWithoutFacesAreRejected) {
    const std::string msg = read_error("v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    EXPECT_TRUE(contains(msg, "read_obj: x.obj: line 3: ")) << msg;
    EXPECT_TRUE(contains(msg, "3 vertices, but no face")) << msg;
}

TEST(ObjTest, BinaryGarbageIsRejected) {
    std::string garbage = "v 0 0 0\n";
    for (int i = 0; i < 64; ++i) garbage += static_cast<char>((i * 37 + 11) % 256);
    const std::string msg = read_error(garbage);
    EXPECT_EQ(msg.rfind("read_obj: x.obj: line 2: expected an OBJ statement", 0), 0u) << msg;
}

TEST(ObjTest, IndexOutOfRangeNamesTheLine) {
    const std::string msg = read_error("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n");
    EXPECT_TRUE(contains(msg, "read_obj: x.obj: line 5: ")) << msg;
    EXPECT_TRUE(contains(msg, "uses vertex 3, but the file has 3 vertices")) << msg;
}

TEST(ObjTest, IndexZeroIsRejected) {
    const std::string msg = read_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    EXPECT_TRUE(contains(msg, "read_obj: x.obj: line 4: ")) << msg;
    EXPECT_TRUE(contains(msg, "OBJ indices start at 1")) << msg;
}

TEST(ObjTest, NegativeIndexBeforeTheFirstVertexIsRejected) {
    const std::string msg = read_error("v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n");
    EXPECT_TRUE(contains(msg, "read_obj: x.obj: line 3: ")) << msg;
    EXPECT_TRUE(contains(msg, "only 2 vertices are defined")) << msg;
}

TEST(ObjTest, HugeIndicesDoNotOverflow) {
    for (const std::string_view face :
         {"f 1 2 9223372036854775807\n", "f 1 2 -9223372036854775808\n",
          "f 1 2 99999999999999999999\n"}) {
        const std::string msg = read_error("v 0 0 0\nv 1 0 0\nv 0 1 0\n" + std::string(face));
        EXPECT_TRUE(contains(msg, "read_obj: x.obj: line 4: ")) << msg;
    }
}

TEST(ObjTest, FaceWithTwoCornersIsRejected) {
    const std::string msg = read_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n");
    EXPECT_TRUE(contains(msg, "read_obj: x.obj: line 4: ")) << msg;
    EXPECT_TRUE(contains(msg, "has 2 corners")) << msg;
}

TEST(ObjTest, MalformedCornersAreRejected) {
    for (const std::string_view corner : {"a", "1/2/3/4", "1.5", "/1", "1/x", "1//y", "1-"}) {
        const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 " + std::string(corner) + "\n";
        const std::string msg = read_error(text);
        EXPECT_TRUE(contains(msg, "read_obj: x.obj: line 4: expected a face corner")) << msg;
    }
    // "3/" (an empty texture index) is a lenient spelling of "3".
    EXPECT_EQ(read_obj_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/ 2/ 3/\n").mesh.num_faces(), 1);
}

TEST(ObjTest, VertexWithTooFewOrBadCoordinatesIsRejected) {
    std::string msg = read_error("v 0 0 0\nv 1 0\nf 1 2 3\n");
    EXPECT_TRUE(contains(msg, "read_obj: x.obj: line 2: a vertex needs 3 coordinates")) << msg;
    msg = read_error("v 0 0 0\nv 1 0 zero\nf 1 2 3\n");
    EXPECT_TRUE(contains(msg, "read_obj: x.obj: line 2: expected a vertex coordinate")) << msg;
}

TEST(ObjTest, TruncatedFileIsReadOrRejectedWithAnIoError) {
    const std::string bytes = cald::write_mesh_to_memory(cald::cube(1), MeshFormat::obj);
    for (std::size_t n = 0; n < bytes.size(); ++n) {
        try {
            (void)read_obj_text(std::string_view(bytes).substr(0, n));
        } catch (const cald::IoError& e) {
            EXPECT_EQ(std::string(e.what()).rfind("read_obj: x.obj: line ", 0), 0u) << e.what();
        }
    }
}

// ---------------------------------------------------------------------------------------------
// MNI BIC OBJ

/// A tetrahedron as MNI OBJ with the given colour block.
std::string mni_tetrahedron(const std::string& colours) {
    return "P 0.3 0.3 0.4 10 1 4\n"
           " 0 0 0\n 1 0 0\n 0 1 0\n 0 0 1\n\n"
           " 0 0 -1\n 0 -1 0\n -1 0 0\n 1 1 1\n\n"
           " 4\n " +
           colours +
           "\n\n 3 6 9 12\n\n"
           " 0 2 1 0 1 3 0 3 2 1 2 3\n";
}

TEST(MniObjTest, RoundTripIsExactThroughBothFormatNames) {
    for (const cald::TriMesh& mesh : small_meshes()) {
        const std::string bytes = cald::write_mesh_to_memory(mesh, MeshFormat::mni_obj);
        for (const MeshFormat format : {MeshFormat::obj, MeshFormat::mni_obj}) {
            const cald::LoadedMesh back = cald::read_mesh_from_memory(bytes, format, "x.obj");
            EXPECT_EQ(back.info.format, MeshFormat::mni_obj);
            EXPECT_EQ(back.mesh.V, mesh.V);
            EXPECT_EQ(back.mesh.F, mesh.F);
        }
    }
}

TEST(MniObjTest, WriterWritesUnitVertexNormalsAndOneColour) {
    const cald::TriMesh mesh = cald::icosphere(1);
    std::istringstream in(cald::write_mesh_to_memory(mesh, MeshFormat::mni_obj));
    std::string marker;
    in >> marker;
    EXPECT_EQ(marker, "P");
    std::vector<double> values;
    for (double value = 0.0; values.size() < 6 + 6 * 42 + 6 && in >> value;) {
        values.push_back(value);
    }
    ASSERT_EQ(values.size(), 6u + 6 * 42 + 6);
    EXPECT_EQ(values[5], 42.0);
    const auto normals = cald::vertex_normals(mesh);
    for (int v = 0; v < 42; ++v) {
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(values[static_cast<std::size_t>(6 + 3 * 42 + 3 * v + k)], normals(v, k),
                        1e-15);
        }
    }
    const std::size_t after = 6 + 6 * 42;
    EXPECT_EQ(values[after], 80.0);     // nitems
    EXPECT_EQ(values[after + 1], 0.0);  // one colour for the whole object
    for (int k = 0; k < 4; ++k) EXPECT_EQ(values[after + 2 + k], 1.0);
}

TEST(MniObjTest, RealHippocampusMatchesItsOffTwin) {
    CALD_REQUIRE_SHARED_DATA();
    const auto root = *cald::test::shared_data();
    const cald::LoadedMesh mni = cald::read_mesh(root / "formats/hippocampus_left_mni.obj");
    const cald::LoadedMesh off = cald::read_mesh(root / "meshes/med_hippocampus_left_cobralab.off");
    EXPECT_EQ(mni.info.format, MeshFormat::mni_obj);
    ASSERT_EQ(mni.mesh.num_vertices(), 1152);
    ASSERT_EQ(mni.mesh.num_faces(), 2300);
    EXPECT_EQ(mni.mesh.F, off.mesh.F);
    EXPECT_LE((mni.mesh.V - off.mesh.V).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(MniObjTest, OnlyAnExactPMarkerMakesAFileMni) {
    const std::string mni = mni_tetrahedron("0 1 1 1 1");
    EXPECT_EQ(read_obj_text("  \n\t" + mni).info.format, MeshFormat::mni_obj);
    // "Pv" is no MNI marker: read as Wavefront, where it is an unknown statement.
    const cald::LoadedMesh m = read_obj_text("Pv 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_EQ(m.info.format, MeshFormat::obj);
}

TEST(MniObjTest, ColourPerItemAndPerVertexAreSkipped) {
    const std::string per_item = "1 1 0 0 1 0 1 0 1 0 0 1 1 1 1 1 1";
    const std::string per_vertex = "2 1 0 0 1 0 1 0 1 0 0 1 1 1 1 1 1";
    for (const std::string& colours : {per_item, per_vertex}) {
        const cald::LoadedMesh m = read_obj_text(mni_tetrahedron(colours));
        ASSERT_EQ(m.mesh.num_faces(), 4);
        EXPECT_EQ(m.mesh.F.row(3), Eigen::RowVector3i(1, 2, 3));
        EXPECT_GT(cald::signed_volume(m.mesh), 0.0);
    }
}

TEST(MniObjTest, PolygonsAreTriangulatedAndCounted) {
    const cald::LoadedMesh m = read_obj_text(
        "P 0 1 0 1 1 5\n0 0 0 1 0 0 1 1 0 0 1 0 0.5 0.5 1\n"
        "0 0 1 0 0 1 0 0 1 0 0 1 0 0 1\n5 0 1 1 1 1\n4 7 10 13 16\n"
        "3 2 1 0  0 1 4  1 2 4  2 3 4  3 0 4\n");
    EXPECT_EQ(m.mesh.num_faces(), 6);
    EXPECT_EQ(m.info.polygons_triangulated, 1u);
    EXPECT_EQ(m.info.largest_polygon, 4u);
}

TEST(MniObjTest, LineObjectIsRefusedClearly) {
    const std::string line_object = "L 1 3\n0 0 0 1 0 0 0 1 0\n1\n0 1 1 1 1\n3\n0 1 2\n";
    for (const MeshFormat format : {MeshFormat::obj, MeshFormat::mni_obj}) {
        const std::string msg = read_error(line_object, format);
        EXPECT_EQ(msg.rfind("read_mni_obj: x.obj: line 1: ", 0), 0u) << msg;
        EXPECT_TRUE(contains(msg, "line object ('L')")) << msg;
    }
}

TEST(MniObjTest, OtherMarkersAreRejectedWhenMniIsAskedFor) {
    std::string msg = read_error("v 0 0 0\n", MeshFormat::mni_obj);
    EXPECT_EQ(msg.rfind("read_mni_obj: x.obj: line 1: expected the MNI polygon object marker", 0),
              0u)
        << msg;
    msg = read_error("", MeshFormat::mni_obj);
    EXPECT_EQ(msg.rfind("read_mni_obj: x.obj: line 1: file ends early", 0), 0u) << msg;
}

TEST(MniObjTest, LyingPointCountIsRejectedWithoutAllocating) {
    const std::string msg = read_error("P 0 1 0 1 1 4000000000\n0 0 0\n1 0 0\n");
    EXPECT_TRUE(contains(msg, "read_mni_obj: x.obj: line ")) << msg;
    EXPECT_TRUE(contains(msg, "outside [0, ")) << msg;
    const std::string big = "P 0 1 0 1 1 8\n0 0 0\n1 0 0\n";
    const std::string msg2 = read_error(big);
    EXPECT_TRUE(contains(msg2, "line 4: file ends early: the header says 8 points, found 2"))
        << msg2;
}

TEST(MniObjTest, BadColourFlagIsRejected) {
    const std::string msg = read_error(mni_tetrahedron("3 1 1 1 1"));
    EXPECT_TRUE(contains(msg, "read_mni_obj: x.obj: line 13: the colour flag is 3")) << msg;
}

TEST(MniObjTest, DecreasingEndIndicesAreRejected) {
    std::string text = mni_tetrahedron("0 1 1 1 1");
    text.replace(text.find("3 6 9 12"), 8, "3 9 6 12");
    const std::string msg = read_error(text);
    EXPECT_TRUE(contains(msg, "read_mni_obj: x.obj: line 15: the end index of polygon 2 is 6"))
        << msg;
}

TEST(MniObjTest, IndexOutOfRangeNamesTheLine) {
    std::string text = mni_tetrahedron("0 1 1 1 1");
    text.replace(text.find(" 1 2 3\n"), 7, " 1 2 4\n");
    const std::string msg = read_error(text);
    EXPECT_TRUE(contains(msg, "read_mni_obj: x.obj: line 17: ")) << msg;
    EXPECT_TRUE(contains(msg, "uses vertex 4, but the file has 4 vertices")) << msg;
}

TEST(MniObjTest, TrailingContentIsRejected) {
    const std::string msg = read_error(mni_tetrahedron("0 1 1 1 1") + "P 0 1 0 1 1 0\n");
    EXPECT_TRUE(contains(msg, "read_mni_obj: x.obj: line 18: expected the end of the file")) << msg;
}

TEST(MniObjTest, TruncatedFileIsRejectedAtEveryOffset) {
    const std::string bytes = mni_tetrahedron("0 1 1 1 1");
    // Cutting inside the last index leaves a valid file; everything shorter must fail.
    const std::size_t last = bytes.find_last_of("0123456789");
    for (std::size_t n = 1; n < last; ++n) {
        const std::string msg = read_error(std::string_view(bytes).substr(0, n));
        EXPECT_EQ(msg.rfind("read_mni_obj: x.obj: line ", 0), 0u) << n << ": " << msg;
    }
}

}  // namespace
