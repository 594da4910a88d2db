// The cald program: parses the command line, runs one subcommand, and is the only place that
// catches exceptions, prints errors and picks the exit code:
//   0 ok, 1 usage, 2 I/O, 3 invalid mesh, 4 numerical failure.

#include <fmt/format.h>
#include <omp.h>

#include <CLI/CLI.hpp>

#include <iostream>

#include "cald/core/errors.h"
#include "commands.h"

int main(int argc, char** argv) {
    using namespace cald::app;
    CLI::App app{"cald: spherical mapping and SPHARM shape models for closed genus-zero surfaces"};
    app.set_version_flag("--version", "cald 0.1.0");
    app.require_subcommand(1);
    // OpenMP's own default is a thread per core. Several maps at once on one machine (a cohort's
    // jobs) each want --threads 1: on 2 cores, two 64k-vertex maps at once on two threads each
    // took 10.0 and 10.6 s, against 2.4 s alone, since libgomp's waiting threads spin on the
    // cores the others need. The output is the same for any count.
    int threads = 0;
    app.add_option("--threads", threads,
                   "OpenMP threads for the maps and fits (0: one per core, OpenMP's default); "
                   "1: all on one core, for each of several runs at once. The output is the "
                   "same for any count")
        ->check(CLI::Range(0, 4096));
    app.fallthrough();
    Action action;
    add_check_command(app, action);
    add_map_command(app, action);
    add_spharm_command(app, action);
    add_reconstruct_command(app, action);
    add_distance_command(app, action);
    add_shape_command(app, action);
    add_remesh_command(app, action);
    add_morph_command(app, action);
    add_geometry_image_command(app, action);
    add_repair_command(app, action);
    add_surface_command(app, action);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? exit_ok : exit_usage;
    }
    if (threads > 0) omp_set_num_threads(threads);
    try {
        return action ? action() : exit_usage;
    } catch (const cald::IoError& e) {
        std::cerr << "cald: error: " << e.what() << "\n";
        return exit_io;
    } catch (const cald::InvalidMeshError& e) {
        std::cerr << "cald: invalid mesh: " << e.what() << "\n";
        return exit_invalid_mesh;
    } catch (const cald::InvalidArgumentError& e) {
        std::cerr << "cald: invalid argument: " << e.what() << "\n";
        return exit_usage;
    } catch (const cald::NumericalError& e) {
        std::cerr << "cald: numerical failure: " << e.what() << "\n";
        return exit_numerical;
    } catch (const std::bad_alloc&) {
        std::cerr << "cald: out of memory\n";
        return exit_numerical;
    } catch (const std::exception& e) {
        std::cerr << "cald: internal error: " << e.what() << "\n";
        return exit_numerical;
    }
}
