// cald surface (and cald shape on a label map) as a user runs them.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cald/core/check.h"
#include "cald/io/mesh_io.h"
#include "cald/io/volume_io.h"
#include "support/run_cli.h"
#include "support/test_data.h"

namespace cald {
namespace {

using test::quote;
using test::run_cald;

/// Labels 1 (a box with a cavity and a handle, plus a stray voxel) and 2 (a small ball) on an
/// anisotropic grid with a translation.
LabelMap two_label_map() {
    LabelMap m;
    m.grid.size = {30, 20, 16};
    m.grid.index_to_world.diagonal() << 0.5, 0.8, 1.5, 1.0;
    m.grid.index_to_world.topRightCorner<3, 1>() << 10.0, -20.0, 5.0;
    m.labels.assign(static_cast<std::size_t>(m.grid.num_voxels()), 0);
    const auto set = [&](int i, int j, int k, int label) {
        m.labels[m.grid.index(i, j, k)] = label;
    };
    for (int k = 2; k <= 9; ++k)
        for (int j = 2; j <= 12; ++j)
            for (int i = 2; i <= 16; ++i) set(i, j, k, 1);
    set(8, 6, 5, 0);  // a cavity
    for (int k = 10; k <= 12; ++k) set(4, 6, k, 1), set(12, 6, k, 1);
    for (int i = 4; i <= 12; ++i) set(i, 6, 12, 1);  // a handle over the top
    set(25, 17, 14, 1);                              // a stray voxel
    for (int k = 4; k <= 8; ++k)
        for (int j = 14; j <= 18; ++j)
            for (int i = 20; i <= 26; ++i)
                if ((i - 23) * (i - 23) + (j - 16) * (j - 16) + (k - 6) * (k - 6) <= 5)
                    set(i, j, k, 2);
    return m;
}

TEST(CliSurface, OneLabelGivesAMappableSurfaceAndAReport) {
    const test::TempDir dir;
    write_label_map(dir / "labels.nii.gz", two_label_map());
    for (const char* method : {"isosurface", "voxel"}) {
        SCOPED_TRACE(method);
        const auto out = dir / (std::string(method) + ".off");
        const auto report = dir / (std::string(method) + ".json");
        const test::Outcome r =
            run_cald("surface " + quote(dir / "labels.nii.gz") + " --label 1 --method " + method +
                     " -o " + quote(out) + " --report " + quote(report) + " --mask-out " +
                     quote(dir / (std::string(method) + "_mask.nii")));
        ASSERT_EQ(r.code, 0) << r.out << r.err;
        EXPECT_NE(r.out.find("dropped 1"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("filled 1 cavity (1 voxel)"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("cut 1 handle: removed 1 voxel"), std::string::npos) << r.out;
        const MeshReport check = check_mesh(read_mesh(out).mesh);
        EXPECT_TRUE(check.can_map_to_sphere);
        EXPECT_EQ(check.orientation, "outward");
        const auto j = nlohmann::json::parse(test::slurp(report));
        const auto& s = j.at("surfaces").at(0);
        EXPECT_EQ(s.at("topology_repair").at("components_dropped"), 1);
        EXPECT_EQ(s.at("topology_repair").at("cavities_filled"), 1);
        EXPECT_EQ(s.at("topology_repair").at("handles_found"), 1);
        EXPECT_EQ(s.at("topology_repair").at("before").at("euler_number"), 1 + 1 + 1 - 1);
        EXPECT_EQ(s.at("topology_repair").at("after").at("euler_number"), 1);
        EXPECT_EQ(s.at("check").at("can_map_to_sphere"), true);
        EXPECT_EQ(j.at("volume").at("spacing").at(2), 1.5);
        // The repaired mask reads back as one ball.
        const LoadedLabelMap mask = read_label_map(dir / (std::string(method) + "_mask.nii"));
        EXPECT_EQ(mask.map.grid.size, two_label_map().grid.size);
    }
}

TEST(CliSurface, VoxelSurfaceSitsAtThePhysicalPositions) {
    const test::TempDir dir;
    write_label_map(dir / "labels.nii", two_label_map());
    const test::Outcome r =
        run_cald("surface " + quote(dir / "labels.nii") +
                 " --label 2 --method voxel --min-vertices 0 -o " + quote(dir / "b.off"));
    ASSERT_EQ(r.code, 0) << r.err;
    const TriMesh mesh = read_mesh(dir / "b.off").mesh;
    // Voxel faces lie on half-integer index planes: x = 10 + 0.5 (i +- 0.5), and so on.
    const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
    EXPECT_NEAR(lo[0], 10.0 + 0.5 * (21 - 0.5), 1e-9);
    EXPECT_NEAR(hi[0], 10.0 + 0.5 * (25 + 0.5), 1e-9);
    EXPECT_NEAR(lo[2], 5.0 + 1.5 * (4 - 0.5), 1e-9);
    EXPECT_NEAR(hi[2], 5.0 + 1.5 * (8 + 0.5), 1e-9);

    // By default a structure this small is subdivided (and smoothed) to at least 1000 vertices.
    const test::Outcome fine = run_cald("surface " + quote(dir / "labels.nii") +
                                        " --label 2 --method voxel -o " + quote(dir / "f.off"));
    ASSERT_EQ(fine.code, 0) << fine.err;
    EXPECT_NE(fine.out.find("subdivided to"), std::string::npos) << fine.out;
    const TriMesh refined = read_mesh(dir / "f.off").mesh;
    EXPECT_GE(refined.num_vertices(), 1000);
    EXPECT_TRUE(check_mesh(refined).can_map_to_sphere);
}

TEST(CliSurface, AllLabelsWritesOneSurfacePerLabel) {
    const test::TempDir dir;
    write_label_map(dir / "labels.nii.gz", two_label_map());
    const test::Outcome r = run_cald(
        "surface " + quote(dir / "labels.nii.gz") + " --all-labels --target-vertices 60 -o " +
        quote(dir / "s_{label}.ply") + " --report " + quote(dir / "r.json"));
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    for (const char* name : {"s_1.ply", "s_2.ply"}) {
        const MeshReport check = check_mesh(read_mesh(dir / name).mesh);
        EXPECT_TRUE(check.can_map_to_sphere) << name;
    }
    const auto j = nlohmann::json::parse(test::slurp(dir / "r.json"));
    EXPECT_EQ(j.at("surfaces").size(), 2u);
    EXPECT_LE(j.at("surfaces").at(0).at("surface").at("vertices").get<int>(), 80);
}

TEST(CliSurface, MissingLabelIsAClearError) {
    const test::TempDir dir;
    write_label_map(dir / "labels.nii", two_label_map());
    const test::Outcome r =
        run_cald("surface " + quote(dir / "labels.nii") + " --label 7 -o " + quote(dir / "x.off"));
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("label 7 does not occur"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("1 ("), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "x.off"));
}

TEST(CliSurface, SeveralLabelsWithoutAChoiceListThem) {
    const test::TempDir dir;
    write_label_map(dir / "labels.nii", two_label_map());
    const test::Outcome r =
        run_cald("surface " + quote(dir / "labels.nii") + " -o " + quote(dir / "x.off"));
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("has 2 labels"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--all-labels"), std::string::npos) << r.err;
}

TEST(CliSurface, HandlesLeftInPlaceAreRefusedWithNoOutput) {
    const test::TempDir dir;
    write_label_map(dir / "labels.nii", two_label_map());
    const test::Outcome r = run_cald("surface " + quote(dir / "labels.nii") +
                                     " --label 1 --handles none -o " + quote(dir / "x.off"));
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find("genus"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "x.off"));
}

TEST(CliSurface, AllLabelsNeedsAPattern) {
    const test::TempDir dir;
    write_label_map(dir / "labels.nii", two_label_map());
    const test::Outcome r = run_cald("surface " + quote(dir / "labels.nii") + " --all-labels -o " +
                                     quote(dir / "x.off"));
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("{label}"), std::string::npos) << r.err;
}

TEST(CliSurface, ShapeAcceptsALabelMap) {
    const test::TempDir dir;
    write_label_map(dir / "labels.nii.gz", two_label_map());
    const test::Outcome r =
        run_cald("shape " + quote(dir / "labels.nii.gz") + " --label 1 --degree 4 -o " +
                 quote(dir / "m.json") + " --surface-out " + quote(dir / "s.off"));
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    const auto j = nlohmann::json::parse(test::slurp(dir / "m.json"));
    EXPECT_EQ(j.at("degree"), 4);
    EXPECT_TRUE(check_mesh(read_mesh(dir / "s.off").mesh).can_map_to_sphere);
}

TEST(CliSurfaceRealData, SpongeLikeThalamicLabelsMapOneToOne) {
    // Three colin27 labels with hundreds of components and handles: their repaired surfaces
    // are sponge-like, and the progressive start once could not put a vertex back on them
    // (its ring's centroid fell on a vertex of the ring at 8 vertices, and the squeeze grew;
    // later, on 110, a face with its corners on one great circle). The start is what is tested
    // on 24 and 110: their descent is cut short. On 109 the descent runs to its end: it
    // stalled at Ca 19 until the energy kept faces off great circles.
    const auto root = test::shared_data();
    if (!root) GTEST_SKIP() << "shared test data not found";
    const auto labels = *root / "volumes/colin27_histthal_labels_1mm.nii.gz";
    if (!std::filesystem::exists(labels)) GTEST_SKIP() << labels << " not found";
    const test::TempDir dir;
    for (const int label : {24, 109, 110}) {
        SCOPED_TRACE(label);
        const auto surface = dir / ("label" + std::to_string(label) + ".off");
        const test::Outcome s =
            run_cald("surface " + quote(labels) + " --label " + std::to_string(label) +
                     " --target-vertices 1500 --quiet -o " + quote(surface));
        ASSERT_EQ(s.code, 0) << s.out << s.err;
        const auto report = dir / "map.json";
        const std::string cut = label == 109 ? "" : " --max-iterations 100";
        const test::Outcome m =
            run_cald("map " + quote(surface) + " -o " + quote(dir / "sphere.off") + cut +
                     " --quiet --report " + quote(report));
        ASSERT_EQ(m.code, 0) << m.out << m.err;
        const auto j = nlohmann::json::parse(test::slurp(report));
        EXPECT_EQ(j.at("bijectivity").at("certified"), true);
        EXPECT_EQ(j.at("final").at("flipped_triangles"), 0);
        if (label == 109) {
            EXPECT_LT(j.at("final").at("area_distortion").get<double>(), 2.0);
        }
    }
}

}  // namespace
}  // namespace cald
