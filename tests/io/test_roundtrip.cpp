// Every format written to a file by write_mesh reads back as the same surface through read_mesh.

#include <gtest/gtest.h>

#include <map>

#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "support/test_data.h"

namespace cald {
namespace {

struct Case {
    std::string name;  // file name, which picks the format
    bool binary;
    bool keeps_vertex_order;  // STL stores triangle soups: order is first appearance
    double tolerance;         // relative: float32 formats lose precision
};

class RoundTripTest : public ::testing::TestWithParam<Case> {};

// Same triangles at the same positions, allowing a renumbering of vertices.
void expect_same_surface(const TriMesh& a, const TriMesh& b, double tolerance) {
    ASSERT_EQ(a.num_faces(), b.num_faces());
    ASSERT_EQ(a.num_vertices(), b.num_vertices());
    for (Eigen::Index f = 0; f < a.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k) {
            const double d = (a.V.row(a.F(f, k)) - b.V.row(b.F(f, k))).norm();
            ASSERT_LE(d, tolerance * (1.0 + a.V.row(a.F(f, k)).norm())) << "face " << f;
        }
    }
}

TEST_P(RoundTripTest, WriteThenReadGivesTheSameMesh) {
    const Case& c = GetParam();
    const test::TempDir dir;
    for (const TriMesh& mesh : {icosphere(2), cube(2), tetrahedron(), ellipsoid({100, 20, 3}, 1)}) {
        WriteOptions options;
        options.binary = c.binary;
        write_mesh(dir / c.name, mesh, options);
        const LoadedMesh back = read_mesh(dir / c.name);
        if (c.keeps_vertex_order) {
            EXPECT_EQ(back.mesh.F, mesh.F) << c.name;
            if (c.tolerance == 0.0) {
                EXPECT_EQ(back.mesh.V, mesh.V) << c.name;
            }
        }
        expect_same_surface(mesh, back.mesh, c.tolerance);
        // Writing is deterministic: the same mesh gives the same bytes.
        EXPECT_EQ(write_mesh_to_memory(mesh, format_from_path(c.name), options),
                  write_mesh_to_memory(mesh, format_from_path(c.name), options));
    }
}

INSTANTIATE_TEST_SUITE_P(
    AllFormats, RoundTripTest,
    ::testing::Values(Case{"m.off", false, true, 0.0}, Case{"m.obj", false, true, 0.0},
                      Case{"m_ascii.ply", false, true, 0.0}, Case{"m_binary.ply", true, true, 0.0},
                      Case{"m_ascii.stl", false, false, 1e-6},
                      Case{"m_binary.stl", true, false, 1e-6},
                      Case{"m_ascii.vtk", false, true, 0.0}, Case{"m_binary.vtk", true, true, 0.0},
                      Case{"m.surf.gii", true, true, 1e-6}, Case{"lh.white", true, true, 1e-6},
                      Case{"m.byu", false, true, 0.0}),
    [](const ::testing::TestParamInfo<Case>& param_info) {
        std::string n = param_info.param.name;
        for (char& ch : n) {
            if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
        }
        return n;
    });

TEST(RoundTripTest, MniObjRoundTripsThroughMemory) {
    const TriMesh mesh = icosphere(2);
    const std::string bytes = write_mesh_to_memory(mesh, MeshFormat::mni_obj);
    // An MNI file named .obj is recognised by its content.
    const LoadedMesh back = read_mesh_from_memory(bytes, MeshFormat::obj, "m.obj");
    EXPECT_EQ(back.info.format, MeshFormat::mni_obj);
    EXPECT_EQ(back.mesh.F, mesh.F);
    expect_same_surface(mesh, back.mesh, 1e-6);
}

}  // namespace
}  // namespace cald
