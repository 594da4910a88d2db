// Every file in ../shared/data/formats reads with the counts of the same surface stored as OFF
// in ../shared/data/meshes, at the same positions, and passes the mesh check.

#include <gtest/gtest.h>

#include <map>

#include "cald/core/check.h"
#include "cald/io/mesh_io.h"
#include "support/test_data.h"

namespace cald {
namespace {

// The OFF twin of each file, or "" where there is none (then only the check must pass).
const std::map<std::string, std::string>& twins() {
    static const std::map<std::string, std::string> t = {
        {"fsaverage5_sphere_left.gii.gz", "med_fsaverage5_sphere_left_10242v.off"},
        {"fsaverage5_white_left.gii.gz", "med_fsaverage5_white_left_10242v.off"},
        {"globus_pallidus_left_colin27.stl", "med_globus_pallidus_left_colin27.off"},
        {"hippocampus_01_surface.byu", "med_hippocampus_01_byu.off"},
        {"hippocampus_left_mni.obj", "med_hippocampus_left_cobralab.off"},
        {"hippocampus_spharmpdm.vtk", "med_hippocampus_spharmpdm_1002v.off"},
        {"spot_wavefront.obj", "spot_keenan_2930v.off"},
        {"sphere_cgal.ply", ""},
    };
    return t;
}

TEST(RealFilesTest, EveryFormatFileReadsLikeItsOffTwin) {
    CALD_REQUIRE_SHARED_DATA();
    const auto files = test::shared_files("formats");
    ASSERT_FALSE(files.empty());
    for (const auto& path : files) {
        const std::string name = path.filename().string();
        SCOPED_TRACE(name);
        const LoadedMesh loaded = read_mesh(path);
        const MeshReport report = check_mesh(loaded.mesh);
        EXPECT_TRUE(report.can_map_to_sphere) << describe_problems(report);
        const auto twin = twins().find(name);
        ASSERT_NE(twin, twins().end()) << "new file in formats/: add its twin to this test";
        if (twin->second.empty()) continue;
        const LoadedMesh off = read_mesh(*test::shared_data() / "meshes" / twin->second);
        EXPECT_EQ(loaded.mesh.num_faces(), off.mesh.num_faces());
        ASSERT_EQ(loaded.mesh.num_vertices(), off.mesh.num_vertices());
        // Same surface at the same positions (float32 sources: relative 1e-5).
        const double scale = off.mesh.V.cwiseAbs().maxCoeff();
        double worst = 0.0;
        for (Eigen::Index f = 0; f < off.mesh.num_faces(); ++f) {
            for (int k = 0; k < 3; ++k) {
                worst = std::max(worst, (loaded.mesh.V.row(loaded.mesh.F(f, k)) -
                                         off.mesh.V.row(off.mesh.F(f, k)))
                                            .norm());
            }
        }
        EXPECT_LE(worst, 1e-5 * scale);
    }
}

}  // namespace
}  // namespace cald
