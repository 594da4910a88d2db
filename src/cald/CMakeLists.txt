# The library, one target per module so the dependency direction stays visible:
#   core <- sh <- io (coefficient files)
#   core <- sh <- param
#   core <- remesh
#   core <- volume (label maps: voxel topology repair, surface extraction)
#   core <- repair (mesh repair and decimation, through CGAL; kept out of the core)
# core and sh depend on Eigen only, param adds CHOLMOD (and OpenMP, for the loop over faces of
# the authalic energy and for holding an OpenBLAS under CHOLMOD to one thread; Threads, for the
# factorisation beside the start; libdl, to find OpenBLAS), io adds zlib and libgiftiio;
# nothing here prints or exits.
# io also links libpng privately, for geometry images (io/image_io.cpp), and libnifti2 for label
# maps (io/volume_io.cpp).

add_library(cald_core
    core/check.cpp
    core/collapse_hierarchy.cpp
    core/errors.cpp
    core/genus_zero_mesh.cpp
    core/geometry.cpp
    core/polygon.cpp
    core/shapes.cpp
    core/sphere.cpp
    core/subdivide.cpp
    core/topology.cpp)
add_library(cald::core ALIAS cald_core)
target_include_directories(cald_core PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
target_link_libraries(cald_core PUBLIC Eigen3::Eigen PRIVATE cald_warnings)

add_library(cald_io
    io/image_io.cpp
    io/mesh_io.cpp
    io/spharm_io.cpp
    io/volume_io.cpp
    io/detail/file_bytes.cpp
    io/detail/mesh_builder.cpp
    io/detail/parse.cpp
    io/formats/byu.cpp
    io/formats/freesurfer.cpp
    io/formats/gifti.cpp
    io/formats/obj.cpp
    io/formats/off.cpp
    io/formats/ply.cpp
    io/formats/stl.cpp
    io/formats/vtk.cpp)
add_library(cald::io ALIAS cald_io)
target_link_libraries(cald_io PUBLIC cald_core cald_sh
    PRIVATE ZLIB::ZLIB GIFTI::GIFTI nlohmann_json::nlohmann_json cald_warnings)
target_link_libraries(cald_io PRIVATE PNG::PNG NIFTI2::NIFTI2)

add_library(cald_sh
    sh/basis.cpp
    sh/distance.cpp
    sh/fit.cpp
    sh/normalize.cpp
    sh/quadrature.cpp
    sh/rotation.cpp
    sh/spharm.cpp)
add_library(cald::sh ALIAS cald_sh)
target_link_libraries(cald_sh PUBLIC cald_core PRIVATE cald_warnings)

add_library(cald_param
    param/area_ratio.cpp
    param/authalic.cpp
    param/authalic_energy.cpp
    param/bijectivity.cpp
    param/cut_tree.cpp
    param/gauss_newton_metric.cpp
    param/cald.cpp
    param/global_smoothing.cpp
    param/harmonic.cpp
    param/initial_map.cpp
    param/local_smoothing.cpp
    param/metrics.cpp
    param/progressive_map.cpp
    param/sobolev_metric.cpp
    param/sparse_cholesky.cpp
    param/tree_solve.cpp
    param/tutte_map.cpp
    param/untangle.cpp
    param/vertex_fan.cpp)
add_library(cald::param ALIAS cald_param)
target_link_libraries(cald_param PUBLIC cald_core cald_sh
    PRIVATE CHOLMOD::CHOLMOD OpenMP::OpenMP_CXX Threads::Threads ${CMAKE_DL_LIBS} cald_warnings)
# The authalic energy's loops over faces (authalic_energy.cpp) run in vector registers only if
# the compiler may take square roots without setting errno and compute both sides of a select
# (it assumes no floating-point trap is watched, which is Clang's default). cald reads neither
# errno nor the floating-point flags, and the values are the same bits.
set_source_files_properties(param/authalic_energy.cpp PROPERTIES
    COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno;-fno-trapping-math>")

add_library(cald_remesh
    remesh/geometry_image.cpp
    remesh/remesh.cpp
    remesh/sphere_locator.cpp)
add_library(cald::remesh ALIAS cald_remesh)
target_link_libraries(cald_remesh PUBLIC cald_core PRIVATE cald_warnings)

add_library(cald_volume
    volume/components.cpp
    volume/distance_transform.cpp
    volume/select.cpp
    volume/simple_point.cpp
    volume/smooth.cpp
    volume/surface_nets.cpp
    volume/topology_repair.cpp
    volume/voxel_surface.cpp)
add_library(cald::volume ALIAS cald_volume)
target_link_libraries(cald_volume PUBLIC cald_core PRIVATE cald_warnings)

# CGAL is header-only here; its Polygon Mesh Processing and edge-collapse simplification stay
# behind this target so that nothing else includes it.
add_library(cald_repair
    repair/decimate.cpp
    repair/mesh_repair.cpp)
add_library(cald::repair ALIAS cald_repair)
target_link_libraries(cald_repair PUBLIC cald_core PRIVATE CGAL::CGAL cald_warnings)

# Everything cald offers, for users of the library.
add_library(cald INTERFACE)
add_library(cald::cald ALIAS cald)
target_link_libraries(cald INTERFACE cald_core cald_io cald_sh cald_param cald_remesh cald_volume
    cald_repair)
