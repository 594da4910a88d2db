# Benchmarks: measured, never asserted; not part of the default test run.
find_package(benchmark REQUIRED)

add_executable(bench_check bench_check.cpp)
target_link_libraries(bench_check PRIVATE cald::cald benchmark::benchmark cald_warnings)
target_compile_definitions(bench_check PRIVATE
    CALD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_map bench_map.cpp)
target_link_libraries(bench_map PRIVATE cald::cald cald_warnings)
target_compile_definitions(bench_map PRIVATE CALD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_spharm bench_spharm.cpp)
target_link_libraries(bench_spharm PRIVATE cald::cald cald_warnings)
target_compile_definitions(bench_spharm PRIVATE CALD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_remesh bench_remesh.cpp)
target_link_libraries(bench_remesh PRIVATE cald::cald cald_warnings)
target_compile_definitions(bench_remesh PRIVATE CALD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_surface bench_surface.cpp)
target_link_libraries(bench_surface PRIVATE cald::cald cald_warnings)
target_compile_definitions(bench_surface PRIVATE CALD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Children per run (fork + exec + wait4) for peak memory; times CHOLMOD itself, so links it.
add_executable(bench_map_scaling bench_map_scaling.cpp)
target_link_libraries(bench_map_scaling PRIVATE cald::cald CHOLMOD::CHOLMOD OpenMP::OpenMP_CXX
    cald_warnings)
target_compile_definitions(bench_map_scaling PRIVATE CALD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
