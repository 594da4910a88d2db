#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "support/read_error.h"
#include "support/test_data.h"

namespace cald {
namespace {

LoadedMesh read_fs(const std::string& bytes) {
    return read_mesh_from_memory(bytes, MeshFormat::freesurfer, "lh.white");
}

std::string io_error(const std::string& bytes) {
    const std::string what = test::read_error(bytes, MeshFormat::freesurfer, "lh.white");
    EXPECT_EQ(what.rfind("read_freesurfer: lh.white: byte ", 0), 0u) << what;
    return what;
}

void expect_io_error(const std::string& bytes, const std::string& fragment) {
    const std::string what = io_error(bytes);
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
}

// Big-endian writers for building files by hand.
void put_be(std::string& out, std::uint32_t value, int bytes) {
    for (int shift = 8 * (bytes - 1); shift >= 0; shift -= 8) {
        out += static_cast<char>((value >> shift) & 0xFF);
    }
}
void put_i32(std::string& out, std::int32_t v) { put_be(out, static_cast<std::uint32_t>(v), 4); }
void put_f32(std::string& out, float v) { put_be(out, std::bit_cast<std::uint32_t>(v), 4); }
void put_i16(std::string& out, std::int16_t v) { put_be(out, static_cast<std::uint16_t>(v), 2); }

const float unit_square[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};

/// A triangle file of the unit square (two triangles) with the given creation text.
std::string square_file(const std::string& created, std::int32_t nv = 4, std::int32_t nf = 2) {
    std::string out = "\xFF\xFF\xFE" + created;
    put_i32(out, nv);
    put_i32(out, nf);
    for (const auto& p : unit_square) {
        for (const float c : p) put_f32(out, c);
    }
    for (const std::int32_t i : {0, 1, 2, 0, 2, 3}) put_i32(out, i);
    return out;
}

/// A quad file of the unit square: one quad with first corner `first` (0 or 1).
std::string quad_file(bool new_style, std::uint32_t first) {
    std::string out = new_style ? "\xFF\xFF\xFD" : "\xFF\xFF\xFF";
    put_be(out, 4, 3);
    put_be(out, 1, 3);
    for (const auto& p : unit_square) {
        for (const float c : p) {
            if (new_style) {
                put_f32(out, c);
            } else {
                put_i16(out, static_cast<std::int16_t>(c * 100));
            }
        }
    }
    for (std::uint32_t k = 0; k < 4; ++k) put_be(out, (first + k) % 4, 3);
    return out;
}

TEST(FreeSurferTest, ReadsTriangleFileWithCreationLine) {
    const LoadedMesh m = read_fs(square_file("created by someone on Mon Jan 1\n\n"));
    EXPECT_EQ(m.mesh.num_vertices(), 4);
    EXPECT_EQ(m.mesh.num_faces(), 2);
    EXPECT_EQ(m.mesh.F.row(1), Eigen::RowVector3i(0, 2, 3));
    EXPECT_EQ(m.mesh.V(2, 1), 1.0);
    EXPECT_EQ(m.info.format, MeshFormat::freesurfer);
    EXPECT_TRUE(m.info.notes.empty());
}

TEST(FreeSurferTest, CreationLineWithOneNewlineIsAccepted) {
    // nibabel skips the second newline only if it is there.
    const LoadedMesh m = read_fs(square_file("created by nibabel\n"));
    EXPECT_EQ(m.mesh.num_faces(), 2);
    EXPECT_EQ(m.mesh.V(1, 0), 1.0);
}

TEST(FreeSurferTest, TrailingTagsAreIgnoredWithANote) {
    std::string bytes = square_file("created by x\n\n");
    put_i32(bytes, 3);  // TAG_OLD_USEREALRAS
    bytes += "valid = 1  # volume info valid\n";
    const LoadedMesh m = read_fs(bytes);
    EXPECT_EQ(m.mesh.num_faces(), 2);
    ASSERT_EQ(m.info.notes.size(), 1u);
    EXPECT_NE(m.info.notes[0].find("ignored"), std::string::npos);
}

TEST(FreeSurferTest, RoundTripKeepsFacesAndFloatPositions) {
    for (const TriMesh& mesh : {icosphere(2), cube(2), tetrahedron()}) {
        const std::string bytes = write_mesh_to_memory(mesh, MeshFormat::freesurfer);
        const LoadedMesh back = read_fs(bytes);
        EXPECT_EQ(back.mesh.F, mesh.F);
        // float32 in the file: exactly the float nearest to each coordinate.
        const Vertices rounded = mesh.V.cast<float>().cast<double>();
        EXPECT_EQ(back.mesh.V, rounded);
        EXPECT_LT((back.mesh.V - mesh.V).cwiseAbs().maxCoeff(), 1e-7);
    }
}

TEST(FreeSurferTest, WriterIsDeterministicTriangleFormat) {
    const TriMesh mesh = icosphere(1);
    const std::string a = write_mesh_to_memory(mesh, MeshFormat::freesurfer);
    const std::string b = write_mesh_to_memory(mesh, MeshFormat::freesurfer);
    EXPECT_EQ(a, b);
    EXPECT_EQ(a.rfind("\xFF\xFF\xFE"
                      "created by cald\n\n",
                      0),
              0u);
    EXPECT_EQ(a.size(), 3 + 17 + 8 + 12 * 42 + 12 * 80u);
}

TEST(FreeSurferTest, HugeCoordinatesBecomeInfinitiesNotUndefinedBehaviour) {
    TriMesh mesh = tetrahedron();
    mesh.V(0, 0) = 1e300;
    mesh.V(1, 1) = -1e300;
    const LoadedMesh back = read_fs(write_mesh_to_memory(mesh, MeshFormat::freesurfer));
    EXPECT_EQ(back.mesh.V(0, 0), std::numeric_limits<double>::infinity());
    EXPECT_EQ(back.mesh.V(1, 1), -std::numeric_limits<double>::infinity());
}

TEST(FreeSurferTest, NewQuadFileIsSplitByFreeSurfersRule) {
    // Even first corner: (0 1 3) and (2 3 1).
    const LoadedMesh even = read_fs(quad_file(true, 0));
    ASSERT_EQ(even.mesh.num_faces(), 2);
    EXPECT_EQ(even.mesh.F.row(0), Eigen::RowVector3i(0, 1, 3));
    EXPECT_EQ(even.mesh.F.row(1), Eigen::RowVector3i(2, 3, 1));
    EXPECT_EQ(even.mesh.V(2, 0), 1.0);
    ASSERT_FALSE(even.info.notes.empty());
    EXPECT_NE(even.info.notes[0].find("quad"), std::string::npos);
    // Odd first corner (quad 1 2 3 0): (1 2 3) and (1 3 0).
    const LoadedMesh odd = read_fs(quad_file(true, 1));
    ASSERT_EQ(odd.mesh.num_faces(), 2);
    EXPECT_EQ(odd.mesh.F.row(0), Eigen::RowVector3i(1, 2, 3));
    EXPECT_EQ(odd.mesh.F.row(1), Eigen::RowVector3i(1, 3, 0));
}

TEST(FreeSurferTest, OldQuadFileHasCoordinatesInHundredths) {
    const LoadedMesh m = read_fs(quad_file(false, 0));
    EXPECT_EQ(m.mesh.num_vertices(), 4);
    EXPECT_EQ(m.mesh.num_faces(), 2);
    EXPECT_EQ(m.mesh.V(2, 0), 1.0);
    EXPECT_EQ(m.mesh.V(2, 1), 1.0);
}

TEST(FreeSurferTest, EmptyFileIsRefused) { expect_io_error("", "empty"); }

TEST(FreeSurferTest, WrongMagicIsRefused) {
    expect_io_error("OFF\n3 1 0\n", "the magic number is 4F 46 46");
    expect_io_error(std::string("\xFF\xFF\x00", 3) + "created by x\n\n", "expected FF FF FE");
}

TEST(FreeSurferTest, TruncationAtEveryOffsetIsRefused) {
    const std::string bytes = write_mesh_to_memory(tetrahedron(), MeshFormat::freesurfer);
    for (std::size_t n = 0; n < bytes.size(); ++n) {
        const std::string what = io_error(bytes.substr(0, n));
        EXPECT_TRUE(what.find("ends early") != std::string::npos ||
                    what.find("empty") != std::string::npos)
            << n << ": " << what;
    }
    const std::string quads = quad_file(false, 0);
    for (std::size_t n = 0; n < quads.size(); ++n) (void)io_error(quads.substr(0, n));
}

TEST(FreeSurferTest, MissingEndOfCreationLineIsRefused) {
    expect_io_error(
        "\xFF\xFF\xFE"
        "created by x",
        "creation line");
}

TEST(FreeSurferTest, HugeCountsFailWithoutAllocating) {
    // 4000000000 does not fit int32: it reads as a negative count.
    std::string negative = "\xFF\xFF\xFE\n\n";
    put_be(negative, 4000000000u, 4);
    put_i32(negative, 1);
    expect_io_error(negative, "cannot be negative");
    expect_io_error(square_file("c\n\n", 2000000000, 2), "the header says 2000000000 vertices");
    expect_io_error(square_file("c\n\n", 4, 2000000000), "the header says 2000000000 faces");
    std::string quads = "\xFF\xFF\xFD";
    put_be(quads, 0xFFFFFF, 3);
    put_be(quads, 0xFFFFFF, 3);
    expect_io_error(quads, "16777215 vertices");
}

TEST(FreeSurferTest, IndexOutOfRangeNamesTheFace) {
    std::string bytes = "\xFF\xFF\xFE\n\n";
    put_i32(bytes, 3);
    put_i32(bytes, 2);
    for (int k = 0; k < 9; ++k) put_f32(bytes, static_cast<float>(k));
    for (const std::int32_t i : {0, 1, 2, 0, 2, 7}) put_i32(bytes, i);
    try {
        (void)read_fs(bytes);
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind("read_freesurfer: lh.white: ", 0), 0u) << what;
        EXPECT_NE(what.find("face 1 uses vertex 7, but the file has 3 vertices"), std::string::npos)
            << what;
    }
}

TEST(FreeSurferTest, NonFiniteCoordinatesAreDataNotErrors) {
    std::string bytes = "\xFF\xFF\xFE\n\n";
    put_i32(bytes, 3);
    put_i32(bytes, 1);
    for (int k = 0; k < 9; ++k) {
        put_f32(bytes, k == 0 ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(k));
    }
    for (const std::int32_t i : {0, 1, 2}) put_i32(bytes, i);
    EXPECT_FALSE(read_fs(bytes).mesh.V.allFinite());
}

TEST(FreeSurferTest, ConvertedGiftiSurfaceKeepsItsFloats) {
    CALD_REQUIRE_SHARED_DATA();
    const auto root = *test::shared_data();
    const LoadedMesh gifti = read_mesh(root / "formats" / "fsaverage5_white_left.gii.gz");
    const LoadedMesh fs = read_fs(write_mesh_to_memory(gifti.mesh, MeshFormat::freesurfer));
    EXPECT_EQ(fs.mesh.num_vertices(), 10242);
    EXPECT_EQ(fs.mesh.num_faces(), 20480);
    EXPECT_EQ(fs.mesh.F, gifti.mesh.F);
    EXPECT_EQ(fs.mesh.V, gifti.mesh.V);  // the GIfTI file holds float32 already
}

}  // namespace
}  // namespace cald
