#pragma once
// SPHARM surface models: a closed surface as three spherical-harmonic expansions x, y, z over its
// spherical map, fitted by least squares, evaluated and reconstructed at any degree.
//
// Based on: Shen & Makedon 2006, Section 3.1, eq. 17,
//     v(theta, phi) = sum_{l=0}^{L} sum_{m=-l}^{l} c_l^m Y_l^m(theta, phi),  c_l^m in R^3,
// with the coefficients estimated by least squares over the mapped vertices (Brechbuehler,
// Gerig and Kuebler 1995). The basis is the real orthonormal one of cald/sh/basis.h.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "cald/core/trimesh.h"
#include "cald/sh/normalize.h"

namespace cald {

/// A SPHARM model: coefficient row sh_index(l, m) holds c_l^m = (x, y, z) for l <= degree.
struct SpharmModel {
    int degree = 0;
    Eigen::MatrixXd coefficients;  ///< (degree + 1)^2 by 3
    /// Set when the model was put in the canonical position (cald/sh/normalize.h).
    std::optional<FoeNormalization> normalization;
};

/// How a model is fitted.
struct SpharmFitOptions {
    int degree = 15;
    /// Weight each vertex by a third of the spherical area of its triangles, so that the fit
    /// approximates the L2 projection over the sphere rather than over the vertices; without it
    /// every vertex counts the same, as in the paper.
    bool area_weighted = false;
    /// Refuse fits whose condition estimate is larger (see sh_least_squares).
    double max_condition = 1e8;
};

/// Reconstruction error of the model truncated at one degree, at the mapped vertices.
struct DegreeError {
    int degree = 0;
    double mean = 0.0;            ///< mean distance |v_i - model_l(u_i)|, object units
    double rms = 0.0;             ///< root mean square distance
    double max = 0.0;             ///< largest distance
    Eigen::Index max_vertex = 0;  ///< where the largest distance is
};

/// A fitted model and how well it describes its mesh.
struct SpharmFit {
    SpharmModel model;
    bool area_weighted = false;
    double condition = 0.0;  ///< of the least-squares system (sh_least_squares)
    /// errors[l] for the model truncated at degree l = 0 .. degree, so convergence can be seen.
    std::vector<DegreeError> errors;
};

/// Fits x, y, z of the object's vertices over their positions on the sphere (eq. 17).
/// \param object the surface; only its vertices are fitted, its faces give the area weights
/// \param sphere one unit vector per object vertex (the spherical map)
/// \throw InvalidArgumentError if the vertex counts differ, a sphere point is not unit length
///        (first offending vertex named), or the degree is too high for the number of vertices
/// \throw NumericalError if the system is ill-conditioned
[[nodiscard]] SpharmFit spharm_fit(const TriMesh& object, const Vertices& sphere,
                                   const SpharmFitOptions& options = {});

/// Points of the model, truncated at `degree` (-1: the model's degree), at the given unit
/// vectors of parameter space.
/// \throw InvalidArgumentError if degree > model.degree or the model's coefficients have the
///        wrong shape
[[nodiscard]] Vertices spharm_evaluate(const SpharmModel& model, const Vertices& sphere,
                                       int degree = -1);

/// Reconstruction errors at the mapped vertices for every truncation degree 0 .. model degree.
[[nodiscard]] std::vector<DegreeError> spharm_errors(const SpharmModel& model,
                                                     const Vertices& object,
                                                     const Vertices& sphere);

/// The model evaluated on an icosphere with `level` subdivisions (10 * 4^level + 2 vertices),
/// truncated at `degree` (-1: the model's degree). Faces are those of the icosphere, so models
/// reconstructed at the same level share connectivity and correspond vertex by vertex.
/// \throw InvalidArgumentError if level is outside [0, 9] or degree is out of range
[[nodiscard]] TriMesh spharm_reconstruct(const SpharmModel& model, int level, int degree = -1);

/// Checks that the coefficient matrix is (degree + 1)^2 by 3 and finite.
/// \throw InvalidArgumentError naming the function `who`, the shape or the first bad entry
void validate_model(const SpharmModel& model, const char* who);

}  // namespace cald
