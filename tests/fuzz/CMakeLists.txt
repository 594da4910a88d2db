# libFuzzer targets: one per mesh reader, one for check_mesh, one for SPHARM coefficient files,
# one for label maps through repair and surface extraction. Built by the "fuzz" preset (clang,
# ASan + UBSan); scripts/test.sh --fuzz runs each for a bounded time from tests/fuzz/corpus.
foreach(format off obj mni_obj ply stl vtk gifti freesurfer byu)
    add_executable(fuzz_${format} fuzz_read_mesh.cpp)
    target_compile_definitions(fuzz_${format} PRIVATE CALD_FUZZ_FORMAT=${format})
    target_link_libraries(fuzz_${format} PRIVATE cald::cald)
    target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer)
endforeach()

add_executable(fuzz_check_mesh fuzz_check_mesh.cpp)
target_link_libraries(fuzz_check_mesh PRIVATE cald::cald)
target_link_options(fuzz_check_mesh PRIVATE -fsanitize=fuzzer)

add_executable(fuzz_spharm fuzz_spharm.cpp)
target_link_libraries(fuzz_spharm PRIVATE cald::cald)
target_link_options(fuzz_spharm PRIVATE -fsanitize=fuzzer)

add_executable(fuzz_volume fuzz_volume.cpp)
target_link_libraries(fuzz_volume PRIVATE cald::cald)
target_link_options(fuzz_volume PRIVATE -fsanitize=fuzzer)
