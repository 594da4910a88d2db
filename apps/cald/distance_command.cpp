// cald distance A.json B.json: mean squared distance between two SPHARM models from their
// coefficients (Shen & Makedon 2006, Section 3.2).

#include <fmt/format.h>

#include <iostream>

#include "cald/io/files.h"
#include "cald/io/spharm_io.h"
#include "cald/sh/distance.h"
#include "commands.h"
#include "json_report.h"

namespace cald::app {
namespace {

struct DistanceCommand {
    std::string a, b;
    int degree = -1;
    bool json = false;
    std::string report;
};

std::string normalization_name(const SpharmModel& m) {
    if (!m.normalization) return "none";
    const FoeNormalization& n = *m.normalization;
    return fmt::format("foe(translation {}, rotation {}, scale {}{})", n.translation_applied,
                       n.rotation_applied, to_string(n.scale_mode),
                       n.orientation_reversed ? ", orientation reversed" : "");
}

int run_distance(const DistanceCommand& c) {
    const SpharmDocument a = read_spharm(c.a);
    const SpharmDocument b = read_spharm(c.b);
    const SpharmDistance d = spharm_distance(a.model, b.model, c.degree);
    std::vector<std::string> warnings;
    const std::string na = normalization_name(a.model), nb = normalization_name(b.model);
    if (na != nb) {
        warnings.push_back(fmt::format(
            "the models are not normalised the same way ({}: {}; {}: {}): the distance mixes "
            "pose and shape",
            c.a, na, c.b, nb));
    }
    if (a.model.degree != b.model.degree && d.degree > std::min(a.model.degree, b.model.degree)) {
        warnings.push_back(
            fmt::format("degrees differ ({} and {}): the missing coefficients count as zero",
                        a.model.degree, b.model.degree));
    }
    nlohmann::ordered_json j;
    j["a"] = c.a;
    j["b"] = c.b;
    j["degree"] = d.degree;
    j["msd"] = d.msd;
    j["rms"] = d.rms;
    j["warnings"] = warnings;
    if (!c.report.empty()) write_file_atomically(c.report, dump(j));
    for (const std::string& w : warnings) std::cerr << "cald: warning: " << w << "\n";
    if (c.json) {
        std::cout << dump(j);
    } else {
        std::cout << fmt::format("msd {:.10g}  rms {:.10g}  (degree {})\n", d.msd, d.rms, d.degree);
    }
    return exit_ok;
}

}  // namespace

void add_distance_command(CLI::App& app, Action& action) {
    auto c = std::make_shared<DistanceCommand>();
    CLI::App* cmd = app.add_subcommand(
        "distance", "Mean squared distance between two SPHARM models (from coefficients)");
    cmd->add_option("a", c->a, "First model file")->required();
    cmd->add_option("b", c->b, "Second model file")->required();
    cmd->add_option("--degree", c->degree, "Compare up to this degree (default: the larger)")
        ->check(CLI::Range(0, 200));
    cmd->add_flag("--json", c->json, "Print JSON ({\"msd\", \"rms\", ...}) instead of text");
    cmd->add_option("--report", c->report, "Also write the JSON here");
    cmd->callback([c, &action] { action = [c] { return run_distance(*c); }; });
}

}  // namespace cald::app
