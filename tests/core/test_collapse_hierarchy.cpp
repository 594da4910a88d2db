#include <gtest/gtest.h>

#include <algorithm>

#include "cald/core/check.h"
#include "cald/core/collapse_hierarchy.h"
#include "cald/core/errors.h"
#include "cald/core/shapes.h"

namespace cald {
namespace {

/// The alive part of a splitter's state as a mesh of its own.
TriMesh alive_mesh(const TriMesh& full, const Faces& faces, const std::vector<char>& face_alive,
                   const std::vector<char>& vertex_alive) {
    std::vector<int> index(vertex_alive.size(), -1);
    TriMesh m;
    m.V.resize(std::count(vertex_alive.begin(), vertex_alive.end(), char{1}), 3);
    int next = 0;
    for (std::size_t v = 0; v < vertex_alive.size(); ++v) {
        if (!vertex_alive[v]) continue;
        index[v] = next;
        m.V.row(next++) = full.V.row(static_cast<Eigen::Index>(v));
    }
    m.F.resize(std::count(face_alive.begin(), face_alive.end(), char{1}), 3);
    Eigen::Index row = 0;
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
        if (!face_alive[static_cast<std::size_t>(f)]) continue;
        for (int k = 0; k < 3; ++k) {
            const int v = faces(f, k);
            EXPECT_GE(index[static_cast<std::size_t>(v)], 0)
                << "face " << f << " uses a removed vertex";
            m.F(row, k) = index[static_cast<std::size_t>(v)];
        }
        ++row;
    }
    return m;
}

void expect_genus_zero(const TriMesh& m, const std::string& where) {
    const MeshReport report = check_mesh(m);
    EXPECT_EQ(report.boundary_edges, 0u) << where;
    EXPECT_EQ(report.non_manifold_edges + report.non_manifold_vertices, 0u) << where;
    EXPECT_EQ(report.components, 1u) << where;
    EXPECT_EQ(report.euler_characteristic, 2) << where;
    EXPECT_TRUE(report.consistently_oriented) << where;
}

TEST(CollapseHierarchyTest, ReachesATetrahedron) {
    const GenusZeroMesh mesh(ellipsoid({3.0, 1.0, 0.5}, 3));
    const CollapseHierarchy h = build_collapse_hierarchy(mesh);
    EXPECT_EQ(std::count(h.vertex_alive.begin(), h.vertex_alive.end(), char{1}), 4);
    EXPECT_EQ(std::count(h.face_alive.begin(), h.face_alive.end(), char{1}), 4);
    EXPECT_EQ(static_cast<Eigen::Index>(h.collapses.size()), mesh.mesh().num_vertices() - 4);
}

/// The base mesh and every level after it, split by split, as closed genus-zero manifolds.
void expect_every_level_genus_zero(const GenusZeroMesh& mesh, const CollapseHierarchy& h) {
    VertexSplitter s(h);
    expect_genus_zero(alive_mesh(mesh.mesh(), s.faces(), s.face_alive(), s.vertex_alive()), "base");
    while (s.remaining() > 0) {
        const HalfEdgeCollapse& c = s.split();
        EXPECT_NE(c.removed, c.kept);
        expect_genus_zero(alive_mesh(mesh.mesh(), s.faces(), s.face_alive(), s.vertex_alive()),
                          "after putting back vertex " + std::to_string(c.removed));
    }
}

TEST(CollapseHierarchyTest, EveryLevelIsAClosedGenusZeroManifold) {
    const GenusZeroMesh mesh(cube(4));
    expect_every_level_genus_zero(mesh, build_collapse_hierarchy(mesh));
}

TEST(CollapseHierarchyTest, AFlatShapeReachesATetrahedronThroughForcedCollapses) {
    // Squashed to a sliver, most collapses would leave a face of almost no area, which the
    // geometric test refuses: the later passes collapse without it (the queue is refilled for
    // each pass), and every level is still a closed genus-zero manifold.
    TriMesh flat = cube(4);
    flat.V.col(2) *= 1e-8;
    const GenusZeroMesh mesh(std::move(flat));
    const CollapseHierarchy h = build_collapse_hierarchy(mesh);
    EXPECT_GT(h.forced_collapses, 0);
    EXPECT_EQ(static_cast<Eigen::Index>(h.collapses.size()), mesh.mesh().num_vertices() - 4);
    expect_every_level_genus_zero(mesh, h);
}

TEST(CollapseHierarchyTest, UndoingEverySplitGivesTheOriginalFaces) {
    const GenusZeroMesh mesh(icosphere(3));
    const CollapseHierarchy h = build_collapse_hierarchy(mesh);
    VertexSplitter s(h);
    while (s.remaining() > 0) s.split();
    EXPECT_EQ(s.faces(), mesh.mesh().F);
    EXPECT_TRUE(
        std::all_of(s.face_alive().begin(), s.face_alive().end(), [](char a) { return a; }));
    EXPECT_EQ(s.alive_vertices(), mesh.mesh().num_vertices());
}

TEST(CollapseHierarchyTest, UnsplitRestoresTheStateBeforeTheSplit) {
    const GenusZeroMesh mesh(ellipsoid({2.0, 1.0, 1.0}, 2));
    const CollapseHierarchy h = build_collapse_hierarchy(mesh);
    VertexSplitter s(h);
    for (int i = 0; i < 40; ++i) s.split();
    const Faces faces = s.faces();
    const auto face_alive = s.face_alive();
    const auto vertex_alive = s.vertex_alive();
    const auto remaining = s.remaining();
    s.split();
    s.unsplit();
    EXPECT_EQ(s.faces(), faces);
    EXPECT_EQ(s.face_alive(), face_alive);
    EXPECT_EQ(s.vertex_alive(), vertex_alive);
    EXPECT_EQ(s.remaining(), remaining);
    EXPECT_EQ(s.alive_vertices(), std::count(vertex_alive.begin(), vertex_alive.end(), char{1}));
}

TEST(CollapseHierarchyTest, StopsAtTheTarget) {
    const GenusZeroMesh mesh(icosphere(2));
    const CollapseHierarchy h = build_collapse_hierarchy(mesh, {.target_vertices = 50});
    EXPECT_EQ(std::count(h.vertex_alive.begin(), h.vertex_alive.end(), char{1}), 50);
}

TEST(CollapseHierarchyTest, TheTetrahedronIsItsOwnBase) {
    const GenusZeroMesh mesh(tetrahedron());
    const CollapseHierarchy h = build_collapse_hierarchy(mesh);
    EXPECT_TRUE(h.collapses.empty());
    EXPECT_EQ(h.faces, mesh.mesh().F);
}

TEST(CollapseHierarchyTest, RefusesATargetBelowFour) {
    const GenusZeroMesh mesh(icosphere(1));
    try {
        (void)build_collapse_hierarchy(mesh, {.target_vertices = 3});
        FAIL() << "expected InvalidArgumentError";
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("target_vertices"), std::string::npos);
    }
}

TEST(CollapseHierarchyTest, IsDeterministic) {
    const GenusZeroMesh mesh(ellipsoid({1.0, 2.0, 0.7}, 2));
    const CollapseHierarchy a = build_collapse_hierarchy(mesh);
    const CollapseHierarchy b = build_collapse_hierarchy(mesh);
    ASSERT_EQ(a.collapses.size(), b.collapses.size());
    for (std::size_t i = 0; i < a.collapses.size(); ++i) {
        EXPECT_EQ(a.collapses[i].removed, b.collapses[i].removed);
        EXPECT_EQ(a.collapses[i].kept, b.collapses[i].kept);
    }
}

TEST(CollapseHierarchyTest, ConsecutiveSplitsRarelyTouchEachOthersVertices) {
    // Undone in order, a split may be placed together with the splits before it while its ring
    // holds none of their vertices (progressive_map.cpp). The collapses come in epochs in which
    // none removes a neighbour of an earlier one, so runs of such splits are long: 53 splits on
    // average here, against 21 with the collapses in plain cost order (and under 3 on a
    // subdivided hippocampus).
    const GenusZeroMesh mesh(ellipsoid({1.0, 2.0, 0.7}, 4));
    const CollapseHierarchy h = build_collapse_hierarchy(mesh);
    VertexSplitter splitter(h);
    std::vector<char> in_run(static_cast<std::size_t>(mesh.mesh().num_vertices()), 0);
    std::vector<int> run;
    std::size_t runs = 1, splits = 0;
    while (splitter.remaining() > 0) {
        const HalfEdgeCollapse& c = splitter.split();
        ++splits;
        bool independent = true;
        const auto& F = splitter.faces();
        for (Eigen::Index f = 0; f < F.rows(); ++f) {
            if (!splitter.face_alive()[static_cast<std::size_t>(f)]) continue;
            const bool on_v = F(f, 0) == c.removed || F(f, 1) == c.removed || F(f, 2) == c.removed;
            for (int k = 0; k < 3 && on_v; ++k) {
                if (in_run[static_cast<std::size_t>(F(f, k))] != 0) independent = false;
            }
        }
        if (!independent) {
            for (const int v : run) in_run[static_cast<std::size_t>(v)] = 0;
            run.clear();
            ++runs;
        }
        run.push_back(c.removed);
        in_run[static_cast<std::size_t>(c.removed)] = 1;
    }
    EXPECT_GE(static_cast<double>(splits) / static_cast<double>(runs), 40.0)
        << splits << " splits in " << runs << " runs";
}

}  // namespace
}  // namespace cald
