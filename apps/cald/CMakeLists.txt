add_executable(cald_app
    main.cpp
    check_command.cpp
    distance_command.cpp
    geometry_image_command.cpp
    json_report.cpp
    map_command.cpp
    map_inputs.cpp
    map_runner.cpp
    model_builder.cpp
    morph_command.cpp
    reconstruct_command.cpp
    repair_command.cpp
    remesh_command.cpp
    shape_command.cpp
    spharm_command.cpp
    surface_command.cpp
    surface_runner.cpp)
set_target_properties(cald_app PROPERTIES OUTPUT_NAME cald)
target_link_libraries(cald_app PRIVATE cald::cald CLI11::CLI11 nlohmann_json::nlohmann_json
    fmt::fmt OpenMP::OpenMP_CXX cald_warnings)
