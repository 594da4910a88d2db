// Remeshing through the spherical map (Shen & Makedon 2006, Section 3.3): how close the remeshed
// surface stays to the original, and how fast remeshing is.
//
//   build/release/bench/bench_remesh [--meshes DIR] [--max-vertices N] [--only NAME]
//                                    [--level 5] [--speed-level 7] [--markdown OUT.md]
// Part 1, one row per shared mesh: the CALD map (default options), then the remeshed level-5
// surface (10242 vertices). The distance from each original vertex to the remeshed surface is
// measured at the corresponding point: the vertex's own place on the sphere is located in the
// template and the distance to that remeshed triangle taken. That is an upper bound of the
// distance to the surface (the nearest point may be in another triangle), so the figures are
// conservative. Anatomical rows (med_ hippocampus, caudate, thalamus, globus pallidus) are
// marked: the bar is a largest distance below 1% of the bounding-box diagonal there.
// Part 2: remeshing time at --speed-level (7: 163842 vertices) for the largest shared mesh
// through its initial map (Algorithm 1; the cost of point location does not need the full
// CALD) and for the identity map of a level-7 icosphere.

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cald/core/genus_zero_mesh.h"
#include "cald/core/geometry.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "cald/param/cald.h"
#include "cald/remesh/remesh.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

bool anatomical(const std::string& name) {
    if (!name.starts_with("med_")) return false;
    for (const char* organ : {"hippocampus", "caudate", "thalamus", "globus_pallidus"}) {
        if (name.find(organ) != std::string::npos) return true;
    }
    return false;
}

std::string stem(const std::filesystem::path& p) {
    std::string s = p.filename().string();
    for (const char* ext : {".gz", ".off", ".obj", ".ply"}) {
        if (s.ends_with(ext)) s.resize(s.size() - std::string(ext).size());
    }
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    const std::filesystem::path source = CALD_SOURCE_DIR;
    std::filesystem::path dir = source / ".." / "shared" / "data" / "meshes";
    if (!std::filesystem::is_directory(dir)) dir = source / "data";
    long max_vertices = 14000;
    int level = 5, speed_level = 7;
    std::string only, markdown_path;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--meshes" && i + 1 < argc)
            dir = argv[++i];
        else if (a == "--max-vertices" && i + 1 < argc)
            max_vertices = std::stol(argv[++i]);
        else if (a == "--only" && i + 1 < argc)
            only = argv[++i];
        else if (a == "--level" && i + 1 < argc)
            level = std::stoi(argv[++i]);
        else if (a == "--speed-level" && i + 1 < argc)
            speed_level = std::stoi(argv[++i]);
        else if (a == "--markdown" && i + 1 < argc)
            markdown_path = argv[++i];
        else {
            std::fprintf(stderr,
                         "usage: bench_remesh [--meshes DIR] [--max-vertices N] [--only NAME] "
                         "[--level K] [--speed-level K] [--markdown OUT.md]\n");
            return 1;
        }
    }
    std::vector<std::filesystem::path> files;
    if (std::filesystem::is_directory(dir)) {
        for (const auto& e : std::filesystem::directory_iterator(dir)) {
            if (e.is_regular_file()) files.push_back(e.path());
        }
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) {
        std::printf("bench_remesh: no meshes in %s\n", dir.string().c_str());
        return 0;
    }
    std::string md;
    const auto emit = [&](const std::string& line) {
        std::printf("%s\n", line.c_str());
        std::fflush(stdout);
        md += line + "\n";
    };
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "| mesh | V | anatomical | map s | Ca | remesh s | level-%d V | max dist %% diag "
                  "| mean dist %% diag |",
                  level);
    emit(buf);
    emit("|---|---|---|---|---|---|---|---|---|");
    const cald::TriMesh templ = cald::icosphere(level);
    int anatomical_rows = 0, anatomical_below = 0;
    std::filesystem::path largest;
    long largest_vertices = 0;
    for (const auto& path : files) {
        const std::string name = stem(path);
        cald::LoadedMesh loaded;
        try {
            loaded = cald::read_mesh(path);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
            continue;
        }
        const long nv = static_cast<long>(loaded.mesh.num_vertices());
        if (nv > largest_vertices) {
            largest_vertices = nv;
            largest = path;
        }
        if (nv > max_vertices || (!only.empty() && name.find(only) == std::string::npos)) continue;
        const cald::GenusZeroMesh mesh(loaded.mesh);
        auto t = Clock::now();
        const cald::CaldResult map = cald::cald_map(mesh);
        const double map_seconds = seconds_since(t);
        const cald::TriMesh& object = mesh.mesh();
        t = Clock::now();
        const cald::Remeshed r = cald::remesh(object, map.points, templ);
        const double remesh_seconds = seconds_since(t);
        // Corresponding point of every original vertex on the remeshed surface.
        const cald::SphereLocator on_template(templ.V, templ.F);
        double worst = 0.0, sum = 0.0;
        for (Eigen::Index v = 0; v < object.num_vertices(); ++v) {
            const cald::SphereHit h = on_template.locate(map.points.row(v).transpose());
            const double d = cald::point_triangle_distance(
                object.V.row(v).transpose(), r.mesh.V.row(templ.F(h.face, 0)).transpose(),
                r.mesh.V.row(templ.F(h.face, 1)).transpose(),
                r.mesh.V.row(templ.F(h.face, 2)).transpose());
            worst = std::max(worst, d);
            sum += d;
        }
        const double diagonal = cald::bounding_box_diagonal(object);
        const double worst_pct = 100.0 * worst / diagonal;
        const bool anat = anatomical(name);
        if (anat) {
            ++anatomical_rows;
            if (worst_pct < 1.0) ++anatomical_below;
        }
        std::snprintf(buf, sizeof buf, "| %s | %ld | %s | %.2f | %.3f | %.4f | %ld | %.3f | %.4f |",
                      name.c_str(), nv, anat ? "yes" : "", map_seconds,
                      map.final_input_metrics.area_distortion, remesh_seconds,
                      static_cast<long>(templ.num_vertices()), worst_pct,
                      100.0 * sum / static_cast<double>(object.num_vertices()) / diagonal);
        emit(buf);
    }
    std::snprintf(buf, sizeof buf,
                  "\nAnatomical meshes with the largest distance below 1%% of the diagonal: %d of "
                  "%d.\n",
                  anatomical_below, anatomical_rows);
    emit(buf);

    // Part 2: speed at a fine level.
    const cald::TriMesh fine = cald::icosphere(speed_level);
    emit("| map | map V | template V | locator build + remesh s |");
    emit("|---|---|---|---|");
    {
        const cald::TriMesh sphere = cald::icosphere(speed_level);
        auto t = Clock::now();
        const cald::Remeshed r = cald::remesh(sphere, sphere.V, fine);
        std::snprintf(buf, sizeof buf, "| identity of icosphere(%d) | %ld | %ld | %.3f |",
                      speed_level, static_cast<long>(sphere.num_vertices()),
                      static_cast<long>(fine.num_vertices()), seconds_since(t));
        emit(buf);
        (void)r;
    }
    if (!largest.empty()) {
        const cald::GenusZeroMesh mesh(cald::read_mesh(largest).mesh);
        cald::CaldOptions options;
        options.init_only = true;
        const cald::CaldResult map = cald::cald_map(mesh, options);
        auto t = Clock::now();
        const cald::Remeshed r = cald::remesh(mesh.mesh(), map.points, fine);
        std::snprintf(buf, sizeof buf, "| %s, initial map | %ld | %ld | %.3f |",
                      stem(largest).c_str(), largest_vertices,
                      static_cast<long>(fine.num_vertices()), seconds_since(t));
        emit(buf);
        (void)r;
    }
    if (!markdown_path.empty()) std::ofstream(markdown_path) << md;
    return 0;
}
