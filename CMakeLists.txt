cmake_minimum_required(VERSION 3.25)
project(cald VERSION 0.1.0 DESCRIPTION "Spherical mapping and SPHARM shape models for closed surfaces"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CALD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CALD_BUILD_BENCH "Build the benchmark harness" ON)
option(CALD_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CHOLMOD REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(GIFTI REQUIRED)
find_package(NIFTI2 REQUIRED)
find_package(CGAL 5.5 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)

# No multiply and add fused into one instruction where the source has two: GCC fuses by default
# in C++ even with -std=c++20, Clang within an expression, wherever the target has FMA. The
# authalic energy's block form and its one-face form (param/authalic_face.h) must round alike,
# and a map should not change with -march. (Baseline x86-64 has no FMA: no value changes there.)
add_compile_options($<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-ffp-contract=off>)

# Warnings belong to our targets only, never to the global flags.
add_library(cald_warnings INTERFACE)
target_compile_options(cald_warnings INTERFACE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)

add_subdirectory(src/cald)
add_subdirectory(apps/cald)

if(CALD_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(CALD_BUILD_BENCH)
    add_subdirectory(bench)
endif()
if(CALD_BUILD_FUZZERS)
    add_subdirectory(tests/fuzz)
endif()
