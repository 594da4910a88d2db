// cald morph A SPHERE_A B SPHERE_B --frames N -o PREFIX: two surfaces remeshed on one template
// and interpolated linearly (Shen & Makedon 2006, Section 3.3, Fig. 12).

#include <fmt/format.h>

#include <iostream>

#include "cald/core/errors.h"
#include "cald/io/files.h"
#include "cald/io/mesh_io.h"
#include "cald/remesh/remesh.h"
#include "commands.h"
#include "json_report.h"
#include "map_inputs.h"

namespace cald::app {

namespace {

struct MorphCommand {
    std::string a, sphere_a, b, sphere_b, prefix, template_path, report;
    std::string format = "off";
    int frames = 10;
    int level = 4;
    bool align = false;
    bool quiet = false;
};

int run_morph(const MorphCommand& c) {
    const int width = std::max(3, static_cast<int>(std::to_string(c.frames - 1).size()));
    const auto name = [&](int i) {
        return fmt::format("{}{:0{}}.{}", c.prefix, i, width, c.format);
    };
    (void)format_from_path(name(0));
    Vertices sa, sb;
    const TriMesh a = read_object_and_map(c.a, c.sphere_a, sa);
    const TriMesh b = read_object_and_map(c.b, c.sphere_b, sb);
    const TriMesh templ = template_sphere(c.template_path, c.level);
    const TriMesh ra = remesh(a, sa, templ).mesh;
    const TriMesh rb = remesh(b, sb, templ).mesh;
    // One frame in memory at a time: a fine template and many frames would not fit otherwise.
    const Vertices target = c.align ? rigid_align(rb.V, ra.V) : rb.V;
    nlohmann::ordered_json files = nlohmann::ordered_json::array();
    for (int i = 0; i < c.frames; ++i) {
        write_mesh(name(i), morph_frame(ra, target, i, c.frames));
        files.push_back(name(i));
    }
    if (!c.report.empty()) {
        nlohmann::ordered_json j;
        j["a"] = c.a;
        j["b"] = c.b;
        j["frames"] = files;
        j["vertices"] = templ.num_vertices();
        j["aligned"] = c.align;
        write_file_atomically(c.report, dump(j));
    }
    if (!c.quiet) {
        std::cout << fmt::format("wrote {} frames {} .. {} ({} vertices each)\n", c.frames, name(0),
                                 name(c.frames - 1), templ.num_vertices());
    }
    return exit_ok;
}

}  // namespace

void add_morph_command(CLI::App& app, Action& action) {
    auto c = std::make_shared<MorphCommand>();
    CLI::App* cmd =
        app.add_subcommand("morph", "Morph one surface into another through their spherical maps");
    cmd->add_option("a", c->a, "First mesh (frame 0)")->required();
    cmd->add_option("sphere_a", c->sphere_a, "Its spherical map")->required();
    cmd->add_option("b", c->b, "Second mesh (last frame)")->required();
    cmd->add_option("sphere_b", c->sphere_b, "Its spherical map")->required();
    cmd->add_option("-o,--output", c->prefix,
                    "Prefix of the frame files: PREFIX000.off, PREFIX001.off, ...")
        ->required();
    cmd->add_option("--frames", c->frames, "Number of frames, both inputs included")
        ->check(CLI::Range(2, 100000))
        ->capture_default_str();
    cmd->add_option("--format", c->format, "Extension of the frame files (any mesh format)")
        ->capture_default_str();
    auto* level = cmd->add_option("--level", c->level, "Icosphere subdivisions of the template")
                      ->check(CLI::Range(0, 10))
                      ->capture_default_str();
    cmd->add_option("--template", c->template_path, "A mesh on the unit sphere as template")
        ->excludes(level);
    cmd->add_flag("--align", c->align, "Move B rigidly onto A first (least squares, no scale)");
    cmd->add_option("--report", c->report, "Write a JSON report here");
    cmd->add_flag("-q,--quiet", c->quiet, "Print nothing but errors");
    cmd->callback([c, &action] { action = [c] { return run_morph(*c); }; });
}

}  // namespace cald::app
