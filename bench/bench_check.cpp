// Reading and checking: time per mesh for read_mesh and check_mesh, with the counts and the
// verdict beside the time. Meshes: ../shared/data/meshes when present, else the shipped data/.
//   build/release/bench/bench_check [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "cald/core/check.h"
#include "cald/io/mesh_io.h"

namespace {

std::vector<std::filesystem::path> meshes() {
    const std::filesystem::path root = CALD_SOURCE_DIR;
    std::filesystem::path dir = root / ".." / "shared" / "data" / "meshes";
    if (!std::filesystem::is_directory(dir)) dir = root / "data";
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        const std::string name = entry.path().filename().string();
        if (name.find(".off") != std::string::npos) files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

void bench_read(benchmark::State& state, const std::filesystem::path& path) {
    std::size_t faces = 0;
    for (auto _ : state) {
        const cald::LoadedMesh m = cald::read_mesh(path);
        faces = static_cast<std::size_t>(m.mesh.num_faces());
        benchmark::DoNotOptimize(m.mesh.V.data());
    }
    state.counters["faces"] = static_cast<double>(faces);
    state.counters["faces_per_s"] = benchmark::Counter(
        static_cast<double>(faces), benchmark::Counter::kIsIterationInvariantRate);
}

void bench_check(benchmark::State& state, const cald::TriMesh& mesh) {
    cald::MeshReport report;
    for (auto _ : state) {
        report = cald::check_mesh(mesh);
        benchmark::DoNotOptimize(report.edges);
    }
    state.counters["faces"] = static_cast<double>(report.faces);
    state.counters["genus"] = report.genus ? *report.genus : -1;
    state.counters["ok"] = report.can_map_to_sphere ? 1 : 0;
    state.counters["faces_per_s"] = benchmark::Counter(
        static_cast<double>(report.faces), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

int main(int argc, char** argv) {
    for (const auto& path : meshes()) {
        const std::string name = path.filename().string();
        benchmark::RegisterBenchmark(("read/" + name).c_str(), bench_read, path)
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark(("check/" + name).c_str(), bench_check,
                                     cald::read_mesh(path).mesh)
            ->Unit(benchmark::kMillisecond);
    }
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
