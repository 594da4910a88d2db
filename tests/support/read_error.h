#pragma once
// The message of the IoError a reader throws, for tests of rejection paths.

#include <gtest/gtest.h>

#include <string>
#include <string_view>

#include "cald/core/errors.h"
#include "cald/io/mesh_io.h"

namespace cald::test {

/// The message of the IoError that reading `bytes` as `format` (named `source`) throws; a test
/// failure if it reads, or throws anything else.
inline std::string read_error(std::string_view bytes, MeshFormat format, std::string_view source) {
    try {
        (void)read_mesh_from_memory(bytes, format, source);
    } catch (const IoError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "not an IoError: " << e.what();
        return {};
    }
    ADD_FAILURE() << "no error reading:\n" << bytes.substr(0, 200);
    return {};
}

}  // namespace cald::test
