find_package(GTest REQUIRED)
include(GoogleTest)

# Real meshes live in ../shared/data beside the checkout; tests that need them skip without it.
set(CALD_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the shared test meshes (meshes/, bad/, formats/)")

function(cald_test name)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE cald::cald GTest::gtest GTest::gtest_main cald_warnings)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    target_compile_definitions(${name} PRIVATE
        CALD_TEST_DATA_DIR="${CALD_TEST_DATA_DIR}"
        CALD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        CALD_EXECUTABLE="$<TARGET_FILE:cald_app>")
    # ctest runs the tests side by side (-j2 in CI), each on as many OpenMP threads as there are
    # cores; with libgomp's default spin (300,000 rounds before a waiting thread sleeps) the
    # waiting threads hold the cores that the others need: the Release run took 86 s, and 48 and
    # 56 s in two runs with 3,000 rounds (2 cores). The spin count changes no result.
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600
        ENVIRONMENT "GOMP_SPINCOUNT=3000")
endfunction()

cald_test(test_core
    core/test_check.cpp
    core/test_collapse_hierarchy.cpp
    core/test_genus_zero_mesh.cpp
    core/test_geometry.cpp
    core/test_polygon.cpp
    core/test_shapes.cpp
    core/test_sphere.cpp
    core/test_topology.cpp)

cald_test(test_sh
    sh/test_basis.cpp
    sh/test_normalize.cpp
    sh/test_rotation.cpp
    sh/test_spharm.cpp
    sh/test_spharm_real.cpp)

cald_test(test_param
    param/test_authalic.cpp
    param/test_cald.cpp
    param/test_gauss_newton_metric.cpp
    param/test_metrics.cpp
    param/test_progressive.cpp
    param/test_sparse_cholesky.cpp
    param/test_tree_solve.cpp
    param/test_vertex_fan.cpp)
# test_tree_solve makes CHOLMOD factors of its own and sets OpenMP's thread count.
target_link_libraries(test_param PRIVATE CHOLMOD::CHOLMOD OpenMP::OpenMP_CXX)

cald_test(test_remesh
    remesh/test_geometry_image.cpp
    remesh/test_remesh.cpp
    remesh/test_sphere_locator.cpp)

cald_test(test_io
    io/test_byu.cpp
    io/test_freesurfer.cpp
    io/test_gifti.cpp
    io/test_image_io.cpp
    io/test_malformed.cpp
    io/test_mesh_io.cpp
    io/test_obj.cpp
    io/test_off.cpp
    io/test_ply.cpp
    io/test_real_files.cpp
    io/test_roundtrip.cpp
    io/test_spharm_io.cpp
    io/test_stl.cpp
    io/test_volume_io.cpp
    io/test_vtk.cpp)

cald_test(test_volume
    volume/test_components.cpp
    volume/test_surface.cpp
    volume/test_topology_repair.cpp)

cald_test(test_repair
    repair/test_decimate.cpp
    repair/test_mesh_repair.cpp)

cald_test(test_apps apps/test_cli.cpp apps/test_cli_repair.cpp apps/test_cli_surface.cpp)
target_link_libraries(test_apps PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_apps cald_app)
