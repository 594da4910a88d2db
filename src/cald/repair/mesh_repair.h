#pragma once
// repair_mesh: turns the broken surface meshes met in practice (duplicated seam vertices, zero-area
// and repeated faces, non-manifold edges and pinched vertices, flipped faces, stray components,
// holes, isolated vertices) into a closed, manifold, outward-facing triangle mesh, and says what
// it changed. Handles are not removed: a surface of genus > 0 stays so, and the result says it
// cannot be mapped (see RepairReport::refusal and require_mappable).

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "cald/core/check.h"
#include "cald/core/trimesh.h"

namespace cald {

/// Which steps repair_mesh runs (all by default) and how.
struct RepairOptions {
    /// Merge vertices at the same position, so that faces stitched along a seam share edges.
    bool weld = true;
    /// Vertices closer than this fraction of the bounding-box diagonal are welded; 0 welds only
    /// exactly coincident vertices (the safe choice: a positive tolerance can close thin gaps
    /// that are part of the shape).
    double weld_tolerance = 0.0;
    /// Drop faces with a repeated corner and faces that repeat the three vertices of an earlier
    /// face; collapse or flip away zero-area faces.
    bool remove_degenerate = true;
    /// Twice a face's area at most this times its longest edge squared counts as zero area; the
    /// default is check_mesh's, so that what check_mesh calls degenerate is repaired.
    double degenerate_tolerance = 1e-12;
    /// Duplicate the vertices of non-manifold edges and pinched vertices, so that each edge has
    /// at most two faces and each vertex one fan.
    bool split_non_manifold = true;
    /// Make neighbouring faces agree in orientation and each closed component enclose positive
    /// volume (outward).
    bool orient = true;
    /// Keep only the largest connected component (by face count; the first of equals).
    bool keep_largest_component = true;
    /// Close every boundary cycle with a triangulated, refined and faired patch (or, where no
    /// triangulation of the boundary exists, a fan around a new vertex at its centroid).
    bool fill_holes = true;
    /// Holes with more boundary edges than this are left open (and reported).
    std::size_t max_hole_edges = std::numeric_limits<std::size_t>::max();
    /// Drop vertices no face uses.
    bool remove_unreferenced = true;
};

/// Step 1: welding. Only vertices some face uses are welded (isolated ones go in step 7).
struct WeldStep {
    bool enabled = false;
    double tolerance = 0.0;           ///< absolute distance used (weld_tolerance x diagonal)
    std::size_t vertices_welded = 0;  ///< vertices merged into an earlier vertex
    int first_vertex = -1;            ///< the first of them, input numbering
};

/// Step 2: degenerate and duplicate faces.
struct DegenerateStep {
    bool enabled = false;
    std::size_t repeated_corner_faces = 0;  ///< dropped: a corner repeats (often after welding)
    int first_repeated_corner_face = -1;
    std::size_t duplicate_faces = 0;  ///< dropped: same three vertices as an earlier face
    int first_duplicate_face = -1;
    /// Zero-area faces with three distinct corners. Dropping them would leave a hole that can only
    /// be closed by the same flat triangle, so they are removed by collapsing their shortest edge
    /// or flipping their longest one instead (CGAL remove_degenerate_faces).
    std::size_t zero_area_faces = 0;
    int first_zero_area_face = -1;
    std::size_t zero_area_faces_left = 0;  ///< in the result (those the collapses could not remove)
};

/// Step 3: non-manifold edges and vertices.
struct NonManifoldStep {
    bool enabled = false;
    std::size_t non_manifold_edges = 0;        ///< found (three or more faces), after steps 1-2
    std::array<int, 2> first_edge = {-1, -1};  ///< its vertices, input numbering
    std::size_t non_manifold_vertices = 0;     ///< found (more than one fan), after steps 1-2
    int first_vertex = -1;
    std::size_t vertices_duplicated = 0;  ///< copies made to split them
};

/// Step 4: orientation.
struct OrientStep {
    bool enabled = false;
    std::size_t inconsistent_edges = 0;  ///< found after steps 1-2: both faces run the same way
    /// Faces of the result that run opposite to their input face (to agree with their
    /// neighbours, or because their component faced inward).
    std::size_t faces_reversed = 0;
    int first_face = -1;                        ///< input numbering
    std::size_t components_turned_outward = 0;  ///< closed components whose volume was negative
};

/// Step 5: connected components (through edges, after splitting).
struct ComponentStep {
    bool enabled = false;
    std::size_t components = 0;  ///< found
    std::size_t components_dropped = 0;
    std::size_t faces_dropped = 0;
    int first_face = -1;  ///< the first input face of the first dropped component
};

/// Step 6: holes.
struct HoleStep {
    bool enabled = false;
    std::size_t holes = 0;  ///< boundary cycles found
    std::size_t holes_filled = 0;
    std::size_t holes_left = 0;  ///< larger than max_hole_edges
    /// Filled with a fan around one new vertex, because no triangulation of the boundary alone
    /// exists (every diagonal is already an edge elsewhere).
    std::size_t fan_filled = 0;
    std::size_t largest_hole_edges = 0;
    std::size_t faces_added = 0;
    std::size_t vertices_added = 0;  ///< by refinement of the patches
    std::size_t fairing_failed = 0;  ///< patches filled but left unfaired
    int first_vertex = -1;           ///< a vertex on the first hole, input numbering
};

/// Step 7: unreferenced vertices (of the input; vertices left isolated by steps 2-5 always go).
struct UnreferencedStep {
    bool enabled = false;
    std::size_t vertices = 0;  ///< input vertices no input face uses
    int first_vertex = -1;
};

/// What repair_mesh found and did. Element numbers are of the input mesh.
struct RepairReport {
    MeshReport before;  ///< check_mesh of the input
    WeldStep weld;
    DegenerateStep degenerate;
    NonManifoldStep non_manifold;
    OrientStep orientation;
    ComponentStep components;
    HoleStep holes;
    UnreferencedStep unreferenced;
    MeshReport after;                ///< check_mesh of the result
    std::vector<std::string> notes;  ///< anything else worth telling the user
    /// Empty when the result can be mapped to the sphere (after.can_map_to_sphere). Otherwise one
    /// message for a person, starting "repair_mesh: "; for a closed manifold surface of genus > 0
    /// it names the genus: "repair_mesh: the repaired surface has genus 3 (one component, 0
    /// boundary loops); cald maps genus-zero surfaces only; ...".
    std::string refusal;
};

struct RepairResult {
    TriMesh mesh;
    RepairReport report;
    /// For each vertex of mesh, the input vertex it is (or a copy of); -1 for vertices added by
    /// hole filling. Surviving vertices keep their input order, added ones come last.
    std::vector<int> vertex_origin;
    /// For each face of mesh, the input face it is (perhaps reversed); -1 for faces made by hole
    /// filling or by collapses and flips of zero-area faces.
    std::vector<int> face_origin;
};

/// Runs the enabled steps in the order of RepairReport's fields and reports each.
///
/// A repaired surface of genus > 0 (or one that still fails check_mesh because steps were
/// switched off or a hole was too large) is not an error: it is returned with
/// report.refusal set, so that a caller can show what was repaired before refusing it.
/// Call require_mappable to turn that into an exception.
/// \throw InvalidMeshError if the mesh has no faces, a face uses a vertex with a non-finite
///        coordinate (naming the count and the first vertex), or no face is left after repair
/// \throw InvalidArgumentError if a face index is outside [0, #V) (naming the face), or
///        weld_tolerance or degenerate_tolerance is negative or not finite
[[nodiscard]] RepairResult repair_mesh(const TriMesh& mesh, const RepairOptions& options = {});

/// \throw InvalidMeshError with report.refusal as message and report.after attached, if the
///        repaired mesh cannot be mapped to the sphere
void require_mappable(const RepairReport& report);

/// The changes, one line per step that found something, for a person.
[[nodiscard]] std::string describe_repair(const RepairReport& report);

}  // namespace cald
