#pragma once
// Fitting, normalising and writing a SPHARM model for a command: shared by `cald spharm` (mesh
// and sphere from files) and `cald shape` (check, map and model in one go).

#include <string>

#include <CLI/CLI.hpp>

#include "cald/io/spharm_io.h"

namespace cald::app {

struct ModelRequest {
    std::string output;         ///< model file (.json; .csv writes the CSV export only)
    std::string csv;            ///< optional CSV export beside the model
    std::string report;         ///< optional JSON report
    std::string vertex_errors;  ///< optional CSV: per-vertex distance to the model
    std::string normalize = "foe";
    bool area_weighted = false;
    int degree = 15;
    bool quiet = false;
};

/// Registers --degree, --normalize, --area-weighted, --csv, --vertex-errors, -o and --report.
void add_model_options(CLI::App& command, ModelRequest& request);

/// Fails on the output names before any work is done.
void check_model_outputs(const ModelRequest& request);

/// Fits (eq. 17), normalises (FOE unless "none"), writes the model, the CSV and the report, and
/// prints the reconstruction error per degree. `report` holds what the caller already knows
/// (the map's part) and is completed here.
int build_model(const ModelRequest& request, const TriMesh& object, const Vertices& sphere,
                SpharmProvenance provenance, double seconds_before);

}  // namespace cald::app
