// Quality and speed of the two spherical maps, the authalic map (`cald map`'s default) and CALD,
// on a folder of meshes, side by side with the published figures: the original CALD
// (SPHARM-MAT under Octave, bench/reference_cald.csv) and stretch-energy minimisation (SEM, Yueh,
// Lin, Wu & Yau 2019, under Octave, bench/reference_sem.csv).
//
//   build/release/bench/bench_map [--method authalic|cald|both] [--meshes DIR]
//                                 [--max-vertices N] [--only NAME] [--no-ablations]
//                                 [--csv OUT.csv] [--markdown OUT.md]
//
// One row per mesh, the same columns on the terminal, in the CSV and in the markdown table:
//   authalic   seconds, iterations, converged, final Ca / Ca_obj / Cs / Cws, flips, certified
//              (the map's certificate of bijectivity)
//   cald       seconds, final Ca / Cs / flips of the map of the input mesh (final_input_metrics)
//   ablations  (unless --no-ablations) with --method cald, Ca of the initial map, of the map
//              without global smoothing and of the map without local smoothing; with --method
//              authalic, the authalic map without its area target (area_target = 0,
//              authalic.h): its seconds, iterations, Ca and Cs, and its seconds over the
//              default's (both run twice, alternating, mesh by mesh, and keep the faster time)
//   reference  the original CALD's Ca / Ca_obj / Cs / seconds, SEM's Ca / Ca_obj / Cs / flips /
//              seconds, "-" for a mesh they were not measured on
//   ratios     authalic Ca / SEM Ca and whether it beats SEM (lower); authalic Cs / our CALD's Cs
//              and / the original CALD's Cs and whether it is no worse; SEM seconds / authalic
//              seconds; with --method cald, the original CALD's seconds / ours
// A published figure has three decimals, so ours is rounded to three before it is compared
// with one. The summary at the end counts the rows; the totals are of the main runs (not of the
// ablations). A mesh that cannot be read or is not a closed genus-zero surface is skipped with a
// note on stderr.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cald/core/genus_zero_mesh.h"
#include "cald/io/mesh_io.h"
#include "cald/param/authalic.h"
#include "cald/param/cald.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

/// A reference table: mesh name -> column name -> value, by the header of the CSV file.
using Table = std::map<std::string, std::map<std::string, double>>;

Table read_table(const std::filesystem::path& path) {
    Table out;
    std::ifstream in(path);
    std::string line;
    if (!std::getline(in, line)) return out;
    const auto split = [](const std::string& text) {
        std::vector<std::string> cells;
        std::stringstream ss(text);
        for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
        return cells;
    };
    const std::vector<std::string> header = split(line);
    while (std::getline(in, line)) {
        const std::vector<std::string> cells = split(line);
        if (cells.size() != header.size()) continue;
        for (std::size_t c = 1; c < cells.size(); ++c)
            out[cells[0]][header[c]] = std::stod(cells[c]);
    }
    return out;
}

std::optional<double> lookup(const Table& table, const std::string& mesh,
                             const std::string& column) {
    const auto row = table.find(mesh);
    if (row == table.end()) return std::nullopt;
    const auto cell = row->second.find(column);
    if (cell == row->second.end()) return std::nullopt;
    return cell->second;
}

double round3(double value) { return std::round(value * 1000.0) / 1000.0; }

/// One cell as shown on the terminal and in the markdown table, and as written to the CSV.
struct Cell {
    std::string shown = "-", csv;
};

Cell fixed(double value, int digits) {
    char shown[64], csv[64];
    std::snprintf(shown, sizeof shown, "%.*f", digits, value);
    std::snprintf(csv, sizeof csv, "%.9g", value);
    return {shown, csv};
}

Cell fixed(const std::optional<double>& value, int digits) {
    return value ? fixed(*value, digits) : Cell{};
}

Cell times(double value) {
    Cell c = fixed(value, 2);
    c.shown += 'x';
    return c;
}

Cell integer(long long value) { return {std::to_string(value), std::to_string(value)}; }

Cell flag(bool value) { return {value ? "yes" : "no", value ? "yes" : "no"}; }

enum class Group { always, authalic, cald, ablations, authalic_ablations, both };

struct Column {
    const char* key;    ///< CSV header
    const char* head;   ///< terminal header
    const char* title;  ///< markdown header
    int width;          ///< terminal width (negative: left-aligned)
    Group group;        ///< shown when the methods of the group ran
};

// clang-format off
const Column kColumns[] = {
    {"mesh", "mesh", "mesh", -34, Group::always},
    {"vertices", "verts", "V", 6, Group::always},
    {"authalic_seconds", "A_s", "authalic s", 6, Group::authalic},
    {"authalic_iterations", "A_it", "authalic it", 5, Group::authalic},
    {"authalic_converged", "A_cv", "authalic converged", 4, Group::authalic},
    {"authalic_ca", "A_Ca", "authalic Ca", 6, Group::authalic},
    {"authalic_ca_obj", "A_CaO", "authalic Ca_obj", 7, Group::authalic},
    {"authalic_cs", "A_Cs", "authalic Cs", 6, Group::authalic},
    {"authalic_cws", "A_Cws", "authalic Cws", 7, Group::authalic},
    {"authalic_flips", "A_fl", "authalic flips", 4, Group::authalic},
    {"authalic_certified", "A_crt", "authalic certified", 5, Group::authalic},
    {"authalic_gauss_newton_updates", "A_gn", "authalic Gauss-Newton updates", 4, Group::authalic},
    {"authalic_area_target_rounds", "A_rnd", "authalic area target rounds", 5, Group::authalic},
    {"untargeted_seconds", "nT_s", "no area target s", 6, Group::authalic_ablations},
    {"untargeted_iterations", "nT_it", "no area target it", 5, Group::authalic_ablations},
    {"untargeted_ca", "nT_Ca", "no area target Ca", 6, Group::authalic_ablations},
    {"untargeted_cs", "nT_Cs", "no area target Cs", 6, Group::authalic_ablations},
    {"speedup_over_untargeted", "xnT", "speed-up over no area target", 6,
     Group::authalic_ablations},
    {"cald_seconds", "C_s", "CALD s", 7, Group::cald},
    {"cald_ca", "C_Ca", "CALD Ca", 6, Group::cald},
    {"cald_cs", "C_Cs", "CALD Cs", 6, Group::cald},
    {"cald_flips", "C_fl", "CALD flips", 4, Group::cald},
    {"init_only_ca", "initCa", "init-only Ca", 6, Group::ablations},
    {"no_global_ca", "noGlob", "no-global Ca", 6, Group::ablations},
    {"no_local_ca", "noLoc", "no-local Ca", 6, Group::ablations},
    {"orig_cald_ca", "oC_Ca", "orig. CALD Ca", 6, Group::always},
    {"orig_cald_ca_obj", "oC_CaO", "orig. CALD Ca_obj", 8, Group::always},
    {"orig_cald_cs", "oC_Cs", "orig. CALD Cs", 6, Group::always},
    {"orig_cald_seconds", "oC_s", "orig. CALD s", 6, Group::always},
    {"sem_ca", "S_Ca", "SEM Ca", 6, Group::always},
    {"sem_ca_obj", "S_CaO", "SEM Ca_obj", 6, Group::always},
    {"sem_cs", "S_Cs", "SEM Cs", 6, Group::always},
    {"sem_flips", "S_fl", "SEM flips", 4, Group::always},
    {"sem_seconds", "S_s", "SEM s", 6, Group::always},
    {"authalic_ca_over_sem", "Ca/S", "Ca / SEM Ca", 5, Group::authalic},
    {"beats_sem_ca", "<S", "beats SEM Ca", 3, Group::authalic},
    {"authalic_cs_over_cald", "Cs/C", "Cs / CALD Cs", 5, Group::both},
    {"cs_no_worse_than_cald", "<=C", "Cs no worse than CALD", 3, Group::both},
    {"authalic_cs_over_orig_cald", "Cs/oC", "Cs / orig. CALD Cs", 5, Group::authalic},
    {"cs_no_worse_than_orig_cald", "<=oC", "Cs no worse than orig. CALD", 4, Group::authalic},
    {"speedup_over_sem", "xSEM", "speed-up over SEM", 7, Group::authalic},
    {"cald_speedup_over_orig_cald", "xoC", "CALD speed-up over orig. CALD", 7, Group::cald},
};
// clang-format on

enum class Method { authalic, cald, both };

struct Options {
    Method method = Method::both;
    bool ablations = true;
};

bool shown(const Column& column, const Options& options) {
    const bool authalic = options.method != Method::cald;
    const bool cald = options.method != Method::authalic;
    switch (column.group) {
        case Group::always:
            return true;
        case Group::authalic:
            return authalic;
        case Group::cald:
            return cald;
        case Group::ablations:
            return options.method == Method::cald && options.ablations;
        case Group::authalic_ablations:
            return options.method == Method::authalic && options.ablations;
        case Group::both:
            return authalic && cald;
    }
    return false;
}

/// The figures of one map that the row and the summary need (not the points).
struct AuthalicFigures {
    cald::DistortionMetrics final_metrics;
    int iterations = 0;
    bool converged = false, certified = false;
    double seconds = 0.0;
    int gauss_newton_updates = 0;
    int area_target_rounds = 0;
};

struct CaldFigures {
    cald::DistortionMetrics initial_metrics, final_metrics;  ///< of the map of the input mesh
    double seconds = 0.0;
    std::optional<double> no_global_ca, no_local_ca;  ///< the ablations, when they ran
};

struct Row {
    std::string name;
    long vertices = 0;
    std::optional<AuthalicFigures> authalic;
    std::optional<AuthalicFigures> untargeted;  ///< the ablation: no area target
    std::optional<CaldFigures> cald;
};

std::map<std::string, Cell> cells(const Row& row, const Table& orig, const Table& sem) {
    std::map<std::string, Cell> c;
    c["mesh"] = {row.name, row.name};
    c["vertices"] = integer(row.vertices);
    const auto orig_ca = lookup(orig, row.name, "cald_ca");
    const auto orig_cs = lookup(orig, row.name, "cald_cs");
    const auto orig_seconds = lookup(orig, row.name, "cald_seconds");
    const auto sem_ca = lookup(sem, row.name, "ca");
    const auto sem_seconds = lookup(sem, row.name, "seconds");
    c["orig_cald_ca"] = fixed(orig_ca, 3);
    c["orig_cald_ca_obj"] = fixed(lookup(orig, row.name, "cald_ca_obj"), 3);
    c["orig_cald_cs"] = fixed(orig_cs, 3);
    c["orig_cald_seconds"] = fixed(orig_seconds, 2);
    c["sem_ca"] = fixed(sem_ca, 3);
    c["sem_ca_obj"] = fixed(lookup(sem, row.name, "ca_obj"), 3);
    c["sem_cs"] = fixed(lookup(sem, row.name, "cs"), 3);
    if (const auto flips = lookup(sem, row.name, "flips")) {
        c["sem_flips"] = integer(std::lround(*flips));
    }
    c["sem_seconds"] = fixed(sem_seconds, 2);
    if (row.authalic) {
        const auto& r = *row.authalic;
        const auto& f = r.final_metrics;
        c["authalic_seconds"] = fixed(r.seconds, 2);
        c["authalic_iterations"] = integer(r.iterations);
        c["authalic_converged"] = flag(r.converged);
        c["authalic_ca"] = fixed(f.area_distortion, 3);
        c["authalic_ca_obj"] = fixed(f.area_distortion_object_weighted, 3);
        c["authalic_cs"] = fixed(f.length_distortion, 3);
        c["authalic_cws"] = fixed(f.worst_length_distortion, 2);
        c["authalic_flips"] = integer(static_cast<long long>(f.flipped_triangles));
        c["authalic_certified"] = flag(r.certified);
        c["authalic_gauss_newton_updates"] = integer(r.gauss_newton_updates);
        c["authalic_area_target_rounds"] = integer(r.area_target_rounds);
        if (row.untargeted) {
            const auto& nt = *row.untargeted;
            c["untargeted_seconds"] = fixed(nt.seconds, 2);
            c["untargeted_iterations"] = integer(nt.iterations);
            c["untargeted_ca"] = fixed(nt.final_metrics.area_distortion, 3);
            c["untargeted_cs"] = fixed(nt.final_metrics.length_distortion, 3);
            c["speedup_over_untargeted"] = times(nt.seconds / r.seconds);
        }
        if (sem_ca) {
            c["authalic_ca_over_sem"] = fixed(f.area_distortion / *sem_ca, 3);
            c["beats_sem_ca"] = flag(round3(f.area_distortion) < *sem_ca);
        }
        if (orig_cs) {
            c["authalic_cs_over_orig_cald"] = fixed(f.length_distortion / *orig_cs, 3);
            c["cs_no_worse_than_orig_cald"] = flag(round3(f.length_distortion) <= *orig_cs);
        }
        if (sem_seconds) c["speedup_over_sem"] = times(*sem_seconds / r.seconds);
    }
    if (row.cald) {
        const auto& r = *row.cald;
        const auto& f = r.final_metrics;
        c["cald_seconds"] = fixed(r.seconds, 2);
        c["cald_ca"] = fixed(f.area_distortion, 3);
        c["cald_cs"] = fixed(f.length_distortion, 3);
        c["cald_flips"] = integer(static_cast<long long>(f.flipped_triangles));
        if (orig_seconds) c["cald_speedup_over_orig_cald"] = times(*orig_seconds / r.seconds);
        if (r.no_global_ca) {
            c["init_only_ca"] = fixed(r.initial_metrics.area_distortion, 3);
            c["no_global_ca"] = fixed(r.no_global_ca, 3);
            c["no_local_ca"] = fixed(r.no_local_ca, 3);
        }
    }
    if (row.authalic && row.cald) {
        const double ours = row.authalic->final_metrics.length_distortion;
        const double theirs = row.cald->final_metrics.length_distortion;
        c["authalic_cs_over_cald"] = fixed(ours / theirs, 3);
        c["cs_no_worse_than_cald"] = flag(ours <= theirs);
    }
    return c;
}

std::string pad(const std::string& text, int width) {
    const auto w = static_cast<std::size_t>(std::abs(width));
    if (text.size() >= w) return text;
    const std::string fill(w - text.size(), ' ');
    return width < 0 ? text + fill : fill + text;
}

double median(std::vector<double> values) {
    if (values.empty()) return 0.0;
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::vector<std::string> summary(const std::vector<Row>& rows, const Options& options,
                                 const Table& orig, const Table& sem, int skipped) {
    std::vector<std::string> lines;
    char line[512];
    std::snprintf(line, sizeof line, "%zu meshes mapped, %d skipped", rows.size(), skipped);
    lines.emplace_back(line);
    if (options.method != Method::cald) {
        int certified = 0, with_sem = 0, beats_sem = 0, faster_than_sem = 0, with_orig = 0,
            cs_orig = 0, both = 0, cs_cald = 0;
        // The area target (authalic.h) bounds the larger of Ca and Ca_obj; the shared meshes
        // named med_ are the anatomical ones.
        const double target = cald::AuthalicOptions{}.area_target;
        int within_target = 0, anatomical = 0, anatomical_within = 0;
        int ablated = 0, faster_than_untargeted = 0, ca_vs_untargeted = 0, cs_vs_untargeted = 0;
        long iterations = 0, untargeted_iterations = 0;
        double untargeted_seconds = 0.0;
        std::vector<double> ca;
        double seconds = 0.0, worst = 0.0;
        std::string worst_name;
        for (const Row& row : rows) {
            const auto& f = row.authalic->final_metrics;
            certified += row.authalic->certified && f.flipped_triangles == 0;
            ca.push_back(f.area_distortion);
            if (f.area_distortion > worst) {
                worst = f.area_distortion;
                worst_name = row.name;
            }
            seconds += row.authalic->seconds;
            iterations += row.authalic->iterations;
            const bool within = cald::worst_area_distortion(f) <= target;
            within_target += within;
            if (row.name.rfind("med_", 0) == 0) {
                ++anatomical;
                anatomical_within += within;
            }
            if (const auto s = lookup(sem, row.name, "ca")) {
                ++with_sem;
                beats_sem += round3(f.area_distortion) < *s;
            }
            if (const auto s = lookup(sem, row.name, "seconds")) {
                faster_than_sem += row.authalic->seconds < *s;
            }
            if (row.untargeted) {
                const auto& nt = *row.untargeted;
                ++ablated;
                untargeted_seconds += nt.seconds;
                untargeted_iterations += nt.iterations;
                faster_than_untargeted += row.authalic->seconds < nt.seconds;
                ca_vs_untargeted +=
                    round3(f.area_distortion) <= round3(nt.final_metrics.area_distortion);
                cs_vs_untargeted +=
                    round3(f.length_distortion) <= round3(nt.final_metrics.length_distortion);
            }
            if (const auto s = lookup(orig, row.name, "cald_cs")) {
                ++with_orig;
                cs_orig += round3(f.length_distortion) <= *s;
            }
            if (row.cald) {
                ++both;
                cs_cald += f.length_distortion <= row.cald->final_metrics.length_distortion;
            }
        }
        std::snprintf(line, sizeof line,
                      "authalic: certified bijective with 0 flips on %d of %zu; Ca median %.3f, "
                      "max %.3f (%s)",
                      certified, rows.size(), median(ca), worst,
                      worst_name.empty() ? "-" : worst_name.c_str());
        lines.emplace_back(line);
        std::snprintf(line, sizeof line,
                      "authalic: Ca beats SEM's on %d of %d; Cs no worse than the original CALD's "
                      "on %d of %d",
                      beats_sem, with_sem, cs_orig, with_orig);
        lines.emplace_back(line);
        if (options.method == Method::both) {
            std::snprintf(line, sizeof line, "authalic: Cs no worse than our CALD's on %d of %d",
                          cs_cald, both);
            lines.emplace_back(line);
        }
        std::snprintf(line, sizeof line,
                      "authalic: Ca and Ca_obj within the area target %.2f on %d of %zu; on the "
                      "anatomical (med_) meshes on %d of %d",
                      target, within_target, rows.size(), anatomical_within, anatomical);
        lines.emplace_back(line);
        std::snprintf(line, sizeof line,
                      "authalic: %.2f s and %ld iterations in total; faster than SEM on %d of %d",
                      seconds, iterations, faster_than_sem, with_sem);
        lines.emplace_back(line);
        if (ablated > 0) {
            std::snprintf(line, sizeof line,
                          "no area target: %.2f s and %ld iterations in total (%.2fx the default's "
                          "time); the default is faster on %d of %d, its Ca no worse on %d, its "
                          "Cs no worse on %d",
                          untargeted_seconds, untargeted_iterations, untargeted_seconds / seconds,
                          faster_than_untargeted, ablated, ca_vs_untargeted, cs_vs_untargeted);
            lines.emplace_back(line);
        }
    }
    if (options.method != Method::authalic) {
        int no_flips = 0, compared = 0, ca_ok = 0, ca_obj_ok = 0, cs_ok = 0, all_ok = 0, fast = 0;
        int beats_init = 0, beats_no_global = 0, beats_no_local = 0;
        double seconds = 0.0;
        for (const Row& row : rows) {
            const CaldFigures& r = *row.cald;
            const auto& f = r.final_metrics;
            seconds += r.seconds;
            no_flips += f.flipped_triangles == 0;
            if (r.no_global_ca && r.no_local_ca) {
                beats_init += f.area_distortion < r.initial_metrics.area_distortion;
                beats_no_global += f.area_distortion < *r.no_global_ca;
                beats_no_local += f.area_distortion < *r.no_local_ca;
            }
            const auto ca = lookup(orig, row.name, "cald_ca");
            const auto ca_obj = lookup(orig, row.name, "cald_ca_obj");
            const auto cs = lookup(orig, row.name, "cald_cs");
            const auto s = lookup(orig, row.name, "cald_seconds");
            if (!ca || !ca_obj || !cs || !s) continue;
            ++compared;
            const bool a = round3(f.area_distortion) <= *ca;
            const bool b = round3(f.area_distortion_object_weighted) <= *ca_obj;
            const bool c = round3(f.length_distortion) <= *cs;
            ca_ok += a;
            ca_obj_ok += b;
            cs_ok += c;
            all_ok += a && b && c && f.flipped_triangles == 0;
            fast += *s / r.seconds >= 20.0;
        }
        std::snprintf(line, sizeof line, "cald: %d of %zu without flips; %.2f s in total", no_flips,
                      rows.size(), seconds);
        lines.emplace_back(line);
        if (options.method == Method::cald && options.ablations) {
            std::snprintf(line, sizeof line,
                          "cald: lower Ca than init-only on %d, than no-global on %d, than "
                          "no-local on %d",
                          beats_init, beats_no_global, beats_no_local);
            lines.emplace_back(line);
        }
        std::snprintf(line, sizeof line,
                      "cald vs the original CALD on %d meshes: Ca no worse on %d, Ca_obj on %d, "
                      "Cs on %d, all three and no flip on %d, at least 20x faster on %d",
                      compared, ca_ok, ca_obj_ok, cs_ok, all_ok, fast);
        lines.emplace_back(line);
    }
    return lines;
}

int usage() {
    std::fprintf(stderr,
                 "usage: bench_map [--method authalic|cald|both] [--meshes DIR] [--max-vertices N] "
                 "[--only NAME] [--no-ablations] [--csv F] [--markdown F]\n");
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    const std::filesystem::path source = CALD_SOURCE_DIR;
    std::filesystem::path dir = source / ".." / "shared" / "data" / "meshes";
    if (!std::filesystem::is_directory(dir)) dir = source / "data";
    long max_vertices = 1L << 40;
    std::string csv_path, markdown_path, only;
    Options options;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--meshes" && i + 1 < argc) {
            dir = argv[++i];
        } else if (a == "--max-vertices" && i + 1 < argc) {
            max_vertices = std::stol(argv[++i]);
        } else if (a == "--csv" && i + 1 < argc) {
            csv_path = argv[++i];
        } else if (a == "--markdown" && i + 1 < argc) {
            markdown_path = argv[++i];
        } else if (a == "--only" && i + 1 < argc) {
            only = argv[++i];
        } else if (a == "--no-ablations") {
            options.ablations = false;
        } else if (a == "--method" && i + 1 < argc) {
            const std::string m = argv[++i];
            if (m == "authalic")
                options.method = Method::authalic;
            else if (m == "cald")
                options.method = Method::cald;
            else if (m == "both")
                options.method = Method::both;
            else
                return usage();
        } else {
            return usage();
        }
    }
    const bool run_authalic = options.method != Method::cald;
    const bool run_cald = options.method != Method::authalic;
    const bool run_ablations = options.method == Method::cald && options.ablations;
    const bool run_authalic_ablations = options.method == Method::authalic && options.ablations;
    const Table orig = read_table(source / "bench" / "reference_cald.csv");
    const Table sem = read_table(source / "bench" / "reference_sem.csv");

    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        const std::string n = e.path().filename().string();
        if (n.find(".off") != std::string::npos &&
            (only.empty() || n.find(only) != std::string::npos)) {
            files.push_back(e.path());
        }
    }
    std::sort(files.begin(), files.end());

    std::vector<const Column*> columns;
    for (const Column& column : kColumns) {
        if (shown(column, options)) columns.push_back(&column);
    }
    std::ofstream csv, md;
    if (!csv_path.empty()) {
        csv.open(csv_path);
        for (std::size_t c = 0; c < columns.size(); ++c) csv << (c ? "," : "") << columns[c]->key;
        csv << '\n';
    }
    if (!markdown_path.empty()) {
        md.open(markdown_path);
        for (const Column* column : columns) md << "| " << column->title << ' ';
        md << "|\n";
        for (const Column* column : columns) md << (column->width < 0 ? "|---" : "|---:");
        md << "|\n";
    }
    std::printf(
        "A_: authalic, C_: our CALD, oC_: original CALD, S_: SEM; <S: Ca beats SEM's; <=C, <=oC: "
        "Cs no worse than CALD's; xSEM: SEM s / authalic s; xoC: original CALD s / ours\n");
    {
        std::string header;
        for (const Column* column : columns) header += pad(column->head, column->width) + ' ';
        std::printf("%s\n", header.c_str());
    }

    std::vector<Row> rows;
    int skipped = 0;
    for (const auto& path : files) {
        Row row;
        row.name = path.filename().string();
        row.name = row.name.substr(0, row.name.find(".off"));
        try {
            cald::LoadedMesh loaded = cald::read_mesh(path);
            if (loaded.mesh.num_vertices() > max_vertices) continue;
            const cald::GenusZeroMesh mesh(std::move(loaded.mesh));
            row.vertices = static_cast<long>(mesh.mesh().num_vertices());
            if (run_authalic) {
                // With the ablation, each of the two runs twice, alternating, and keeps its
                // faster time (the maps are the same each time): a single run of each, one after
                // the other, favoured the second by up to 30% on the small meshes.
                const int runs = run_authalic_ablations ? 2 : 1;
                const auto timed = [&](const cald::AuthalicOptions& o,
                                       std::optional<AuthalicFigures>& figures) {
                    const auto start = Clock::now();
                    const cald::AuthalicResult r = cald::authalic_map(mesh, o);
                    const double seconds = seconds_since(start);
                    if (!figures || seconds < figures->seconds) {
                        figures = AuthalicFigures{
                            r.final_metrics,           r.iterations, r.converged,
                            r.certificate.bijective(), seconds,      r.gauss_newton_updates,
                            r.area_target_rounds};
                    }
                };
                cald::AuthalicOptions untargeted;
                untargeted.area_target = 0.0;
                for (int run = 0; run < runs; ++run) {
                    timed({}, row.authalic);
                    if (run_authalic_ablations) timed(untargeted, row.untargeted);
                }
            }
            if (run_cald) {
                const auto start = Clock::now();
                const cald::CaldResult r = cald::cald_map(mesh);
                row.cald = CaldFigures{r.initial_metrics, r.final_input_metrics,
                                       seconds_since(start), std::nullopt, std::nullopt};
            }
            if (run_ablations) {
                cald::CaldOptions o;
                o.global_smoothing = false;
                row.cald->no_global_ca =
                    cald::cald_map(mesh, o).final_input_metrics.area_distortion;
                o = {};
                o.local_smoothing = false;
                row.cald->no_local_ca = cald::cald_map(mesh, o).final_input_metrics.area_distortion;
            }
        } catch (const std::exception& e) {
            std::fprintf(stderr, "bench_map: skipping %s: %s\n", row.name.c_str(), e.what());
            ++skipped;
            continue;
        }
        const std::map<std::string, Cell> c = cells(row, orig, sem);
        const auto cell = [&](const Column* column) {
            const auto found = c.find(column->key);
            return found == c.end() ? Cell{} : found->second;
        };
        std::string line;
        for (const Column* column : columns) line += pad(cell(column).shown, column->width) + ' ';
        std::printf("%s\n", line.c_str());
        std::fflush(stdout);
        if (csv) {
            for (std::size_t k = 0; k < columns.size(); ++k) {
                csv << (k ? "," : "") << cell(columns[k]).csv;
            }
            csv << '\n';
        }
        if (md) {
            for (const Column* column : columns) md << "| " << cell(column).shown << ' ';
            md << "|\n";
        }
        rows.push_back(std::move(row));
    }
    const std::vector<std::string> lines = summary(rows, options, orig, sem, skipped);
    std::printf("\n");
    for (const std::string& line : lines) std::printf("%s\n", line.c_str());
    if (md) {
        md << '\n';
        for (const std::string& line : lines) md << "- " << line << '\n';
    }
    return 0;
}
