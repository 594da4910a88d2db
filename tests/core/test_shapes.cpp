#include <gtest/gtest.h>

#include <cmath>

#include "cald/core/check.h"
#include "cald/core/errors.h"
#include "cald/core/shapes.h"

namespace cald {
namespace {

TEST(ShapesTest, IcosphereHasTheIcosahedralVertexCountAndUnitRadius) {
    for (int s = 0; s <= 4; ++s) {
        const TriMesh m = icosphere(s);
        EXPECT_EQ(m.num_vertices(), 10 * (1 << (2 * s)) + 2);
        EXPECT_EQ(m.num_faces(), 20 * (1 << (2 * s)));
        EXPECT_NEAR((m.V.rowwise().norm().array() - 1.0).abs().maxCoeff(), 0.0, 1e-14);
    }
}

TEST(ShapesTest, EveryClosedShapeIsAValidGenusZeroSurfaceFacingOutward) {
    for (const TriMesh& m :
         {icosphere(0), icosphere(3), ellipsoid({3, 2, 1}, 2), cube(1), cube(4), tetrahedron()}) {
        const MeshReport r = check_mesh(m);
        EXPECT_TRUE(r.can_map_to_sphere) << describe_problems(r);
        EXPECT_EQ(r.orientation, "outward");
        EXPECT_EQ(r.genus, 0);
    }
}

TEST(ShapesTest, CubeSharesVerticesAlongItsEdges) {
    const TriMesh m = cube(3);
    EXPECT_EQ(m.num_vertices(), 6 * 9 + 2);
    EXPECT_EQ(m.num_faces(), 12 * 9);
}

TEST(ShapesTest, TorusHasGenusOne) {
    const MeshReport r = check_mesh(torus(2.0, 0.5, 24, 12));
    EXPECT_EQ(r.genus, 1);
    EXPECT_EQ(r.euler_characteristic, 0);
    EXPECT_EQ(r.orientation, "outward");
}

TEST(ShapesTest, PinchedAndOpenShapesHaveTheirOneDefect) {
    const MeshReport pinched = check_mesh(pinched_spheres(1));
    EXPECT_EQ(pinched.non_manifold_vertices, 1u);
    EXPECT_EQ(pinched.components, 1u);
    EXPECT_EQ(pinched.boundary_edges, 0u);
    const MeshReport open = check_mesh(open_sphere(1));
    EXPECT_EQ(open.boundary_edges, 3u);
    EXPECT_EQ(open.boundary_loops, 1u);
}

TEST(ShapesTest, OutOfRangeParametersAreRefused) {
    EXPECT_THROW((void)icosphere(-1), InvalidArgumentError);
    EXPECT_THROW((void)icosphere(11), InvalidArgumentError);
    EXPECT_THROW((void)cube(0), InvalidArgumentError);
    EXPECT_THROW((void)torus(1.0, 2.0, 8, 8), InvalidArgumentError);
    EXPECT_THROW((void)torus(2.0, 1.0, 2, 8), InvalidArgumentError);
    EXPECT_THROW((void)ellipsoid({1, 0, 1}, 1), InvalidArgumentError);
}

}  // namespace
}  // namespace cald
