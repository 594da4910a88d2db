#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <numeric>
#include <tuple>
#include <vector>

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

// Every array against one built by sorting, on a mesh with what check_mesh must see through: faces
// in shuffled order, a face with a repeated index, a duplicate face and an edge of three faces.
TEST(TopologyTest, MatchesSortedReferenceOnIrregularMesh) {
    TriMesh m = icosphere(1);
    std::vector<Eigen::Index> order(static_cast<std::size_t>(m.num_faces()));
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    std::reverse(order.begin(), order.begin() + 30);
    std::rotate(order.begin(), order.begin() + 17, order.end());
    Faces F(m.num_faces() + 3, 3);
    for (std::size_t i = 0; i < order.size(); ++i) {
        F.row(static_cast<Eigen::Index>(i)) = m.F.row(order[i]);
    }
    const Eigen::Index n = m.num_faces();
    F.row(n) << 4, 4, 9;                       // repeated index
    F.row(n + 1) = m.F.row(3);                 // duplicate
    F.row(n + 2) << m.F(5, 0), m.F(5, 1), 11;  // a third face on an edge
    m.F = F;
    const Topology t(m);

    std::vector<std::tuple<int, int, int, int>> half;  // (a, b, face, corner)
    for (int f = 0; f < m.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k) {
            const int u = m.F(f, k), w = m.F(f, (k + 1) % 3);
            half.emplace_back(std::min(u, w), std::max(u, w), f, k);
        }
    }
    std::sort(half.begin(), half.end());
    std::vector<std::array<int, 2>> edges;
    std::vector<std::vector<int>> edge_faces;
    for (const auto& [a, b, f, k] : half) {
        if (edges.empty() || edges.back() != std::array<int, 2>{a, b}) {
            edges.push_back({a, b});
            edge_faces.emplace_back();
        }
        edge_faces.back().push_back(f);
        EXPECT_EQ(t.face_edges()(f, k), static_cast<int>(edges.size()) - 1);
    }
    ASSERT_EQ(t.num_edges(), static_cast<Eigen::Index>(edges.size()));
    const auto row = [](const Adjacency& adj, std::size_t i) {
        return std::vector<int>(adj[i].begin(), adj[i].end());
    };
    for (std::size_t e = 0; e < edges.size(); ++e) {
        EXPECT_EQ(t.edges()(static_cast<Eigen::Index>(e), 0), edges[e][0]);
        EXPECT_EQ(t.edges()(static_cast<Eigen::Index>(e), 1), edges[e][1]);
        EXPECT_EQ(row(t.edge_faces(), e), edge_faces[e]);
    }
    for (int v = 0; v < m.num_vertices(); ++v) {
        std::vector<int> faces, neighbours;
        for (int f = 0; f < m.num_faces(); ++f) {
            if ((m.F.row(f).array() == v).any()) faces.push_back(f);
        }
        for (const auto& [a, b] : edges) {
            if (a != b && a == v) neighbours.push_back(b);
            if (a != b && b == v) neighbours.push_back(a);
        }
        std::sort(neighbours.begin(), neighbours.end());
        EXPECT_EQ(row(t.vertex_faces(), static_cast<std::size_t>(v)), faces) << "vertex " << v;
        EXPECT_EQ(row(t.vertex_neighbors(), static_cast<std::size_t>(v)), neighbours)
            << "vertex " << v;
    }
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
