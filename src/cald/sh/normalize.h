#pragma once
// Canonical position of a SPHARM model by its first-order ellipsoid (FOE): translation, scale
// and rotation removed, in parameter space and in object space, by rotating coefficients.
//
// Based on: Brechbuehler, Gerig and Kuebler, "Parametrization of closed surfaces for 3-D shape
// description", CVIU 61 (1995), Section 5, and Shen & Makedon 2006, Section 3.2. The degree-1
// part of a model maps the unit sphere linearly, v1(u) = A u with
//     A = sqrt(3 / (4 pi)) [c_1^1  c_1^-1  c_1^0]   (columns: coefficients of u_x, u_y, u_z),
// so it traces an ellipsoid whose semi-axes are the singular values of A = U S V^T. Rotating the
// parameter space by R_p and the object by R_o turns A into R_o A R_p^T; the canonical position
// makes that diagonal with the longest axis on z, the middle one on y and the shortest on x, as
// SPHARM-MAT does: the north pole of parameter space then lies at the +z end of the longest axis
// and the point (theta, phi) = (pi/2, 0) at the +x end of the shortest.
//
// Four proper rotations (the identity and the half-turns about x, y and z applied to both
// spaces) leave the degree-1 part unchanged; cald picks the one that makes the third moments of
// the surface along z and y non-negative (the shape's heavier side points to +z, then +y), and
// warns when a moment is too small for that choice to be stable.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "cald/core/trimesh.h"

namespace cald {

struct SpharmModel;

/// What the size of a normalised model is.
enum class ScaleNormalization {
    surface_area,  ///< unit surface area (of the model's surface, before truncation)
    none,          ///< object units kept
};

struct FoeOptions {
    bool translation = true;  ///< drop c_0^0 (the parameter-space centroid)
    bool rotation = true;     ///< align the FOE in parameter and object space
    ScaleNormalization scale = ScaleNormalization::surface_area;
    /// Icosphere level on which the surface area is measured (10 * 4^level + 2 points); -1
    /// picks one with about ten points per coefficient, at least level 5 (10242 points).
    int area_level = -1;
    /// Semi-axes whose ratio is below 1 + this are "within a few percent": warned about.
    double degenerate_tolerance = 0.05;
    /// A third moment below this fraction of rms^3 cannot pick a sign reliably: warned about.
    double symmetric_tolerance = 0.01;
};

/// What normalisation did: the normalised surface point is scale * R_o (v - translation) and sits
/// at parameter R_p u.
struct FoeNormalization {
    bool translation_applied = false;
    bool rotation_applied = false;
    ScaleNormalization scale_mode = ScaleNormalization::none;
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();
    double scale = 1.0;
    double surface_area = 0.0;  ///< of the model in object units, before scaling
    Eigen::Matrix3d parameter_rotation = Eigen::Matrix3d::Identity();  ///< R_p
    Eigen::Matrix3d object_rotation = Eigen::Matrix3d::Identity();     ///< R_o
    Eigen::Vector3d semi_axes =
        Eigen::Vector3d::Zero();  ///< of the FOE, longest first, object units
    /// The half-turn chosen: 0 none, 1 about x, 2 about y, 3 about z.
    int sign_choice = 0;
    /// Third moments along x, y, z of the aligned surface (after the choice), rms^3 units.
    Eigen::Vector3d third_moments = Eigen::Vector3d::Zero();
    /// The map reverses orientation at degree 1 (det A < 0): the shortest axis points to -x.
    bool orientation_reversed = false;
    std::vector<std::string> warnings;
};

/// Puts a model in the canonical position. The coefficients are rotated exactly
/// (cald/sh/rotation.h), not refitted, so the result does not depend on the samples.
/// \throw InvalidArgumentError if the model is not valid, rotation is asked for with degree < 1,
///        or the FOE is degenerate (a zero semi-axis: the degree-1 part is flat)
[[nodiscard]] SpharmModel foe_normalize(const SpharmModel& model, const FoeOptions& options = {});

/// The normalisation applied to raw data: object vertices to scale * R_o (v - t), sphere points
/// to R_p u, so that a mesh and its map can be drawn beside the normalised model.
void apply_normalization(const FoeNormalization& normalization, Vertices& object, Vertices& sphere);

[[nodiscard]] const char* to_string(ScaleNormalization mode);

}  // namespace cald
