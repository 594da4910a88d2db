// How the spherical maps scale with the size of a real mesh: time, iterations, peak memory and
// quality at about 10k, 100k and 1M vertices, set against the cost of one sparse Cholesky
// factorisation of the same mesh.
//
//   build/release/bench/bench_map_scaling [--method authalic|cald|both] [--meshes DIR]
//                                         [--only NAME] [--max-vertices N] [--max-iterations N]
//                                         [--threads-check] [--repeat N] [--csv OUT.csv]
//                                         [--markdown OUT.md]
//
// Meshes: med_hippocampus_spharmpdm_1002v.off, peer_brain.off and igea_134kv.off.gz from DIR
// (default ../shared/data/meshes); --only NAME takes instead every mesh in DIR whose file name
// contains NAME. Versions of each: the mesh as it is, and 1-to-4 midpoint subdivisions
// (refine_mesh) of it with about 10k, 100k and 1M vertices; a subdivision multiplies the count
// by about 4, so the version for a target T is the first with at least T / 2 vertices (it has
// T / 2 to 2 T). A target the mesh as it is already reaches gives no version of its own;
// --max-vertices N drops versions larger than N.
//
// Each run is a child process (fork, then exec of this program with a hidden --child
// argument, then wait4), which reads and refines the mesh itself: so the peak resident memory
// of the child, its getrusage ru_maxrss taken right after the map, is that run's alone
// (reading, refining and mapping the mesh; the parent holds no mesh when it forks). The
// child then times one CHOLMOD factorisation (Eigen::CholmodSupernodalLLT: analyse, factor;
// OpenBLAS on one thread, as in the map) and solve with three right-hand sides of the
// cotangent Laplacian plus 1e-3 times the lumped mass matrix (object scaled to area 4 pi) of the
// same mesh, and sends its figures back through a pipe. "map/chol" is the map's seconds over that
// time: how many factorisations the map costs.
//
// --threads-check: the smallest version in the run is mapped by the authalic method twice
// more, with OMP_NUM_THREADS and OPENBLAS_NUM_THREADS set to 1 and then 2 in the child. The
// child sets them before the exec, because OpenMP and OpenBLAS read them when they are loaded,
// not when they are used. (On one thread the metric and the start's levels are also made in
// turn rather than ahead, AuthalicOptions::work_ahead, so the check covers that too.) The rows
// show a hash of the sphere points; the summary says whether the two maps are bit-identical.
//
// --repeat N: the largest version in the run is mapped by the authalic method N times more
// (each a child of its own, its rows after the others; N + 1 times with --method cald, which
// maps no authalic version first); the summary says whether all its runs gave bit-identical
// points. (Before session 17, two orderings at once could draw on one random state, and the
// 1M map changed from run to run: sparse_cholesky.h.)
//
// --max-iterations N bounds the authalic map (default: AuthalicOptions' default), so a run on
// the largest versions can be bounded; CALD keeps its own defaults.

#include <omp.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/CholmodSupport>
#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cald/core/genus_zero_mesh.h"
#include "cald/core/geometry.h"
#include "cald/core/subdivide.h"
#include "cald/io/mesh_io.h"
#include "cald/param/authalic.h"
#include "cald/param/bijectivity.h"
#include "cald/param/cald.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Weight of the lumped mass matrix added to the cotangent Laplacian, whose kernel (the
/// constants) it removes; small, so the factorisation is the Laplacian's.
constexpr double kMassWeight = 1e-3;

// ---------------------------------------------------------------------------------------------
// The child: one map of one version of one mesh, figures written to a pipe as "key value" lines.

class Report {
  public:
    void put(const char* key, double value) {
        char text[64];
        std::snprintf(text, sizeof text, "%.17g", value);
        put(key, std::string(text));
    }
    void put(const char* key, std::string value) {
        std::replace(value.begin(), value.end(), '\n', ' ');
        text_ += std::string(key) + ' ' + value + '\n';
    }
    /// Writes everything to `fd` and closes it.
    void send(int fd) const {
        std::size_t done = 0;
        while (done < text_.size()) {
            const ssize_t n = ::write(fd, text_.data() + done, text_.size() - done);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) break;
            done += static_cast<std::size_t>(n);
        }
        ::close(fd);
    }

  private:
    std::string text_;
};

/// FNV-1a over the bytes of the points: equal hashes for bit-identical maps.
std::string points_hash(const cald::Vertices& points) {
    std::uint64_t h = 14695981039346656037ull;
    const auto* bytes = reinterpret_cast<const unsigned char*>(points.data());
    const std::size_t size = static_cast<std::size_t>(points.size()) * sizeof(double);
    for (std::size_t i = 0; i < size; ++i) {
        h ^= bytes[i];
        h *= 1099511628211ull;
    }
    char text[32];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
    return text;
}

double peak_rss_mib() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: KiB
}

/// The cotangent Laplacian (cot a + cot b) / 2 of the mesh scaled to area 4 pi, plus
/// kMassWeight times its lumped mass matrix: symmetric positive definite.
Eigen::SparseMatrix<double> cotangent_system(const cald::TriMesh& mesh) {
    const double area_scale = 4.0 * std::numbers::pi / cald::surface_area(mesh);
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<std::size_t>(mesh.num_faces()) * 15);
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)).transpose();
        const Eigen::Vector3d p1 = mesh.V.row(mesh.F(f, 1)).transpose();
        const Eigen::Vector3d p2 = mesh.V.row(mesh.F(f, 2)).transpose();
        const double mass = kMassWeight * area_scale * 0.5 * (p1 - p0).cross(p2 - p0).norm() / 3.0;
        for (int k = 0; k < 3; ++k) {
            const int i = mesh.F(f, k), a = mesh.F(f, (k + 1) % 3), b = mesh.F(f, (k + 2) % 3);
            t.emplace_back(i, i, mass);
            const Eigen::Vector3d x = mesh.V.row(a) - mesh.V.row(i);
            const Eigen::Vector3d y = mesh.V.row(b) - mesh.V.row(i);
            const double twice_area = x.cross(y).norm();
            if (!(twice_area > 0.0)) continue;  // a degenerate corner adds no stiffness
            const double w = 0.5 * x.dot(y) / twice_area;
            t.emplace_back(a, a, w);
            t.emplace_back(b, b, w);
            t.emplace_back(a, b, -w);
            t.emplace_back(b, a, -w);
        }
    }
    Eigen::SparseMatrix<double> A(mesh.num_vertices(), mesh.num_vertices());
    A.setFromTriplets(t.begin(), t.end());
    return A;
}

void time_cholmod(const cald::TriMesh& mesh, Report& report) {
    const Eigen::SparseMatrix<double> A = cotangent_system(mesh);
    const Eigen::MatrixXd rhs = mesh.V;
    Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> llt;
    llt.cholmod().print = 0;
    // On one BLAS thread, as the map's own factorisations run (param/sparse_cholesky.h): the
    // OpenMP build of OpenBLAS follows the calling thread's OpenMP count. (On two threads it was
    // slower still: 1.8 s against 0.7 s at 64k vertices.)
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    struct Restore {
        int threads;
        ~Restore() { omp_set_num_threads(threads); }
    } restore{threads};
    auto start = Clock::now();
    llt.analyzePattern(A);
    report.put("chol_analyse_s", seconds_since(start));
    start = Clock::now();
    llt.factorize(A);
    report.put("chol_factor_s", seconds_since(start));
    if (llt.info() != Eigen::Success) {
        report.put("chol_error", std::string("the cotangent system could not be factored"));
        return;
    }
    start = Clock::now();
    const Eigen::MatrixXd x = llt.solve(rhs);
    report.put("chol_solve_s", seconds_since(start));
    report.put("chol_residual", (A * x - rhs).norm() / rhs.norm());
}

void put_metrics(Report& report, const cald::DistortionMetrics& m) {
    report.put("ca", m.area_distortion);
    report.put("ca_obj", m.area_distortion_object_weighted);
    report.put("cs", m.length_distortion);
    report.put("flips", static_cast<double>(m.flipped_triangles));
}

int child_main(int fd, const std::filesystem::path& path, Eigen::Index min_vertices,
               const std::string& method, int max_iterations, bool cholmod) {
    Report report;
    try {
        cald::TriMesh input = cald::read_mesh(path).mesh;
        if (input.num_vertices() < min_vertices) {
            input = cald::refine_mesh(input, std::numeric_limits<double>::infinity(), min_vertices);
        }
        const cald::GenusZeroMesh mesh(std::move(input));
        report.put("vertices", static_cast<double>(mesh.mesh().num_vertices()));
        report.put("faces", static_cast<double>(mesh.mesh().num_faces()));
        const auto start = Clock::now();
        if (method == "authalic") {
            cald::AuthalicOptions options;
            if (max_iterations >= 0) options.max_iterations = max_iterations;
            const cald::AuthalicResult r = cald::authalic_map(mesh, options);
            report.put("seconds", seconds_since(start));
            report.put("start_s", r.seconds_start);
            report.put("factor_s", r.seconds_factor);
            report.put("factor_wait_s", r.seconds_factor_wait);
            report.put("optimise_s", r.seconds_optimise);
            report.put("iterations", r.iterations);
            report.put("converged", r.converged ? 1.0 : 0.0);
            put_metrics(report, r.final_metrics);
            report.put("certified", r.certificate.bijective() ? 1.0 : 0.0);
            report.put("hash", points_hash(r.points));
        } else {
            const cald::CaldResult r = cald::cald_map(mesh);
            report.put("seconds", seconds_since(start));
            report.put("iterations", r.iterations);
            report.put("converged", r.converged ? 1.0 : 0.0);
            put_metrics(report, r.final_input_metrics);
            const auto certificate = cald::certify_spherical_map(mesh.mesh().F, r.points);
            report.put("certified", certificate.bijective() ? 1.0 : 0.0);
            report.put("hash", points_hash(r.points));
        }
        report.put("rss_mib", peak_rss_mib());
        if (cholmod) time_cholmod(mesh.mesh(), report);
    } catch (const std::exception& e) {
        report.put("error", std::string(e.what()));
        report.send(fd);
        return 4;
    }
    report.send(fd);
    return 0;
}

// ---------------------------------------------------------------------------------------------
// The parent: versions, children, rows.

struct Child {
    std::map<std::string, std::string> values;
    std::string failure;  ///< empty when the child ran to the end
    double peak_rss_mib = 0.0;
    double cpu_seconds = 0.0;
};

Child run_child(const std::vector<std::string>& args, int threads) {
    Child out;
    int fds[2];
    if (::pipe(fds) != 0) {
        out.failure = std::string("pipe: ") + std::strerror(errno);
        return out;
    }
    std::fflush(stdout);
    std::fflush(stderr);
    const pid_t pid = ::fork();
    if (pid < 0) {
        out.failure = std::string("fork: ") + std::strerror(errno);
        ::close(fds[0]);
        ::close(fds[1]);
        return out;
    }
    if (pid == 0) {
        ::close(fds[0]);
        if (threads > 0) {
            const std::string n = std::to_string(threads);
            ::setenv("OMP_NUM_THREADS", n.c_str(), 1);
            ::setenv("OPENBLAS_NUM_THREADS", n.c_str(), 1);
        }
        std::vector<std::string> full = args;
        full.insert(full.begin() + 2, std::to_string(fds[1]));  // after argv[0] and --child
        std::vector<char*> argv;
        for (std::string& a : full) argv.push_back(a.data());
        argv.push_back(nullptr);
        ::execv("/proc/self/exe", argv.data());
        _exit(127);
    }
    ::close(fds[1]);
    std::string text;
    char buffer[4096];
    for (;;) {
        const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        text.append(buffer, static_cast<std::size_t>(n));
    }
    ::close(fds[0]);
    int status = 0;
    rusage usage{};
    while (::wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
    }
    out.peak_rss_mib = static_cast<double>(usage.ru_maxrss) / 1024.0;
    out.cpu_seconds = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                      1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    std::stringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
        const auto space = line.find(' ');
        if (space != std::string::npos) out.values[line.substr(0, space)] = line.substr(space + 1);
    }
    if (WIFSIGNALED(status)) {
        out.failure = "killed by signal " + std::to_string(WTERMSIG(status));
    } else if (const auto e = out.values.find("error"); e != out.values.end()) {
        out.failure = e->second;
    } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        out.failure = "exit status " + std::to_string(WEXITSTATUS(status));
    }
    return out;
}

std::optional<double> number(const Child& child, const char* key) {
    const auto found = child.values.find(key);
    if (found == child.values.end()) return std::nullopt;
    return std::stod(found->second);
}

struct Cell {
    std::string shown = "-", csv;
};

Cell fixed(const std::optional<double>& value, int digits) {
    if (!value) return {};
    char shown[64], csv[64];
    std::snprintf(shown, sizeof shown, "%.*f", digits, *value);
    std::snprintf(csv, sizeof csv, "%.9g", *value);
    return {shown, csv};
}

Cell integer(const std::optional<double>& value) {
    if (!value) return {};
    const std::string s = std::to_string(std::llround(*value));
    return {s, s};
}

Cell flag(const std::optional<double>& value) {
    if (!value) return {};
    const char* s = *value != 0.0 ? "yes" : "no";
    return {s, s};
}

Cell text(const std::string& value) { return {value, value}; }

struct Column {
    const char* key;    ///< CSV header
    const char* head;   ///< terminal header
    const char* title;  ///< markdown header
    int width;          ///< terminal width (negative: left-aligned)
};

// clang-format off
const Column kColumns[] = {
    {"mesh", "mesh", "mesh", -32},
    {"vertices", "verts", "V", 8},
    {"faces", "faces", "F", 8},
    {"method", "method", "method", -8},
    {"threads", "thr", "threads", 3},
    {"seconds", "sec", "s", 8},
    {"start_s", "start", "start s", 7},
    {"factor_s", "factor", "factor s (beside the start)", 7},
    {"factor_wait_s", "fwait", "factor wait s", 6},
    {"optimise_s", "optim", "optimise s", 8},
    {"iterations", "it", "it", 5},
    {"converged", "cv", "converged", 3},
    {"peak_rss_mib", "RSS_MiB", "peak RSS MiB", 8},
    {"child_peak_rss_mib", "childRSS", "child peak RSS MiB (with CHOLMOD test)", 8},
    {"cpu_seconds", "cpu_s", "child CPU s", 8},
    {"ca", "Ca", "Ca", 6},
    {"ca_obj", "Ca_obj", "Ca_obj", 7},
    {"cs", "Cs", "Cs", 6},
    {"flips", "flips", "flips", 5},
    {"certified", "cert", "certified", 4},
    {"chol_seconds", "chol_s", "CHOLMOD s", 7},
    {"map_over_chol", "map/chol", "map / CHOLMOD", 8},
    {"points_hash", "points_hash", "points hash", -16},
    {"note", "note", "note", -1},
};
// clang-format on

std::map<std::string, Cell> cells(const std::string& name, const std::string& method, int threads,
                                  const Child& child) {
    std::map<std::string, Cell> c;
    c["mesh"] = text(name);
    c["method"] = text(method);
    c["threads"] = threads > 0 ? text(std::to_string(threads)) : Cell{};
    c["vertices"] = integer(number(child, "vertices"));
    c["faces"] = integer(number(child, "faces"));
    c["seconds"] = fixed(number(child, "seconds"), 2);
    c["start_s"] = fixed(number(child, "start_s"), 2);
    c["factor_s"] = fixed(number(child, "factor_s"), 2);
    c["factor_wait_s"] = fixed(number(child, "factor_wait_s"), 2);
    c["optimise_s"] = fixed(number(child, "optimise_s"), 2);
    c["iterations"] = integer(number(child, "iterations"));
    c["converged"] = flag(number(child, "converged"));
    c["peak_rss_mib"] = fixed(number(child, "rss_mib"), 1);
    if (child.peak_rss_mib > 0.0) c["child_peak_rss_mib"] = fixed(child.peak_rss_mib, 1);
    c["cpu_seconds"] = fixed(child.cpu_seconds, 2);
    c["ca"] = fixed(number(child, "ca"), 3);
    c["ca_obj"] = fixed(number(child, "ca_obj"), 3);
    c["cs"] = fixed(number(child, "cs"), 3);
    c["flips"] = integer(number(child, "flips"));
    c["certified"] = flag(number(child, "certified"));
    const auto analyse = number(child, "chol_analyse_s");
    const auto factor = number(child, "chol_factor_s");
    const auto solve = number(child, "chol_solve_s");
    if (analyse && factor && solve) {
        const double chol = *analyse + *factor + *solve;
        c["chol_seconds"] = fixed(chol, 3);
        if (const auto s = number(child, "seconds")) c["map_over_chol"] = fixed(*s / chol, 1);
    }
    if (const auto h = child.values.find("hash"); h != child.values.end()) {
        c["points_hash"] = text(h->second);
    }
    std::string note = child.failure;
    if (const auto e = child.values.find("chol_error"); e != child.values.end()) {
        note += (note.empty() ? "" : "; ") + e->second;
    }
    if (!note.empty()) c["note"] = text(note);
    return c;
}

std::string pad(const std::string& value, int width) {
    const auto w = static_cast<std::size_t>(std::abs(width));
    if (value.size() >= w) return value;
    const std::string fill(w - value.size(), ' ');
    return width < 0 ? value + fill : fill + value;
}

/// One version of a mesh: the mesh as it is (min_vertices 0) or refined to min_vertices.
struct Version {
    std::filesystem::path path;
    std::string name;
    Eigen::Index min_vertices = 0;
    Eigen::Index vertices = 0;  ///< expected
};

/// The versions of a closed genus-zero mesh with `vertices` vertices: as it is, and for each
/// target the first 1-to-4 subdivision with at least target / 2 vertices (each pass makes
/// V + E = 4 V - 6 vertices).
std::vector<Eigen::Index> version_sizes(Eigen::Index vertices) {
    std::vector<Eigen::Index> sizes{vertices};
    for (const Eigen::Index target : {10'000, 100'000, 1'000'000}) {
        Eigen::Index v = vertices;
        for (int pass = 0; pass < 8 && v < target / 2; ++pass) v = 4 * v - 6;
        if (std::find(sizes.begin(), sizes.end(), v) == sizes.end()) sizes.push_back(v);
    }
    return sizes;
}

int usage() {
    std::fprintf(stderr,
                 "usage: bench_map_scaling [--method authalic|cald|both] [--meshes DIR] "
                 "[--only NAME] [--max-vertices N] [--max-iterations N] [--threads-check] "
                 "[--repeat N] [--csv F] [--markdown F]\n");
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    // --child FD PATH MIN_VERTICES METHOD MAX_ITERATIONS CHOLMOD: one run, from run_child().
    if (argc == 8 && std::string(argv[1]) == "--child") {
        return child_main(std::atoi(argv[2]), argv[3], std::atol(argv[4]), argv[5],
                          std::atoi(argv[6]), std::string(argv[7]) == "1");
    }
    const std::filesystem::path source = CALD_SOURCE_DIR;
    std::filesystem::path dir = source / ".." / "shared" / "data" / "meshes";
    long max_vertices = std::numeric_limits<long>::max();
    int max_iterations = -1;
    bool threads_check = false;
    int repeat = 0;
    std::string csv_path, markdown_path, only;
    std::vector<std::string> methods{"authalic"};
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--meshes" && i + 1 < argc) {
            dir = argv[++i];
        } else if (a == "--only" && i + 1 < argc) {
            only = argv[++i];
        } else if (a == "--max-vertices" && i + 1 < argc) {
            max_vertices = std::stol(argv[++i]);
        } else if (a == "--max-iterations" && i + 1 < argc) {
            max_iterations = std::stoi(argv[++i]);
            if (max_iterations < 0) return usage();
        } else if (a == "--threads-check") {
            threads_check = true;
        } else if (a == "--repeat" && i + 1 < argc) {
            repeat = std::stoi(argv[++i]);
            if (repeat < 0) return usage();
        } else if (a == "--csv" && i + 1 < argc) {
            csv_path = argv[++i];
        } else if (a == "--markdown" && i + 1 < argc) {
            markdown_path = argv[++i];
        } else if (a == "--method" && i + 1 < argc) {
            const std::string m = argv[++i];
            if (m == "authalic" || m == "cald")
                methods = {m};
            else if (m == "both")
                methods = {"authalic", "cald"};
            else
                return usage();
        } else {
            return usage();
        }
    }

    std::vector<std::filesystem::path> files;
    if (only.empty()) {
        for (const char* n :
             {"med_hippocampus_spharmpdm_1002v.off", "peer_brain.off", "igea_134kv.off.gz"}) {
            if (std::filesystem::exists(dir / n))
                files.push_back(dir / n);
            else
                std::fprintf(stderr, "bench_map_scaling: %s not in %s\n", n, dir.c_str());
        }
    } else if (std::filesystem::is_directory(dir)) {
        for (const auto& e : std::filesystem::directory_iterator(dir)) {
            const std::string n = e.path().filename().string();
            if (n.find(".off") != std::string::npos && n.find(only) != std::string::npos)
                files.push_back(e.path());
        }
        std::sort(files.begin(), files.end());
    }

    // The parent reads each mesh only to check it and count its versions, and lets it go
    // before any child starts.
    std::vector<Version> versions;
    for (const auto& path : files) {
        std::string name = path.filename().string();
        name = name.substr(0, name.find(".off"));
        Eigen::Index vertices = 0;
        try {
            const cald::GenusZeroMesh mesh(cald::read_mesh(path).mesh);
            vertices = mesh.mesh().num_vertices();
        } catch (const std::exception& e) {
            std::fprintf(stderr, "bench_map_scaling: skipping %s: %s\n", name.c_str(), e.what());
            continue;
        }
        for (const Eigen::Index v : version_sizes(vertices)) {
            if (v > max_vertices) {
                std::fprintf(stderr, "bench_map_scaling: %s at %ld vertices: over --max-vertices\n",
                             name.c_str(), static_cast<long>(v));
                continue;
            }
            versions.push_back({path, name, v == vertices ? 0 : v, v});
        }
    }

    std::ofstream csv, md;
    if (!csv_path.empty()) {
        csv.open(csv_path);
        for (const Column& column : kColumns) csv << (&column == kColumns ? "" : ",") << column.key;
        csv << '\n';
    }
    if (!markdown_path.empty()) {
        md.open(markdown_path);
        for (const Column& column : kColumns) md << "| " << column.title << ' ';
        md << "|\n";
        for (const Column& column : kColumns) md << (column.width < 0 ? "|---" : "|---:");
        md << "|\n";
    }
    {
        std::string header;
        for (const Column& column : kColumns) header += pad(column.head, column.width) + ' ';
        std::printf("%s\n", header.c_str());
    }
    const auto emit = [&](const std::map<std::string, Cell>& c) {
        const auto cell = [&](const Column& column) {
            const auto found = c.find(column.key);
            return found == c.end() ? Cell{} : found->second;
        };
        std::string line;
        for (const Column& column : kColumns) line += pad(cell(column).shown, column.width) + ' ';
        std::printf("%s\n", line.c_str());
        std::fflush(stdout);
        if (csv) {
            for (const Column& column : kColumns) {
                std::string value = cell(column).csv;
                if (value.find(',') != std::string::npos) value = '"' + value + '"';
                csv << (&column == kColumns ? "" : ",") << value;
            }
            csv << '\n' << std::flush;
        }
        if (md) {
            for (const Column& column : kColumns) md << "| " << cell(column).shown << ' ';
            md << "|\n" << std::flush;
        }
    };
    const auto child_args = [&](const Version& v, const std::string& method, bool cholmod) {
        return std::vector<std::string>{argv[0],
                                        "--child",
                                        v.path.string(),
                                        std::to_string(v.min_vertices),
                                        method,
                                        std::to_string(max_iterations),
                                        cholmod ? "1" : "0"};
    };

    // --repeat: the largest version's authalic points, hash -> runs.
    const Version* largest = versions.empty()
                                 ? nullptr
                                 : &*std::max_element(versions.begin(), versions.end(),
                                                      [](const Version& a, const Version& b) {
                                                          return a.vertices < b.vertices;
                                                      });
    std::map<std::string, int> repeat_hashes;
    int repeat_runs = 0;
    const auto count_repeat = [&](const Child& child) {
        ++repeat_runs;
        if (const auto h = child.values.find("hash"); h != child.values.end())
            ++repeat_hashes[h->second];
    };
    int runs = 0, failed = 0, certified = 0;
    double seconds = 0.0;
    for (const Version& v : versions) {
        for (const std::string& method : methods) {
            const Child child = run_child(child_args(v, method, true), 0);
            emit(cells(v.name, method, 0, child));
            if (repeat > 0 && &v == largest && method == "authalic") count_repeat(child);
            ++runs;
            failed += !child.failure.empty();
            certified += number(child, "certified").value_or(0.0) != 0.0;
            seconds += number(child, "seconds").value_or(0.0);
        }
    }
    std::vector<std::string> lines;
    char line[512];
    std::snprintf(line, sizeof line, "%d runs, %d failed, %d certified bijective; %.1f s mapping",
                  runs, failed, certified, seconds);
    lines.emplace_back(line);
    if (threads_check && !versions.empty()) {
        const Version& smallest = *std::min_element(
            versions.begin(), versions.end(),
            [](const Version& a, const Version& b) { return a.vertices < b.vertices; });
        std::string hashes[2];
        for (int threads = 1; threads <= 2; ++threads) {
            const Child child = run_child(child_args(smallest, "authalic", false), threads);
            emit(cells(smallest.name, "authalic", threads, child));
            if (const auto h = child.values.find("hash"); h != child.values.end())
                hashes[threads - 1] = h->second;
        }
        const bool same = !hashes[0].empty() && hashes[0] == hashes[1];
        std::snprintf(line, sizeof line,
                      "threads check, %s at %ld vertices: authalic points with "
                      "OMP_NUM_THREADS=OPENBLAS_NUM_THREADS=1 and =2 bit-identical: %s",
                      smallest.name.c_str(), static_cast<long>(smallest.vertices),
                      same ? "yes" : "no");
        lines.emplace_back(line);
    }
    if (repeat > 0 && largest != nullptr) {
        for (int k = repeat_runs > 0 ? 1 : 0; k <= repeat; ++k) {
            const Child child = run_child(child_args(*largest, "authalic", false), 0);
            emit(cells(largest->name, "authalic", 0, child));
            count_repeat(child);
        }
        int with_points = 0;
        std::string counts;
        for (const auto& [hash, n] : repeat_hashes) {
            with_points += n;
            counts += (counts.empty() ? "" : ", ") + hash + " x" + std::to_string(n);
        }
        lines.push_back("repeat check, " + largest->name + " at " +
                        std::to_string(largest->vertices) +
                        " vertices: " + std::to_string(repeat_runs) + " authalic runs, " +
                        std::to_string(with_points) + " with points, all bit-identical: " +
                        (with_points == repeat_runs && repeat_hashes.size() == 1 ? "yes" : "no") +
                        " (" + counts + ")");
    }
    std::printf("\n");
    for (const std::string& l : lines) std::printf("%s\n", l.c_str());
    if (md) {
        md << '\n';
        for (const std::string& l : lines) md << "- " << l << '\n';
    }
    return 0;
}
