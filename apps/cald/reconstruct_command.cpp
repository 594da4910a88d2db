// cald reconstruct MODEL.json -o MESH: a SPHARM model evaluated on an icosahedral sphere
// (Shen & Makedon 2006, Section 3.1, eq. 17, truncated at any degree).

#include <fmt/format.h>

#include <iostream>

#include "cald/core/errors.h"
#include "cald/io/files.h"
#include "cald/io/mesh_io.h"
#include "cald/io/spharm_io.h"
#include "cald/sh/spharm.h"
#include "commands.h"
#include "json_report.h"

namespace cald::app {
namespace {

struct ReconstructCommand {
    std::string model;
    std::string output;
    std::string report;
    int degree = -1;
    int level = 4;
    bool quiet = false;
};

int run_reconstruct(const ReconstructCommand& c) {
    (void)format_from_path(c.output);
    const SpharmDocument document = read_spharm(c.model);
    if (c.degree > document.model.degree) {
        throw InvalidArgumentError(
            fmt::format("reconstruct: --degree {} is above the model's degree {} ({})", c.degree,
                        document.model.degree, c.model));
    }
    const TriMesh mesh = spharm_reconstruct(document.model, c.level, c.degree);
    write_mesh(c.output, mesh);
    if (!c.report.empty()) {
        nlohmann::ordered_json j;
        j["model"] = c.model;
        j["output"] = c.output;
        j["degree"] = c.degree < 0 ? document.model.degree : c.degree;
        j["level"] = c.level;
        j["vertices"] = mesh.num_vertices();
        j["faces"] = mesh.num_faces();
        write_file_atomically(c.report, dump(j));
    }
    if (!c.quiet) {
        std::cout << fmt::format("{}: degree {} on icosphere level {}: {} vertices, {} faces\n",
                                 c.output, c.degree < 0 ? document.model.degree : c.degree, c.level,
                                 mesh.num_vertices(), mesh.num_faces());
    }
    return exit_ok;
}

}  // namespace

void add_reconstruct_command(CLI::App& app, Action& action) {
    auto c = std::make_shared<ReconstructCommand>();
    CLI::App* cmd = app.add_subcommand(
        "reconstruct", "Surface of a SPHARM model on an icosahedral sphere (shared connectivity)");
    cmd->add_option("model", c->model, "Model file (cald spharm / cald shape)")->required();
    cmd->add_option("-o,--output", c->output, "Mesh to write (any format cald writes)")->required();
    cmd->add_option("--degree", c->degree, "Truncate at this degree (default: the model's)")
        ->check(CLI::Range(0, 200));
    cmd->add_option("--level", c->level,
                    "Icosphere subdivisions: 10 * 4^level + 2 vertices (4: 2562)")
        ->check(CLI::Range(0, 9))
        ->capture_default_str();
    cmd->add_option("--report", c->report, "Write a JSON report here");
    cmd->add_flag("-q,--quiet", c->quiet, "Print nothing but errors");
    cmd->callback([c, &action] { action = [c] { return run_reconstruct(*c); }; });
}

}  // namespace cald::app
