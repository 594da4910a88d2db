// Speed and quality of SPHARM expansion and reconstruction on one mesh at several degrees: the
// least-squares fit (with and without the per-degree error evaluation), FOE normalisation,
// reconstruction on an icosphere and evaluation at the mesh's own mapped vertices, side by side
// with the reconstruction error and the condition of the fit.
//
//   build/release/bench/bench_spharm [--mesh PATH] [--sphere PATH] [--full-map]
//                                    [--degrees 6,15,30,60] [--level 5] [--repeat N]
//                                    [--area-weighted] [--max-condition X] [--no-split]
//                                    [--csv OUT.csv]
// Without --mesh, the mesh with the most vertices in ../shared/data/meshes is used. Without
// --sphere, the map is CALD's Algorithm 1 only (--full-map: the whole CALD): the cost of the
// expansion depends on the vertex count and the degree, not on the quality of the map; the error
// and condition columns do.

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cald/core/genus_zero_mesh.h"
#include "cald/core/geometry.h"
#include "cald/core/sphere.h"
#include "cald/io/mesh_io.h"
#include "cald/param/cald.h"
#include "cald/sh/basis.h"
#include "cald/sh/fit.h"
#include "cald/sh/normalize.h"
#include "cald/sh/spharm.h"

namespace {

constexpr double library_max_condition = cald::SpharmFitOptions{}.max_condition;

// Best (least) wall-clock time of `repeat` calls; the result of the last call is kept.
template <class F>
auto best_of(int repeat, double& seconds, F&& f) {
    seconds = std::numeric_limits<double>::infinity();
    decltype(f()) result{};
    for (int r = 0; r < repeat; ++r) {
        const auto start = std::chrono::steady_clock::now();
        result = f();
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        seconds = std::min(seconds, s);
    }
    return result;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Vertex count from an OFF header without reading the file; nullopt when the file is not a plain
// OFF file (compressed, another format, an unusual header), which is then read whole.
std::optional<long> off_vertex_count(const std::filesystem::path& path) {
    if (path.extension() != ".off") return std::nullopt;
    std::ifstream in(path);
    std::string line;
    bool keyword = false;
    while (std::getline(in, line)) {
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        std::istringstream tokens(line);
        std::string first;
        if (!(tokens >> first)) continue;
        if (!keyword) {
            if (first.size() < 3 || first.compare(first.size() - 3, 3, "OFF") != 0) {
                return std::nullopt;
            }
            keyword = true;
            if (!(tokens >> first)) continue;  // counts on the next line
        }
        try {
            std::size_t used = 0;
            const long n = std::stol(first, &used);
            if (used != first.size() || n < 0) return std::nullopt;
            return n;
        } catch (const std::exception&) {
            return std::nullopt;
        }
    }
    return std::nullopt;
}

// The mesh with the most vertices in `dir`, or an empty path if it holds none.
std::filesystem::path largest_mesh(const std::filesystem::path& dir) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        if (!e.is_regular_file()) continue;
        try {
            (void)cald::format_from_path(e.path());
            files.push_back(e.path());
        } catch (const std::exception&) {
        }
    }
    std::sort(files.begin(), files.end());
    std::filesystem::path best;
    long most = -1;
    for (const auto& path : files) {
        long n = -1;
        if (const auto header = off_vertex_count(path)) {
            n = *header;
        } else {
            try {
                n = static_cast<long>(cald::read_mesh(path).mesh.num_vertices());
            } catch (const std::exception&) {
                continue;  // an unreadable file is not a candidate
            }
        }
        if (n > most) {
            most = n;
            best = path;
        }
    }
    return best;
}

std::string machine_line() {
    std::ifstream in("/proc/cpuinfo");
    std::string line, model = "unknown CPU";
    int cpus = 0;
    while (std::getline(in, line)) {
        if (line.rfind("processor", 0) == 0) ++cpus;
        if (line.rfind("model name", 0) == 0 && model == "unknown CPU") {
            const auto colon = line.find(':');
            if (colon != std::string::npos)
                model = line.substr(line.find_first_not_of(" \t", colon + 1));
        }
    }
    return model + ", " + std::to_string(cpus) + " logical cores; Eigen " +
           std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
           std::to_string(EIGEN_MINOR_VERSION) + ", " + std::to_string(Eigen::nbThreads()) +
           " thread(s), " + Eigen::SimdInstructionSetsInUse();
}

std::vector<int> parse_degrees(const std::string& text) {
    std::vector<int> out;
    std::stringstream ss(text);
    for (std::string cell; std::getline(ss, cell, ',');) {
        std::size_t used = 0;
        const int d = std::stoi(cell, &used);
        if (used != cell.size() || d < 0) throw std::invalid_argument("bad degree " + cell);
        out.push_back(d);
    }
    if (out.empty()) throw std::invalid_argument("no degree");
    return out;
}

// The weights spharm_fit uses with area_weighted: a third of the spherical area of each vertex's
// triangles, floored so that they stay positive.
Eigen::VectorXd area_weights(const cald::Vertices& sphere, const cald::Faces& faces) {
    const Eigen::VectorXd areas = cald::spherical_face_areas(sphere, faces);
    Eigen::VectorXd w = Eigen::VectorXd::Zero(sphere.rows());
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
        for (int c = 0; c < 3; ++c) w(faces(f, c)) += areas(f) / 3.0;
    }
    const double floor = 1e-12 * 4.0 * std::numbers::pi /
                         static_cast<double>(std::max<Eigen::Index>(1, sphere.rows()));
    return w.cwiseMax(floor);
}

struct Row {
    int degree = 0;
    long coefficients = 0;
    double fit = 0, least_squares = -1, errors = 0, normalise = -1, reconstruct = 0, evaluate = 0;
    double mean_error = 0, max_error = 0, condition = 0;
    double coefficient_difference = -1;    // |spharm_fit - sh_least_squares|, should be ~0
    double evaluate_error_difference = 0;  // mean error from spharm_evaluate vs errors[degree]
    std::string note;
};

std::string seconds_text(double s) {
    if (s < 0) return "-";
    char text[32];
    std::snprintf(text, sizeof text, s < 0.1 ? "%.4f" : s < 10 ? "%.3f" : "%.1f", s);
    return text;
}

int usage() {
    std::fprintf(stderr,
                 "usage: bench_spharm [--mesh PATH] [--sphere PATH] [--full-map] "
                 "[--degrees 6,15,30,60] [--level L] [--repeat N] [--area-weighted] "
                 "[--max-condition X] [--no-split] [--csv F]\n");
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    const std::filesystem::path source = CALD_SOURCE_DIR;
    const std::filesystem::path shared = source / ".." / "shared" / "data" / "meshes";
    std::filesystem::path mesh_path, sphere_path;
    std::string csv_path;
    std::vector<int> degrees{6, 15, 30, 60};
    int level = 5, repeat = 1;
    bool full_map = false, area_weighted = false, split = true;
    double max_condition = std::numeric_limits<double>::infinity();
    std::string command = argv[0];
    for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
    try {
        for (int i = 1; i < argc; ++i) {
            const std::string a = argv[i];
            if (a == "--mesh" && i + 1 < argc)
                mesh_path = argv[++i];
            else if (a == "--sphere" && i + 1 < argc)
                sphere_path = argv[++i];
            else if (a == "--full-map")
                full_map = true;
            else if (a == "--degrees" && i + 1 < argc)
                degrees = parse_degrees(argv[++i]);
            else if (a == "--level" && i + 1 < argc)
                level = std::stoi(argv[++i]);
            else if (a == "--repeat" && i + 1 < argc)
                repeat = std::max(1, std::stoi(argv[++i]));
            else if (a == "--area-weighted")
                area_weighted = true;
            else if (a == "--max-condition" && i + 1 < argc)
                max_condition = std::stod(argv[++i]);
            else if (a == "--no-split")
                split = false;
            else if (a == "--csv" && i + 1 < argc)
                csv_path = argv[++i];
            else
                return usage();
        }
    } catch (const std::exception&) {
        return usage();
    }
    if (mesh_path.empty()) {
        if (std::filesystem::is_directory(shared)) mesh_path = largest_mesh(shared);
        if (mesh_path.empty()) {
            std::printf(
                "bench_spharm: no shared meshes in %s and no --mesh given; nothing to measure\n",
                shared.lexically_normal().string().c_str());
            return 0;
        }
    }

    try {
        std::printf("machine: %s\ncommand: %s\n", machine_line().c_str(), command.c_str());
        std::string name = mesh_path.filename().string();
        name = name.substr(0, name.find('.'));
        auto start = std::chrono::steady_clock::now();
        cald::TriMesh object = cald::read_mesh(mesh_path).mesh;
        const double read_seconds = seconds_since(start);
        const long n = static_cast<long>(object.num_vertices());
        cald::Vertices sphere;
        std::string map_label, map_text;
        if (!sphere_path.empty()) {
            sphere = cald::read_mesh(sphere_path).mesh.V;
            if (sphere.rows() != object.num_vertices()) {
                std::fprintf(stderr, "bench_spharm: %s has %ld vertices but %s has %ld\n",
                             mesh_path.string().c_str(), n, sphere_path.string().c_str(),
                             static_cast<long>(sphere.rows()));
                return 1;
            }
            // Files store few digits: renormalise, but refuse what is not a map onto the sphere.
            const double worst = (sphere.rowwise().norm().array() - 1.0).abs().maxCoeff();
            if (!(worst <= 1e-3)) {
                std::fprintf(stderr, "bench_spharm: %s is not on the unit sphere (|r - 1| = %g)\n",
                             sphere_path.string().c_str(), worst);
                return 1;
            }
            cald::normalize_rows(sphere);
            map_label = "file";
            map_text = "read from " + sphere_path.string();
        } else {
            start = std::chrono::steady_clock::now();
            const cald::GenusZeroMesh checked(std::move(object));
            const double check_seconds = seconds_since(start);
            cald::CaldOptions options;
            options.init_only = !full_map;
            start = std::chrono::steady_clock::now();
            const cald::CaldResult map = cald::cald_map(checked, options);
            const double map_seconds = seconds_since(start);
            object = checked.mesh();
            sphere = map.points;
            const auto& m = map.final_input_metrics;
            char text[256];
            std::snprintf(
                text, sizeof text, "%s, %.2f s (mesh check %.2f s); Ca %.3f, Cs %.3f, %zu flipped",
                full_map ? "full CALD" : "CALD Algorithm 1 only (init_only)", map_seconds,
                check_seconds, m.area_distortion, m.length_distortion, m.flipped_triangles);
            map_label = full_map ? "CALD" : "init-only";
            map_text = text;
        }
        const double diagonal = cald::bounding_box_diagonal(object);
        const Eigen::VectorXd weights =
            area_weighted ? area_weights(sphere, object.F) : Eigen::VectorXd();
        std::printf("mesh: %s, %ld vertices, %ld faces (read %.2f s), bbox diagonal %.6g\n",
                    mesh_path.string().c_str(), n, static_cast<long>(object.num_faces()),
                    read_seconds, diagonal);
        std::printf("map: %s\n", map_text.c_str());
        std::printf(
            "fit: %s, best of %d; reconstruct on icosphere level %d (%ld vertices); max "
            "condition %g\n\n",
            area_weighted ? "area-weighted" : "unweighted", repeat, level,
            10L * (1L << (2 * level)) + 2, max_condition);
        std::printf(
            "| mesh | vertices | map | degree | coefficients | fit s | of which LS s | of which "
            "errors s | normalise s | reconstruct s | evaluate-at-vertices s | mean error %% "
            "diag | max error %% diag | condition |\n"
            "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        std::fflush(stdout);

        std::vector<Row> rows;
        for (const int degree : degrees) {
            Row row;
            row.degree = degree;
            row.coefficients = cald::sh_count(degree);
            try {
                cald::SpharmFitOptions options;
                options.degree = degree;
                options.area_weighted = area_weighted;
                options.max_condition = max_condition;
                std::fprintf(stderr, "degree %d: spharm_fit...\n", degree);
                const cald::SpharmFit fit = best_of(
                    repeat, row.fit, [&] { return cald::spharm_fit(object, sphere, options); });
                row.condition = fit.condition;
                const auto& e = fit.errors[static_cast<std::size_t>(degree)];
                row.mean_error = 100.0 * e.mean / diagonal;
                row.max_error = 100.0 * e.max / diagonal;
                if (split) {
                    std::fprintf(stderr, "degree %d: sh_least_squares...\n", degree);
                    const cald::ShLeastSquares ls = best_of(repeat, row.least_squares, [&] {
                        return cald::sh_least_squares(sphere, object.V, degree, weights,
                                                      max_condition);
                    });
                    row.coefficient_difference =
                        (ls.coefficients - fit.model.coefficients).cwiseAbs().maxCoeff();
                }
                std::fprintf(stderr, "degree %d: errors, normalise, reconstruct, evaluate...\n",
                             degree);
                (void)best_of(repeat, row.errors,
                              [&] { return cald::spharm_errors(fit.model, object.V, sphere); });
                try {
                    const cald::SpharmModel normalised = best_of(
                        repeat, row.normalise, [&] { return cald::foe_normalize(fit.model); });
                    for (const std::string& w : normalised.normalization->warnings) {
                        row.note += "FOE: " + w + "; ";
                    }
                } catch (const std::exception& x) {
                    row.note += std::string("normalise failed: ") + x.what() + "; ";
                }
                (void)best_of(repeat, row.reconstruct,
                              [&] { return cald::spharm_reconstruct(fit.model, level); });
                const cald::Vertices at_vertices = best_of(
                    repeat, row.evaluate, [&] { return cald::spharm_evaluate(fit.model, sphere); });
                const double mean =
                    (at_vertices - object.V).rowwise().norm().mean() / diagonal * 100.0;
                row.evaluate_error_difference = std::abs(mean - row.mean_error);
                if (row.condition > library_max_condition) {
                    row.note += "condition above the library's default limit; ";
                }
            } catch (const std::exception& x) {
                row.note += x.what();
                row.fit = -1;
            }
            if (row.fit < 0) {
                std::printf("| %s | %ld | %s | %d | %ld | failed: %s |\n", name.c_str(), n,
                            map_label.c_str(), degree, row.coefficients, row.note.c_str());
            } else {
                std::printf(
                    "| %s | %ld | %s | %d | %ld | %s | %s | %s | %s | %s | %s | %.4f | %.3f | "
                    "%.3g%s |\n",
                    name.c_str(), n, map_label.c_str(), degree, row.coefficients,
                    seconds_text(row.fit).c_str(), seconds_text(row.least_squares).c_str(),
                    seconds_text(row.errors).c_str(), seconds_text(row.normalise).c_str(),
                    seconds_text(row.reconstruct).c_str(), seconds_text(row.evaluate).c_str(),
                    row.mean_error, row.max_error, row.condition,
                    row.condition > library_max_condition ? " (!)" : "");
            }
            std::fflush(stdout);
            rows.push_back(row);
        }

        std::printf("\n");
        for (const Row& r : rows) {
            if (r.fit < 0) continue;
            if (r.coefficient_difference > 1e-9 * diagonal) {
                std::printf(
                    "degree %d: spharm_fit and sh_least_squares coefficients differ by %g\n",
                    r.degree, r.coefficient_difference);
            }
            if (r.evaluate_error_difference > 1e-9) {
                std::printf(
                    "degree %d: mean error from spharm_evaluate differs from spharm_errors by "
                    "%g%% of the diagonal\n",
                    r.degree, r.evaluate_error_difference);
            }
            if (!r.note.empty()) std::printf("degree %d: %s\n", r.degree, r.note.c_str());
        }
        std::printf(
            "(fit = spharm_fit, which includes the per-degree errors; LS = sh_least_squares "
            "alone; errors = spharm_errors alone; (!) = condition above %g, the default limit)\n",
            library_max_condition);

        if (!csv_path.empty()) {
            const std::filesystem::path target = csv_path;
            std::filesystem::path temporary = target;
            temporary += ".tmp";
            {
                std::ofstream csv(temporary);
                csv << "mesh,vertices,map,area_weighted,degree,coefficients,fit_s,least_squares_s,"
                       "errors_s,normalise_s,reconstruct_s,reconstruct_level,evaluate_s,"
                       "mean_error_pct_diag,max_error_pct_diag,condition,note\n";
                for (const Row& r : rows) {
                    std::string note = r.note;
                    std::replace(note.begin(), note.end(), ',', ';');
                    csv << name << ',' << n << ',' << map_label << ',' << area_weighted << ','
                        << r.degree << ',' << r.coefficients << ',' << r.fit << ','
                        << r.least_squares << ',' << r.errors << ',' << r.normalise << ','
                        << r.reconstruct << ',' << level << ',' << r.evaluate << ',' << r.mean_error
                        << ',' << r.max_error << ',' << r.condition << ',' << note << '\n';
                }
                if (!csv) {
                    std::fprintf(stderr, "bench_spharm: cannot write %s\n", csv_path.c_str());
                    return 2;
                }
            }
            std::filesystem::rename(temporary, target);
        }
    } catch (const std::exception& x) {
        std::fprintf(stderr, "bench_spharm: %s\n", x.what());
        return 2;
    }
    return 0;
}
