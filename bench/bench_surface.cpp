// From label maps to mapped surfaces: every label of every volume in ../shared/data/volumes,
// through the same steps as `cald surface` (select, voxel topology repair, extraction, decimation,
// check) and then the spherical map (authalic by default, as `cald map`; --map-method cald for
// the paper's), with quality and time side by side.
//
//   build/release/bench/bench_surface [--volumes DIR] [--only NAME] [--method isosurface|voxel]
//                                     [--target-vertices 3000] [--min-vertices 1000]
//                                     [--max-labels N] [--no-map] [--map-method authalic|cald]
//                                     [--markdown OUT.md]
// One row per (file, label); binary masks have one label. The summary counts the labels whose
// surface passes check_mesh and the ones whose map has flipped triangles.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "cald/core/check.h"
#include "cald/core/genus_zero_mesh.h"
#include "cald/core/subdivide.h"
#include "cald/io/volume_io.h"
#include "cald/param/authalic.h"
#include "cald/param/cald.h"
#include "cald/repair/decimate.h"
#include "cald/volume/select.h"
#include "cald/volume/smooth.h"
#include "cald/volume/surface_nets.h"
#include "cald/volume/topology_repair.h"
#include "cald/volume/voxel_surface.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string stem(const std::filesystem::path& p) {
    std::string s = p.filename().string();
    for (const char* ext : {".gz", ".nii"})
        if (s.ends_with(ext)) s.resize(s.size() - std::string(ext).size());
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    const std::filesystem::path source = CALD_SOURCE_DIR;
    std::filesystem::path dir = source / ".." / "shared" / "data" / "volumes";
    std::string only, method = "isosurface", markdown_path, map_method = "authalic";
    std::size_t target = 3000, max_labels = 0, min_vertices = 1000;
    bool map = true;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--volumes" && i + 1 < argc)
            dir = argv[++i];
        else if (a == "--only" && i + 1 < argc)
            only = argv[++i];
        else if (a == "--method" && i + 1 < argc)
            method = argv[++i];
        else if (a == "--target-vertices" && i + 1 < argc)
            target = std::stoul(argv[++i]);
        else if (a == "--min-vertices" && i + 1 < argc)
            min_vertices = std::stoul(argv[++i]);
        else if (a == "--max-labels" && i + 1 < argc)
            max_labels = std::stoul(argv[++i]);
        else if (a == "--no-map")
            map = false;
        else if (a == "--map-method" && i + 1 < argc &&
                 (std::string(argv[i + 1]) == "authalic" || std::string(argv[i + 1]) == "cald"))
            map_method = argv[++i];
        else if (a == "--markdown" && i + 1 < argc)
            markdown_path = argv[++i];
        else {
            std::fprintf(stderr,
                         "usage: bench_surface [--volumes DIR] [--only NAME] [--method "
                         "isosurface|voxel] [--target-vertices N] [--min-vertices N] [--max-labels "
                         "N] [--no-map] [--map-method authalic|cald] "
                         "[--markdown OUT.md]\n");
            return 1;
        }
    }
    std::vector<std::filesystem::path> files;
    if (std::filesystem::is_directory(dir))
        for (const auto& e : std::filesystem::directory_iterator(dir))
            if (e.is_regular_file() && e.path().string().find(".nii") != std::string::npos)
                files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) {
        std::printf("bench_surface: no volumes in %s\n", dir.string().c_str());
        return 0;
    }

    std::string md;
    const auto emit = [&](const std::string& line) {
        std::printf("%s\n", line.c_str());
        std::fflush(stdout);
        md += line + "\n";
    };
    emit(
        "| volume | label | voxels | comps | cavities | handles | repair | +vox | -vox | "
        "Euler | extracted V | V | check | Ca | Cs | flips | repair s | extract s | decimate s "
        "| map s |");
    emit("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    int rows = 0, passed = 0, mapped = 0, with_flips = 0, failed = 0;
    double total_surface = 0.0, total_map = 0.0;
    char buf[1024];
    for (const auto& path : files) {
        const std::string name = stem(path);
        if (!only.empty() && name.find(only) == std::string::npos) continue;
        cald::LoadedLabelMap loaded;
        try {
            loaded = cald::read_label_map(path);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
            ++failed;
            continue;
        }
        std::vector<cald::LabelCount> labels = cald::label_counts(loaded.map);
        if (max_labels > 0 && labels.size() > max_labels) labels.resize(max_labels);
        for (const cald::LabelCount& label : labels) {
            ++rows;
            try {
                auto t = Clock::now();
                const cald::BinaryMask mask = cald::select_labels(loaded.map, {label.label});
                const cald::TopologyRepairResult repaired = cald::repair_topology(mask);
                const double repair_s = seconds_since(t);
                t = Clock::now();
                const cald::VoxelSurface voxels = cald::voxel_surface(repaired.mask);
                cald::TriMesh mesh = method == "voxel"
                                         ? voxels.mesh
                                         : cald::surface_nets(voxels, repaired.mask.grid);
                const double extract_s = seconds_since(t);
                const auto extracted = mesh.num_vertices();
                t = Clock::now();
                if (target > 0 && static_cast<std::size_t>(mesh.num_vertices()) > target)
                    mesh = cald::decimate(mesh, {target});
                const std::size_t floor =
                    target > 0 ? std::min(min_vertices, target) : min_vertices;
                if (static_cast<std::size_t>(mesh.num_vertices()) < floor) {
                    mesh = cald::refine_mesh(mesh, std::numeric_limits<double>::infinity(),
                                             static_cast<Eigen::Index>(floor), 6);
                    cald::TaubinOptions taubin;  // as cald surface does
                    taubin.iterations = 20;
                    mesh = cald::taubin_smooth(mesh, taubin);
                }
                const double decimate_s = seconds_since(t);
                total_surface += repair_s + extract_s + decimate_s;
                const cald::MeshReport check = cald::check_mesh(mesh);
                passed += check.can_map_to_sphere;
                double ca = 0, cs = 0, map_s = 0;
                long flips = -1;
                if (map && check.can_map_to_sphere) {
                    t = Clock::now();
                    const cald::GenusZeroMesh genus_zero(mesh);
                    const cald::DistortionMetrics m =
                        map_method == "cald" ? cald::cald_map(genus_zero).final_input_metrics
                                             : cald::authalic_map(genus_zero).final_metrics;
                    map_s = seconds_since(t);
                    total_map += map_s;
                    ca = m.area_distortion;
                    cs = m.length_distortion;
                    flips = static_cast<long>(m.flipped_triangles);
                    ++mapped;
                    with_flips += flips > 0;
                }
                const cald::TopologyRepairReport& rep = repaired.report;
                std::snprintf(
                    buf, sizeof buf,
                    "| %s | %d | %lld | %d | %d | %d | %s | %lld | %lld | %lld→%lld | %ld | %ld | "
                    "%s | %.3f | %.3f | %ld | %.2f | %.2f | %.2f | %.2f |",
                    name.c_str(), label.label, static_cast<long long>(rep.before.voxels),
                    rep.before.components, rep.before.cavities, rep.before.handles,
                    rep.handle_method.c_str(), static_cast<long long>(rep.voxels_added),
                    static_cast<long long>(rep.voxels_removed),
                    static_cast<long long>(rep.before.euler_number),
                    static_cast<long long>(rep.after.euler_number), static_cast<long>(extracted),
                    static_cast<long>(mesh.num_vertices()), check.can_map_to_sphere ? "ok" : "FAIL",
                    ca, cs, flips, repair_s, extract_s, decimate_s, map_s);
                emit(buf);
            } catch (const std::exception& e) {
                ++failed;
                std::snprintf(buf, sizeof buf, "| %s | %d | error: %s |", name.c_str(), label.label,
                              e.what());
                emit(buf);
            }
        }
    }
    std::snprintf(buf, sizeof buf,
                  "\n%d labels: %d surfaces pass the check, %d errors; %d mapped, %d with flipped "
                  "triangles; surface time %.1f s, map time %.1f s (method %s, target %zu, map %s)",
                  rows, passed, failed, mapped, with_flips, total_surface, total_map,
                  method.c_str(), target, map_method.c_str());
    emit(buf);
    if (!markdown_path.empty()) std::ofstream(markdown_path) << md;
    return 0;
}
