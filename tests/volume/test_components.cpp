// Digital topology of masks: components, cavities, Euler number, simple points.

#include <gtest/gtest.h>

#include "cald/core/errors.h"
#include "cald/volume/components.h"
#include "cald/volume/distance_transform.h"
#include "cald/volume/simple_point.h"
#include "volume/masks.h"

namespace cald {
namespace {

using test::empty_mask;
using test::fill_box;
using test::set;

TEST(MaskTopology, SolidBoxIsABall) {
    BinaryMask m = empty_mask(6, 6, 6);
    fill_box(m, 1, 1, 1, 4, 3, 2);
    const MaskTopology t = mask_topology(m);
    EXPECT_EQ(t.voxels, 4 * 3 * 2);
    EXPECT_EQ(t.components, 1);
    EXPECT_EQ(t.cavities, 0);
    EXPECT_EQ(t.handles, 0);
    EXPECT_EQ(t.euler_number, 1);
}

TEST(MaskTopology, HollowBoxHasOneCavity) {
    BinaryMask m = empty_mask(7, 7, 7);
    fill_box(m, 1, 1, 1, 5, 5, 5);
    set(m, 3, 3, 3, false);
    const MaskTopology t = mask_topology(m);
    EXPECT_EQ(t.cavities, 1);
    EXPECT_EQ(t.handles, 0);
    EXPECT_EQ(t.euler_number, 2);
}

TEST(MaskTopology, RingHasOneHandle) {
    BinaryMask m = empty_mask(7, 7, 3);
    fill_box(m, 1, 1, 1, 5, 5, 1);
    fill_box(m, 2, 2, 1, 4, 4, 1, false);
    const MaskTopology t = mask_topology(m);
    EXPECT_EQ(t.components, 1);
    EXPECT_EQ(t.handles, 1);
    EXPECT_EQ(t.euler_number, 0);
}

TEST(MaskTopology, VoxelsTouchingAlongAnEdgeAreTwoComponents) {
    BinaryMask m = empty_mask(4, 4, 3);
    set(m, 1, 1, 1);
    set(m, 2, 2, 1);
    const MaskTopology t = mask_topology(m);
    EXPECT_EQ(t.components, 2);
    EXPECT_EQ(t.euler_number, 2);
    EXPECT_EQ(t.handles, 0);
}

TEST(MaskTopology, DiagonalRingIsNotAHandleInSixConnectivity) {
    // Four voxels around a square, touching only along edges: four components, and the
    // background passes between them (26-connected), so no cavity and no handle.
    BinaryMask m = empty_mask(5, 5, 3);
    set(m, 2, 1, 1);
    set(m, 3, 2, 1);
    set(m, 2, 3, 1);
    set(m, 1, 2, 1);
    const MaskTopology t = mask_topology(m);
    EXPECT_EQ(t.components, 4);
    EXPECT_EQ(t.cavities, 0);
    EXPECT_EQ(t.handles, 0);
}

TEST(MaskTopology, TorusHasOneHandle) {
    const MaskTopology t = mask_topology(test::torus_mask(24, 7.0, 3.0));
    EXPECT_EQ(t.components, 1);
    EXPECT_EQ(t.cavities, 0);
    EXPECT_EQ(t.handles, 1);
}

TEST(ConnectedComponents, NumbersLargestFirstAndMarksTheBorder) {
    BinaryMask m = empty_mask(8, 4, 4);
    set(m, 0, 0, 0);                // touches the border
    fill_box(m, 3, 1, 1, 5, 2, 2);  // 12 voxels inside
    const VoxelComponents c = connected_components(m.grid, m.inside, 1, Connectivity::face6);
    ASSERT_EQ(c.sizes.size(), 2u);
    EXPECT_EQ(c.sizes[0], 12);
    EXPECT_EQ(c.sizes[1], 1);
    EXPECT_FALSE(c.touches_border[0]);
    EXPECT_TRUE(c.touches_border[1]);
    EXPECT_EQ(c.component[m.grid.index(0, 0, 0)], 1);
    EXPECT_EQ(c.component[m.grid.index(1, 1, 1)], -1);
}

TEST(ConnectedComponents, RefusesAMaskOfTheWrongSize) {
    BinaryMask m = empty_mask(3, 3, 3);
    m.inside.pop_back();
    EXPECT_THROW((void)connected_components(m.grid, m.inside, 1, Connectivity::face6),
                 InvalidArgumentError);
    EXPECT_THROW((void)mask_topology(m), InvalidArgumentError);
}

Neighbourhood bit(int di, int dj, int dk) { return 1u << ((di + 1) + 3 * (dj + 1) + 9 * (dk + 1)); }

TEST(SimplePoint, IsolatedVoxelAndInteriorVoxelAreNotSimple) {
    EXPECT_FALSE(is_simple_6_26(0));  // adding it would make a new component
    Neighbourhood full = 0;
    for (int n = 0; n < 27; ++n)
        if (n != 13) full |= 1u << n;
    EXPECT_FALSE(is_simple_6_26(full));  // removing it would make a cavity
}

TEST(SimplePoint, VoxelOnAFlatFaceIsSimple) {
    Neighbourhood below = 0;
    for (int di = -1; di <= 1; ++di)
        for (int dj = -1; dj <= 1; ++dj) below |= bit(di, dj, -1);
    EXPECT_TRUE(is_simple_6_26(below));
}

TEST(SimplePoint, VoxelJoiningTwoPartsIsNotSimple) {
    EXPECT_FALSE(is_simple_6_26(bit(-1, 0, 0) | bit(1, 0, 0)));
    EXPECT_EQ(t6_object(bit(-1, 0, 0) | bit(1, 0, 0)), 2);
}

TEST(SimplePoint, OnlyFaceNeighboursConnectTheObject) {
    // An edge neighbour alone is not 6-adjacent to the centre: adding would isolate it.
    EXPECT_EQ(t6_object(bit(1, 1, 0)), 0);
    EXPECT_FALSE(is_simple_6_26(bit(1, 1, 0)));
    // With the face neighbour between, one component.
    EXPECT_EQ(t6_object(bit(1, 1, 0) | bit(1, 0, 0)), 1);
    EXPECT_TRUE(is_simple_6_26(bit(1, 1, 0) | bit(1, 0, 0)));
}

TEST(DistanceTransform, MatchesBruteForceWithAnisotropicSpacing) {
    BinaryMask m = test::random_mask(9, 0.05, 3);
    const std::array<double, 3> spacing{0.5, 1.0, 2.5};
    const auto d = squared_distance_transform(m.grid, m.inside, spacing);
    for (int k = 0; k < 9; ++k)
        for (int j = 0; j < 9; ++j)
            for (int i = 0; i < 9; ++i) {
                double best = std::numeric_limits<double>::infinity();
                for (int c = 0; c < 9; ++c)
                    for (int b = 0; b < 9; ++b)
                        for (int a = 0; a < 9; ++a)
                            if (test::get(m, a, b, c)) {
                                const double x = (a - i) * spacing[0], y = (b - j) * spacing[1],
                                             z = (c - k) * spacing[2];
                                best = std::min(best, x * x + y * y + z * z);
                            }
                ASSERT_NEAR(d[m.grid.index(i, j, k)], best, 1e-4 * (1 + best))
                    << "voxel " << i << " " << j << " " << k;
            }
}

TEST(DistanceTransform, RefusesANonPositiveSpacing) {
    BinaryMask m = empty_mask(3, 3, 3);
    try {
        (void)squared_distance_transform(m.grid, m.inside, {1.0, 0.0, 1.0});
        FAIL();
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("axis 1"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace cald
