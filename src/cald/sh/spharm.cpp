#include "cald/sh/spharm.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/core/sphere.h"
#include "cald/sh/basis.h"
#include "cald/sh/fit.h"

namespace cald {
namespace {

// Rows of basis evaluated at once: bounds memory to about 8 MB whatever the degree.
Eigen::Index block_rows(int degree) {
    return std::max<Eigen::Index>(64, (1 << 20) / sh_count(degree));
}

void check_degree(const SpharmModel& model, int degree, const char* who) {
    if (degree < 0 || degree > model.degree) {
        throw InvalidArgumentError(std::string(who) + ": degree " + std::to_string(degree) +
                                   " is outside the model's range [0, " +
                                   std::to_string(model.degree) + "]");
    }
}

// Third of the spherical area of each vertex's triangles: the vertex's share of the sphere.
Eigen::VectorXd vertex_sphere_areas(const Vertices& sphere, const Faces& faces) {
    const Eigen::VectorXd areas = spherical_face_areas(sphere, faces);
    Eigen::VectorXd w = Eigen::VectorXd::Zero(sphere.rows());
    // Unsigned: the map of an inward-facing mesh has every area negative, and a folded triangle
    // still covers its part of the sphere.
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
        for (int c = 0; c < 3; ++c) w(faces(f, c)) += std::abs(areas(f)) / 3.0;
    }
    return w;
}

}  // namespace

void validate_model(const SpharmModel& model, const char* who) {
    if (model.degree < 0 || model.degree > 200) {
        throw InvalidArgumentError(std::string(who) + ": model degree " +
                                   std::to_string(model.degree) + " is outside [0, 200]");
    }
    if (model.coefficients.rows() != sh_count(model.degree) || model.coefficients.cols() != 3) {
        throw InvalidArgumentError(std::string(who) + ": a degree-" + std::to_string(model.degree) +
                                   " model has " + std::to_string(sh_count(model.degree)) +
                                   " by 3 coefficients, got " +
                                   std::to_string(model.coefficients.rows()) + " by " +
                                   std::to_string(model.coefficients.cols()));
    }
    for (Eigen::Index r = 0; r < model.coefficients.rows(); ++r) {
        if (!model.coefficients.row(r).allFinite()) {
            throw InvalidArgumentError(std::string(who) + ": coefficient " + std::to_string(r) +
                                       " is not finite");
        }
    }
}

SpharmFit spharm_fit(const TriMesh& object, const Vertices& sphere,
                     const SpharmFitOptions& options) {
    if (sphere.rows() != object.num_vertices()) {
        throw InvalidArgumentError("spharm_fit: the object has " +
                                   std::to_string(object.num_vertices()) +
                                   " vertices but the sphere " + std::to_string(sphere.rows()) +
                                   "; the sphere must be the map of this mesh");
    }
    for (Eigen::Index v = 0; v < sphere.rows(); ++v) {
        const double norm = sphere.row(v).norm();
        if (!(std::abs(norm - 1.0) <= 1e-6)) {
            throw InvalidArgumentError("spharm_fit: sphere vertex " + std::to_string(v) +
                                       " has length " + std::to_string(norm) +
                                       ", not 1: the second mesh is not a map onto the unit "
                                       "sphere");
        }
    }
    if (!object.V.allFinite()) {
        throw InvalidArgumentError("spharm_fit: the object has non-finite coordinates");
    }
    Eigen::VectorXd weights;
    if (options.area_weighted) {
        weights = vertex_sphere_areas(sphere, object.F);
        // A vertex with no area (an isolated vertex, or a map that squeezed its triangles to
        // nothing) still counts, a little, so that the weights stay positive.
        const double floor = 1e-12 * 4.0 * std::numbers::pi /
                             static_cast<double>(std::max<Eigen::Index>(1, sphere.rows()));
        weights = weights.cwiseMax(floor);
    }
    const ShLeastSquares ls =
        sh_least_squares(sphere, object.V, options.degree, weights, options.max_condition);
    SpharmFit fit;
    fit.model.degree = options.degree;
    fit.model.coefficients = ls.coefficients;
    fit.area_weighted = options.area_weighted;
    fit.condition = ls.condition;
    fit.errors = spharm_errors(fit.model, object.V, sphere);
    return fit;
}

Vertices spharm_evaluate(const SpharmModel& model, const Vertices& sphere, int degree) {
    validate_model(model, "spharm_evaluate");
    if (degree < 0) degree = model.degree;
    check_degree(model, degree, "spharm_evaluate");
    const Eigen::Index k = sh_count(degree);
    Vertices out(sphere.rows(), 3);
    const Eigen::Index block = block_rows(degree);
    for (Eigen::Index first = 0; first < sphere.rows(); first += block) {
        const Eigen::Index rows = std::min(block, sphere.rows() - first);
        const Eigen::MatrixXd basis = sh_basis(Vertices(sphere.middleRows(first, rows)), degree);
        out.middleRows(first, rows).noalias() = basis * model.coefficients.topRows(k);
    }
    return out;
}

std::vector<DegreeError> spharm_errors(const SpharmModel& model, const Vertices& object,
                                       const Vertices& sphere) {
    validate_model(model, "spharm_errors");
    if (object.rows() != sphere.rows()) {
        throw InvalidArgumentError("spharm_errors: " + std::to_string(object.rows()) +
                                   " object vertices but " + std::to_string(sphere.rows()) +
                                   " sphere points");
    }
    const int L = model.degree;
    std::vector<DegreeError> errors(static_cast<std::size_t>(L + 1));
    for (int l = 0; l <= L; ++l) errors[static_cast<std::size_t>(l)].degree = l;
    const Eigen::Index n = object.rows();
    if (n == 0) return errors;
    std::vector<double> sum(errors.size(), 0.0), sum_sq(errors.size(), 0.0);
    const Eigen::Index block = block_rows(L);
    for (Eigen::Index first = 0; first < n; first += block) {
        const Eigen::Index rows = std::min(block, n - first);
        const Eigen::MatrixXd basis = sh_basis(Vertices(sphere.middleRows(first, rows)), L);
        // The truncations share their lower degrees: add one degree's band at a time.
        Eigen::MatrixXd partial = Eigen::MatrixXd::Zero(rows, 3);
        for (int l = 0; l <= L; ++l) {
            const int start = l * l, width = 2 * l + 1;
            partial.noalias() +=
                basis.middleCols(start, width) * model.coefficients.middleRows(start, width);
            DegreeError& e = errors[static_cast<std::size_t>(l)];
            for (Eigen::Index r = 0; r < rows; ++r) {
                const double d = (object.row(first + r) - partial.row(r)).norm();
                sum[static_cast<std::size_t>(l)] += d;
                sum_sq[static_cast<std::size_t>(l)] += d * d;
                if (d > e.max) {
                    e.max = d;
                    e.max_vertex = first + r;
                }
            }
        }
    }
    for (std::size_t l = 0; l < errors.size(); ++l) {
        errors[l].mean = sum[l] / static_cast<double>(n);
        errors[l].rms = std::sqrt(sum_sq[l] / static_cast<double>(n));
    }
    return errors;
}

TriMesh spharm_reconstruct(const SpharmModel& model, int level, int degree) {
    if (level < 0 || level > 9) {
        throw InvalidArgumentError("spharm_reconstruct: icosphere level must be in [0, 9], got " +
                                   std::to_string(level));
    }
    validate_model(model, "spharm_reconstruct");
    if (degree < 0) degree = model.degree;
    check_degree(model, degree, "spharm_reconstruct");
    TriMesh mesh = icosphere(level);
    mesh.V = spharm_evaluate(model, mesh.V, degree);
    return mesh;
}

}  // namespace cald
