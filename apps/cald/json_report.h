#pragma once
// JSON forms of the library's reports. Field names are the C++ field names, so the JSON and the
// header documentation say the same thing.

#include <nlohmann/json.hpp>

#include "cald/core/check.h"
#include "cald/io/mesh_io.h"

namespace cald::app {

[[nodiscard]] nlohmann::ordered_json to_json(const MeshReport& report);
[[nodiscard]] nlohmann::ordered_json to_json(const ReadInfo& info);

/// Serialises with two-space indentation and a final newline.
[[nodiscard]] std::string dump(const nlohmann::ordered_json& json);

}  // namespace cald::app
