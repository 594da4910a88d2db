// cald surface LABELMAP -o MESH: from a segmentation (NIfTI label map or mask) to a closed
// genus-zero surface cald can map, with a report of every voxel the repair changed.

#include <fmt/format.h>

#include <iostream>

#include "cald/core/errors.h"
#include "cald/io/files.h"
#include "cald/io/mesh_io.h"
#include "cald/volume/select.h"
#include "commands.h"
#include "json_report.h"
#include "surface_runner.h"

namespace cald::app {
namespace {

struct SurfaceCommand {
    std::string input;
    std::string output;
    std::string mask_output;
    std::string report;
    bool all_labels = false;
    bool json = false;
    bool quiet = false;
    SurfaceRequest request;
};

std::string with_label(const std::string& pattern, std::int32_t label) {
    std::string s = pattern;
    const std::string key = "{label}";
    for (std::size_t at = s.find(key); at != std::string::npos; at = s.find(key))
        s.replace(at, key.size(), std::to_string(label));
    return s;
}

nlohmann::ordered_json volume_json(const LoadedLabelMap& m) {
    nlohmann::ordered_json affine = nlohmann::ordered_json::array();
    for (int r = 0; r < 4; ++r)
        affine.push_back({m.map.grid.index_to_world(r, 0), m.map.grid.index_to_world(r, 1),
                          m.map.grid.index_to_world(r, 2), m.map.grid.index_to_world(r, 3)});
    return {{"format", m.info.format},         {"gzipped", m.info.gzipped},
            {"datatype", m.info.datatype},     {"size", m.map.grid.size},
            {"spacing", m.info.spacing},       {"affine_source", m.info.affine_source},
            {"index_to_world", affine},        {"sform_code", m.info.sform_code},
            {"qform_code", m.info.qform_code}, {"notes", m.info.notes}};
}

int run_surface(SurfaceCommand& c) {
    const bool pattern = c.output.find("{label}") != std::string::npos;
    if (c.all_labels && !pattern)
        throw InvalidArgumentError(
            "--all-labels writes one surface per label: put {label} in "
            "the output name, e.g. -o out/structure_{label}.off");
    if (c.all_labels && !c.mask_output.empty() &&
        c.mask_output.find("{label}") == std::string::npos)
        throw InvalidArgumentError("--all-labels with --mask-out: put {label} in the mask name");
    if (c.all_labels && (!c.request.labels.empty() || c.request.all_nonzero))
        throw InvalidArgumentError("--all-labels cannot be combined with --label or --all-nonzero");
    // Fail on the output names before any work.
    (void)format_from_path(with_label(c.output, 1));
    if (!c.mask_output.empty() && !is_label_map_path(c.mask_output))
        throw IoError("--mask-out " + c.mask_output +
                      ": the repaired mask is written as NIfTI; "
                      "name it .nii or .nii.gz");

    VolumeReadOptions read;
    read.threshold = c.request.threshold;
    const LoadedLabelMap loaded = read_label_map(c.input, read);

    std::vector<std::vector<std::int32_t>> selections;
    if (c.all_labels) {
        for (const LabelCount& l : label_counts(loaded.map)) selections.push_back({l.label});
        if (selections.empty())
            throw InvalidMeshError(c.input + ": every voxel is 0; there is no label to extract");
    } else {
        selections.push_back(default_labels(loaded, c.request, c.input));
    }

    nlohmann::ordered_json report;
    report["input"] = c.input;
    report["volume"] = volume_json(loaded);
    report["surfaces"] = nlohmann::ordered_json::array();
    int failed = 0;
    std::string first_failure;
    for (const auto& labels : selections) {
        const std::int32_t key = labels.empty() ? 0 : labels.front();
        const std::string out = pattern ? with_label(c.output, key) : c.output;
        nlohmann::ordered_json entry;
        try {
            SurfaceRun run = extract_surface(loaded, labels, c.request);
            write_mesh(out, run.mesh);
            std::string mask_out;
            if (!c.mask_output.empty()) {
                mask_out = c.all_labels ? with_label(c.mask_output, key) : c.mask_output;
                VolumeWriteOptions w;
                if (loaded.info.sform_code > 0) w.xform_code = loaded.info.sform_code;
                write_label_map(mask_out,
                                LabelMap{run.repaired.grid,
                                         std::vector<std::int32_t>(run.repaired.inside.begin(),
                                                                   run.repaired.inside.end())},
                                w);
            }
            entry = std::move(run.report);
            entry["output"] = out;
            if (!mask_out.empty()) entry["mask_output"] = mask_out;
            if (!c.quiet && !c.json) std::cout << run.summary << "  wrote " << out << "\n";
        } catch (const InvalidMeshError& e) {
            // One bad label must not stop a batch over an atlas: report it and go on.
            if (!c.all_labels) throw;
            ++failed;
            if (first_failure.empty()) first_failure = e.what();
            entry["labels"] = labels;
            entry["error"] = e.what();
            std::cerr << "cald: label " << key << ": " << e.what() << "\n";
        }
        report["surfaces"].push_back(std::move(entry));
    }
    report["failed"] = failed;
    if (!c.report.empty()) write_file_atomically(c.report, dump(report));
    if (c.json) std::cout << dump(report);
    if (failed > 0) {
        std::cerr << fmt::format("cald: {} of {} labels gave no surface; the first: {}\n", failed,
                                 selections.size(), first_failure);
        return exit_invalid_mesh;
    }
    return exit_ok;
}

}  // namespace

void add_surface_command(CLI::App& app, Action& action) {
    auto c = std::make_shared<SurfaceCommand>();
    CLI::App* cmd = app.add_subcommand(
        "surface",
        "Label map (NIfTI .nii/.nii.gz) to a closed genus-zero surface: select, repair the "
        "voxel topology, extract, smooth, decimate");
    cmd->add_option("labelmap", c->input, "Label map or mask (.nii, .nii.gz; NIfTI-1 or -2)")
        ->required();
    cmd->add_option("-o,--output", c->output,
                    "Output mesh (.off .obj .ply .stl .vtk .gii ...); with --all-labels a "
                    "pattern containing {label}")
        ->required();
    cmd->add_flag("--all-labels", c->all_labels, "One surface per label of a multi-label map");
    add_surface_options(*cmd, c->request, "");
    cmd->add_option("--mask-out", c->mask_output,
                    "Also write the repaired mask (NIfTI; {label} with --all-labels)");
    cmd->add_option("--report", c->report, "Write the JSON report of every change here");
    cmd->add_flag("--json", c->json, "Print the JSON report instead of the summary");
    cmd->add_flag("-q,--quiet", c->quiet, "Print nothing but errors");
    cmd->callback([c, &action] { action = [c] { return run_surface(*c); }; });
}

}  // namespace cald::app
