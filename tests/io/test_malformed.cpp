// Bad bytes in every format: each reader either reads a mesh whose indices are valid or throws
// IoError naming itself. Nothing else may escape, and nothing may crash (the sanitizer build
// runs these too). The libFuzzer targets in tests/fuzz go further; this is the quick sweep.

#include <gtest/gtest.h>

#include <random>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"

namespace cald {
namespace {

struct Variant {
    MeshFormat format;
    bool binary;
};

class MalformedTest : public ::testing::TestWithParam<Variant> {
  protected:
    std::string valid() const {
        WriteOptions options;
        options.binary = GetParam().binary;
        return write_mesh_to_memory(icosphere(1), GetParam().format, options);
    }
    // Returns true if it read; fails the test on anything but IoError or a valid mesh.
    bool read_survives(const std::string& bytes) const {
        try {
            const LoadedMesh m = read_mesh_from_memory(bytes, GetParam().format, "bad");
            for (Eigen::Index f = 0; f < m.mesh.num_faces(); ++f) {
                for (int k = 0; k < 3; ++k) {
                    EXPECT_GE(m.mesh.F(f, k), 0);
                    EXPECT_LT(m.mesh.F(f, k), m.mesh.num_vertices());
                }
            }
            return true;
        } catch (const IoError& e) {
            EXPECT_NE(std::string(e.what()).find("bad"), std::string::npos) << e.what();
            return false;
        }
    }
};

TEST_P(MalformedTest, EmptyInputIsAnIoError) { EXPECT_FALSE(read_survives("")); }

TEST_P(MalformedTest, EveryTruncationIsSafe) {
    const std::string bytes = valid();
    ASSERT_TRUE(read_survives(bytes));
    const std::size_t step = std::max<std::size_t>(1, bytes.size() / 301);
    for (std::size_t n = 0; n < bytes.size(); n += (n < 128 ? 1 : step)) {
        read_survives(bytes.substr(0, n));
    }
}

TEST_P(MalformedTest, RandomByteChangesAreSafe) {
    const std::string bytes = valid();
    std::mt19937 rng(1234);
    std::uniform_int_distribution<std::size_t> where(0, bytes.size() - 1);
    std::uniform_int_distribution<int> value(0, 255);
    for (int trial = 0; trial < 300; ++trial) {
        std::string changed = bytes;
        const int edits = 1 + trial % 8;
        for (int e = 0; e < edits; ++e) changed[where(rng)] = static_cast<char>(value(rng));
        read_survives(changed);
    }
}

TEST_P(MalformedTest, GarbageIsSafe) {
    std::mt19937 rng(99);
    std::uniform_int_distribution<int> value(0, 255);
    for (std::size_t size : {1u, 7u, 84u, 100u, 1000u, 65536u}) {
        std::string garbage(size, '\0');
        for (char& c : garbage) c = static_cast<char>(value(rng));
        read_survives(garbage);
    }
}

INSTANTIATE_TEST_SUITE_P(
    AllReaders, MalformedTest,
    ::testing::Values(Variant{MeshFormat::off, false}, Variant{MeshFormat::obj, false},
                      Variant{MeshFormat::mni_obj, false}, Variant{MeshFormat::ply, false},
                      Variant{MeshFormat::ply, true}, Variant{MeshFormat::stl, false},
                      Variant{MeshFormat::stl, true}, Variant{MeshFormat::vtk, false},
                      Variant{MeshFormat::vtk, true}, Variant{MeshFormat::gifti, true},
                      Variant{MeshFormat::freesurfer, true}, Variant{MeshFormat::byu, false}),
    [](const ::testing::TestParamInfo<Variant>& param_info) {
        return std::string(format_name(param_info.param.format)) +
               (param_info.param.binary ? "_binary" : "_ascii");
    });

}  // namespace
}  // namespace cald
