#pragma once
// decimate: fewer vertices, same shape and same topology, for surfaces extracted from label maps
// (50k-500k vertices) that are mapped at a few thousand.

#include <cstddef>

#include "cald/core/trimesh.h"

namespace cald {

/// Where a collapsed edge's new vertex goes, and what a collapse costs.
enum class DecimatePlacement {
    /// Garland & Heckbert 1997 quadric error metrics (plane quadrics).
    garland_heckbert,
    /// Lindstrom & Turk 1998 memoryless simplification: volume- and boundary-preserving.
    lindstrom_turk,
};

struct DecimateOptions {
    /// Vertices to keep (at least 4). A mesh with at most this many is returned unchanged.
    std::size_t target_vertices = 0;
    DecimatePlacement placement = DecimatePlacement::garland_heckbert;
};

/// Collapses edges, cheapest first, until target_vertices vertices are left. Only collapses that
/// keep the surface a manifold of the same topology are made (link condition) and none that turn
/// a face over, so a closed, genus-zero, outward-facing input stays so; a boundary stays a
/// boundary. The result may keep more vertices than asked for if no further collapse is allowed.
/// Surviving vertices keep their input order (at new positions).
/// \pre the mesh is manifold and consistently oriented (what check_mesh reports as such)
/// \throw InvalidArgumentError if target_vertices < 4
/// \throw InvalidMeshError if the mesh has no faces, a non-finite or unreferenced vertex, a
///        repeated-corner or duplicate face, a non-manifold edge or vertex, or inconsistently
///        oriented faces (naming the count and the first element)
[[nodiscard]] TriMesh decimate(const TriMesh& mesh, const DecimateOptions& options);

}  // namespace cald
