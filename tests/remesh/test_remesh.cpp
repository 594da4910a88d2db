#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "cald/core/errors.h"
#include "cald/core/genus_zero_mesh.h"
#include "cald/core/geometry.h"
#include "cald/core/shapes.h"
#include "cald/param/cald.h"
#include "cald/remesh/remesh.h"

namespace cald {
namespace {

TEST(RemeshTest, EveryRemeshedVertexLiesOnTheOriginalSurface) {
    const GenusZeroMesh mesh(ellipsoid({1.6, 1.2, 1.0}, 3));
    const CaldResult map = cald_map(mesh);
    const Remeshed r = remesh_icosphere(mesh.mesh(), map.points, 4);
    ASSERT_EQ(r.mesh.num_vertices(), 2562);
    EXPECT_EQ(r.mesh.F, icosphere(4).F);
    const double diagonal = bounding_box_diagonal(mesh.mesh());
    const TriMesh& o = mesh.mesh();
    for (Eigen::Index v = 0; v < r.mesh.num_vertices(); ++v) {
        const SphereHit& h = r.hits[static_cast<std::size_t>(v)];
        const double d = point_triangle_distance(
            r.mesh.V.row(v).transpose(), o.V.row(o.F(h.face, 0)).transpose(),
            o.V.row(o.F(h.face, 1)).transpose(), o.V.row(o.F(h.face, 2)).transpose());
        EXPECT_LT(d, 1e-9 * diagonal) << v;
    }
    // The remeshed surface is a faithful copy: about the same area.
    EXPECT_NEAR(surface_area(r.mesh), surface_area(o), 0.02 * surface_area(o));
}

TEST(RemeshTest, RemeshingOntoItsOwnMapReproducesTheMesh) {
    const GenusZeroMesh mesh(ellipsoid({1.3, 1.1, 1.0}, 3));
    const CaldResult map = cald_map(mesh);
    TriMesh own;
    own.V = map.points;
    own.F = mesh.mesh().F;
    const Remeshed r = remesh(mesh.mesh(), map.points, own);
    EXPECT_LT((r.mesh.V - mesh.mesh().V).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(r.mesh.F, mesh.mesh().F);
}

TEST(RemeshTest, MorphStartsAtAAndEndsAtB) {
    const TriMesh a = icosphere(2);
    TriMesh b = ellipsoid({2.0, 1.0, 0.5}, 2);
    const std::vector<TriMesh> frames = morph(a, b, 5);
    ASSERT_EQ(frames.size(), 5u);
    EXPECT_EQ(frames.front().V, a.V);
    EXPECT_EQ(frames.back().V, b.V);
    EXPECT_LT((frames[2].V - 0.5 * (a.V + b.V)).cwiseAbs().maxCoeff(), 1e-15);
    for (const TriMesh& f : frames) EXPECT_EQ(f.F, a.F);
    EXPECT_THROW((void)morph(a, b, 1), InvalidArgumentError);
    EXPECT_THROW((void)morph(a, icosphere(1), 3), InvalidArgumentError);
}

TEST(RemeshTest, AlignedMorphRemovesARigidMotion) {
    const TriMesh a = ellipsoid({2.0, 1.0, 0.5}, 2);
    TriMesh b = a;
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    b.V = (a.V * r.transpose()).rowwise() + Eigen::RowVector3d(4, -2, 1);
    EXPECT_LT((rigid_align(b.V, a.V) - a.V).cwiseAbs().maxCoeff(), 1e-12);
    const std::vector<TriMesh> frames = morph(a, b, 3, true);
    EXPECT_LT((frames[1].V - a.V).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((frames[2].V - a.V).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RemeshTest, RefusesAMapOfAnotherMesh) {
    const TriMesh a = icosphere(2);
    try {
        (void)remesh_icosphere(a, icosphere(1).V, 3);
        FAIL();
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("162 vertices but its map 42"), std::string::npos)
            << e.what();
    }
    EXPECT_THROW((void)remesh_icosphere(a, a.V, 11), InvalidArgumentError);
}

}  // namespace
}  // namespace cald
