#pragma once
// The cald SPHARM coefficient file: a documented, versioned JSON document, and a CSV export.
//
// Format "cald-spharm", version 1 (one JSON object; unknown fields are ignored on reading, so
// later minor additions stay readable):
//   "format": "cald-spharm", "version": 1,
//   "basis": the convention of cald/sh/basis.h spelled out: real, orthonormal (integral of Y^2
//            over the sphere is 1), no Condon-Shortley phase, index l*l + l + m, cosine at +m and
//            sine at -m, theta the colatitude from +z, phi = atan2(y, x),
//   "degree": L,
//   "coefficients": (L + 1)^2 rows [x, y, z] in index order (row l*l + l + m is c_l^m),
//   "normalization": null, or what foe_normalize did (translation, scale, surface_area,
//            parameter_rotation and object_rotation as 3 rows, semi_axes, sign_choice,
//            third_moments, orientation_reversed, warnings),
//   "source": {"mesh", "sphere", "vertices", "faces"},
//   "fit": {"area_weighted", "condition", "errors": [{"degree", "mean", "rms", "max",
//            "max_vertex"}, ...]} (the reconstruction error at the mapped vertices per degree),
//   "map": the JSON report of the spherical map (cald map --report), or null.
// Numbers are written in the shortest form that reads back as the same double, so a file read
// back gives the same model bit for bit. Reconstruction errors ("fit") are in the source mesh's
// units; normalised coefficients are in the units of the normalised (unit-area) surface.
//
// The CSV export has the header "l,m,x,y,z" and one row per coefficient, for spreadsheets and
// statistics tools.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "cald/sh/spharm.h"

namespace cald {

/// Where a model came from, stored beside its coefficients.
struct SpharmProvenance {
    std::string mesh;    ///< the source mesh as the user named it
    std::string sphere;  ///< its spherical map, or "" when computed in the same run
    Eigen::Index vertices = 0;
    Eigen::Index faces = 0;
    bool area_weighted = false;
    double condition = 0.0;
    std::vector<DegreeError> errors;
    /// The map's report as a JSON object ("" for none). Kept as text so that the library's
    /// types do not depend on a JSON library.
    std::string map_report_json;
};

/// A model with its provenance: what a coefficient file holds.
struct SpharmDocument {
    SpharmModel model;
    SpharmProvenance provenance;
};

/// The JSON text of a document (two-space indentation, final newline).
/// \throw InvalidArgumentError if the model is not valid or map_report_json is not a JSON object
[[nodiscard]] std::string spharm_to_json(const SpharmDocument& document);

/// Parses a coefficient file; `where` names it in error messages.
/// \throw IoError naming `where` and what is wrong: not JSON (with the byte offset), another
///        format or a newer version, a missing field, a coefficient row that is not three finite
///        numbers (its index), a row count that does not match the degree
[[nodiscard]] SpharmDocument spharm_from_json(std::string_view text, const std::string& where);

/// CSV export: "l,m,x,y,z" and one row per coefficient.
[[nodiscard]] std::string spharm_to_csv(const SpharmModel& model);

/// Writes a document atomically: CSV if the path ends in .csv, else JSON.
void write_spharm(const std::filesystem::path& path, const SpharmDocument& document);

/// Reads a JSON coefficient file (optionally gzipped).
/// \throw IoError as spharm_from_json, or if the file cannot be read
[[nodiscard]] SpharmDocument read_spharm(const std::filesystem::path& path);

}  // namespace cald
