// libFuzzer target for one reader (CALD_FUZZ_FORMAT): any bytes must give a mesh with valid
// indices or an IoError; any other exception, a crash or a sanitizer report is a bug.

#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "cald/core/errors.h"
#include "cald/io/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    try {
        const cald::LoadedMesh m =
            cald::read_mesh_from_memory(bytes, cald::MeshFormat::CALD_FUZZ_FORMAT, "fuzz");
        const auto nv = m.mesh.num_vertices();
        if (m.mesh.num_faces() > 0 && (m.mesh.F.minCoeff() < 0 || m.mesh.F.maxCoeff() >= nv)) {
            std::abort();  // a reader let an invalid index through
        }
    } catch (const cald::IoError&) {
    }
    return 0;
}
