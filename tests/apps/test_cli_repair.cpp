// cald repair as a user runs it: exit codes, the report, the file written or not.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cald/core/check.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "support/run_cli.h"
#include "support/test_data.h"

namespace cald {
namespace {

using test::Outcome;
using test::quote;
using test::slurp;

Outcome cald(const std::string& args) { return test::run_cald(args); }

/// An icosphere with one face gone and one face flipped, as an OFF file.
void write_broken(const std::filesystem::path& path) {
    TriMesh m = open_sphere(2);
    std::swap(m.F(10, 1), m.F(10, 2));
    write_mesh(path, m);
}

TEST(CliRepairTest, BrokenOffIsRepairedIntoAFileCheckAccepts) {
    const test::TempDir dir;
    write_broken(dir / "broken.off");
    ASSERT_EQ(cald("check " + quote((dir / "broken.off").string())).code, 3);
    const Outcome r = cald("repair " + quote((dir / "broken.off").string()) + " -o " +
                           quote((dir / "fixed.off").string()));
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("holes: 1 found"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("orientation:"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("can be mapped to the sphere"), std::string::npos) << r.out;
    const Outcome c = cald("check " + quote((dir / "fixed.off").string()));
    EXPECT_EQ(c.code, 0) << c.out;
}

TEST(CliRepairTest, ReportHasEveryStepAndBothChecks) {
    const test::TempDir dir;
    write_broken(dir / "broken.ply");
    const Outcome r =
        cald("repair -q " + quote((dir / "broken.ply").string()) + " -o " +
             quote((dir / "fixed.ply").string()) + " --report " + quote((dir / "r.json").string()));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    const auto j = nlohmann::json::parse(slurp(dir / "r.json"));
    for (const char* field : {"file", "output", "written", "can_map_to_sphere", "refusal", "read",
                              "steps", "notes", "before", "after"}) {
        EXPECT_TRUE(j.contains(field)) << field;
    }
    for (const char* step : {"weld", "degenerate", "non_manifold", "orientation", "components",
                             "holes", "unreferenced"}) {
        EXPECT_TRUE(j.at("steps").contains(step)) << step;
    }
    EXPECT_EQ(j.at("steps").at("holes").at("holes_filled"), 1);
    EXPECT_EQ(j.at("steps").at("orientation").at("faces_reversed"), 1);
    EXPECT_EQ(j.at("steps").at("orientation").at("first_face"), 10);
    EXPECT_EQ(j.at("before").at("can_map_to_sphere"), false);
    EXPECT_EQ(j.at("after").at("can_map_to_sphere"), true);
    EXPECT_EQ(j.at("written"), true);
    const Outcome json = cald("repair --json " + quote((dir / "broken.ply").string()) + " -o " +
                              quote((dir / "fixed2.ply").string()));
    ASSERT_EQ(json.code, 0) << json.err;
    EXPECT_EQ(nlohmann::json::parse(json.out).at("after").at("genus"), 0);
}

TEST(CliRepairTest, TorusIsRefusedWithExitThreeAndNoOutput) {
    const test::TempDir dir;
    write_mesh(dir / "torus.obj", torus(2.0, 0.5, 20, 10));
    const Outcome r =
        cald("repair " + quote((dir / "torus.obj").string()) + " -o " +
             quote((dir / "out.obj").string()) + " --report " + quote((dir / "r.json").string()));
    EXPECT_EQ(r.code, 3) << r.out << r.err;
    EXPECT_NE(r.err.find("genus 1"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("handles are not removed"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.obj"));
    // The report is still written, so the user sees what was found.
    const auto j = nlohmann::json::parse(slurp(dir / "r.json"));
    EXPECT_EQ(j.at("written"), false);
    EXPECT_EQ(j.at("after").at("genus"), 1);
}

TEST(CliRepairTest, StepSwitchedOffWritesTheMeshButExitsThree) {
    const test::TempDir dir;
    write_broken(dir / "broken.off");
    const Outcome r = cald("repair --no-fill-holes " + quote((dir / "broken.off").string()) +
                           " -o " + quote((dir / "out.off").string()));
    EXPECT_EQ(r.code, 3) << r.out << r.err;
    EXPECT_NE(r.err.find("boundary_edges"), std::string::npos) << r.err;
    ASSERT_TRUE(std::filesystem::exists(dir / "out.off"));
    EXPECT_EQ(check_mesh(read_mesh(dir / "out.off").mesh).boundary_loops, 1u);
}

TEST(CliRepairTest, IoProblemsExitTwo) {
    const test::TempDir dir;
    write_broken(dir / "broken.off");
    Outcome r = cald("repair " + quote((dir / "missing.off").string()) + " -o " +
                     quote((dir / "out.off").string()));
    EXPECT_EQ(r.code, 2) << r.err;
    r = cald("repair " + quote((dir / "broken.off").string()) + " -o " +
             quote((dir / "no/such/out.off").string()));
    EXPECT_EQ(r.code, 2) << r.err;
    r = cald("repair " + quote((dir / "broken.off").string()) + " -o " +
             quote((dir / "out.txt").string()));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.txt"));
}

TEST(CliRepairTest, HelpAndUsage) {
    const Outcome r = cald("repair --help");
    EXPECT_EQ(r.code, 0);
    for (const char* option : {"--no-weld", "--weld-tolerance", "--no-degenerate",
                               "--no-split-nonmanifold", "--no-orient", "--keep-all-components",
                               "--no-fill-holes", "--max-hole-edges", "--report", "--json"}) {
        EXPECT_NE(r.out.find(option), std::string::npos) << option;
    }
    EXPECT_EQ(cald("repair a.off").code, 1);  // -o is required
    EXPECT_EQ(cald("repair a.off -o b.off --weld-tolerance -1").code, 1);
}

}  // namespace
}  // namespace cald
