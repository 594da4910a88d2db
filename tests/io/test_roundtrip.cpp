// Every format written to a file by write_mesh reads back as the same surface through read_mesh,
// with the same vertex attributes where the format carries them.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "cald/core/errors.h"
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

/// Attributes of the shapes read_mesh gives back: a colour, a scalar, a normal, a wide array.
std::vector<VertexAttribute> sample_attributes(const TriMesh& mesh) {
    const Eigen::Index n = mesh.num_vertices();
    Eigen::MatrixXd color(n, 4);
    Eigen::MatrixXd feature(n, 6);
    for (Eigen::Index v = 0; v < n; ++v) {
        color.row(v) << static_cast<double>((v * 41) % 256), 0, 255, 128;
        for (int c = 0; c < 6; ++c) feature(v, c) = std::sin(static_cast<double>(v * 6 + c));
    }
    return {{"color", color},
            {"thickness", mesh.V.rowwise().norm() / 7.0},
            {"normal", mesh.V.rowwise().normalized()},
            {"feature", feature}};
}

TEST_P(RoundTripTest, AttributesComeBackExactlyWhereTheFormatCarriesThem) {
    const Case& c = GetParam();
    const test::TempDir dir;
    const MeshFormat format = format_from_path(c.name);
    for (const TriMesh& mesh : {icosphere(2), tetrahedron()}) {
        const std::vector<VertexAttribute> attributes = sample_attributes(mesh);
        WriteOptions options;
        options.binary = c.binary;
        write_mesh(dir / c.name, mesh, attributes, options);
        const LoadedMesh back = read_mesh(dir / c.name);
        expect_same_surface(mesh, back.mesh, c.tolerance);
        if (!format_carries_attributes(format)) {
            // Dropped, as documented; the surface is written all the same.
            EXPECT_TRUE(back.attributes.empty()) << c.name;
            EXPECT_EQ(write_mesh_to_memory(mesh, attributes, format, options),
                      write_mesh_to_memory(mesh, format, options));
            continue;
        }
        ASSERT_EQ(back.attributes.size(), attributes.size()) << c.name;
        for (std::size_t a = 0; a < attributes.size(); ++a) {
            EXPECT_EQ(back.attributes[a].name, attributes[a].name) << c.name;
            EXPECT_EQ(back.attributes[a].values, attributes[a].values)
                << c.name << " " << attributes[a].name;
        }
    }
}

TEST(RoundTripTest, OnlyPlyAndVtkCarryAttributes) {
    for (const MeshFormat format :
         {MeshFormat::off, MeshFormat::obj, MeshFormat::mni_obj, MeshFormat::ply, MeshFormat::stl,
          MeshFormat::vtk, MeshFormat::gifti, MeshFormat::freesurfer, MeshFormat::byu}) {
        EXPECT_EQ(format_carries_attributes(format),
                  format == MeshFormat::ply || format == MeshFormat::vtk)
            << format_name(format);
    }
}

TEST(RoundTripTest, MisshapenAttributesAreRefusedInEveryFormat) {
    const TriMesh mesh = tetrahedron();
    struct Bad {
        VertexAttribute attribute;
        std::string expected;
    };
    const Bad cases[] = {
        {{"thickness", Eigen::MatrixXd::Zero(3, 1)},
         "write_mesh: attribute 1 'thickness' has 3 rows, but the mesh has 4 vertices"},
        {{"", Eigen::MatrixXd::Zero(4, 1)}, "write_mesh: attribute 1 has no name"},
        {{"empty", Eigen::MatrixXd::Zero(4, 0)}, "write_mesh: attribute 1 'empty' has no columns"},
    };
    for (const Bad& bad : cases) {
        const std::vector<VertexAttribute> attributes = {{"ok", Eigen::MatrixXd::Ones(4, 2)},
                                                         bad.attribute};
        for (const MeshFormat format : {MeshFormat::off, MeshFormat::ply, MeshFormat::vtk}) {
            try {
                (void)write_mesh_to_memory(mesh, attributes, format);
                ADD_FAILURE() << "written: " << bad.expected;
            } catch (const InvalidArgumentError& e) {
                EXPECT_EQ(std::string(e.what()), bad.expected);
            }
        }
        const test::TempDir dir;
        EXPECT_THROW(write_mesh(dir / "m.ply", mesh, attributes), InvalidArgumentError);
        EXPECT_FALSE(std::filesystem::exists(dir / "m.ply"));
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
