// Voxel topology repair: components, cavities and handles, with the report of each change.

#include <gtest/gtest.h>

#include "cald/core/errors.h"
#include "cald/volume/topology_repair.h"
#include "volume/masks.h"

namespace cald {
namespace {

using test::empty_mask;
using test::fill_box;
using test::get;
using test::set;

/// A 20x12x12 block with a cavity (2x2x2 hollow), a handle (a bar joined to the block at two
/// ends) and a stray voxel cluster away from it.
BinaryMask broken_mask() {
    BinaryMask m = empty_mask(30, 20, 20);
    fill_box(m, 2, 2, 2, 21, 13, 13);        // the block
    fill_box(m, 10, 6, 6, 11, 7, 7, false);  // a cavity of 8 voxels
    // A handle: a bar from the top face up, across and back down (one loop with the block).
    fill_box(m, 5, 7, 14, 5, 7, 17);
    fill_box(m, 5, 7, 17, 15, 7, 17);
    fill_box(m, 15, 7, 14, 15, 7, 17);
    fill_box(m, 26, 16, 16, 27, 17, 17);  // a stray component of 8 voxels
    return m;
}

TEST(RepairTopology, BrokenMaskBecomesABallWithTheExpectedReport) {
    const BinaryMask m = broken_mask();
    const MaskTopology before = mask_topology(m);
    ASSERT_EQ(before.components, 2);
    ASSERT_EQ(before.cavities, 1);
    ASSERT_EQ(before.handles, 1);

    const TopologyRepairResult r = repair_topology(m);
    const TopologyRepairReport& rep = r.report;
    EXPECT_EQ(rep.before.components, 2);
    EXPECT_EQ(rep.components_dropped, 1);
    EXPECT_EQ(rep.component_voxels_removed, 8);
    EXPECT_EQ(rep.cavities_filled, 1);
    EXPECT_EQ(rep.cavity_voxels_added, 8);
    EXPECT_EQ(rep.handles_found, 1);
    // Cutting the one-voxel-thick bar takes one voxel; filling the loop takes a whole sheet.
    EXPECT_EQ(rep.handle_method, "cut");
    EXPECT_EQ(rep.handle_voxels_removed, 1);
    EXPECT_GT(rep.fill_would_change, rep.cut_would_change);
    EXPECT_EQ(rep.after.components, 1);
    EXPECT_EQ(rep.after.cavities, 0);
    EXPECT_EQ(rep.after.handles, 0);
    EXPECT_EQ(rep.after.euler_number, 1);
    EXPECT_EQ(rep.voxels_removed, 8 + 1);
    EXPECT_EQ(rep.voxels_added, 8);
    EXPECT_EQ(mask_topology(r.mask).euler_number, 1);
    // The block and the cavity are inside, the stray cluster is gone.
    EXPECT_TRUE(get(r.mask, 10, 6, 6));
    EXPECT_FALSE(get(r.mask, 26, 16, 16));
}

TEST(RepairTopology, ThickRingWithThinMembraneIsFilled) {
    // A thick ring whose hole is nearly closed by a membrane with a one-voxel pinhole: filling
    // the pinhole (1 voxel) is cheaper than cutting the ring (a 5x5 cross-section).
    BinaryMask m = empty_mask(24, 24, 9);
    fill_box(m, 2, 2, 2, 21, 21, 6);
    fill_box(m, 7, 7, 2, 16, 16, 6, false);  // the hole
    fill_box(m, 7, 7, 4, 16, 16, 4);         // a membrane across it
    set(m, 11, 11, 4, false);                // with a pinhole
    ASSERT_EQ(mask_topology(m).handles, 1);
    const TopologyRepairResult r = repair_topology(m);
    EXPECT_EQ(r.report.handle_method, "fill");
    EXPECT_EQ(r.report.tunnel_voxels_added, 1);
    EXPECT_TRUE(get(r.mask, 11, 11, 4));
    EXPECT_EQ(r.report.after.handles, 0);
}

TEST(RepairTopology, ForcedMethodsBothGiveABall) {
    const BinaryMask torus = test::torus_mask(26, 8.0, 3.2);
    for (const HandleRepair method : {HandleRepair::cut, HandleRepair::fill}) {
        TopologyRepairOptions o;
        o.handles = method;
        const TopologyRepairResult r = repair_topology(torus, o);
        EXPECT_EQ(r.report.handle_method, method == HandleRepair::cut ? "cut" : "fill");
        const MaskTopology t = mask_topology(r.mask);
        EXPECT_EQ(t.components, 1);
        EXPECT_EQ(t.cavities, 0);
        EXPECT_EQ(t.handles, 0);
        if (method == HandleRepair::cut) {
            EXPECT_EQ(r.report.voxels_added, 0);
            EXPECT_GT(r.report.voxels_removed, 0);
        } else {
            EXPECT_EQ(r.report.voxels_removed, 0);
            EXPECT_GT(r.report.voxels_added, 0);
        }
    }
}

TEST(RepairTopology, ManyHandlesAndRandomMasksEndAsBalls) {
    for (unsigned seed = 1; seed <= 6; ++seed) {
        BinaryMask m = test::random_mask(14, 0.55, seed);
        const TopologyRepairResult r = repair_topology(m);
        const MaskTopology t = mask_topology(r.mask);
        EXPECT_EQ(t.components, 1) << "seed " << seed;
        EXPECT_EQ(t.cavities, 0) << "seed " << seed;
        EXPECT_EQ(t.handles, 0) << "seed " << seed;
        EXPECT_EQ(r.report.after.euler_number, 1);
    }
}

TEST(RepairTopology, ObjectTouchingTheImageBorderIsRepaired) {
    // The ring lies on the image's bottom face: the outside counts as background.
    BinaryMask m = empty_mask(12, 12, 3);
    fill_box(m, 0, 0, 0, 11, 11, 0);
    fill_box(m, 4, 4, 0, 7, 7, 0, false);
    ASSERT_EQ(mask_topology(m).handles, 1);
    const TopologyRepairResult r = repair_topology(m);
    EXPECT_EQ(mask_topology(r.mask).handles, 0);
    EXPECT_EQ(mask_topology(r.mask).components, 1);
}

TEST(RepairTopology, StepsCanBeSwitchedOff) {
    const BinaryMask m = broken_mask();
    TopologyRepairOptions o;
    o.keep_largest_component = false;
    o.fill_cavities = false;
    o.handles = HandleRepair::none;
    const TopologyRepairResult r = repair_topology(m, o);
    EXPECT_EQ(r.mask.inside, m.inside);
    EXPECT_EQ(r.report.handle_method, "left");
    EXPECT_EQ(r.report.after.handles, 1);
}

TEST(RepairTopology, BallIsLeftAlone) {
    const BinaryMask m = test::ball_mask(15, 5.5);
    const TopologyRepairResult r = repair_topology(m);
    EXPECT_EQ(r.mask.inside, m.inside);
    EXPECT_EQ(r.report.handle_method, "none needed");
    EXPECT_EQ(r.report.voxels_added + r.report.voxels_removed, 0);
}

TEST(RepairTopology, EmptyMaskIsRefused) {
    try {
        (void)repair_topology(empty_mask(4, 4, 4));
        FAIL();
    } catch (const InvalidMeshError& e) {
        EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace cald
