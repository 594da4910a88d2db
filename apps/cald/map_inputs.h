#pragma once
// Reading an object with its spherical map, and template spheres: shared by the commands that
// work through a map (remesh, morph, geometry images).

#include <string>

#include <vector>

#include "cald/core/trimesh.h"
#include "cald/io/mesh_io.h"

namespace cald::app {

/// The object mesh and its map's points; refuses a map with another vertex count.
/// \throw IoError if a file cannot be read; InvalidArgumentError if the counts differ
/// The object's per-vertex attributes (PLY properties, VTK point data) go to `attributes` when
/// it is given.
[[nodiscard]] TriMesh read_object_and_map(const std::string& mesh, const std::string& sphere_path,
                                          Vertices& sphere,
                                          std::vector<VertexAttribute>* attributes = nullptr);

/// The icosphere of `level`, or the mesh at template_path checked to lie on the unit sphere.
[[nodiscard]] TriMesh template_sphere(const std::string& template_path, int level);

}  // namespace cald::app
