#include <gtest/gtest.h>

#include "cald/core/errors.h"
#include "cald/core/genus_zero_mesh.h"
#include "cald/core/geometry.h"
#include "cald/core/shapes.h"

namespace cald {
namespace {

TEST(GenusZeroMeshTest, ValidMeshIsKeptAsGiven) {
    const TriMesh m = icosphere(2);
    const GenusZeroMesh g(m);
    EXPECT_FALSE(g.reoriented());
    EXPECT_EQ(g.mesh().F, m.F);
    EXPECT_EQ(g.mesh().V, m.V);
    EXPECT_TRUE(g.report().can_map_to_sphere);
    EXPECT_EQ(g.one_rings().neighbors.rows(), static_cast<std::size_t>(m.num_vertices()));
}

TEST(GenusZeroMeshTest, InwardMeshIsReorientedAndInputFacesKept) {
    TriMesh m = cube(2);
    m.F.col(0).swap(m.F.col(1));
    const GenusZeroMesh g(m);
    EXPECT_TRUE(g.reoriented());
    EXPECT_GT(signed_volume(g.mesh()), 0.0);
    EXPECT_EQ(g.input_faces(), m.F);
}

TEST(GenusZeroMeshTest, TorusIsRefusedWithTheReportAttached) {
    try {
        const GenusZeroMesh g(torus(2.0, 1.0, 12, 8));
        FAIL() << "expected InvalidMeshError";
    } catch (const InvalidMeshError& e) {
        EXPECT_NE(std::string(e.what()).find("genus"), std::string::npos) << e.what();
        ASSERT_NE(e.report(), nullptr);
        EXPECT_EQ(e.report()->genus, 1);
    }
}

TEST(GenusZeroMeshTest, OpenMeshIsRefusedNamingAnEdge) {
    try {
        const GenusZeroMesh g(open_sphere(2));
        FAIL() << "expected InvalidMeshError";
    } catch (const InvalidMeshError& e) {
        EXPECT_NE(std::string(e.what()).find("boundary_edges"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("edge ("), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace cald
