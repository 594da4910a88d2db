#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "cald/core/check.h"
#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "support/test_data.h"

namespace cald {
namespace {

const MeshProblem* find_problem(const MeshReport& r, const std::string& check) {
    const auto it = std::find_if(r.problems.begin(), r.problems.end(),
                                 [&](const MeshProblem& p) { return p.check == check; });
    return it == r.problems.end() ? nullptr : &*it;
}

bool names(const MeshProblem& p, const std::vector<int>& element) {
    return std::find(p.first.begin(), p.first.end(), element) != p.first.end();
}

TEST(CheckTest, IcosphereCountsAndVerdict) {
    const MeshReport r = check_mesh(icosphere(2));
    EXPECT_EQ(r.vertices, 162u);
    EXPECT_EQ(r.edges, 480u);
    EXPECT_EQ(r.faces, 320u);
    EXPECT_EQ(r.components, 1u);
    EXPECT_EQ(r.euler_characteristic, 2);
    EXPECT_EQ(r.genus, 0);
    EXPECT_EQ(r.orientation, "outward");
    EXPECT_GT(r.signed_volume, 0.0);
    EXPECT_TRUE(r.consistently_oriented);
    EXPECT_TRUE(r.can_map_to_sphere);
    EXPECT_TRUE(r.problems.empty());
}

TEST(CheckTest, InwardFacingMeshIsValidAndSaysSo) {
    TriMesh m = icosphere(1);
    m.F.col(1).swap(m.F.col(2));
    const MeshReport r = check_mesh(m);
    EXPECT_TRUE(r.can_map_to_sphere);
    EXPECT_EQ(r.orientation, "inward");
    EXPECT_LT(r.signed_volume, 0.0);
    EXPECT_FALSE(r.notes.empty());
}

TEST(CheckTest, WithTopologyGivesTheSameReportAndTheMeshTopology) {
    TriMesh m = open_sphere(2);
    m.F.row(4) = m.F.row(7);  // a duplicate face too
    const MeshReport r = check_mesh(m);
    const CheckedMesh c = check_mesh_with_topology(m);
    EXPECT_EQ(c.report.can_map_to_sphere, r.can_map_to_sphere);
    EXPECT_EQ(c.report.edges, r.edges);
    EXPECT_EQ(c.report.boundary_edges, r.boundary_edges);
    EXPECT_EQ(c.report.duplicate_faces, r.duplicate_faces);
    EXPECT_EQ(describe_problems(c.report), describe_problems(r));
    const Topology t(m);
    EXPECT_EQ(c.topology.edges(), t.edges());
    EXPECT_EQ(c.topology.face_edges(), t.face_edges());
    EXPECT_EQ(c.topology.vertex_faces().items, t.vertex_faces().items);
    EXPECT_EQ(c.topology.vertex_neighbors().offsets, t.vertex_neighbors().offsets);
}

TEST(CheckTest, OpenSurfaceNamesABoundaryEdgeOfTheHole) {
    const TriMesh full = icosphere(1);
    const MeshReport r = check_mesh(open_sphere(1));
    EXPECT_FALSE(r.can_map_to_sphere);
    EXPECT_EQ(r.boundary_edges, 3u);
    EXPECT_EQ(r.boundary_loops, 1u);
    const MeshProblem* p = find_problem(r, "boundary_edges");
    ASSERT_NE(p, nullptr);
    const int a = std::min(full.F(0, 0), full.F(0, 1)), b = std::max(full.F(0, 0), full.F(0, 1));
    EXPECT_TRUE(names(*p, {a, b}));
    EXPECT_NE(p->message.find("edge (" + std::to_string(a) + ", " + std::to_string(b) + ")"),
              std::string::npos)
        << p->message;
}

TEST(CheckTest, TorusFailsForItsGenus) {
    const MeshReport r = check_mesh(torus(3.0, 1.0, 16, 8));
    const MeshProblem* p = find_problem(r, "genus");
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(p->count, 1u);
    EXPECT_NE(p->message.find("genus 1"), std::string::npos);
    EXPECT_EQ(r.problems.size(), 1u);
}

TEST(CheckTest, PinchedVertexIsNamed) {
    const MeshReport r = check_mesh(pinched_spheres(1));
    const MeshProblem* p = find_problem(r, "non_manifold_vertices");
    ASSERT_NE(p, nullptr);
    EXPECT_TRUE(names(*p, {0}));
    EXPECT_NE(p->message.find("vertex 0"), std::string::npos);
    EXPECT_FALSE(r.genus.has_value());
}

TEST(CheckTest, EdgeSharedByThreeFacesIsNonManifold) {
    TriMesh m = icosphere(1);
    const int a = m.F(0, 0), b = m.F(0, 1);
    m.V.conservativeResize(m.num_vertices() + 1, 3);
    m.V.row(m.num_vertices() - 1) << 0.0, 0.0, 3.0;
    m.F.conservativeResize(m.num_faces() + 1, 3);
    m.F.row(m.num_faces() - 1) << a, b, static_cast<int>(m.num_vertices() - 1);
    const MeshReport r = check_mesh(m);
    const MeshProblem* p = find_problem(r, "non_manifold_edges");
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(r.non_manifold_edges, 1u);
    EXPECT_TRUE(names(*p, {std::min(a, b), std::max(a, b)}));
}

TEST(CheckTest, SeparatePiecesAreCountedAndTheSmallerOneNamed) {
    const TriMesh a = icosphere(2), b = icosphere(0);
    TriMesh m;
    m.V.resize(a.num_vertices() + b.num_vertices(), 3);
    m.V << a.V, (b.V.array() + 5.0).matrix();
    m.F.resize(a.num_faces() + b.num_faces(), 3);
    m.F << a.F, (b.F.array() + static_cast<int>(a.num_vertices())).matrix();
    const MeshReport r = check_mesh(m);
    EXPECT_EQ(r.components, 2u);
    const MeshProblem* p = find_problem(r, "components");
    ASSERT_NE(p, nullptr);
    EXPECT_TRUE(names(*p, {static_cast<int>(a.num_faces())}));
    EXPECT_EQ(r.component_genus, (std::vector<int>{0, 0}));
}

TEST(CheckTest, DuplicateFaceIsNamed) {
    TriMesh m = icosphere(1);
    m.F.conservativeResize(m.num_faces() + 1, 3);
    m.F.row(m.num_faces() - 1) << m.F(5, 2), m.F(5, 0), m.F(5, 1);
    const MeshReport r = check_mesh(m);
    const MeshProblem* p = find_problem(r, "duplicate_faces");
    ASSERT_NE(p, nullptr);
    EXPECT_TRUE(names(*p, {static_cast<int>(m.num_faces() - 1)}));
}

TEST(CheckTest, CollinearFaceIsDegenerate) {
    TriMesh m = icosphere(2);
    // Pull a corner of face 0 onto the midpoint of its opposite edge.
    m.V.row(m.F(0, 2)) = 0.5 * (m.V.row(m.F(0, 0)) + m.V.row(m.F(0, 1)));
    const MeshReport r = check_mesh(m);
    const MeshProblem* p = find_problem(r, "degenerate_faces");
    ASSERT_NE(p, nullptr);
    EXPECT_TRUE(names(*p, {0}));
    EXPECT_EQ(r.genus, 0);  // zero area does not change the topology
}

TEST(CheckTest, RepeatedIndexIsDegenerate) {
    TriMesh m = tetrahedron();
    m.F(3, 2) = m.F(3, 0);
    const MeshReport r = check_mesh(m);
    const MeshProblem* p = find_problem(r, "degenerate_faces");
    ASSERT_NE(p, nullptr);
    EXPECT_TRUE(names(*p, {3}));
}

TEST(CheckTest, UnreferencedVertexIsNamed) {
    TriMesh m = icosphere(1);
    m.V.conservativeResize(m.num_vertices() + 1, 3);
    m.V.row(m.num_vertices() - 1) << 9, 9, 9;
    const MeshReport r = check_mesh(m);
    const MeshProblem* p = find_problem(r, "unreferenced_vertices");
    ASSERT_NE(p, nullptr);
    EXPECT_TRUE(names(*p, {static_cast<int>(m.num_vertices() - 1)}));
    EXPECT_EQ(r.euler_characteristic, 2);  // counted over the vertices in use
    EXPECT_EQ(r.genus, 0);
}

TEST(CheckTest, NonFiniteCoordinateIsNamed) {
    TriMesh m = icosphere(1);
    m.V(3, 1) = std::numeric_limits<double>::quiet_NaN();
    const MeshReport r = check_mesh(m);
    const MeshProblem* p = find_problem(r, "non_finite_vertices");
    ASSERT_NE(p, nullptr);
    EXPECT_TRUE(names(*p, {3}));
    EXPECT_EQ(r.problems.front().check, "non_finite_vertices");
}

TEST(CheckTest, FlippedFaceBreaksConsistentOrientation) {
    TriMesh m = icosphere(1);
    std::swap(m.F(7, 1), m.F(7, 2));
    const MeshReport r = check_mesh(m);
    EXPECT_FALSE(r.consistently_oriented);
    EXPECT_EQ(r.inconsistently_oriented_edges, 3u);
    EXPECT_EQ(r.orientation, "undefined");
    ASSERT_NE(find_problem(r, "inconsistently_oriented_edges"), nullptr);
}

TEST(CheckTest, EmptyMeshFails) {
    const MeshReport r = check_mesh(TriMesh{});
    EXPECT_FALSE(r.can_map_to_sphere);
    ASSERT_NE(find_problem(r, "faces"), nullptr);
}

TEST(CheckTest, ExamplesAreCappedAtTheOption) {
    TriMesh m = icosphere(1);
    const Eigen::Index n = m.num_vertices();
    m.V.conservativeResize(n + 10, 3);
    m.V.bottomRows(10).setOnes();
    CheckOptions options;
    options.max_examples = 3;
    const MeshReport r = check_mesh(m, options);
    const MeshProblem* p = find_problem(r, "unreferenced_vertices");
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(p->count, 10u);
    EXPECT_EQ(p->first.size(), 3u);
    EXPECT_EQ(r.coincident_vertices, 9u);
}

TEST(CheckTest, OutOfRangeIndexIsAnArgumentError) {
    TriMesh m = tetrahedron();
    m.F(0, 0) = -1;
    EXPECT_THROW((void)check_mesh(m), InvalidArgumentError);
}

TEST(CheckTest, DescribeProblemsListsEveryFailedCheck) {
    TriMesh m = open_sphere(1);
    m.V.conservativeResize(m.num_vertices() + 1, 3);
    m.V.row(m.num_vertices() - 1) << 2, 2, 2;
    const std::string text = describe_problems(check_mesh(m));
    EXPECT_NE(text.find("boundary_edges"), std::string::npos);
    EXPECT_NE(text.find("unreferenced_vertices"), std::string::npos);
}

// Every mesh in the shared corpus of good meshes passes.
TEST(CheckRealDataTest, EverySharedGoodMeshCanBeMapped) {
    CALD_REQUIRE_SHARED_DATA();
    const auto files = test::shared_files("meshes");
    ASSERT_FALSE(files.empty());
    for (const auto& path : files) {
        const LoadedMesh loaded = read_mesh(path);
        const MeshReport r = check_mesh(loaded.mesh);
        EXPECT_TRUE(r.can_map_to_sphere) << path << ": " << describe_problems(r);
        EXPECT_NE(r.orientation, "undefined") << path;
    }
}

// Every mesh in the shared corpus of bad meshes fails for the reason its name gives.
TEST(CheckRealDataTest, EverySharedBadMeshFailsForTheReasonInItsName) {
    CALD_REQUIRE_SHARED_DATA();
    const std::vector<std::pair<std::string, std::vector<std::string>>> reasons = {
        {"nonmanifold_vertex", {"non_manifold_vertices"}},
        {"nonmanifold", {"non_manifold_edges", "non_manifold_vertices"}},
        {"open", {"boundary_edges"}},
        {"genus", {"genus"}},
        {"multicomp", {"components"}},
        {"misoriented", {"inconsistently_oriented_edges"}},
        {"degenerate", {"degenerate_faces"}},
        {"unreferenced", {"unreferenced_vertices"}},
        {"derived_mc", {"components"}},
    };
    const auto files = test::shared_files("bad");
    ASSERT_FALSE(files.empty());
    for (const auto& path : files) {
        const std::string name = path.filename().string();
        const LoadedMesh loaded = read_mesh(path);
        const MeshReport r = check_mesh(loaded.mesh);
        if (name.starts_with("polygons") || name.starts_with("quads")) {
            // Polygon meshes are triangulated on reading; the reader says so.
            EXPECT_GT(loaded.info.polygons_triangulated, 0u) << name;
            EXPECT_TRUE(r.can_map_to_sphere) << name << ": " << describe_problems(r);
            continue;
        }
        EXPECT_FALSE(r.can_map_to_sphere) << name;
        const auto reason = std::find_if(reasons.begin(), reasons.end(), [&](const auto& entry) {
            return name.starts_with(entry.first);
        });
        ASSERT_NE(reason, reasons.end()) << "no expected reason for " << name;
        bool found = false;
        for (const std::string& check : reason->second) {
            if (const MeshProblem* p = find_problem(r, check)) {
                found = true;
                EXPECT_FALSE(p->first.empty() && check != "genus") << name;
                EXPECT_FALSE(p->message.empty());
            }
        }
        EXPECT_TRUE(found) << name << ": " << describe_problems(r);
    }
}

}  // namespace
}  // namespace cald
