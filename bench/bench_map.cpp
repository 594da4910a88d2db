// Quality and speed of `cald map` on a folder of meshes, with the ablations, side by side with
// the original CALD (SPHARM-MAT under Octave) where bench/reference_cald.csv has it.
//
//   build/release/bench/bench_map [--meshes DIR] [--max-vertices N] [--csv OUT.csv]
//                                 [--no-ablations] [--only NAME]
// Prints one row per mesh: time, iterations, initial and final Ca / Ca_obj / Cs / Cws, flips,
// the ablations' final Ca, and the original CALD's Ca / Ca_obj / Cs / seconds with the speed-up.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cald/core/genus_zero_mesh.h"
#include "cald/io/mesh_io.h"
#include "cald/param/cald.h"

namespace {

struct Reference {
    double ca = 0, ca_obj = 0, cs = 0, seconds = 0;
};

std::map<std::string, Reference> read_reference(const std::filesystem::path& path) {
    std::map<std::string, Reference> out;
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
        std::vector<std::string> cells;
        std::stringstream ss(line);
        for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
        if (cells.size() < 7) continue;
        out[cells[0]] = {std::stod(cells[2]), std::stod(cells[3]), std::stod(cells[4]),
                         std::stod(cells[6])};
    }
    return out;
}

struct Run {
    cald::CaldResult result;
    double seconds = 0;
};

Run run(const cald::GenusZeroMesh& mesh, const cald::CaldOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    Run r{cald::cald_map(mesh, options), 0.0};
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    const std::filesystem::path source = CALD_SOURCE_DIR;
    std::filesystem::path dir = source / ".." / "shared" / "data" / "meshes";
    if (!std::filesystem::is_directory(dir)) dir = source / "data";
    long max_vertices = 1L << 40;
    std::string csv_path, only;
    bool ablations = true;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--meshes" && i + 1 < argc)
            dir = argv[++i];
        else if (a == "--max-vertices" && i + 1 < argc)
            max_vertices = std::stol(argv[++i]);
        else if (a == "--csv" && i + 1 < argc)
            csv_path = argv[++i];
        else if (a == "--only" && i + 1 < argc)
            only = argv[++i];
        else if (a == "--no-ablations")
            ablations = false;
        else {
            std::fprintf(stderr,
                         "usage: bench_map [--meshes DIR] [--max-vertices N] [--csv F] "
                         "[--no-ablations] [--only NAME]\n");
            return 1;
        }
    }
    const auto reference = read_reference(source / "bench" / "reference_cald.csv");
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        const std::string n = e.path().filename().string();
        if (n.find(".off") != std::string::npos &&
            (only.empty() || n.find(only) != std::string::npos)) {
            files.push_back(e.path());
        }
    }
    std::sort(files.begin(), files.end());

    std::ofstream csv;
    if (!csv_path.empty()) {
        csv.open(csv_path);
        csv << "mesh,vertices,seconds,iterations,converged,init_ca,init_cs,ca,ca_obj,cs,cws,flips,"
               "init_only_ca,no_global_ca,no_local_ca,cald_ca,cald_ca_obj,cald_cs,cald_seconds\n";
    }
    std::printf(
        "%-34s %7s %7s %4s | %6s %6s | %6s %8s %6s %7s %5s | %6s %6s %6s | %6s %8s %6s %7s %6s\n",
        "mesh", "verts", "sec", "it", "initCa", "initCs", "Ca", "Ca_obj", "Cs", "Cws", "flips",
        "initA", "noGlob", "noLoc", "CALDCa", "CALDCaO", "CALDCs", "CALDs", "speed");
    for (const auto& path : files) {
        std::string name = path.filename().string();
        name = name.substr(0, name.find(".off"));
        cald::LoadedMesh loaded = cald::read_mesh(path);
        if (loaded.mesh.num_vertices() > max_vertices) continue;
        const cald::GenusZeroMesh mesh(std::move(loaded.mesh));
        const Run full = run(mesh, {});
        double init_ca = full.result.initial_metrics.area_distortion, no_global = 0, no_local = 0;
        if (ablations) {
            cald::CaldOptions o;
            o.global_smoothing = false;
            no_global = run(mesh, o).result.final_metrics.area_distortion;
            o = {};
            o.local_smoothing = false;
            no_local = run(mesh, o).result.final_metrics.area_distortion;
        }
        const auto& f = full.result.final_metrics;
        const auto& i0 = full.result.initial_metrics;
        const auto ref = reference.find(name);
        const Reference r = ref == reference.end() ? Reference{} : ref->second;
        std::printf(
            "%-34s %7ld %7.2f %4d | %6.3f %6.3f | %6.3f %8.3f %6.3f %7.2f %5zu | %6.3f %6.3f %6.3f "
            "|",
            name.c_str(), static_cast<long>(mesh.mesh().num_vertices()), full.seconds,
            full.result.iterations, i0.area_distortion, i0.length_distortion, f.area_distortion,
            f.area_distortion_object_weighted, f.length_distortion, f.worst_length_distortion,
            f.flipped_triangles, init_ca, no_global, no_local);
        if (r.seconds > 0) {
            std::printf(" %6.3f %8.3f %6.3f %7.2f %5.1fx\n", r.ca, r.ca_obj, r.cs, r.seconds,
                        r.seconds / full.seconds);
        } else {
            std::printf(" %6s %8s %6s %7s %6s\n", "-", "-", "-", "-", "-");
        }
        std::fflush(stdout);
        if (csv) {
            csv << name << ',' << mesh.mesh().num_vertices() << ',' << full.seconds << ','
                << full.result.iterations << ',' << full.result.converged << ','
                << i0.area_distortion << ',' << i0.length_distortion << ',' << f.area_distortion
                << ',' << f.area_distortion_object_weighted << ',' << f.length_distortion << ','
                << f.worst_length_distortion << ',' << f.flipped_triangles << ',' << init_ca << ','
                << no_global << ',' << no_local << ',' << r.ca << ',' << r.ca_obj << ',' << r.cs
                << ',' << r.seconds << '\n';
        }
    }
    return 0;
}
