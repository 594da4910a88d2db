#pragma once
// Running the spherical map for a command: the progress line, the mesh to write and the JSON
// report. Shared by `cald map` and `cald shape`, so both report a map the same way.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cald/core/genus_zero_mesh.h"
#include "cald/param/authalic.h"
#include "cald/param/cald.h"

namespace cald::app {

struct MapRequest {
    std::string mesh;  ///< input path
    /// The mesh itself when it did not come from a mesh file (a label map's surface); then
    /// `mesh` only names where it came from.
    std::optional<TriMesh> surface;
    std::string output;               ///< sphere path, "" if not written (for the report only)
    std::string method = "authalic";  ///< "authalic" (the default) or "cald" (the paper's)
    bool quiet = false;
    CaldOptions cald;  ///< --method cald; its max_edge is the refinement of either method
    AuthalicOptions authalic;
};

struct MapRun {
    CaldResult result;        ///< --method cald
    AuthalicResult authalic;  ///< --method authalic
    /// Of the method that ran: the start's metrics, iterations and convergence.
    DistortionMetrics initial_metrics;
    int iterations = 0;
    bool converged = false;
    /// The sphere to write: the input's vertex order and faces (or the refined mesh with
    /// --max-edge), and the object that matches it vertex for vertex.
    TriMesh sphere;
    TriMesh object;
    bool refined_output = false;
    bool reoriented = false;
    Eigen::Index input_vertices = 0, input_faces = 0;
    double seconds_read = 0.0;
    /// The metrics of the map as written.
    DistortionMetrics written_metrics;
};

/// Reads and checks the mesh (InvalidMeshError before any work), maps it, and shows a progress
/// line on stderr for runs longer than a second unless quiet.
[[nodiscard]] MapRun run_map(MapRequest& request);

/// The map's JSON report (the fields documented for `cald map --report`).
[[nodiscard]] nlohmann::ordered_json map_report(const MapRequest& request, const MapRun& run,
                                                double seconds_total);

[[nodiscard]] nlohmann::ordered_json to_json(const DistortionMetrics& metrics);

}  // namespace cald::app
