#include <gtest/gtest.h>
#include <zlib.h>

#include <fstream>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/io/files.h"
#include "cald/io/mesh_io.h"
#include "support/test_data.h"

namespace cald {
namespace {

std::string gzip(const std::string& data) {
    z_stream zs{};
    EXPECT_EQ(deflateInit2(&zs, 6, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY), Z_OK);
    std::string out(deflateBound(&zs, data.size()) + 64, '\0');
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
    zs.avail_in = static_cast<uInt>(data.size());
    zs.next_out = reinterpret_cast<Bytef*>(out.data());
    zs.avail_out = static_cast<uInt>(out.size());
    EXPECT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
    out.resize(zs.total_out);
    deflateEnd(&zs);
    return out;
}

void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

std::string expect_io_error(const std::function<void()>& f) {
    try {
        f();
    } catch (const IoError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected IoError";
    return {};
}

TEST(MeshIoTest, FormatIsChosenByExtensionOrFreeSurferName) {
    EXPECT_EQ(format_from_path("a/b.OFF"), MeshFormat::off);
    EXPECT_EQ(format_from_path("x.off.gz"), MeshFormat::off);
    EXPECT_EQ(format_from_path("x.obj"), MeshFormat::obj);
    EXPECT_EQ(format_from_path("x.ply"), MeshFormat::ply);
    EXPECT_EQ(format_from_path("x.stl"), MeshFormat::stl);
    EXPECT_EQ(format_from_path("x.vtk.gz"), MeshFormat::vtk);
    EXPECT_EQ(format_from_path("lh.white.surf.gii"), MeshFormat::gifti);
    EXPECT_EQ(format_from_path("x.gii.gz"), MeshFormat::gifti);
    EXPECT_EQ(format_from_path("surf/lh.white"), MeshFormat::freesurfer);
    EXPECT_EQ(format_from_path("rh.pial"), MeshFormat::freesurfer);
    EXPECT_EQ(format_from_path("subject.sphere"), MeshFormat::freesurfer);
    EXPECT_EQ(format_from_path("x.byu"), MeshFormat::byu);
    const std::string what = expect_io_error([] { (void)format_from_path("notes.txt"); });
    EXPECT_NE(what.find("notes.txt"), std::string::npos) << what;
    EXPECT_NE(what.find(".off"), std::string::npos) << what;
    // A label map given where a mesh is expected says which command takes it.
    const std::string image = expect_io_error([] { (void)format_from_path("mask.nii.gz"); });
    EXPECT_NE(image.find("is an image, not a mesh"), std::string::npos) << image;
    EXPECT_NE(image.find("cald surface"), std::string::npos) << image;
}

TEST(MeshIoTest, MissingFileFolderAndEmptyFileAreIoErrors) {
    const test::TempDir dir;
    std::string what = expect_io_error([&] { (void)read_mesh(dir / "absent.off"); });
    EXPECT_NE(what.find("absent.off: no such file"), std::string::npos) << what;
    std::filesystem::create_directory(dir / "folder.off");
    what = expect_io_error([&] { (void)read_mesh(dir / "folder.off"); });
    EXPECT_NE(what.find("is a folder"), std::string::npos) << what;
    write_bytes(dir / "empty.off", "");
    what = expect_io_error([&] { (void)read_mesh(dir / "empty.off"); });
    EXPECT_NE(what.find("empty"), std::string::npos) << what;
}

TEST(MeshIoTest, GzipInputIsInflatedForAnyFormat) {
    const test::TempDir dir;
    const TriMesh m = icosphere(1);
    write_bytes(dir / "s.off.gz", gzip(write_mesh_to_memory(m, MeshFormat::off)));
    const LoadedMesh back = read_mesh(dir / "s.off.gz");
    EXPECT_TRUE(back.info.gzipped);
    EXPECT_EQ(back.mesh.F, m.F);
    EXPECT_EQ(back.mesh.V, m.V);
    // Compressed bytes are recognised by their magic number, whatever the name says.
    write_bytes(dir / "t.off", gzip(write_mesh_to_memory(m, MeshFormat::off)));
    EXPECT_EQ(read_mesh(dir / "t.off").mesh.F, m.F);
}

TEST(MeshIoTest, ConcatenatedGzipMembersAreOneFile) {
    const std::string text = write_mesh_to_memory(tetrahedron(), MeshFormat::off);
    const std::string half = text.substr(0, text.size() / 2), rest = text.substr(text.size() / 2);
    const LoadedMesh m = read_mesh_from_memory(gzip(half) + gzip(rest), MeshFormat::off);
    EXPECT_EQ(m.mesh.num_faces(), 4);
}

TEST(MeshIoTest, CorruptAndTruncatedGzipAreIoErrors) {
    const std::string packed = gzip(write_mesh_to_memory(icosphere(2), MeshFormat::off));
    std::string what = expect_io_error([&] {
        (void)read_mesh_from_memory(packed.substr(0, packed.size() / 2), MeshFormat::off,
                                    "z.off.gz");
    });
    EXPECT_NE(what.find("z.off.gz"), std::string::npos) << what;
    EXPECT_NE(what.find("truncated"), std::string::npos) << what;
    std::string corrupt = packed;
    for (std::size_t i = 20; i < 60; ++i) corrupt[i] = static_cast<char>(corrupt[i] ^ 0x5a);
    what =
        expect_io_error([&] { (void)read_mesh_from_memory(corrupt, MeshFormat::off, "z.off.gz"); });
    EXPECT_NE(what.find("gzip"), std::string::npos) << what;
}

TEST(MeshIoTest, WriteReplacesTheFileAtomicallyAndLeavesNoTemporaryFile) {
    const test::TempDir dir;
    write_mesh(dir / "m.off", tetrahedron());
    write_mesh(dir / "m.off", icosphere(1));
    EXPECT_EQ(read_mesh(dir / "m.off").mesh.num_faces(), 80);
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path()))
        ++files;
    EXPECT_EQ(files, 1u);
}

TEST(MeshIoTest, FailedWriteKeepsTheOldFile) {
    const test::TempDir dir;
    write_mesh(dir / "m.off", tetrahedron());
    TriMesh bad = icosphere(1);
    bad.F(10, 1) = 5000;
    const std::string what = expect_io_error([&] { write_mesh(dir / "m.off", bad); });
    EXPECT_NE(what.find("face 10"), std::string::npos) << what;
    EXPECT_EQ(read_mesh(dir / "m.off").mesh.num_faces(), 4);
}

TEST(MeshIoTest, WriteIntoMissingFolderOrAsGzipIsRefused) {
    const test::TempDir dir;
    std::string what = expect_io_error([&] { write_mesh(dir / "no/such/m.off", tetrahedron()); });
    EXPECT_NE(what.find("m.off"), std::string::npos) << what;
    what = expect_io_error([&] { write_mesh(dir / "m.off.gz", tetrahedron()); });
    EXPECT_NE(what.find(".gz"), std::string::npos) << what;
    EXPECT_FALSE(std::filesystem::exists(dir / "m.off.gz"));
}

TEST(MeshIoTest, WriteFileAtomicallyWritesExactBytes) {
    const test::TempDir dir;
    write_file_atomically(dir / "r.json", "{\"a\": 1}\n");
    std::ifstream in(dir / "r.json");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text, "{\"a\": 1}\n");
}

}  // namespace
}  // namespace cald
