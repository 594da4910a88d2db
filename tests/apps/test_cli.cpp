// The cald program as a user runs it: exit codes, messages, JSON fields, files written.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include <fstream>
#include <nlohmann/json.hpp>
#include <utility>

#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "support/hedgehog.h"
#include "support/run_cli.h"
#include "support/test_data.h"

namespace cald {
namespace {

using test::Outcome;
using test::quote;
using test::slurp;

Outcome cald(const std::string& args) { return test::run_cald(args); }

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
    for (const std::string sub :
         {"", "check ", "map ", "spharm ", "shape ", "reconstruct ", "distance ", "remesh ",
          "morph ", "geometry-image ", "geometry-image-mesh "}) {
        const Outcome r = cald(sub + "--help");
        EXPECT_EQ(r.code, 0) << sub;
        EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub << r.out;
        // Every subcommand can write a JSON report (STYLE.md).
        if (!sub.empty()) {
            EXPECT_NE(r.out.find("--report"), std::string::npos) << sub << r.out;
        }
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
    EXPECT_EQ(j.at("method"), "authalic");
    EXPECT_TRUE(j.at("bijectivity").at("certified").get<bool>());
    EXPECT_EQ(j.at("bijectivity").at("degree"), 1);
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

TEST(CliTest, MapIsTheSameForOneAndTwoThreads) {
    // CHOLMOD's supernodal factorisation calls BLAS, which may use threads; the map must not
    // depend on how many. The child processes inherit the variables set here.
    const test::TempDir dir;
    write_mesh(dir / "e.off", ellipsoid({2.0, 1.0, 0.8}, 4));
    for (const char* threads : {"1", "2"}) {
        setenv("OMP_NUM_THREADS", threads, 1);
        setenv("OPENBLAS_NUM_THREADS", threads, 1);
        ASSERT_EQ(cald("map -q " + quote((dir / "e.off").string()) + " -o " +
                       quote((dir / (std::string(threads) + ".off")).string()))
                      .code,
                  0);
    }
    unsetenv("OMP_NUM_THREADS");
    unsetenv("OPENBLAS_NUM_THREADS");
    EXPECT_EQ(slurp(dir / "1.off"), slurp(dir / "2.off"));
}

TEST(CliTest, ThreadsOptionSetsTheThreadCountAndKeepsTheMap) {
    const test::TempDir dir;
    write_mesh(dir / "e.off", ellipsoid({2.0, 1.0, 0.8}, 4));
    const std::string mesh = quote((dir / "e.off").string());
    // Before the subcommand and after it (the option falls through to the program).
    const Outcome one =
        cald("--threads 1 map -q " + mesh + " -o " + quote((dir / "1.off").string()) +
             " --report " + quote((dir / "1.json").string()));
    ASSERT_EQ(one.code, 0) << one.err;
    const Outcome two = cald("map -q " + mesh + " -o " + quote((dir / "2.off").string()) +
                             " --report " + quote((dir / "2.json").string()) + " --threads 2");
    ASSERT_EQ(two.code, 0) << two.err;
    const auto j1 = nlohmann::json::parse(slurp(dir / "1.json"));
    const auto j2 = nlohmann::json::parse(slurp(dir / "2.json"));
    EXPECT_EQ(j1.at("threads"), 1);
    EXPECT_EQ(j2.at("threads"), 2);
    EXPECT_EQ(slurp(dir / "1.off"), slurp(dir / "2.off"));
    // On one thread the metric is factored after the start, and the start's levels are made
    // when they come (all of their making is waiting); on two, beside.
    EXPECT_FALSE(j1.at("worked_ahead").get<bool>());
    EXPECT_TRUE(j2.at("worked_ahead").get<bool>());
    const auto& stage = j1.at("initial_map").at("seconds");
    EXPECT_GT(stage.at("level_preparation").get<double>(), 0.0);
    // The waits are not counted in the splits too: the stages add up to no more than the start.
    double stages = 0.0;
    for (const char* name : {"hierarchy", "splits", "level_preparation", "levels"}) {
        EXPECT_GE(stage.at(name).get<double>(), 0.0) << name;
        stages += stage.at(name).get<double>();
    }
    EXPECT_LE(stages, j1.at("seconds").at("initial").get<double>());
    const Outcome bad =
        cald("--threads -1 map -q " + mesh + " -o " + quote((dir / "x.off").string()));
    EXPECT_EQ(bad.code, 1);
    EXPECT_NE(bad.err.find("--threads"), std::string::npos) << bad.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "x.off"));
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

TEST(CliTest, MapOfAMeshWithNoCertifiedStartExitsFourAndSuggestsMethodCald) {
    // Long thin spikes: the Tutte start loses them to rounding (test_authalic.cpp); held to
    // that start, the map fails and the message says what the user can do about it.
    const test::TempDir dir;
    write_mesh(dir / "h.off", test::hedgehog());
    const Outcome r = cald("map -q --start tutte " + quote((dir / "h.off").string()) + " -o " +
                           quote((dir / "s.off").string()));
    EXPECT_EQ(r.code, 4) << r.err;
    EXPECT_NE(r.err.find("tutte_sphere_map: the embedding lost"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("`--method cald` maps it without the certificate of bijectivity"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "s.off"));
}

TEST(CliTest, MapReportsTheGaussNewtonMetricsUpdates) {
    const test::TempDir dir;
    write_mesh(dir / "e.off", ellipsoid({3.0, 1.0, 0.7}, 3));
    const auto run = [&](const std::string& after, const std::string& name) {
        const Outcome r = cald("map -q --max-iterations 40 --tolerance 0 --gauss-newton-after " +
                               after + " " + quote((dir / "e.off").string()) + " -o " +
                               quote((dir / (name + ".off")).string()) + " --report " +
                               quote((dir / (name + ".json")).string()));
        EXPECT_EQ(r.code, 0) << r.err;
        return nlohmann::json::parse(slurp(dir / (name + ".json")));
    };
    const auto on = run("5", "on");
    EXPECT_GE(on.at("gauss_newton_updates").get<int>(), 1);
    EXPECT_EQ(on.at("options").at("gauss_newton_after").get<int>(), 5);
    // At or above --max-iterations: the Sobolev metric throughout.
    const auto off = run("40", "off");
    EXPECT_EQ(off.at("gauss_newton_updates").get<int>(), 0);
    EXPECT_TRUE(on.at("bijectivity").at("certified").get<bool>());
}

TEST(CliTest, MapAreaTargetLowersTheShapeWeightOrSaysWhyNot) {
    const test::TempDir dir;
    write_mesh(dir / "e.off", ellipsoid({3.0, 1.0, 0.7}, 3));
    const auto run = [&](const std::string& args, const std::string& name) {
        const Outcome r = cald("map -q " + args + " " + quote((dir / "e.off").string()) + " -o " +
                               quote((dir / (name + ".off")).string()) + " --report " +
                               quote((dir / (name + ".json")).string()));
        EXPECT_EQ(r.code, 0) << r.err;
        return std::pair{r.out, nlohmann::json::parse(slurp(dir / (name + ".json")))};
    };
    const auto [off_out, off] = run("--area-target 0", "off");
    const double worst =
        std::max(off.at("final").at("area_distortion").get<double>(),
                 off.at("final").at("area_distortion_object_weighted").get<double>());
    ASSERT_GT(worst, 1.001);
    EXPECT_EQ(off_out.find("--area-target"), std::string::npos) << off_out;
    // A target halfway to none is met with a lighter angle term.
    const auto [met_out, met] = run(
        "--area-target " + std::to_string(1.0 + 0.5 * (worst - 1.0)) + " --area-target-rounds 5",
        "met");
    EXPECT_NE(met_out.find(": met, shape weight lowered"), std::string::npos) << met_out;
    EXPECT_GE(met.at("area_target").at("rounds").get<int>(), 1);
    EXPECT_LE(met.at("area_target").at("rounds_carried").get<int>(),
              met.at("area_target").at("rounds").get<int>());
    EXPECT_LT(met.at("area_target").at("shape_weight").get<double>(), 0.01);
    EXPECT_TRUE(met.at("area_target").at("met").get<bool>());
    EXPECT_TRUE(met.at("bijectivity").at("certified").get<bool>());
    // 1 is met only by a perfect map: the one round allowed is tried, and undone.
    const auto [missed_out, missed] = run("--area-target 1 --area-target-rounds 1", "missed");
    EXPECT_NE(missed_out.find("--area-target 1: not met in 1 round"), std::string::npos)
        << missed_out;
    EXPECT_EQ(missed.at("area_target").at("rounds").get<int>(), 0);
    EXPECT_EQ(missed.at("area_target").at("rounds_undone").get<int>(), 1);
    EXPECT_FALSE(missed.at("area_target").at("met").get<bool>());
    EXPECT_EQ(missed.at("options").at("area_target").get<double>(), 1.0);
    EXPECT_EQ(missed.at("final"), off.at("final"));
    // Below 1 (no map has less area distortion than none) is a usage error, and nothing is
    // written.
    const Outcome bad = cald("map -q --area-target 0.5 " + quote((dir / "e.off").string()) +
                             " -o " + quote((dir / "t.off").string()));
    EXPECT_EQ(bad.code, 1);
    EXPECT_NE(bad.err.find("--area-target"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("at least 1"), std::string::npos) << bad.err;
    for (const char* value : {"abc", "inf", "1.5x"}) {
        const Outcome worse =
            cald(std::string("map -q --area-target ") + value + " " +
                 quote((dir / "e.off").string()) + " -o " + quote((dir / "t.off").string()));
        EXPECT_EQ(worse.code, 1) << value;
        EXPECT_NE(worse.err.find("--area-target"), std::string::npos) << worse.err;
        EXPECT_NE(worse.err.find("at least 1"), std::string::npos) << worse.err;
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "t.off"));
    // Off, the report's verdict is null.
    EXPECT_TRUE(off.at("area_target").at("met").is_null());
}

TEST(CliTest, MapWithTheProgressiveStartSaysSoInTheReport) {
    const test::TempDir dir;
    write_mesh(dir / "e.off", ellipsoid({3.0, 1.0, 0.7}, 3));
    const Outcome r = cald(
        "map -q --start progressive --max-iterations 20 " + quote((dir / "e.off").string()) +
        " -o " + quote((dir / "s.off").string()) + " --report " + quote((dir / "r.json").string()));
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(slurp(dir / "r.json"));
    EXPECT_EQ(j.at("initial_map").at("chosen_name"), "progressive");
    EXPECT_GT(j.at("initial_map").at("levels").get<int>(), 0);
    // Most of its 638 splits go in batches, placed on the threads together.
    EXPECT_GT(j.at("initial_map").at("batched_splits").get<int>(), 319);
    // Its three stages take time, and with the waits for its levels no more than the start
    // as a whole.
    const auto& stage = j.at("initial_map").at("seconds");
    double stages = stage.at("level_preparation").get<double>();
    EXPECT_GE(stages, 0.0);
    for (const char* name : {"hierarchy", "splits", "levels"}) {
        EXPECT_GT(stage.at(name).get<double>(), 0.0) << name;
        stages += stage.at(name).get<double>();
    }
    EXPECT_LE(stages, j.at("seconds").at("initial").get<double>());
    EXPECT_EQ(j.at("options").at("start"), "progressive");
    EXPECT_TRUE(j.at("bijectivity").at("certified").get<bool>());
    // An unknown start is a usage error that lists the ones there are.
    const Outcome bad = cald("map -q --start spiral " + quote((dir / "e.off").string()) + " -o " +
                             quote((dir / "t.off").string()));
    EXPECT_EQ(bad.code, 1);
    EXPECT_NE(bad.err.find("progressive"), std::string::npos) << bad.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "t.off"));
}

TEST(CliTest, MapAblationsRun) {
    const test::TempDir dir;
    write_mesh(dir / "e.off", ellipsoid({2.0, 1.0, 1.0}, 2));
    for (const std::string flags : {"--init-only", "--method cald --init-only",
                                    "--method cald --no-global", "--method cald --no-local"}) {
        const Outcome r =
            cald("map -q " + flags + " " + quote((dir / "e.off").string()) + " -o " +
                 quote((dir / "s.off").string()) + " --report " + quote((dir / "r.json").string()));
        EXPECT_EQ(r.code, 0) << flags << r.err;
        const auto j = nlohmann::json::parse(slurp(dir / "r.json"));
        EXPECT_EQ(j.at("method"), flags.find("cald") != std::string::npos ? "cald" : "authalic");
        if (flags.find("init") != std::string::npos) {
            EXPECT_EQ(j.at("iterations"), 0) << flags;
        }
    }
    // The ablations of the paper's steps mean nothing for the authalic method: a usage error.
    const Outcome ablation = cald("map -q --no-global " + quote((dir / "e.off").string()) + " -o " +
                                  quote((dir / "t.off").string()));
    EXPECT_EQ(ablation.code, 1);
    EXPECT_NE(ablation.err.find("--method cald"), std::string::npos) << ablation.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "t.off"));
    EXPECT_EQ(cald("map -q --method nope " + quote((dir / "e.off").string()) + " -o " +
                   quote((dir / "s.off").string()))
                  .code,
              1);
}

TEST(CliTest, TheOriginalsMeanStretchStopIsAnOptionOfTheCaldMap) {
    // The shipped hippocampus: C_F keeps falling after Cs has stopped, so the original's stop
    // test ends the run sooner, and keeps its least-Cs map.
    const auto mesh =
        std::filesystem::path(CALD_SOURCE_DIR) / "data/hippocampus_spharmpdm_1002v.off";
    const test::TempDir dir;
    nlohmann::json runs[2];
    const std::string stops[2] = {"cf", "mean-stretch"};
    for (int k = 0; k < 2; ++k) {
        const Outcome r =
            cald("map -q --method cald --stop " + stops[k] + " " + quote(mesh.string()) + " -o " +
                 quote((dir / "s.off").string()) + " --report " + quote((dir / "r.json").string()));
        ASSERT_EQ(r.code, 0) << stops[k] << r.err;
        runs[k] = nlohmann::json::parse(slurp(dir / "r.json"));
        EXPECT_EQ(runs[k].at("options").at("stop"), stops[k]);
        EXPECT_EQ(runs[k].at("final").at("flipped_triangles"), 0);
    }
    EXPECT_LT(runs[1].at("iterations").get<int>(), runs[0].at("iterations").get<int>());
    // The kept map has the least Cs of the run.
    const auto& history = runs[1].at("history");
    const auto best = runs[1].at("best_iteration").get<std::size_t>();
    for (std::size_t i = 1; i < history.size(); ++i) {
        EXPECT_LE(history.at(best).at("length_distortion").get<double>(),
                  history.at(i).at("length_distortion").get<double>());
    }
    EXPECT_EQ(cald("map -q --method cald --stop never " + quote(mesh.string()) + " -o " +
                   quote((dir / "t.off").string()))
                  .code,
              1);
    EXPECT_FALSE(std::filesystem::exists(dir / "t.off"));
}

TEST(CliTest, InitialChoiceOfTheCaldMapIsAnOptionInTheReport) {
    const test::TempDir dir;
    write_mesh(dir / "e.off", ellipsoid({3.0, 1.0, 0.7}, 2));
    for (const std::string choice : {"area", "length", "first"}) {
        const Outcome r =
            cald("map -q --method cald --init-only --initial-choice " + choice + " " +
                 quote((dir / "e.off").string()) + " -o " + quote((dir / "s.off").string()) +
                 " --report " + quote((dir / "r.json").string()));
        ASSERT_EQ(r.code, 0) << choice << r.err;
        const auto j = nlohmann::json::parse(slurp(dir / "r.json"));
        EXPECT_EQ(j.at("options").at("initial_choice"), choice);
        const auto& init = j.at("initial_map");
        const auto chosen = init.at("chosen").get<std::size_t>();
        const auto ca = init.at("area_distortion").get<std::vector<double>>();
        const auto cs = init.at("length_distortion").get<std::vector<double>>();
        ASSERT_EQ(ca.size(), 3u);
        ASSERT_EQ(cs.size(), 3u);
        if (choice == "first") {
            EXPECT_EQ(chosen, 0u);
        }
        for (std::size_t k = 0; k < 3; ++k) {
            if (choice == "area") {
                EXPECT_LE(ca[chosen], ca[k]);
            } else if (choice == "length") {
                EXPECT_LE(cs[chosen], cs[k]);
            }
        }
    }
    const Outcome bad =
        cald("map -q --method cald --initial-choice best " + quote((dir / "e.off").string()) +
             " -o " + quote((dir / "t.off").string()));
    EXPECT_EQ(bad.code, 1);
    EXPECT_NE(bad.err.find("length"), std::string::npos) << bad.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "t.off"));
}

// An elongated, asymmetric closed surface built in code: what `cald shape` is for.
TriMesh bumpy_ellipsoid() {
    TriMesh m = ellipsoid({1.8, 1.2, 1.0}, 3);
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
        const Eigen::Vector3d p = m.V.row(v).transpose();
        m.V(v, 2) += 0.3 * p.x() * p.x() / 3.24;
        m.V(v, 1) += 0.1 * p.x() * p.z();
    }
    return m;
}

TEST(CliTest, ShapeWritesANormalisedModelAndTheMap) {
    const test::TempDir dir;
    write_mesh(dir / "b.off", bumpy_ellipsoid());
    const Outcome r = cald(
        "shape " + quote((dir / "b.off").string()) + " -o " + quote((dir / "m.json").string()) +
        " --degree 8 --vertex-errors " + quote((dir / "e.csv").string()) + " --sphere-out " +
        quote((dir / "s.off").string()) + " --csv " + quote((dir / "m.csv").string()) +
        " --report " + quote((dir / "r.json").string()));
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    const auto m = nlohmann::json::parse(slurp(dir / "m.json"));
    EXPECT_EQ(m.at("format"), "cald-spharm");
    EXPECT_EQ(m.at("version"), 1);
    EXPECT_EQ(m.at("degree"), 8);
    EXPECT_EQ(m.at("coefficients").size(), 81u);
    EXPECT_EQ(m.at("basis").at("condon_shortley_phase"), false);
    EXPECT_EQ(m.at("normalization").at("method"), "foe");
    EXPECT_EQ(m.at("map").at("method"), "authalic");
    EXPECT_EQ(m.at("map").at("final").at("flipped_triangles"), 0);
    EXPECT_EQ(m.at("fit").at("errors").size(), 9u);
    EXPECT_EQ(read_mesh(dir / "s.off").mesh.num_vertices(), 642);
    const std::string csv = slurp(dir / "m.csv");
    EXPECT_EQ(csv.rfind("l,m,x,y,z\n0,0,", 0), 0u) << csv.substr(0, 40);
    const auto report = nlohmann::json::parse(slurp(dir / "r.json"));
    const auto& errors = report.at("errors");
    EXPECT_LT(errors.back().at("mean_relative").get<double>(),
              errors.front().at("mean_relative").get<double>());
    EXPECT_NE(r.out.find("degree 8 model of 642 vertices"), std::string::npos) << r.out;
    // Per-vertex errors: one row per vertex, and their mean is the report's degree-8 mean.
    std::ifstream errors_csv(dir / "e.csv");
    std::string line;
    std::getline(errors_csv, line);
    EXPECT_EQ(line, "vertex,error");
    double sum = 0.0;
    int rows = 0;
    while (std::getline(errors_csv, line)) {
        sum += std::stod(line.substr(line.find(',') + 1));
        ++rows;
    }
    EXPECT_EQ(rows, 642);
    EXPECT_NEAR(sum / rows, errors.back().at("mean").get<double>(), 1e-12);
}

TEST(CliTest, SpharmReconstructAndDistanceWorkTogether) {
    const test::TempDir dir;
    const auto p = [&](const char* name) { return quote((dir / name).string()); };
    write_mesh(dir / "b.off", bumpy_ellipsoid());
    ASSERT_EQ(
        cald("map -q " + p("b.off") + " -o " + p("s.off") + " --report " + p("map.json")).code, 0);
    const Outcome fit = cald("spharm " + p("b.off") + " " + p("s.off") + " -o " + p("a.json") +
                             " --degree 10 --map-report " + p("map.json"));
    ASSERT_EQ(fit.code, 0) << fit.out << fit.err;
    EXPECT_EQ(nlohmann::json::parse(slurp(dir / "a.json")).at("map").at("method"), "authalic");
    // The same model again, but of the object moved and scaled: FOE removes that.
    TriMesh moved = bumpy_ellipsoid();
    moved.V = (moved.V * 2.0).rowwise() + Eigen::RowVector3d(5.0, -3.0, 1.0);
    write_mesh(dir / "moved.off", moved);
    ASSERT_EQ(cald("spharm -q " + p("moved.off") + " " + p("s.off") + " -o " + p("b.json") +
                   " --degree 10")
                  .code,
              0);
    const Outcome d = cald("distance --json " + p("a.json") + " " + p("b.json"));
    ASSERT_EQ(d.code, 0) << d.err;
    const auto j = nlohmann::json::parse(d.out);
    EXPECT_LT(j.at("rms").get<double>(), 1e-9);
    EXPECT_NEAR(j.at("rms").get<double>() * j.at("rms").get<double>(), j.at("msd").get<double>(),
                1e-15);
    // Unnormalised, the models are a translation apart and the distance says so.
    ASSERT_EQ(cald("spharm -q " + p("b.off") + " " + p("s.off") + " -o " + p("ua.json") +
                   " --degree 10 --normalize none")
                  .code,
              0);
    ASSERT_EQ(cald("spharm -q " + p("moved.off") + " " + p("s.off") + " -o " + p("ub.json") +
                   " --degree 10 --normalize none")
                  .code,
              0);
    const auto u =
        nlohmann::json::parse(cald("distance --json " + p("ua.json") + " " + p("ub.json")).out);
    EXPECT_GT(u.at("rms").get<double>(), 1.0);
    const Outcome mixed = cald("distance " + p("a.json") + " " + p("ub.json"));
    EXPECT_EQ(mixed.code, 0);
    EXPECT_NE(mixed.err.find("not normalised the same way"), std::string::npos) << mixed.err;

    const Outcome rec =
        cald("reconstruct " + p("a.json") + " -o " + p("rec.ply") + " --level 3 --degree 6");
    ASSERT_EQ(rec.code, 0) << rec.err;
    const TriMesh mesh = read_mesh(dir / "rec.ply").mesh;
    EXPECT_EQ(mesh.num_vertices(), 642);
    EXPECT_EQ(mesh.F, icosphere(3).F);
}

TEST(CliTest, SpharmRefusesMismatchedOrBadInputsAndWritesNothing) {
    const test::TempDir dir;
    const auto p = [&](const char* name) { return quote((dir / name).string()); };
    write_mesh(dir / "b.off", bumpy_ellipsoid());
    write_mesh(dir / "small.off", icosphere(2));
    // A sphere with another vertex count.
    Outcome r = cald("spharm " + p("b.off") + " " + p("small.off") + " -o " + p("m.json"));
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("162 vertices"), std::string::npos) << r.err;
    // A "sphere" that is the object itself.
    r = cald("spharm " + p("b.off") + " " + p("b.off") + " -o " + p("m.json"));
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("sphere vertex"), std::string::npos) << r.err;
    // A degree too high for the vertices.
    r = cald("spharm " + p("small.off") + " " + p("small.off") + " -o " + p("m.json") +
             " --degree 20");
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("441 coefficients"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "m.json"));
    // A missing output folder fails before any work.
    r = cald("spharm " + p("small.off") + " " + p("small.off") + " -o " + p("no/m.json"));
    EXPECT_EQ(r.code, 2) << r.err;
}

TEST(CliTest, ReconstructAndDistanceRefuseBadModelFiles) {
    const test::TempDir dir;
    const auto p = [&](const char* name) { return quote((dir / name).string()); };
    std::ofstream(dir / "junk.json") << "{\"format\": \"cald-spharm\", \"version\": 1, ";
    std::ofstream(dir / "rows.json")
        << R"({"format": "cald-spharm", "version": 1, "degree": 1, "normalization": null,
              "coefficients": [[0,0,0],[1,0,0],[0,1,0]]})";
    Outcome r = cald("reconstruct " + p("junk.json") + " -o " + p("out.off"));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("not valid JSON"), std::string::npos) << r.err;
    r = cald("distance " + p("rows.json") + " " + p("rows.json"));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("needs 4 coefficient rows, found 3"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.off"));
}

TEST(CliTest, RemeshWritesTheObjectOnAnIcosphereOrATemplate) {
    const test::TempDir dir;
    const auto p = [&](const char* name) { return quote((dir / name).string()); };
    write_mesh(dir / "b.off", bumpy_ellipsoid());
    ASSERT_EQ(cald("map -q " + p("b.off") + " -o " + p("s.off")).code, 0);
    Outcome r = cald("remesh " + p("b.off") + " " + p("s.off") + " -o " + p("r.ply") +
                     " --level 3 --report " + p("r.json"));
    ASSERT_EQ(r.code, 0) << r.err;
    const TriMesh remeshed = read_mesh(dir / "r.ply").mesh;
    EXPECT_EQ(remeshed.num_vertices(), 642);
    EXPECT_EQ(remeshed.F, icosphere(3).F);
    EXPECT_EQ(nlohmann::json::parse(slurp(dir / "r.json")).at("vertices"), 642);
    // A template of the user's: here the icosphere of level 2, written to a file.
    write_mesh(dir / "t.off", icosphere(2));
    r = cald("remesh -q " + p("b.off") + " " + p("s.off") + " -o " + p("t_out.off") +
             " --template " + p("t.off"));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(read_mesh(dir / "t_out.off").mesh.num_vertices(), 162);
    // A template that is not on the unit sphere is refused.
    write_mesh(dir / "notsphere.off", ellipsoid({2, 1, 1}, 1));
    r = cald("remesh " + p("b.off") + " " + p("s.off") + " -o " + p("x.off") + " --template " +
             p("notsphere.off"));
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("not 1"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "x.off"));
}

TEST(CliTest, RemeshInterpolatesPerVertexAttributes) {
    const test::TempDir dir;
    const auto p = [&](const char* name) { return quote((dir / name).string()); };
    // A scalar that is linear in x: interpolated on the remeshed surface it stays x there.
    const TriMesh b = bumpy_ellipsoid();
    VertexAttribute thickness{"thickness", Eigen::MatrixXd(b.V.col(0))};
    write_mesh(dir / "b.ply", b, {thickness});
    ASSERT_EQ(cald("map -q " + p("b.ply") + " -o " + p("s.off")).code, 0);
    Outcome r =
        cald("remesh -q " + p("b.ply") + " " + p("s.off") + " -o " + p("r.ply") + " --level 3");
    ASSERT_EQ(r.code, 0) << r.err;
    const LoadedMesh out = read_mesh(dir / "r.ply");
    ASSERT_EQ(out.attributes.size(), 1u);
    EXPECT_EQ(out.attributes[0].name, "thickness");
    ASSERT_EQ(out.attributes[0].values.rows(), 642);
    EXPECT_LT((out.attributes[0].values.col(0) - out.mesh.V.col(0)).cwiseAbs().maxCoeff(), 1e-6);
    // A format without attributes says what it leaves out.
    r = cald("remesh " + p("b.ply") + " " + p("s.off") + " -o " + p("r.off") + " --level 2");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("thickness left out"), std::string::npos) << r.err;
}

TEST(CliTest, MorphWritesNumberedFramesFromAToB) {
    const test::TempDir dir;
    const auto p = [&](const char* name) { return quote((dir / name).string()); };
    write_mesh(dir / "a.off", bumpy_ellipsoid());
    write_mesh(dir / "b.off", ellipsoid({1.0, 1.3, 1.6}, 3));
    ASSERT_EQ(cald("map -q " + p("a.off") + " -o " + p("sa.off")).code, 0);
    ASSERT_EQ(cald("map -q " + p("b.off") + " -o " + p("sb.off")).code, 0);
    const Outcome r = cald("morph " + p("a.off") + " " + p("sa.off") + " " + p("b.off") + " " +
                           p("sb.off") + " --frames 4 --level 2 -o " + p("frame_"));
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* f : {"frame_000.off", "frame_001.off", "frame_002.off", "frame_003.off"}) {
        EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "frame_004.off"));
    // Frame 0 is A remeshed and the last frame B remeshed, on the same template.
    ASSERT_EQ(
        cald("remesh -q " + p("a.off") + " " + p("sa.off") + " --level 2 -o " + p("ra.off")).code,
        0);
    EXPECT_LT((read_mesh(dir / "frame_000.off").mesh.V - read_mesh(dir / "ra.off").mesh.V)
                  .cwiseAbs()
                  .maxCoeff(),
              1e-9);
    EXPECT_EQ(read_mesh(dir / "frame_003.off").mesh.F, icosphere(2).F);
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

// cald geometry-image and geometry-image-mesh: the ellipsoid through its natural map (the
// icosphere it is scaled from) to images and back to a closed mesh.
TEST(CliTest, GeometryImageWritesItsFilesAndComesBackAsAClosedMesh) {
    const test::TempDir dir;
    const auto p = [&](const char* name) { return quote((dir / name).string()); };
    write_mesh(dir / "e.off", ellipsoid({1.0, 2.0, 3.0}, 2));
    write_mesh(dir / "s.off", icosphere(2));
    const Outcome r = cald("geometry-image " + p("e.off") + " " + p("s.off") + " --size 33 -o " +
                           p("g.png") + " --report " + p("r.json"));
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    for (const char* name : {"g.png", "g.json", "g.pfm", "g.normals.png", "r.json"}) {
        EXPECT_TRUE(std::filesystem::is_regular_file(dir / name)) << name;
    }
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                            std::filesystem::directory_iterator()),
              7);  // the two meshes and the five outputs, no temporary file left
    const auto j = nlohmann::json::parse(slurp(dir / "g.json"));
    EXPECT_EQ(j.at("format"), "cald-geometry-image");
    EXPECT_EQ(j.at("size"), 33);
    EXPECT_EQ(j.at("positions_png"), "g.png");
    EXPECT_EQ(j.at("normals_png"), "g.normals.png");
    EXPECT_NEAR(j.at("bounding_box").at("max").at(2).get<double>(), 3.0, 1e-12);  // +z sampled
    const int vertices = 33 * 33 - 2 * 33 + 3;
    for (const char* image : {"g.png", "g.pfm"}) {
        const Outcome back = cald("geometry-image-mesh " + p(image) + " -o " + p("back.ply"));
        ASSERT_EQ(back.code, 0) << image << back.out << back.err;
        const TriMesh mesh = read_mesh(dir / "back.ply").mesh;
        EXPECT_EQ(mesh.num_vertices(), vertices) << image;
        const Outcome check = cald("check " + p("back.ply"));
        EXPECT_EQ(check.code, 0) << image << check.out;
    }
    EXPECT_EQ(cald("geometry-image --help").code, 0);
    EXPECT_EQ(cald("geometry-image-mesh --help").code, 0);
}

TEST(CliTest, GeometryImageRefusesMissingInputsAndBadSizesAndWritesNothing) {
    const test::TempDir dir;
    const auto p = [&](const char* name) { return quote((dir / name).string()); };
    write_mesh(dir / "e.off", ellipsoid({1.0, 2.0, 3.0}, 2));
    write_mesh(dir / "s.off", icosphere(2));
    write_mesh(dir / "small.off", icosphere(1));
    const std::string inputs = p("e.off") + " " + p("s.off");
    Outcome r = cald("geometry-image " + p("e.off") + " " + p("none.off") + " -o " + p("g.png"));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("none.off"), std::string::npos) << r.err;
    for (const char* size : {"2", "5000", "-1", "x"}) {
        r = cald("geometry-image " + inputs + " --size " + size + " -o " + p("g.png"));
        EXPECT_EQ(r.code, 1) << size << r.err;
    }
    r = cald("geometry-image " + inputs + " --size 64 -o " + p("g.png"));
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("size 64 is even"), std::string::npos) << r.err;
    r = cald("geometry-image " + inputs + " -o " + p("g.jpg"));
    EXPECT_EQ(r.code, 1) << r.err;
    r = cald("geometry-image " + p("e.off") + " " + p("small.off") + " -o " + p("g.png"));
    EXPECT_EQ(r.code, 1) << r.err;
    r = cald("geometry-image " + inputs + " -o " + p("no/g.png"));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                            std::filesystem::directory_iterator()),
              3);

    // The way back: a missing sidecar, the normal image, a file that is no image.
    ASSERT_EQ(cald("geometry-image " + inputs + " --size 9 -q -o " + p("g.png")).code, 0);
    std::filesystem::copy_file(dir / "g.png", dir / "lone.png");
    r = cald("geometry-image-mesh " + p("lone.png") + " -o " + p("m.off"));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("lone.json"), std::string::npos) << r.err;
    r = cald("geometry-image-mesh " + p("g.normals.png") + " --sidecar " + p("g.json") + " -o " +
             p("m.off"));
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("normal image"), std::string::npos) << r.err;
    std::ofstream(dir / "junk.pfm") << "PF\n9 9\n-1\n";
    r = cald("geometry-image-mesh " + p("junk.pfm") + " -o " + p("m.off"));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("junk.pfm: truncated"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "m.off"));
}

}  // namespace
}  // namespace cald
