// Bad bytes in every format: each reader either reads a mesh whose indices are valid (and whose
// vertex attributes have a row per vertex) or throws IoError naming itself. Nothing else may
// escape, and nothing may crash (the sanitizer build runs these too). The formats that carry
// vertex attributes are swept with and without them. The libFuzzer targets in tests/fuzz go
// further; this is the quick sweep.

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"

namespace cald {
namespace {

struct Variant {
    MeshFormat format;
    bool binary;
    bool attributes = false;  // written with vertex attributes of several shapes
};

/// A colour, a scalar, a normal and a wide array: every way PLY and VTK write attributes.
std::vector<VertexAttribute> sample_attributes(const TriMesh& mesh) {
    const Eigen::Index n = mesh.num_vertices();
    Eigen::MatrixXd color(n, 3);
    Eigen::MatrixXd feature(n, 5);
    for (Eigen::Index v = 0; v < n; ++v) {
        color.row(v) << static_cast<double>(v % 256), 128, 255;
        for (int c = 0; c < 5; ++c) feature(v, c) = static_cast<double>(v * 5 + c);
    }
    return {{"color", color},
            {"thickness", mesh.V.rowwise().norm() / 3.0},
            {"normal", mesh.V.cast<float>().cast<double>()},
            {"feature", feature}};
}

class MalformedTest : public ::testing::TestWithParam<Variant> {
  protected:
    std::string valid() const {
        WriteOptions options;
        options.binary = GetParam().binary;
        const TriMesh mesh = icosphere(1);
        const std::vector<VertexAttribute> attributes =
            GetParam().attributes ? sample_attributes(mesh) : std::vector<VertexAttribute>{};
        return write_mesh_to_memory(mesh, attributes, GetParam().format, options);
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
            for (const VertexAttribute& a : m.attributes) {
                EXPECT_EQ(a.values.rows(), m.mesh.num_vertices()) << a.name;
                EXPECT_GE(a.values.cols(), 1) << a.name;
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
    if (GetParam().attributes) {
        EXPECT_EQ(read_mesh_from_memory(bytes, GetParam().format, "bad").attributes.size(), 4u);
    }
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
                      Variant{MeshFormat::freesurfer, true}, Variant{MeshFormat::byu, false},
                      Variant{MeshFormat::ply, false, true}, Variant{MeshFormat::ply, true, true},
                      Variant{MeshFormat::vtk, false, true}, Variant{MeshFormat::vtk, true, true}),
    [](const ::testing::TestParamInfo<Variant>& param_info) {
        return std::string(format_name(param_info.param.format)) +
               (param_info.param.binary ? "_binary" : "_ascii") +
               (param_info.param.attributes ? "_attributes" : "");
    });

}  // namespace
}  // namespace cald
