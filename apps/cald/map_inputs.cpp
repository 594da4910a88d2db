#include "map_inputs.h"

#include <fmt/format.h>

#include <cmath>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"

namespace cald::app {

TriMesh read_object_and_map(const std::string& mesh, const std::string& sphere_path,
                            Vertices& sphere, std::vector<VertexAttribute>* attributes) {
    LoadedMesh loaded = read_mesh(mesh);
    TriMesh object = std::move(loaded.mesh);
    if (attributes) *attributes = std::move(loaded.attributes);
    const TriMesh s = read_mesh(sphere_path).mesh;
    if (s.num_vertices() != object.num_vertices()) {
        throw InvalidArgumentError(fmt::format(
            "{} has {} vertices but {} has {}; the sphere must be the map of this mesh, vertex "
            "for vertex (cald map writes one)",
            sphere_path, s.num_vertices(), mesh, object.num_vertices()));
    }
    sphere = s.V;
    return object;
}

TriMesh template_sphere(const std::string& template_path, int level) {
    if (template_path.empty()) return icosphere(level);
    TriMesh t = read_mesh(template_path).mesh;
    for (Eigen::Index v = 0; v < t.num_vertices(); ++v) {
        const double n = t.V.row(v).norm();
        if (!(std::abs(n - 1.0) <= 1e-6)) {
            throw InvalidArgumentError(fmt::format(
                "template {}: vertex {} has length {:.6g}, not 1; a template is a mesh on the "
                "unit sphere (the sphere of cald map, or an icosphere)",
                template_path, v, n));
        }
    }
    return t;
}

}  // namespace cald::app
