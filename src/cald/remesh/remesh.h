#pragma once
// Remeshing and morphing through a spherical map.
//
// Based on: Shen & Makedon 2006, Section 3.3: a regular mesh of the sphere (an icosahedral
// subdivision, level 4 in the paper) is mapped back onto the object by the inverse map
// (gnomonic barycentric coordinates, cald/remesh/sphere_locator.h), so that surfaces remeshed on
// the same template share connectivity, correspond vertex for vertex, and can be morphed
// linearly into each other.

#include <vector>

#include "cald/core/trimesh.h"
#include "cald/remesh/sphere_locator.h"

namespace cald {

/// The object resampled at the template's vertices, with the template's faces.
struct Remeshed {
    TriMesh mesh;
    std::vector<SphereHit> hits;  ///< where each template vertex fell on the map
};

/// Resamples the object at the vertices of a template sphere mesh (unit vectors and faces).
/// \param object the surface; its vertex i is mapped to sphere row i
/// \throw InvalidArgumentError if the vertex counts of object and sphere differ, or as
///        SphereLocator
[[nodiscard]] Remeshed remesh(const TriMesh& object, const Vertices& sphere,
                              const TriMesh& template_sphere);

/// remesh() onto the icosphere with `level` subdivisions (10 * 4^level + 2 vertices).
/// \throw InvalidArgumentError if level is outside [0, 10]
[[nodiscard]] Remeshed remesh_icosphere(const TriMesh& object, const Vertices& sphere, int level);

/// Rigid motion (rotation and translation, no scale) that best maps `moving` onto `fixed`, vertex
/// for vertex, in the least-squares sense (Kabsch / Umeyama without scaling). Returns the moved
/// vertices.
/// \throw InvalidArgumentError if the vertex counts differ
[[nodiscard]] Vertices rigid_align(const Vertices& moving, const Vertices& fixed);

/// `frames` meshes interpolating linearly from a (frame 0) to b (frame frames - 1); both must
/// share connectivity (remeshed on the same template). With align, b is first moved rigidly
/// onto a.
/// \throw InvalidArgumentError if frames < 2 or the faces or vertex counts differ
[[nodiscard]] std::vector<TriMesh> morph(const TriMesh& a, const TriMesh& b, int frames,
                                         bool align = false);

/// One frame of morph(): frame `index` of `frames` from a (frame 0) to the target vertices
/// (frame frames - 1, on a's faces), so long sequences can be written one frame at a time.
/// \throw InvalidArgumentError if the index or the vertex count is out of range
[[nodiscard]] TriMesh morph_frame(const TriMesh& a, const Vertices& target, int index, int frames);

}  // namespace cald
