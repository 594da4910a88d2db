#include "surface_runner.h"

#include <fmt/format.h>

#include <chrono>
#include <limits>

#include "cald/core/check.h"
#include "cald/core/errors.h"
#include "cald/core/subdivide.h"
#include "cald/repair/decimate.h"
#include "cald/volume/select.h"
#include "cald/volume/smooth.h"
#include "cald/volume/surface_nets.h"
#include "cald/volume/voxel_surface.h"
#include "json_report.h"

namespace cald::app {
namespace {

HandleRepair handle_repair(const std::string& name) {
    if (name == "auto") return HandleRepair::fewest_voxels;
    if (name == "cut") return HandleRepair::cut;
    if (name == "fill") return HandleRepair::fill;
    return HandleRepair::none;
}

nlohmann::ordered_json to_json(const MaskTopology& t) {
    return {{"voxels", t.voxels},
            {"components", t.components},
            {"cavities", t.cavities},
            {"handles", t.handles},
            {"euler_number", t.euler_number}};
}

nlohmann::ordered_json to_json(const TopologyRepairReport& r) {
    return {{"connectivity", "object 6-connected, background 26-connected"},
            {"before", to_json(r.before)},
            {"components_dropped", r.components_dropped},
            {"component_voxels_removed", r.component_voxels_removed},
            {"cavities_filled", r.cavities_filled},
            {"cavity_voxels_added", r.cavity_voxels_added},
            {"handles_found", r.handles_found},
            {"handle_method", r.handle_method},
            {"handle_voxels_removed", r.handle_voxels_removed},
            {"tunnel_voxels_added", r.tunnel_voxels_added},
            {"cut_would_change", r.cut_would_change},
            {"fill_would_change", r.fill_would_change},
            {"voxels_added", r.voxels_added},
            {"voxels_removed", r.voxels_removed},
            {"after", to_json(r.after)},
            {"notes", r.notes}};
}

std::string labels_text(const std::vector<std::int32_t>& labels) {
    if (labels.empty()) return "all non-zero voxels";
    std::string s = labels.size() == 1 ? "label " : "labels ";
    for (std::size_t i = 0; i < labels.size(); ++i) s += (i ? "+" : "") + std::to_string(labels[i]);
    return s;
}

std::string count(long long n, const char* one, const char* many = nullptr) {
    const std::string noun = n == 1 ? one : many ? many : std::string(one) + "s";
    return fmt::format("{} {}", n, noun);
}

std::string repair_text(const TopologyRepairReport& r) {
    const auto state = [](const MaskTopology& t) {
        return fmt::format("{}, {}, {}, Euler number {}", count(t.components, "component"),
                           count(t.cavities, "cavity", "cavities"), count(t.handles, "handle"),
                           t.euler_number);
    };
    std::string s = fmt::format("  topology: {} voxels, {}\n", r.before.voxels, state(r.before));
    if (r.components_dropped > 0)
        s += fmt::format("  kept the largest component, dropped {} ({})\n", r.components_dropped,
                         count(r.component_voxels_removed, "voxel"));
    if (r.cavities_filled > 0)
        s += fmt::format("  filled {} ({})\n", count(r.cavities_filled, "cavity", "cavities"),
                         count(r.cavity_voxels_added, "voxel"));
    if (r.handle_method == "cut")
        s += fmt::format("  cut {}: removed {}{}\n", count(r.handles_found, "handle"),
                         count(r.handle_voxels_removed, "voxel"),
                         r.fill_would_change >= 0
                             ? fmt::format(" (filling would have added {})", r.fill_would_change)
                             : "");
    else if (r.handle_method == "fill")
        s += fmt::format("  filled {}: added {}{}\n", count(r.handles_found, "tunnel"),
                         count(r.tunnel_voxels_added, "voxel"),
                         r.cut_would_change >= 0
                             ? fmt::format(" (cutting would have removed {})", r.cut_would_change)
                             : "");
    else if (r.handle_method == "left")
        s += fmt::format("  left {} (--handles none)\n", count(r.handles_found, "handle"));
    for (const std::string& note : r.notes) s += "  note: " + note + "\n";
    s += fmt::format("  repaired: {} voxels (+{} -{}), {}\n", r.after.voxels, r.voxels_added,
                     r.voxels_removed, state(r.after));
    return s;
}

}  // namespace

void add_surface_options(CLI::App& cmd, SurfaceRequest& r, const std::string& prefix) {
    cmd.add_option("--label", r.labels,
                   "Label(s) to extract; several make one object (default: the only label)");
    cmd.add_flag("--all-nonzero", r.all_nonzero, "One object from every voxel that is not 0");
    cmd.add_option("--threshold", r.threshold,
                   "Read a float image (probability map) as inside where value >= this");
    cmd.add_option("--" + prefix + "method", r.method,
                   "voxel: the voxel faces (Shen & Makedon Fig. 1); isosurface: surface nets "
                   "(smooth, within half a voxel of the mask)")
        ->check(CLI::IsMember({"voxel", "isosurface"}));
    cmd.add_option("--handles", r.handles,
                   "Remove handles by: auto (fewest voxels changed), cut, fill, none")
        ->check(CLI::IsMember({"auto", "cut", "fill", "none"}));
    cmd.add_flag("--keep-all-components", r.keep_all_components,
                 "Do not drop the components other than the largest");
    cmd.add_flag("--keep-cavities", r.keep_cavities, "Do not fill cavities");
    cmd.add_option("--" + prefix + "sweeps", r.nets_iterations,
                   "Surface-nets relaxation sweeps (isosurface)")
        ->check(CLI::Range(0, 10000));
    cmd.add_option("--smooth", r.smooth,
                   "Taubin lambda|mu smoothing iterations after extraction (keeps the volume)")
        ->check(CLI::Range(0, 100000));
    cmd.add_option("--min-vertices", r.min_vertices,
                   "Subdivide surfaces with fewer vertices than this (small structures)")
        ->check(CLI::Range(std::size_t{0}, std::size_t{1} << 30));
    cmd.add_option("--target-vertices", r.target_vertices,
                   "Decimate to about this many vertices (edge collapse; topology kept)")
        ->check(CLI::Range(std::size_t{4}, std::size_t{1} << 40));
}

bool is_label_map_path(const std::string& path) {
    const auto ends = [&](const std::string& suffix) {
        return path.size() >= suffix.size() &&
               path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    return ends(".nii") || ends(".nii.gz") || ends(".NII") || ends(".NII.GZ");
}

std::vector<std::int32_t> default_labels(const LoadedLabelMap& map, const SurfaceRequest& request,
                                         const std::string& path) {
    if (!request.labels.empty() || request.all_nonzero) return request.labels;
    const std::vector<LabelCount> counts = label_counts(map.map);
    if (counts.empty())
        throw InvalidMeshError(path + ": every voxel is 0; there is no object to extract" +
                               (request.threshold ? " (is the threshold too high?)" : ""));
    if (counts.size() == 1) return {counts[0].label};
    std::string listed;
    for (std::size_t i = 0; i < counts.size() && i < 10; ++i)
        listed += fmt::format("{}{} ({} voxels)", i ? ", " : "", counts[i].label, counts[i].voxels);
    if (counts.size() > 10) listed += fmt::format(", ... ({} labels in all)", counts.size());
    throw InvalidArgumentError(
        fmt::format("{} has {} labels: {}; choose one with --label N (several: --label N "
                    "--label M), or use --all-labels for one surface per label, or "
                    "--all-nonzero for one object",
                    path, counts.size(), listed));
}

SurfaceRun extract_surface(const LoadedLabelMap& loaded, const std::vector<std::int32_t>& labels,
                           const SurfaceRequest& request) {
    const auto start = std::chrono::steady_clock::now();
    const auto elapsed = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    const BinaryMask mask =
        labels.empty() ? select_nonzero(loaded.map) : select_labels(loaded.map, labels);

    TopologyRepairOptions options;
    options.keep_largest_component = !request.keep_all_components;
    options.fill_cavities = !request.keep_cavities;
    options.handles = handle_repair(request.handles);
    TopologyRepairResult repaired = repair_topology(mask, options);
    const double seconds_repair = elapsed();

    const VoxelSurface voxels = voxel_surface(repaired.mask);
    TriMesh mesh = voxels.mesh;
    if (request.method == "isosurface") {
        SurfaceNetsOptions nets;
        nets.iterations = request.nets_iterations;
        mesh = surface_nets(voxels, repaired.mask.grid, nets);
    }
    const Eigen::Index extracted_vertices = mesh.num_vertices();
    const double seconds_extract = elapsed() - seconds_repair;
    if (request.smooth > 0) {
        TaubinOptions taubin;
        taubin.iterations = request.smooth;
        mesh = taubin_smooth(mesh, taubin);
    }
    if (request.target_vertices > 0 &&
        static_cast<std::size_t>(mesh.num_vertices()) > request.target_vertices) {
        DecimateOptions d;
        d.target_vertices = request.target_vertices;
        mesh = decimate(mesh, d);
    }
    const Eigen::Index before_refine = mesh.num_vertices();
    // An explicit --target-vertices below the floor wins: the user asked for a coarse mesh.
    const std::size_t floor = request.target_vertices > 0
                                  ? std::min(request.min_vertices, request.target_vertices)
                                  : request.min_vertices;
    if (floor > 0 && static_cast<std::size_t>(mesh.num_vertices()) < floor) {
        mesh = refine_mesh(mesh, std::numeric_limits<double>::infinity(),
                           static_cast<Eigen::Index>(floor), 6);
        // Subdivision leaves the new vertices on the old flat faces, which the map handles
        // badly (a 10-voxel label: 121 flipped triangles, 0 once smoothed); round them off.
        TaubinOptions taubin;
        taubin.iterations = 20;
        mesh = taubin_smooth(mesh, taubin);
    }
    const double seconds_total = elapsed();

    const MeshReport check = check_mesh(mesh);
    SurfaceRun run;
    run.summary =
        fmt::format("{}: {} voxels of {} mm\n", labels_text(labels), repaired.report.before.voxels,
                    fmt::format("{:.3g} x {:.3g} x {:.3g}", loaded.info.spacing[0],
                                loaded.info.spacing[1], loaded.info.spacing[2]));
    run.summary += repair_text(repaired.report);
    run.summary += fmt::format(
        "  surface: {} ({} voxel faces{}{}{}), {} vertices{}{}, {} faces, genus {}\n",
        request.method == "voxel" ? "voxel faces" : "surface nets", voxels.voxel_faces,
        voxels.split_corners ? fmt::format(", {} split corners", voxels.split_corners) : "",
        voxels.split_edges ? fmt::format(", {} split edges", voxels.split_edges) : "",
        voxels.tube_corners ? fmt::format(", {} open corners", voxels.tube_corners) : "",
        extracted_vertices, request.smooth ? fmt::format(", smoothed {}x", request.smooth) : "",
        before_refine != extracted_vertices ? fmt::format(", decimated to {}", before_refine)
        : mesh.num_vertices() != before_refine
            ? fmt::format(", subdivided to {}", mesh.num_vertices())
            : "",
        mesh.num_faces(), check.genus ? std::to_string(*check.genus) : "n/a");

    nlohmann::ordered_json j;
    j["labels"] = labels;
    j["all_nonzero"] = labels.empty();
    j["topology_repair"] = to_json(repaired.report);
    j["surface"] = {
        {"method", request.method},
        {"voxel_faces", voxels.voxel_faces},
        {"split_corners", voxels.split_corners},
        {"split_edges", voxels.split_edges},
        {"open_corners", voxels.tube_corners},
        {"surface_nets_sweeps", request.method == "isosurface" ? request.nets_iterations : 0},
        {"extracted_vertices", extracted_vertices},
        {"taubin_iterations", request.smooth},
        {"target_vertices", request.target_vertices},
        {"vertices", mesh.num_vertices()},
        {"faces", mesh.num_faces()}};
    j["check"] = app::to_json(check);
    j["seconds"] = {
        {"repair", seconds_repair}, {"extract", seconds_extract}, {"total", seconds_total}};
    if (!check.can_map_to_sphere) {
        std::string why = check.problems.empty() ? "" : check.problems.front().message;
        throw InvalidMeshError(fmt::format(
            "the surface of {} cannot be mapped to the sphere: {}{}", labels_text(labels), why,
            repaired.report.handle_method == "left" || request.keep_all_components ||
                    request.keep_cavities
                ? " (a repair step was switched off; run without --handles none, "
                  "--keep-all-components and --keep-cavities)"
                : ""));
    }
    run.mesh = std::move(mesh);
    run.repaired = std::move(repaired.mask);
    run.repair = repaired.report;
    run.report = std::move(j);
    return run;
}

}  // namespace cald::app
