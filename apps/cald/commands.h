#pragma once
// Each subcommand registers itself on the CLI11 app and leaves behind the action to run.
// Only main.cpp catches exceptions, prints errors and chooses the exit code.

#include <functional>

#include <CLI/CLI.hpp>

namespace cald::app {

/// Exit codes of the cald program.
enum ExitCode : int {
    exit_ok = 0,
    exit_usage = 1,
    exit_io = 2,
    exit_invalid_mesh = 3,
    exit_numerical = 4,
};

/// What a subcommand does once its options are parsed; returns the exit code.
using Action = std::function<int()>;

void add_check_command(CLI::App& app, Action& action);
void add_map_command(CLI::App& app, Action& action);
void add_spharm_command(CLI::App& app, Action& action);
void add_shape_command(CLI::App& app, Action& action);
void add_reconstruct_command(CLI::App& app, Action& action);
void add_distance_command(CLI::App& app, Action& action);
void add_remesh_command(CLI::App& app, Action& action);
void add_morph_command(CLI::App& app, Action& action);
void add_repair_command(CLI::App& app, Action& action);
void add_surface_command(CLI::App& app, Action& action);
/// geometry-image and geometry-image-mesh.
void add_geometry_image_command(CLI::App& app, Action& action);

}  // namespace cald::app
