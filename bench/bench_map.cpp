// Quality and speed of `cald map` on a folder of meshes, with the ablations, side by side with
// the original CALD (SPHARM-MAT under Octave) where bench/reference_cald.csv has it.
//
//   build/release/bench/bench_map [--meshes DIR] [--max-vertices N] [--csv OUT.csv]
//                                 [--markdown OUT.md] [--no-ablations] [--only NAME]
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
    std::string csv_path, markdown_path, only;
    bool ablations = true;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--meshes" && i + 1 < argc)
            dir = argv[++i];
        else if (a == "--max-vertices" && i + 1 < argc)
            max_vertices = std::stol(argv[++i]);
        else if (a == "--csv" && i + 1 < argc)
            csv_path = argv[++i];
        else if (a == "--markdown" && i + 1 < argc)
            markdown_path = argv[++i];
        else if (a == "--only" && i + 1 < argc)
            only = argv[++i];
        else if (a == "--no-ablations")
            ablations = false;
        else {
            std::fprintf(stderr,
                         "usage: bench_map [--meshes DIR] [--max-vertices N] [--csv F] "
                         "[--markdown F] [--no-ablations] [--only NAME]\n");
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
    std::ofstream md;
    int compared = 0, ca_ok = 0, ca_obj_ok = 0, cs_ok = 0, all_ok = 0, fast = 0, no_flips = 0;
    int rows = 0, beats_init = 0, beats_no_global = 0, beats_no_local = 0;
    if (!markdown_path.empty()) {
        md.open(markdown_path);
        md << "| mesh | V | s | it | init Ca | Ca | Ca_obj | Cs | Cws | flips | init-only Ca | "
              "no-global Ca | no-local Ca | CALD Ca | CALD Ca_obj | CALD Cs | CALD s | speed-up |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    }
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
        ++rows;
        no_flips += f.flipped_triangles == 0;
        beats_init += f.area_distortion < init_ca;
        beats_no_global += ablations && f.area_distortion < no_global;
        beats_no_local += ablations && f.area_distortion < no_local;
        if (r.seconds > 0) {
            ++compared;
            const bool a = f.area_distortion <= r.ca,
                       b = f.area_distortion_object_weighted <= r.ca_obj,
                       c = f.length_distortion <= r.cs;
            ca_ok += a;
            ca_obj_ok += b;
            cs_ok += c;
            all_ok += a && b && c && f.flipped_triangles == 0;
            fast += r.seconds / full.seconds >= 20.0;
        }
        if (md) {
            char line[512];
            char no_global_text[32] = "-", no_local_text[32] = "-";
            if (ablations) {
                std::snprintf(no_global_text, sizeof no_global_text, "%.3f", no_global);
                std::snprintf(no_local_text, sizeof no_local_text, "%.3f", no_local);
            }
            std::snprintf(
                line, sizeof line,
                "| %s | %ld | %.2f | %d | %.3f | %.3f | %.4g | %.3f | %.4g | %zu | %.3f | "
                "%s | %s |",
                name.c_str(), static_cast<long>(mesh.mesh().num_vertices()), full.seconds,
                full.result.iterations, i0.area_distortion, f.area_distortion,
                f.area_distortion_object_weighted, f.length_distortion, f.worst_length_distortion,
                f.flipped_triangles, init_ca, no_global_text, no_local_text);
            md << line;
            if (r.seconds > 0) {
                std::snprintf(line, sizeof line, " %.3f | %.4g | %.3f | %.2f | %.1fx |\n", r.ca,
                              r.ca_obj, r.cs, r.seconds, r.seconds / full.seconds);
            } else {
                std::snprintf(line, sizeof line, " - | - | - | - | - |\n");
            }
            md << line;
        }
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
    std::printf(
        "\n%d meshes, %d without flips; full map has lower Ca than init-only on %d, "
        "than no-global on %d, than no-local on %d\n",
        rows, no_flips, beats_init, beats_no_global, beats_no_local);
    std::printf(
        "vs the original CALD on %d meshes: Ca no worse on %d, Ca_obj on %d, Cs on %d, "
        "all three and no flip on %d, at least 20x faster on %d\n",
        compared, ca_ok, ca_obj_ok, cs_ok, all_ok, fast);
    if (md) {
        md << "\n"
           << rows << " meshes, " << no_flips << " without flips; the full map has lower Ca "
           << "than init-only on " << beats_init << ", than no-global on " << beats_no_global
           << ", than no-local on " << beats_no_local << ".\n\nAgainst the original CALD on "
           << compared << " meshes: Ca no worse on " << ca_ok << ", Ca_obj on " << ca_obj_ok
           << ", Cs on " << cs_ok << ", all three and no flip on " << all_ok
           << ", at least 20x faster on " << fast << ".\n";
    }
    return 0;
}
