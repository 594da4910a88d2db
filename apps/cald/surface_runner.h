#pragma once
// From a label map to a surface cald can map, for a command: label selection, voxel topology
// repair, extraction (voxel faces or surface nets), optional smoothing and decimation, and the
// check. Shared by `cald surface` and `cald shape` (which accepts a label map directly).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cald/core/trimesh.h"
#include "cald/io/volume_io.h"
#include "cald/volume/topology_repair.h"

namespace cald::app {

struct SurfaceRequest {
    std::vector<std::int32_t> labels;   ///< empty: the only label, or all with all_nonzero
    bool all_nonzero = false;           ///< one object from every voxel that is not 0
    std::optional<double> threshold;    ///< read a float image as value >= threshold
    std::string method = "isosurface";  ///< "isosurface" (surface nets) or "voxel"
    std::string handles = "auto";       ///< auto | cut | fill | none
    bool keep_all_components = false;
    bool keep_cavities = false;
    int nets_iterations = 30;
    int smooth = 0;                   ///< Taubin lambda|mu iterations after extraction
    std::size_t target_vertices = 0;  ///< 0: no decimation
    /// Small structures give coarse surfaces (a 10-voxel label has 34 vertices), too coarse to
    /// map or describe; they are refined by midpoint subdivision to at least this many.
    std::size_t min_vertices = 1000;
};

/// Registers the options of SurfaceRequest (with `prefix` before the extraction ones, so that
/// `cald shape` can say --surface-method where `cald surface` says --method).
void add_surface_options(CLI::App& command, SurfaceRequest& request, const std::string& prefix);

/// Whether a path names a label map (.nii or .nii.gz) rather than a mesh.
[[nodiscard]] bool is_label_map_path(const std::string& path);

struct SurfaceRun {
    TriMesh mesh;         ///< passes check_mesh; outward; physical coordinates (mm)
    BinaryMask repaired;  ///< the mask the surface was made from
    TopologyRepairReport repair;
    nlohmann::ordered_json report;  ///< everything, for --report
    std::string summary;            ///< a few lines for a person
};

/// Runs the pipeline on one selection of labels of a map that is already read.
/// \throw InvalidArgumentError for a label that does not occur (naming those that do)
/// \throw InvalidMeshError if the result cannot be mapped (e.g. handles left with --handles none)
[[nodiscard]] SurfaceRun extract_surface(const LoadedLabelMap& map,
                                         const std::vector<std::int32_t>& labels,
                                         const SurfaceRequest& request);

/// The labels to use when none was asked for: the only label of a mask; for a map with several
/// labels an InvalidArgumentError that lists them and says how to choose.
[[nodiscard]] std::vector<std::int32_t> default_labels(const LoadedLabelMap& map,
                                                       const SurfaceRequest& request,
                                                       const std::string& path);

}  // namespace cald::app
