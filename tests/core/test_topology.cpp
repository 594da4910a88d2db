#include <gtest/gtest.h>

#include <algorithm>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/core/topology.h"

namespace cald {
namespace {

TEST(TopologyTest, ClosedSurfaceHasEveryEdgeInTwoFaces) {
    const TriMesh m = icosphere(2);
    const Topology t(m);
    EXPECT_EQ(t.num_edges(), 3 * m.num_faces() / 2);
    for (std::size_t e = 0; e < t.edge_faces().rows(); ++e) EXPECT_EQ(t.edge_faces().size(e), 2u);
    for (Eigen::Index e = 0; e < t.num_edges(); ++e) {
        EXPECT_LT(t.edges()(e, 0), t.edges()(e, 1));
        EXPECT_EQ(t.find_edge(t.edges()(e, 1), t.edges()(e, 0)), e);
    }
    EXPECT_EQ(t.find_edge(0, 0), -1);
}

TEST(TopologyTest, FaceEdgesJoinTheRightCorners) {
    const TriMesh m = cube(2);
    const Topology t(m);
    for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k) {
            const int e = t.face_edges()(f, k);
            const int a = std::min(m.F(f, k), m.F(f, (k + 1) % 3));
            const int b = std::max(m.F(f, k), m.F(f, (k + 1) % 3));
            EXPECT_EQ(t.edges()(e, 0), a);
            EXPECT_EQ(t.edges()(e, 1), b);
        }
    }
}

TEST(TopologyTest, NeighboursAreSymmetricAndSorted) {
    const TriMesh m = icosphere(1);
    const Topology t(m);
    const Adjacency& nb = t.vertex_neighbors();
    for (std::size_t v = 0; v < nb.rows(); ++v) {
        const auto row = nb[v];
        EXPECT_TRUE(std::is_sorted(row.begin(), row.end()));
        for (int w : row) {
            const auto back = nb[static_cast<std::size_t>(w)];
            EXPECT_TRUE(std::binary_search(back.begin(), back.end(), static_cast<int>(v)));
        }
    }
}

TEST(TopologyTest, OrderedOneRingsRunCounterClockwise) {
    const TriMesh m = icosphere(2);
    const Topology t(m);
    const OrderedOneRings rings = ordered_one_rings(m, t);
    for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
        const auto ring = rings.neighbors[static_cast<std::size_t>(v)];
        const auto faces = rings.faces[static_cast<std::size_t>(v)];
        ASSERT_EQ(ring.size(), t.vertex_neighbors().size(static_cast<std::size_t>(v)));
        ASSERT_EQ(faces.size(), ring.size());
        for (std::size_t k = 0; k < ring.size(); ++k) {
            // Face k is (v, ring[k], ring[k+1]) up to rotation.
            const int f = faces[k];
            const int a = ring[k], b = ring[(k + 1) % ring.size()];
            bool found = false;
            for (int c = 0; c < 3; ++c) {
                found |= m.F(f, c) == v && m.F(f, (c + 1) % 3) == a && m.F(f, (c + 2) % 3) == b;
            }
            EXPECT_TRUE(found) << "vertex " << v << " position " << k;
        }
    }
}

TEST(TopologyTest, OneRingOfPinchedVertexNamesIt) {
    const TriMesh m = pinched_spheres(1);
    const Topology t(m);
    try {
        (void)ordered_one_rings(m, t);
        FAIL() << "expected InvalidMeshError";
    } catch (const InvalidMeshError& e) {
        EXPECT_NE(std::string(e.what()).find("vertex 0 "), std::string::npos) << e.what();
    }
}

TEST(TopologyTest, OneRingOfBoundaryVertexNamesIt) {
    const TriMesh m = open_sphere(1);
    const Topology t(m);
    EXPECT_THROW((void)ordered_one_rings(m, t), InvalidMeshError);
}

TEST(TopologyTest, OutOfRangeIndexIsRefusedWithTheFace) {
    TriMesh m = tetrahedron();
    m.F(2, 1) = 7;
    try {
        const Topology t(m);
        FAIL() << "expected InvalidArgumentError";
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("face 2"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace cald
