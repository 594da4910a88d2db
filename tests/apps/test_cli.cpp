// The cald program as a user runs it: exit codes, messages, JSON fields, files written.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "support/test_data.h"

namespace cald {
namespace {

struct Outcome {
    int code = -1;
    std::string out, err;
};

std::string slurp(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {(std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()};
}

std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

Outcome cald(const std::string& args) {
    const test::TempDir dir;
    const std::string command = quote(CALD_EXECUTABLE) + " " + args + " >" +
                                quote((dir / "out").string()) + " 2>" +
                                quote((dir / "err").string()) + " </dev/null";
    const int status = std::system(command.c_str());
    Outcome run;
    run.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    run.out = slurp(dir / "out");
    run.err = slurp(dir / "err");
    return run;
}

TEST(CliTest, CheckOfAGoodMeshExitsZero) {
    const test::TempDir dir;
    write_mesh(dir / "s.off", icosphere(2));
    const Outcome r = cald("check " + quote((dir / "s.off").string()));
    EXPECT_EQ(r.code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("verdict: can be mapped to the sphere"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("vertices 162, edges 480, faces 320"), std::string::npos) << r.out;
}

TEST(CliTest, CheckJsonHasEveryReportField) {
    const test::TempDir dir;
    write_mesh(dir / "s.ply", cube(2));
    const Outcome r = cald("check --json " + quote((dir / "s.ply").string()));
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const auto& c = j.at("check");
    for (const char* field :
         {"vertices", "edges", "faces", "components", "boundary_edges", "boundary_loops",
          "non_manifold_edges", "non_manifold_vertices", "duplicate_faces", "degenerate_faces",
          "unreferenced_vertices", "non_finite_vertices", "consistently_oriented", "signed_volume",
          "orientation", "euler_characteristic", "genus", "can_map_to_sphere", "problems"}) {
        EXPECT_TRUE(c.contains(field)) << field;
    }
    EXPECT_EQ(c.at("genus"), 0);
    EXPECT_EQ(c.at("orientation"), "outward");
    EXPECT_EQ(j.at("read").at("format"), "ply");
}

TEST(CliTest, CheckOfAnOpenMeshExitsThreeAndNamesTheEdge) {
    const test::TempDir dir;
    write_mesh(dir / "open.obj", open_sphere(1));
    const Outcome r = cald("check " + quote((dir / "open.obj").string()) + " --report " +
                           quote((dir / "r.json").string()));
    EXPECT_EQ(r.code, 3) << r.out << r.err;
    EXPECT_NE(r.out.find("boundary_edges"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("edge ("), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(slurp(dir / "r.json"));
    EXPECT_EQ(j.at("check").at("can_map_to_sphere"), false);
    EXPECT_EQ(j.at("check").at("problems").at(0).at("check"), "boundary_edges");
}

TEST(CliTest, UnreadableFileExitsTwoAndNamesIt) {
    const test::TempDir dir;
    std::ofstream(dir / "broken.off") << "OFF\n3 1 0\n0 0 0\n";
    Outcome r = cald("check " + quote((dir / "broken.off").string()));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("broken.off"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("line"), std::string::npos) << r.err;
    r = cald("check " + quote((dir / "missing.off").string()));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;
    r = cald("check " + quote((dir / "notes.txt").string()));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("unknown mesh format"), std::string::npos) << r.err;
}

TEST(CliTest, BadUsageExitsOne) {
    EXPECT_EQ(cald("").code, 1);
    EXPECT_EQ(cald("check").code, 1);
    EXPECT_EQ(cald("check a.off --no-such-option").code, 1);
    EXPECT_EQ(cald("frobnicate").code, 1);
}

TEST(CliTest, EverySubcommandHasHelp) {
    for (const std::string sub : {"", "check ", "map "}) {
        const Outcome r = cald(sub + "--help");
        EXPECT_EQ(r.code, 0) << sub;
        EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub << r.out;
    }
}

TEST(CliTest, FailedReportWriteLeavesNoFile) {
    const test::TempDir dir;
    write_mesh(dir / "s.off", tetrahedron());
    const Outcome r = cald("check " + quote((dir / "s.off").string()) + " --report " +
                           quote((dir / "no/such/r.json").string()));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("r.json"), std::string::npos) << r.err;
}

TEST(CliTest, MapWritesAUnitSphereMeshWithTheInputFacesAndAReport) {
    const test::TempDir dir;
    TriMesh input = ellipsoid({2.0, 1.0, 0.7}, 2);
    input.F.col(1).swap(input.F.col(2));  // inward: written back with the faces as given
    write_mesh(dir / "e.ply", input);
    const Outcome r =
        cald("map -q " + quote((dir / "e.ply").string()) + " -o " +
             quote((dir / "s.off").string()) + " --report " + quote((dir / "r.json").string()) +
             " --coordinates " + quote((dir / "c.csv").string()));
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("final    Ca"), std::string::npos) << r.out;
    const TriMesh sphere = read_mesh(dir / "s.off").mesh;
    EXPECT_EQ(sphere.F, input.F);
    EXPECT_NEAR((sphere.V.rowwise().norm().array() - 1.0).abs().maxCoeff(), 0.0, 1e-12);
    const auto j = nlohmann::json::parse(slurp(dir / "r.json"));
    for (const char* field : {"method", "vertices", "faces", "seconds", "iterations", "converged",
                              "initial", "final", "initial_map", "history"}) {
        EXPECT_TRUE(j.contains(field)) << field;
    }
    EXPECT_EQ(j.at("method"), "cald");
    EXPECT_TRUE(j.at("reoriented").get<bool>());
    for (const char* metric : {"area_distortion", "area_distortion_object_weighted",
                               "length_distortion", "worst_length_distortion", "flipped_triangles",
                               "mean_abs_log_area_ratio", "angle_distortion_deg"}) {
        EXPECT_TRUE(j.at("final").contains(metric)) << metric;
    }
    EXPECT_EQ(j.at("final").at("flipped_triangles"), 0);
    EXPECT_NE(slurp(dir / "c.csv").find("vertex,theta,phi"), std::string::npos);
}

TEST(CliTest, MapIsDeterministicByteForByte) {
    const test::TempDir dir;
    write_mesh(dir / "e.off", ellipsoid({1.5, 1.0, 1.0}, 2));
    for (const char* name : {"a.off", "b.off"}) {
        ASSERT_EQ(cald("map -q " + quote((dir / "e.off").string()) + " -o " +
                       quote((dir / name).string()))
                      .code,
                  0);
    }
    EXPECT_EQ(slurp(dir / "a.off"), slurp(dir / "b.off"));
}

TEST(CliTest, MapRefusesAMeshThatFailsTheCheckBeforeAnyWork) {
    const test::TempDir dir;
    write_mesh(dir / "t.off", torus(2.0, 0.5, 16, 8));
    const Outcome r =
        cald("map " + quote((dir / "t.off").string()) + " -o " + quote((dir / "s.off").string()));
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find("genus 1"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "s.off"));
}

TEST(CliTest, MapAblationsRun) {
    const test::TempDir dir;
    write_mesh(dir / "e.off", ellipsoid({2.0, 1.0, 1.0}, 2));
    for (const std::string flags : {"--init-only", "--no-global", "--no-local"}) {
        const Outcome r = cald("map -q " + flags + " " + quote((dir / "e.off").string()) + " -o " +
                               quote((dir / "s.off").string()));
        EXPECT_EQ(r.code, 0) << flags << r.err;
    }
    EXPECT_EQ(cald("map -q --method nope " + quote((dir / "e.off").string()) + " -o " +
                   quote((dir / "s.off").string()))
                  .code,
              1);
}

// The verdict on the whole shared corpus, as the foundation issue asks of `cald check`.
TEST(CliRealDataTest, CheckGivesTheRightVerdictOnEverySharedFile) {
    CALD_REQUIRE_SHARED_DATA();
    for (const auto& path : test::shared_files("meshes")) {
        const Outcome r = cald("check " + quote(path.string()));
        EXPECT_EQ(r.code, 0) << path << "\n" << r.out << r.err;
    }
    for (const auto& path : test::shared_files("bad")) {
        const std::string name = path.filename().string();
        const bool polygons = name.starts_with("polygons") || name.starts_with("quads");
        const Outcome r = cald("check --json " + quote(path.string()));
        EXPECT_EQ(r.code, polygons ? 0 : 3) << path << "\n" << r.out << r.err;
        const auto j = nlohmann::json::parse(r.out);
        if (polygons) {
            EXPECT_GT(j.at("check").at("triangulated_polygons").get<int>(), 0) << name;
        } else {
            EXPECT_FALSE(j.at("check").at("problems").empty()) << name;
        }
    }
}

}  // namespace
}  // namespace cald
