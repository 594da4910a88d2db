#pragma once
// check_mesh: everything that decides whether a triangle mesh can be mapped to the sphere, and
// for each failed check the count, the first offending elements and what the user can do.

#include <optional>
#include <string>
#include <vector>

#include "cald/core/topology.h"
#include "cald/core/trimesh.h"

namespace cald {

/// One failed check.
struct MeshProblem {
    std::string check;  ///< field name of the count in MeshReport, e.g. "boundary_edges"
    std::size_t count = 0;
    std::string element;  ///< "vertex", "face", "edge" or "component"
    /// The first offending elements (at most five): [v] for a vertex, [f] for a face,
    /// [a, b] (vertex indices) for an edge, [size in faces] for a component.
    std::vector<std::vector<int>> first;
    std::string message;  ///< one sentence for a person: what is wrong, where, what to do
};

/// What check_mesh found. Counts are of elements, not of incidences; see each field.
struct MeshReport {
    std::size_t vertices = 0;
    std::size_t edges = 0;  ///< unique undirected edges
    std::size_t faces = 0;
    std::size_t components = 0;  ///< connected through shared vertices; unused vertices excluded
    std::size_t boundary_edges = 0;         ///< edges used by exactly one face
    std::size_t boundary_loops = 0;         ///< connected chains of boundary edges
    std::size_t non_manifold_edges = 0;     ///< edges used by three or more faces
    std::size_t non_manifold_vertices = 0;  ///< vertices whose faces form more than one fan
    std::size_t duplicate_faces = 0;   ///< faces with the same three vertices as an earlier face
    std::size_t degenerate_faces = 0;  ///< repeated vertex index or (numerically) zero area
    std::size_t unreferenced_vertices = 0;
    std::size_t non_finite_vertices = 0;  ///< vertices with a NaN or infinite coordinate
    std::size_t coincident_vertices = 0;  ///< vertices at the exact position of an earlier one
    bool consistently_oriented = true;
    std::size_t inconsistently_oriented_edges = 0;  ///< edges both faces traverse the same way
    double signed_volume = 0.0;
    std::string orientation = "undefined";  ///< "outward", "inward" or "undefined"
    long euler_characteristic = 0;          ///< referenced vertices - edges + faces
    std::optional<int> genus;               ///< sum over components; empty if non-manifold
    std::vector<int> component_genus;       ///< per component, largest first; empty if n/a
    std::size_t triangulated_polygons = 0;  ///< set by the reader: polygons split into triangles
    bool can_map_to_sphere = false;
    std::vector<MeshProblem> problems;  ///< failed checks, most fundamental first
    std::vector<std::string> notes;     ///< observations that do not fail the mesh
};

/// Options of check_mesh.
struct CheckOptions {
    /// A face is degenerate when twice its area is at most this times its longest edge squared
    /// (about the sine of its smallest angle): zero area up to rounding.
    double degenerate_tolerance = 1e-12;
    /// How many offending elements each problem lists.
    std::size_t max_examples = 5;
};

/// Runs every check on the mesh as given. Never throws on a bad mesh: that is what it reports.
/// \throw InvalidArgumentError if a face index is outside [0, #V) (readers rule this out)
[[nodiscard]] MeshReport check_mesh(const TriMesh& mesh, const CheckOptions& options = {});

/// check_mesh's report with the Topology the checks were made on, for a caller that goes on to
/// use it (GenusZeroMesh), so that the mesh's topology is built once.
struct CheckedMesh {
    MeshReport report;
    Topology topology;
};

/// \throw InvalidArgumentError as check_mesh
[[nodiscard]] CheckedMesh check_mesh_with_topology(const TriMesh& mesh,
                                                   const CheckOptions& options = {});

/// The report's problems as lines for a person ("mesh cannot be mapped: ...").
[[nodiscard]] std::string describe_problems(const MeshReport& report);

}  // namespace cald
