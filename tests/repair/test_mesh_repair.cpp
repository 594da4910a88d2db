// repair_mesh: each step on a shape broken in one known way, the refusals, and every real broken
// mesh of ../shared/data/bad.

#include "cald/repair/mesh_repair.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <string>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "support/test_data.h"

namespace cald {
namespace {

TriMesh remove_face(const TriMesh& m, Eigen::Index f) {
    TriMesh out = m;
    out.F.block(f, 0, m.F.rows() - f - 1, 3) = m.F.bottomRows(m.F.rows() - f - 1);
    out.F.conservativeResize(m.F.rows() - 1, 3);
    return out;
}

TriMesh append(const TriMesh& a, const TriMesh& b) {
    TriMesh out;
    out.V.resize(a.V.rows() + b.V.rows(), 3);
    out.V << a.V, b.V;
    out.F.resize(a.F.rows() + b.F.rows(), 3);
    out.F << a.F, b.F.array() + static_cast<int>(a.V.rows());
    return out;
}

/// Every face gets its own three vertices: what an STL-like "triangle soup" looks like.
TriMesh unwelded(const TriMesh& m) {
    TriMesh out;
    out.V.resize(3 * m.F.rows(), 3);
    out.F.resize(m.F.rows(), 3);
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
        for (int k = 0; k < 3; ++k) {
            out.V.row(3 * f + k) = m.V.row(m.F(f, k));
            out.F(f, k) = static_cast<int>(3 * f + k);
        }
    }
    return out;
}

void expect_mappable(const RepairResult& r) {
    EXPECT_TRUE(r.report.after.can_map_to_sphere) << describe_problems(r.report.after);
    EXPECT_TRUE(r.report.refusal.empty()) << r.report.refusal;
    EXPECT_EQ(r.report.after.orientation, "outward");
    EXPECT_EQ(r.vertex_origin.size(), static_cast<std::size_t>(r.mesh.num_vertices()));
    EXPECT_EQ(r.face_origin.size(), static_cast<std::size_t>(r.mesh.num_faces()));
    EXPECT_NO_THROW(require_mappable(r.report));
}

TEST(RepairTest, GoodMeshIsReturnedAsItIs) {
    const TriMesh cube3 = cube(3);
    const RepairResult r = repair_mesh(cube3);
    expect_mappable(r);
    EXPECT_EQ(r.mesh.V, cube3.V);
    EXPECT_EQ(r.mesh.F, cube3.F);
    EXPECT_EQ(describe_repair(r.report), "  nothing to repair\n");
}

TEST(RepairTest, DuplicatedVerticesAreWelded) {
    const TriMesh soup = unwelded(cube(2));
    const RepairResult r = repair_mesh(soup);
    expect_mappable(r);
    EXPECT_EQ(r.mesh.num_vertices(), cube(2).num_vertices());
    EXPECT_EQ(r.report.weld.vertices_welded,
              static_cast<std::size_t>(soup.num_vertices() - cube(2).num_vertices()));
    EXPECT_GE(r.report.weld.first_vertex, 1);
    // The first vertex at each position survives, in input order.
    EXPECT_TRUE(std::is_sorted(r.vertex_origin.begin(), r.vertex_origin.end()));
}

TEST(RepairTest, WeldToleranceClosesSmallGapsOnly) {
    TriMesh soup = unwelded(icosphere(1));
    // Each copy moved by a hundred-thousandth of the diagonal.
    for (Eigen::Index v = 0; v < soup.V.rows(); ++v) soup.V(v, 0) += 1e-5 * double(v % 3);
    RepairOptions exact;
    exact.fill_holes = false;
    exact.keep_largest_component = false;
    EXPECT_FALSE(repair_mesh(soup, exact).report.after.can_map_to_sphere);
    RepairOptions near;
    near.weld_tolerance = 1e-4;
    const RepairResult r = repair_mesh(soup, near);
    expect_mappable(r);
    EXPECT_EQ(r.mesh.num_vertices(), icosphere(1).num_vertices());
}

TEST(RepairTest, HoleIsFilled) {
    const TriMesh open = remove_face(cube(2), 5);
    const RepairResult r = repair_mesh(open);
    expect_mappable(r);
    EXPECT_EQ(r.report.holes.holes, 1u);
    EXPECT_EQ(r.report.holes.holes_filled, 1u);
    EXPECT_EQ(r.report.holes.largest_hole_edges, 3u);
    EXPECT_GE(r.report.holes.faces_added, 1u);
    EXPECT_NE(r.report.holes.first_vertex, -1);
    EXPECT_EQ(r.face_origin.back(), -1);  // added faces come from no input face
}

TEST(RepairTest, HoleLargerThanTheLimitIsLeftAndReported) {
    TriMesh open = icosphere(2);
    // Drop the faces around vertex 0: one hole of five edges.
    std::vector<Eigen::Index> keep;
    for (Eigen::Index f = 0; f < open.F.rows(); ++f) {
        if ((open.F.row(f).array() != 0).all()) keep.push_back(f);
    }
    TriMesh m;
    m.V = open.V;
    m.F.resize(static_cast<Eigen::Index>(keep.size()), 3);
    for (std::size_t i = 0; i < keep.size(); ++i) m.F.row(Eigen::Index(i)) = open.F.row(keep[i]);
    RepairOptions options;
    options.max_hole_edges = 4;
    const RepairResult r = repair_mesh(m, options);
    EXPECT_EQ(r.report.holes.holes_left, 1u);
    EXPECT_EQ(r.report.holes.largest_hole_edges, 5u);
    EXPECT_FALSE(r.report.after.can_map_to_sphere);
    EXPECT_NE(r.report.refusal.find("boundary_edges"), std::string::npos) << r.report.refusal;
    EXPECT_THROW(require_mappable(r.report), InvalidMeshError);
    options.max_hole_edges = 5;
    expect_mappable(repair_mesh(m, options));
}

TEST(RepairTest, FlippedFacesAreTurnedBack) {
    TriMesh m = icosphere(2);
    for (Eigen::Index f : {3, 17, 40}) std::swap(m.F(f, 1), m.F(f, 2));
    const RepairResult r = repair_mesh(m);
    expect_mappable(r);
    EXPECT_EQ(r.report.orientation.faces_reversed, 3u);
    EXPECT_EQ(r.report.orientation.first_face, 3);
    EXPECT_GT(r.report.orientation.inconsistent_edges, 0u);
    EXPECT_EQ(r.mesh.F, icosphere(2).F);  // row for row, corner order included
}

TEST(RepairTest, InwardMeshIsTurnedOutward) {
    TriMesh m = cube(2);
    m.F.col(1).swap(m.F.col(2));
    const RepairResult r = repair_mesh(m);
    expect_mappable(r);
    EXPECT_EQ(r.report.orientation.components_turned_outward, 1u);
    EXPECT_EQ(r.report.orientation.faces_reversed, static_cast<std::size_t>(m.num_faces()));
    EXPECT_EQ(r.report.orientation.first_face, 0);
}

TEST(RepairTest, OnlyTheLargestComponentIsKept) {
    TriMesh small = tetrahedron();
    small.V.array() += 5.0;
    const TriMesh m = append(small, icosphere(1));
    const RepairResult r = repair_mesh(m);
    expect_mappable(r);
    EXPECT_EQ(r.report.components.components, 2u);
    EXPECT_EQ(r.report.components.components_dropped, 1u);
    EXPECT_EQ(r.report.components.faces_dropped, 4u);
    EXPECT_EQ(r.report.components.first_face, 0);
    EXPECT_EQ(r.mesh.num_vertices(), icosphere(1).num_vertices());
    EXPECT_EQ(r.vertex_origin.front(), 4);  // numbering follows the input
}

TEST(RepairTest, DegenerateAndDuplicateFacesAreDropped) {
    TriMesh m = cube(2);
    const Eigen::Index nf = m.F.rows();
    m.F.conservativeResize(nf + 2, 3);
    m.F.row(nf) << 1, 1, 2;                              // repeated corner
    m.F.row(nf + 1) << m.F(4, 2), m.F(4, 1), m.F(4, 0);  // face 4 again, reversed
    const RepairResult r = repair_mesh(m);
    expect_mappable(r);
    EXPECT_EQ(r.report.degenerate.repeated_corner_faces, 1u);
    EXPECT_EQ(r.report.degenerate.first_repeated_corner_face, nf);
    EXPECT_EQ(r.report.degenerate.duplicate_faces, 1u);
    EXPECT_EQ(r.report.degenerate.first_duplicate_face, nf + 1);
    EXPECT_EQ(r.mesh.F, cube(2).F);
}

TEST(RepairTest, ZeroAreaFaceIsFlippedAway) {
    // A vertex in the middle of a cube edge, joined to both sides: the two triangles beside the
    // edge are split so that one of them is flat.
    TriMesh m = tetrahedron();
    const Eigen::Index nv = m.V.rows();
    m.V.conservativeResize(nv + 1, 3);
    m.V.row(nv) = 0.5 * (m.V.row(m.F(0, 0)) + m.V.row(m.F(0, 1)));
    // Face 0 = (a, b, c) becomes (a, m, c) and (m, b, c); the face across a-b keeps the edge, and
    // a flat face (a, b, m) closes the gap.
    const int a = m.F(0, 0), b = m.F(0, 1), c = m.F(0, 2), mid = static_cast<int>(nv);
    m.F.row(0) << a, mid, c;
    m.F.conservativeResize(m.F.rows() + 2, 3);
    m.F.row(m.F.rows() - 2) << mid, b, c;
    m.F.row(m.F.rows() - 1) << b, mid, a;
    ASSERT_EQ(check_mesh(m).degenerate_faces, 1u);
    const RepairResult r = repair_mesh(m);
    expect_mappable(r);
    EXPECT_EQ(r.report.degenerate.zero_area_faces, 1u);
    EXPECT_EQ(r.report.degenerate.first_zero_area_face, m.F.rows() - 1);
    EXPECT_EQ(r.report.degenerate.zero_area_faces_left, 0u);
}

TEST(RepairTest, PinchedVertexIsSplit) {
    const TriMesh m = pinched_spheres(1);
    RepairOptions options;
    options.keep_largest_component = false;
    const RepairResult r = repair_mesh(m, options);
    EXPECT_EQ(r.report.non_manifold.non_manifold_vertices, 1u);
    EXPECT_GE(r.report.non_manifold.first_vertex, 0);
    EXPECT_EQ(r.report.non_manifold.vertices_duplicated, 1u);
    EXPECT_EQ(r.report.after.non_manifold_vertices, 0u);
    EXPECT_EQ(r.report.after.components, 2u);
    // Kept largest: one sphere, mappable.
    expect_mappable(repair_mesh(m));
}

TEST(RepairTest, NonManifoldEdgeIsSplit) {
    // A fin: a third face on an edge of a closed cube.
    TriMesh m = cube(1);
    const Eigen::Index nv = m.V.rows();
    m.V.conservativeResize(nv + 1, 3);
    m.V.row(nv) << 3.0, 3.0, 3.0;
    m.F.conservativeResize(m.F.rows() + 1, 3);
    m.F.row(m.F.rows() - 1) << m.F(0, 0), m.F(0, 1), static_cast<int>(nv);
    const RepairResult r = repair_mesh(m);
    EXPECT_EQ(r.report.non_manifold.non_manifold_edges, 1u);
    EXPECT_NE(r.report.non_manifold.first_edge[0], -1);
    EXPECT_GE(r.report.non_manifold.vertices_duplicated, 1u);
    expect_mappable(r);
}

TEST(RepairTest, UnreferencedVerticesAreDroppedOrKept) {
    TriMesh m = cube(1);
    const Eigen::Index nv = m.V.rows();
    m.V.conservativeResize(nv + 2, 3);
    m.V.row(nv) << 9, 9, 9;
    m.V.row(nv + 1) << std::nan(""), 0, 0;  // unused: no reason to refuse the mesh
    RepairResult r = repair_mesh(m);
    expect_mappable(r);
    EXPECT_EQ(r.report.unreferenced.vertices, 2u);
    EXPECT_EQ(r.report.unreferenced.first_vertex, nv);
    EXPECT_EQ(r.mesh.num_vertices(), nv);
    RepairOptions keep;
    keep.remove_unreferenced = false;
    r = repair_mesh(m, keep);
    EXPECT_EQ(r.mesh.num_vertices(), nv + 2);
    EXPECT_EQ(r.report.after.unreferenced_vertices, 2u);
    EXPECT_FALSE(r.report.refusal.empty());
}

TEST(RepairTest, StepsCanBeSwitchedOff) {
    const TriMesh m = remove_face(cube(2), 0);
    RepairOptions off;
    off.fill_holes = false;
    const RepairResult r = repair_mesh(m, off);
    EXPECT_EQ(r.report.holes.holes_filled, 0u);
    EXPECT_EQ(r.report.orientation.faces_reversed, 0u);
    EXPECT_GT(r.report.after.boundary_edges, 0u);
    EXPECT_FALSE(r.report.after.can_map_to_sphere);
    EXPECT_NE(describe_repair(r.report).find("holes (off)"), std::string::npos)
        << describe_repair(r.report);
}

TEST(RepairTest, TorusIsRefusedWithItsGenus) {
    const RepairResult r = repair_mesh(torus(2.0, 0.5, 24, 12));
    EXPECT_FALSE(r.report.after.can_map_to_sphere);
    EXPECT_EQ(r.report.refusal.rfind("repair_mesh: the repaired surface has genus 1 (one "
                                     "component, 0 boundary loops)",
                                     0),
              0u)
        << r.report.refusal;
    try {
        require_mappable(r.report);
        FAIL() << "no exception";
    } catch (const InvalidMeshError& e) {
        EXPECT_NE(std::string(e.what()).find("genus 1"), std::string::npos) << e.what();
        ASSERT_NE(e.report(), nullptr);
        EXPECT_EQ(e.report()->genus, 1);
    }
}

TEST(RepairTest, RefusalsNameTheElement) {
    EXPECT_THROW((void)repair_mesh(TriMesh{}), InvalidMeshError);
    TriMesh m = cube(1);
    m.V(5, 1) = std::numeric_limits<double>::infinity();
    m.V(6, 0) = std::nan("");
    try {
        (void)repair_mesh(m);
        FAIL() << "no exception";
    } catch (const InvalidMeshError& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind("repair_mesh: 2 vertices", 0), 0u) << what;
        EXPECT_NE(what.find("vertex 5"), std::string::npos) << what;
    }
    m = cube(1);
    m.F(7, 2) = 99;
    try {
        (void)repair_mesh(m);
        FAIL() << "no exception";
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("face 7"), std::string::npos) << e.what();
    }
    m = cube(1);
    m.F.col(1) = m.F.col(0);  // every face collapses
    try {
        (void)repair_mesh(m);
        FAIL() << "no exception";
    } catch (const InvalidMeshError& e) {
        EXPECT_NE(std::string(e.what()).find("nothing is left"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("face 0"), std::string::npos) << e.what();
    }
    RepairOptions bad;
    bad.weld_tolerance = -1.0;
    try {
        (void)repair_mesh(cube(1), bad);
        FAIL() << "no exception";
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("weld_tolerance"), std::string::npos) << e.what();
    }
}

TEST(RepairTest, Deterministic) {
    TriMesh m = unwelded(remove_face(icosphere(2), 7));
    const RepairResult a = repair_mesh(m), b = repair_mesh(m);
    EXPECT_EQ(a.mesh.V, b.mesh.V);
    EXPECT_EQ(a.mesh.F, b.mesh.F);
}

// Every real broken mesh: repaired into a mesh check_mesh accepts, or refused for its genus.
TEST(RepairRealDataTest, EveryBadMeshIsRepairedOrRefusedForItsGenus) {
    const auto files = test::shared_files("bad");
    if (files.empty()) GTEST_SKIP() << "../shared/data/bad absent";
    // The outcome each file must get; files not listed must get one of the two.
    const std::map<std::string, bool> refused = {
        {"degenerate_faces_mpi_cgal.off", true},  // genus 1 once its two flat faces go
        {"degenerate_open_degtri_sliding_cgal.off", false},
        {"derived_mc_amygdala_left_cobralab.off", true},
        {"derived_mc_hippocampus_left_cobralab.off", true},
        {"genus133_cheese_cgal.off", true},
        {"genus1_knot_cgal.off", true},
        {"genus1_rocker_arm.off", true},
        {"genus2_femur_cgal.off", true},
        {"genus3_elephant_cgal.off", true},
        {"genus3_striatum_left_colin27.off", true},
        {"genus4_fertility_igl.off", true},
        {"misoriented_blobby_shuffled_cgal.off", false},
        {"multicomp_bones_cgal_26cc.off", false},
        {"multicomp_open_blobby_3cc_cgal.off", false},
        {"multicomp_teapot_patches_npm.off", false},
        {"nonmanifold_beast_c3d.off", false},
        // Split where they touch themselves, these three still have handles (the same genus
        // whether non-manifold edges are split or cut out and refilled): refused.
        {"nonmanifold_dragon_npm_5kv.off", true},                            // genus 1
        {"nonmanifold_hippocampus_CA1_left_cobralab.off", true},             // genus 2
        {"nonmanifold_multicomp_hippocampus_2700_left_cobralab.off", true},  // genus 3
        {"nonmanifold_vertex_cow_c3d.off", false},
        {"open_camelhead_igl.off", false},
        {"open_elephant_with_holes_cgal.off", true},  // genus 3 under its holes
        {"open_fsaverage5_flat_left_cut.off", false},
        {"open_mushroom_cgal.off", false},
        {"open_stanford_bunny_original_holes.off", false},
        {"polygons_cylinder_igl.off", false},
        {"quads_horse_igl.off", false},
        {"unreferenced_vertices_CA2CA3_left_cobralab.off", false},
    };
    std::printf("%-58s %7s %7s  %-8s %5s %7s %7s %6s %6s %5s %6s\n", "file", "V in", "V out",
                "outcome", "genus", "welded", "dropF", "split", "flipF", "holes", "sec");
    for (const auto& path : files) {
        const std::string name = path.filename().string();
        SCOPED_TRACE(name);
        const LoadedMesh loaded = read_mesh(path);
        const auto start = std::chrono::steady_clock::now();
        const RepairResult r = repair_mesh(loaded.mesh);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const RepairReport& p = r.report;
        const bool is_refused = !p.after.can_map_to_sphere;
        std::printf("%-58s %7ld %7ld  %-8s %5s %7zu %7zu %6zu %6zu %2zu/%-2zu %6.2f\n",
                    name.c_str(), static_cast<long>(loaded.mesh.num_vertices()),
                    static_cast<long>(r.mesh.num_vertices()), is_refused ? "refused" : "repaired",
                    p.after.genus ? std::to_string(*p.after.genus).c_str() : "n/a",
                    p.weld.vertices_welded,
                    p.degenerate.repeated_corner_faces + p.degenerate.duplicate_faces +
                        p.components.faces_dropped,
                    p.non_manifold.vertices_duplicated, p.orientation.faces_reversed,
                    p.holes.holes_filled, p.holes.holes, seconds);
        if (is_refused) {
            // The only acceptable refusal is a closed manifold surface with handles.
            ASSERT_TRUE(p.after.genus.has_value()) << p.refusal;
            EXPECT_GT(*p.after.genus, 0) << p.refusal;
            EXPECT_EQ(p.refusal.rfind("repair_mesh: the repaired surface has genus " +
                                          std::to_string(*p.after.genus) + " (",
                                      0),
                      0u)
                << p.refusal;
            EXPECT_EQ(p.after.non_manifold_edges + p.after.non_manifold_vertices, 0u);
        } else {
            EXPECT_TRUE(p.refusal.empty()) << p.refusal;
            // A flat map closed by a flat patch encloses no volume ("undefined"); never inward.
            EXPECT_NE(p.after.orientation, "inward");
        }
        if (const auto it = refused.find(name); it != refused.end()) {
            EXPECT_EQ(is_refused, it->second) << p.refusal << "\n" << describe_repair(p);
        }
    }
}

}  // namespace
}  // namespace cald
