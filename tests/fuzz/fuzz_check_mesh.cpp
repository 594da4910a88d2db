// libFuzzer target for check_mesh and GenusZeroMesh: the bytes become a small mesh (a vertex
// count, coordinates from a few bytes each, then faces with indices modulo the count), so
// every combinatorial accident (repeated indices, pinches, flips, pieces) is reachable.

#include <cstdint>
#include <cstdlib>

#include "cald/core/check.h"
#include "cald/core/errors.h"
#include "cald/core/genus_zero_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 2) return 0;
    const int nv = 1 + data[0] % 64;
    std::size_t pos = 1;
    cald::TriMesh mesh;
    mesh.V.resize(nv, 3);
    for (int v = 0; v < nv; ++v) {
        for (int k = 0; k < 3; ++k) {
            // A small integer grid makes exact coincidences and collinear triples common.
            mesh.V(v, k) = pos < size ? static_cast<double>(data[pos++] % 16) - 8.0 : 0.0;
        }
    }
    const std::size_t nf = (size - pos) / 3;
    mesh.F.resize(static_cast<Eigen::Index>(nf), 3);
    for (std::size_t f = 0; f < nf; ++f) {
        for (int k = 0; k < 3; ++k) mesh.F(static_cast<Eigen::Index>(f), k) = data[pos++] % nv;
    }
    const cald::MeshReport report = cald::check_mesh(mesh);
    try {
        const cald::GenusZeroMesh checked(mesh);
        if (!report.can_map_to_sphere) std::abort();  // the type accepted a failed mesh
    } catch (const cald::InvalidMeshError&) {
        if (report.can_map_to_sphere) std::abort();  // the type refused a mesh that passed
    }
    return 0;
}
