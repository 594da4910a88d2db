#include "model_builder.h"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/io/files.h"
#include "cald/io/mesh_io.h"
#include "cald/sh/normalize.h"
#include "cald/sh/spharm.h"
#include "commands.h"
#include "json_report.h"

namespace cald::app {

void add_model_options(CLI::App& command, ModelRequest& request) {
    command.add_option("-o,--output", request.output, "Model file to write (JSON)")->required();
    command.add_option("--degree", request.degree, "Degree L of the expansion")
        ->check(CLI::Range(0, 200))
        ->capture_default_str();
    command
        .add_option("--normalize", request.normalize,
                    "foe: first-order ellipsoid alignment, centring and unit surface area "
                    "(Brechbuehler 1995); none: as fitted")
        ->check(CLI::IsMember({"foe", "none"}))
        ->capture_default_str();
    command.add_flag(
        "--area-weighted", request.area_weighted,
        "Weight vertices by their share of the sphere's area (L2 fit over the sphere)");
    command.add_option("--csv", request.csv, "Also write the coefficients as CSV (l,m,x,y,z)");
    command.add_option("--vertex-errors", request.vertex_errors,
                       "Write each vertex's distance to the model (at --degree) as CSV "
                       "(vertex,error), object units");
    command.add_option("--report", request.report, "Write a JSON report of the fit here");
    command.add_flag("-q,--quiet", request.quiet, "Print nothing but errors");
}

void check_model_outputs(const ModelRequest& request) {
    if (request.degree < 1 && request.normalize == "foe") {
        throw InvalidArgumentError(
            "--normalize foe needs --degree 1 or more (the first-order ellipsoid is the degree-1 "
            "part); use --normalize none for a degree-0 model");
    }
    for (const std::string& path :
         {request.output, request.csv, request.report, request.vertex_errors}) {
        if (path.empty()) continue;
        const std::filesystem::path p(path);
        const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : ".";
        if (!std::filesystem::is_directory(dir)) {
            throw IoError("cannot write " + path + ": folder " + dir.string() + " does not exist");
        }
    }
}

int build_model(const ModelRequest& request, const TriMesh& object, const Vertices& sphere,
                SpharmProvenance provenance, double seconds_before) {
    const auto start = std::chrono::steady_clock::now();
    const auto since = [&](auto from) {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - from).count();
    };
    SpharmFitOptions fit_options;
    fit_options.degree = request.degree;
    fit_options.area_weighted = request.area_weighted;
    const SpharmFit fit = spharm_fit(object, sphere, fit_options);
    const double seconds_fit = since(start);
    const auto normalize_start = std::chrono::steady_clock::now();
    SpharmDocument document;
    document.model = request.normalize == "foe" ? foe_normalize(fit.model) : fit.model;
    const double seconds_normalize = since(normalize_start);
    provenance.vertices = object.num_vertices();
    provenance.faces = object.num_faces();
    provenance.area_weighted = fit.area_weighted;
    provenance.condition = fit.condition;
    provenance.errors = fit.errors;
    document.provenance = std::move(provenance);

    write_spharm(request.output, document);
    if (!request.vertex_errors.empty()) {
        // At the fitted model, before normalisation: distances in the object's own units.
        const Vertices fitted = spharm_evaluate(fit.model, sphere);
        std::string csv = "vertex,error\n";
        for (Eigen::Index v = 0; v < object.num_vertices(); ++v) {
            csv += fmt::format("{},{:.17g}\n", v, (fitted.row(v) - object.V.row(v)).norm());
        }
        write_file_atomically(request.vertex_errors, csv);
    }
    if (!request.csv.empty()) write_file_atomically(request.csv, spharm_to_csv(document.model));

    const double diagonal = bounding_box_diagonal(object);
    if (!request.report.empty()) {
        nlohmann::ordered_json j;
        j["output"] = request.output;
        j["degree"] = request.degree;
        j["vertices"] = object.num_vertices();
        j["area_weighted"] = fit.area_weighted;
        j["condition"] = fit.condition;
        j["bounding_box_diagonal"] = diagonal;
        nlohmann::ordered_json errors = nlohmann::ordered_json::array();
        for (const DegreeError& e : fit.errors) {
            errors.push_back({{"degree", e.degree},
                              {"mean", e.mean},
                              {"rms", e.rms},
                              {"max", e.max},
                              {"max_vertex", e.max_vertex},
                              {"mean_relative", diagonal > 0 ? e.mean / diagonal : 0.0}});
        }
        j["errors"] = errors;
        nlohmann::ordered_json warnings = nlohmann::ordered_json::array();
        if (document.model.normalization) {
            for (const std::string& w : document.model.normalization->warnings)
                warnings.push_back(w);
        }
        j["warnings"] = warnings;
        j["seconds"] = {{"before", seconds_before},
                        {"fit", seconds_fit},
                        {"normalize", seconds_normalize},
                        {"total", seconds_before + since(start)}};
        write_file_atomically(request.report, dump(j));
    }
    if (document.model.normalization) {
        for (const std::string& w : document.model.normalization->warnings) {
            std::cerr << "cald: warning: " << w << "\n";
        }
    }
    if (!request.quiet) {
        std::cout << fmt::format("degree {} model of {} vertices (condition {:.3g}){}\n",
                                 request.degree, object.num_vertices(), fit.condition,
                                 request.normalize == "foe" ? ", FOE-normalised" : "");
        std::cout
            << "  distance from the original at its vertices, model truncated at each degree:\n"
               "  degree         mean         rms          max   (mean, % of bbox diagonal)\n";
        for (const DegreeError& e : fit.errors) {
            const int l = e.degree;
            // Every degree up to 10, then every fifth, and the last: enough to see convergence.
            if (l > 10 && l % 5 != 0 && l != request.degree) continue;
            std::cout << fmt::format("  {:>6}   {:>10.4g}  {:>10.4g}   {:>10.4g}   ({:.3f}%)\n", l,
                                     e.mean, e.rms, e.max, 100.0 * e.mean / diagonal);
        }
        std::cout << fmt::format("  wrote {} in {:.2f} s\n", request.output,
                                 seconds_before + since(start));
    }
    return exit_ok;
}

}  // namespace cald::app
