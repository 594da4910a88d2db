#pragma once
// The Gauss-Newton metric of the authalic descent (authalic.h): the energy's Hessian at the
// current map with its indefinite parts left out, in each point's tangent plane (two coordinates
// a vertex), refactored as the map moves (every 80 iterations or more, authalic.h) on one
// symbolic analysis.
//
// For a face with object area A, sphere area omega and chord area S (authalic_energy.h):
//
//   H_t = max(0, g''(omega)) grad(omega) grad(omega)^T + mu A / S K_t,
//   g(omega) = (A + omega) / 2 log^2(omega / A),
//   g''(omega) = 2 log(omega / A) / omega + (A + omega) (1 - log(omega / A)) / omega^2,
//
// with K_t the face's cotangent stiffness (the Hessian of Q_t, which is quadratic in the corners;
// positive semi-definite for any triangle). Left out: g'(omega) times the Hessian of omega, which
// vanishes where the face keeps its area (g'(A) = 0); the MIPS term's curvature from S; the
// barrier; the sphere's own curvature term. What is kept is positive semi-definite face by face,
// and a small multiple of the lumped mass (kMassShift) makes the sum definite.
//
// Why: the Sobolev metric (sobolev_metric.h) is the object's Laplacian, the same whatever the
// map. Where a limb is squeezed on the sphere, the energy's curvature there is far from it, and
// L-BFGS took hundreds of iterations to open it (elephant 623, camel 1893). This metric follows
// the map: measured with a scratch prototype, the descent reached the Sobolev descent's final
// energy in 4-9x fewer iterations (elephant 94 against 623, camel 278 against 1893).
//
// Based on: Gauss-Newton (the outer product of the first derivatives of each term); Teran,
// Sifakis, Irving & Fedkiw 2005 and Shtengel, Poranne, Sorkine-Hornung, Kovalsky & Lipman 2017
// (per-element positive semi-definite Hessian approximations for distortion energies);
// Absil, Mahony & Sepulchre 2008 (tangent coordinates on a manifold).

#include <Eigen/SparseCore>
#include <memory>
#include <string>
#include <vector>

#include "cald/core/trimesh.h"
#include "cald/param/authalic_energy.h"
#include "cald/param/sparse_cholesky.h"

namespace cald::param_detail {

class GaussNewtonMetric {
  public:
    /// Weight of the lumped vertex areas (object scaled to 4 pi) added to the diagonal: far
    /// below the face terms (about 1 an object area), enough to keep the factor definite.
    static constexpr double kMassShift = 1e-4;
    /// A face's entries in the lower triangle of the metric: 3 diagonal 2 x 2 blocks of 3, and
    /// 3 off-diagonal blocks of 4.
    static constexpr int kFaceEntries = 21;

    /// The pattern (two rows a vertex, coupled along the edges) and its analysis (they depend
    /// on the object alone). The metric refers to the energy's faces and object areas, which
    /// must outlive it.
    /// \throw NumericalError (naming `function`) if the mesh has too many faces for int
    /// indices, or the analysis fails (out of memory)
    GaussNewtonMetric(const TriMesh& object, const AuthalicEnergy& energy, double shape_weight,
                      const std::string& function);

    /// Assembles the metric at `points` (unit vectors, one per vertex, a map the energy admits)
    /// and factors it. The same bits for any thread count.
    /// \throw NumericalError (naming the function given to the constructor) if it is not
    /// positive definite (then solve() throws until an update succeeds), or a face of `points`
    /// has no positive area (an internal error: the descent only takes maps the energy admits)
    void update(const Vertices& points);

    /// P^-1 v: v's rows taken into the tangent bases of the points of the last update, solved,
    /// and carried back to R^3 (so each row is tangent at its point of the last update).
    [[nodiscard]] Vertices solve(const Vertices& v) const;

    /// The lower triangle of the last assembled matrix, rows 2i and 2i+1 for vertex i (for the
    /// tests).
    [[nodiscard]] const Eigen::SparseMatrix<double>& matrix() const { return matrix_; }
    /// The tangent basis of the last update: columns 0-2 and 3-5 are two orthonormal vectors
    /// tangent at each point.
    [[nodiscard]] const Eigen::Matrix<double, Eigen::Dynamic, 6>& basis() const { return basis_; }

    /// How many solves (of one right-hand side) cost as much as one factorisation, from the
    /// analysis' counts: about fl / (4 nnz(L)), a solve making two passes over the factor with a
    /// multiply and an add per entry: 20 on the elephant (6k vertices, limbs: little fill), 66
    /// on a 10k cortex (much fill). The descent updates the metric no more often than this, so
    /// that the factorisations take at most about half of its time where they fill in most.
    [[nodiscard]] int solves_per_factorisation() const;

    /// The weight mu of the conformal term that the next update() assembles with; the factor of
    /// the last update stays as it is until then (the area target's rounds, authalic.cpp, carry
    /// the metric into a descent with a lighter weight).
    void set_shape_weight(double shape_weight) { shape_weight_ = shape_weight; }

    /// Updates that succeeded (factorisations).
    [[nodiscard]] int updates() const { return updates_; }

  private:
    const Faces& faces_;
    const Eigen::VectorXd& area_;
    Eigen::Matrix<double, Eigen::Dynamic, 3> cot_;
    double shape_weight_;
    std::string function_;
    Eigen::SparseMatrix<double> matrix_;
    /// The gather of the faces' entries into matrix_'s values: value k sums the face entries
    /// sources_[source_begin_[k] .. source_begin_[k + 1]), numbered face * 21 + entry and
    /// ascending, so the sums run in face order whichever thread makes them.
    std::vector<int> source_begin_, sources_;
    Eigen::VectorXd
        mass_values_;  ///< kMassShift times the lumped area, per value (0 off the diagonal)
    Eigen::Matrix<double, Eigen::Dynamic, 6> basis_;
    /// The faces' entries of the last update, a buffer that update() reuses: 168 bytes a face
    /// for the metric's life (about 2 MB at 6k vertices; the metric is made up to 20k,
    /// AuthalicOptions::gauss_newton_max_vertices).
    Eigen::Matrix<double, Eigen::Dynamic, kFaceEntries> entries_;
    std::unique_ptr<SparseCholesky> factor_;
    int updates_ = 0;
};

}  // namespace cald::param_detail
