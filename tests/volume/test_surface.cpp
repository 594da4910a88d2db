// Surfaces from masks: the (6,26) voxel surface is a closed oriented manifold with the mask's
// topology, at the right physical place; surface nets and Taubin smoothing keep that.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "cald/core/check.h"
#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/volume/components.h"
#include "cald/volume/smooth.h"
#include "cald/volume/surface_nets.h"
#include "cald/volume/topology_repair.h"
#include "cald/volume/voxel_surface.h"
#include "volume/masks.h"

namespace cald {
namespace {

using test::empty_mask;
using test::fill_box;
using test::set;

/// The surface is closed, manifold and consistently oriented outward, with Euler characteristic
/// twice the mask's Euler number (one sphere per component and per cavity, a handle per tunnel).
void expect_surface_of(const BinaryMask& m, const VoxelSurface& s) {
    const MeshReport r = check_mesh(s.mesh);
    const MaskTopology t = mask_topology(m);
    EXPECT_EQ(r.boundary_edges, 0u);
    EXPECT_EQ(r.non_manifold_edges, 0u);
    EXPECT_EQ(r.non_manifold_vertices, 0u);
    EXPECT_EQ(r.degenerate_faces, 0u);
    EXPECT_EQ(r.duplicate_faces, 0u);
    EXPECT_TRUE(r.consistently_oriented);
    EXPECT_EQ(r.euler_characteristic, 2 * t.euler_number);
    EXPECT_EQ(r.components, static_cast<std::size_t>(t.components + t.cavities));
    EXPECT_GT(signed_volume(s.mesh), 0.0);
}

TEST(VoxelSurface, SingleVoxelIsACube) {
    BinaryMask m = empty_mask(3, 3, 3);
    set(m, 1, 1, 1);
    const VoxelSurface s = voxel_surface(m);
    EXPECT_EQ(s.mesh.V.rows(), 8);
    EXPECT_EQ(s.mesh.F.rows(), 12);
    EXPECT_NEAR(signed_volume(s.mesh), 1.0, 1e-12);
    EXPECT_TRUE(check_mesh(s.mesh).can_map_to_sphere);
}

TEST(VoxelSurface, BoxVolumeAndAreaAreExact) {
    BinaryMask m = empty_mask(8, 7, 6);
    fill_box(m, 1, 1, 1, 5, 4, 3);
    const VoxelSurface s = voxel_surface(m);
    EXPECT_NEAR(signed_volume(s.mesh), 5.0 * 4 * 3, 1e-9);
    EXPECT_NEAR(surface_area(s.mesh), 2.0 * (5 * 4 + 4 * 3 + 5 * 3), 1e-9);
    EXPECT_TRUE(check_mesh(s.mesh).can_map_to_sphere);
    EXPECT_EQ(s.split_corners, 0);
    EXPECT_EQ(s.split_edges, 0);
}

TEST(VoxelSurface, VoxelsTouchingAlongAnEdgeGiveTwoSeparateCubes) {
    BinaryMask m = empty_mask(4, 4, 3);
    set(m, 1, 1, 1);
    set(m, 2, 2, 1);
    const VoxelSurface s = voxel_surface(m);
    expect_surface_of(m, s);
    EXPECT_EQ(s.split_edges, 1);
    EXPECT_EQ(check_mesh(s.mesh).components, 2u);
}

TEST(VoxelSurface, VoxelsTouchingAtACornerGiveTwoSeparateCubes) {
    BinaryMask m = empty_mask(4, 4, 4);
    set(m, 1, 1, 1);
    set(m, 2, 2, 2);
    const VoxelSurface s = voxel_surface(m);
    expect_surface_of(m, s);
    EXPECT_EQ(s.split_corners, 1);
    EXPECT_EQ(check_mesh(s.mesh).coincident_vertices, 0u);
}

TEST(VoxelSurface, HorseshoeClosingAtAnEdgeStaysManifold) {
    // Two voxels diagonal across an edge, also joined above and below: the same pair of corner
    // copies on both ends of the edge, which needs the per-pair midpoints.
    BinaryMask m = empty_mask(4, 4, 5);
    set(m, 1, 1, 2);
    set(m, 2, 2, 2);
    fill_box(m, 1, 1, 1, 2, 1, 1);
    fill_box(m, 2, 1, 1, 2, 2, 1);
    fill_box(m, 1, 1, 3, 2, 1, 3);
    fill_box(m, 2, 1, 3, 2, 2, 3);
    const VoxelSurface s = voxel_surface(m);
    expect_surface_of(m, s);
}

TEST(VoxelSurface, BackgroundThroughACornerGivesATube) {
    // Six voxels around a corner with the two opposite octants empty: a 6-connected ring, and
    // the background passes through the corner point (26-adjacency), so the object has a
    // tunnel and the surface must be a torus, not a sphere pinched at the corner.
    BinaryMask m = empty_mask(4, 4, 4);
    fill_box(m, 1, 1, 1, 2, 2, 2);
    set(m, 1, 1, 1, false);
    set(m, 2, 2, 2, false);
    const VoxelSurface s = voxel_surface(m);
    expect_surface_of(m, s);
    EXPECT_EQ(s.tube_corners, 1);
    const MeshReport r = check_mesh(s.mesh);
    ASSERT_TRUE(r.genus.has_value());
    EXPECT_EQ(*r.genus, 1);
    EXPECT_EQ(mask_topology(m).handles, 1);
    EXPECT_EQ(r.unreferenced_vertices, 0u);
}

TEST(VoxelSurface, RandomMasksGiveManifoldsWithTheirTopology) {
    for (unsigned seed = 1; seed <= 12; ++seed) {
        const BinaryMask m = test::random_mask(9, seed % 3 == 0 ? 0.3 : 0.55, seed);
        SCOPED_TRACE("seed " + std::to_string(seed));
        expect_surface_of(m, voxel_surface(m));
    }
}

TEST(VoxelSurface, TorusHasGenusOne) {
    const BinaryMask m = test::torus_mask(24, 7.0, 3.0);
    const MeshReport r = check_mesh(voxel_surface(m).mesh);
    ASSERT_TRUE(r.genus.has_value());
    EXPECT_EQ(*r.genus, 1);
}

TEST(VoxelSurface, AnisotropicAffinePlacesVerticesAtPhysicalPositions) {
    BinaryMask m = empty_mask(4, 4, 4);
    set(m, 1, 2, 3);
    Eigen::Matrix4d a = Eigen::Matrix4d::Identity();
    const Eigen::Matrix3d rotation =
        Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    a.topLeftCorner<3, 3>() = rotation * Eigen::Vector3d(0.5, 1.0, 2.5).asDiagonal();
    a.topRightCorner<3, 1>() = Eigen::Vector3d(-10, 20, 5);
    m.grid.index_to_world = a;
    const VoxelSurface s = voxel_surface(m);
    ASSERT_EQ(s.mesh.V.rows(), 8);
    // Every corner of voxel (1, 2, 3) appears once, at A * (corner, 1).
    for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d idx(1 + (c & 1 ? 0.5 : -0.5), 2 + (c & 2 ? 0.5 : -0.5),
                                  3 + (c & 4 ? 0.5 : -0.5));
        const Eigen::Vector3d want = a.topLeftCorner<3, 3>() * idx + a.topRightCorner<3, 1>();
        double best = 1e9;
        for (Eigen::Index v = 0; v < 8; ++v)
            best = std::min(best, (s.mesh.V.row(v).transpose() - want).norm());
        EXPECT_LT(best, 1e-12) << "corner " << c;
    }
    EXPECT_NEAR(signed_volume(s.mesh), 0.5 * 1.0 * 2.5, 1e-12);
}

TEST(VoxelSurface, LeftHandedAffineStillFacesOutward) {
    BinaryMask m = empty_mask(6, 6, 6);
    fill_box(m, 1, 1, 1, 3, 4, 2);
    m.grid.index_to_world.diagonal() << -0.8, 1.0, 1.2, 1.0;  // radiological x
    const VoxelSurface s = voxel_surface(m);
    EXPECT_NEAR(signed_volume(s.mesh), 3 * 4 * 2 * 0.8 * 1.2, 1e-9);
    EXPECT_EQ(check_mesh(s.mesh).orientation, "outward");
}

TEST(VoxelSurface, RefusesEmptyAndSingularInput) {
    EXPECT_THROW((void)voxel_surface(empty_mask(3, 3, 3)), InvalidMeshError);
    BinaryMask m = empty_mask(3, 3, 3);
    set(m, 1, 1, 1);
    m.grid.index_to_world(2, 2) = 0.0;
    try {
        (void)voxel_surface(m);
        FAIL();
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
    }
}

TEST(SurfaceNets, StaysWithinHalfAVoxelAndKeepsTheTopology) {
    const BinaryMask m = test::ball_mask(21, 7.3);
    const VoxelSurface s = voxel_surface(m);
    const TriMesh nets = surface_nets(s, m.grid);
    const MeshReport r = check_mesh(nets);
    EXPECT_TRUE(r.can_map_to_sphere) << (r.problems.empty() ? "" : r.problems[0].message);
    // Every vertex within its cell; for a ball the net lies close to the sphere of radius r.
    const double c = 10.0;
    double worst = 0.0;
    for (Eigen::Index v = 0; v < nets.V.rows(); ++v) {
        const Eigen::Vector3d p = nets.V.row(v).transpose();
        EXPECT_LE((p - s.anchors.row(v).transpose()).cwiseAbs().maxCoeff(),
                  SurfaceNetsOptions{}.cell_extent + 1e-12);
        worst = std::max(worst, std::abs((p - Eigen::Vector3d(c, c, c)).norm() - 7.3));
    }
    EXPECT_LT(worst, 0.75);
    // Smoother than the voxel surface: much less area (the staircase is gone).
    EXPECT_LT(surface_area(nets), 0.8 * surface_area(s.mesh));
}

TEST(SurfaceNets, ThinPartsKeepTheirThickness) {
    // Gibson's full cell lets a one-voxel part collapse onto its centre; the default quarter
    // voxel keeps a single voxel a cube at least half a voxel wide.
    BinaryMask m = empty_mask(3, 3, 3);
    set(m, 1, 1, 1);
    const TriMesh nets = surface_nets(voxel_surface(m), m.grid);
    EXPECT_GT(signed_volume(nets), 0.5 * 0.5 * 0.5 - 1e-12);
    EXPECT_TRUE(check_mesh(nets).can_map_to_sphere);
    SurfaceNetsOptions o;
    o.cell_extent = 0.6;
    EXPECT_THROW((void)surface_nets(voxel_surface(m), m.grid, o), InvalidArgumentError);
}

TEST(SurfaceNets, TouchingPartsDoNotCollide) {
    for (unsigned seed = 1; seed <= 6; ++seed) {
        const BinaryMask m = test::random_mask(9, 0.5, seed);
        const VoxelSurface s = voxel_surface(m);
        const MeshReport r = check_mesh(surface_nets(s, m.grid));
        EXPECT_EQ(r.degenerate_faces, 0u) << "seed " << seed;
        EXPECT_EQ(r.coincident_vertices, 0u) << "seed " << seed;
        EXPECT_EQ(r.non_manifold_edges, 0u);
    }
}

TEST(TaubinSmooth, KeepsTheVolumeOfABall) {
    const BinaryMask m = test::ball_mask(25, 9.0);
    const VoxelSurface s = voxel_surface(m);
    const double before = signed_volume(s.mesh);
    TaubinOptions o;
    o.iterations = 20;
    const TriMesh smooth = taubin_smooth(s.mesh, o);
    EXPECT_NEAR(signed_volume(smooth) / before, 1.0, 0.03);
    EXPECT_LT(surface_area(smooth), surface_area(s.mesh));
    EXPECT_TRUE(check_mesh(smooth).can_map_to_sphere);
}

TEST(TaubinSmooth, RefusesOptionsOutOfRange) {
    const TriMesh mesh = voxel_surface(test::ball_mask(7, 2.0)).mesh;
    TaubinOptions o;
    o.mu = -0.4;  // weaker than lambda: shrinks
    EXPECT_THROW((void)taubin_smooth(mesh, o), InvalidArgumentError);
    o = {};
    o.iterations = -1;
    EXPECT_THROW((void)taubin_smooth(mesh, o), InvalidArgumentError);
}

TEST(VolumeToSurface, RepairedRandomMaskGivesAMappableSurface) {
    for (unsigned seed = 20; seed <= 25; ++seed) {
        const TopologyRepairResult r = repair_topology(test::random_mask(12, 0.5, seed));
        const VoxelSurface s = voxel_surface(r.mask);
        const MeshReport voxel = check_mesh(s.mesh);
        EXPECT_TRUE(voxel.can_map_to_sphere) << "seed " << seed;
        EXPECT_TRUE(check_mesh(surface_nets(s, r.mask.grid)).can_map_to_sphere) << "seed " << seed;
    }
}

}  // namespace
}  // namespace cald
