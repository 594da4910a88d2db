#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "cald/core/errors.h"
#include "cald/core/genus_zero_mesh.h"
#include "cald/core/geometry.h"
#include "cald/core/shapes.h"
#include "cald/param/cald.h"
#include "cald/sh/basis.h"
#include "cald/sh/normalize.h"
#include "cald/sh/rotation.h"
#include "cald/sh/spharm.h"

namespace cald {
namespace {

// A surface with distinct semi-axes and no symmetry, on the identity map of an icosphere:
// band-limited (degree 2), so every fit below is exact.
SpharmModel asymmetric_model(
    const Eigen::Matrix3d& object_rotation = Eigen::Matrix3d::Identity(),
    const Eigen::Matrix3d& parameter_rotation = Eigen::Matrix3d::Identity(),
    const Eigen::Vector3d& shift = Eigen::Vector3d::Zero(), double scale = 1.0) {
    const TriMesh sphere = icosphere(3);
    TriMesh object = sphere;
    for (Eigen::Index i = 0; i < sphere.V.rows(); ++i) {
        const Eigen::Vector3d u = sphere.V.row(i).transpose();
        const Eigen::Vector3d v(2.0 * u.x() + 0.3 * u.y() * u.y(),
                                1.4 * u.y() + 0.2 * u.z() * u.z() - 0.1 * u.x() * u.z(),
                                u.z() + 0.25 * u.x() * u.x());
        object.V.row(i) = (scale * (object_rotation * v) + shift).transpose();
    }
    // The point that was at u is at R_p u afterwards.
    const Vertices moved_sphere = sphere.V * parameter_rotation.transpose();
    return spharm_fit(object, moved_sphere, {.degree = 4}).model;
}

const Eigen::Matrix3d rotation_a =
    Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix();
const Eigen::Matrix3d rotation_b =
    Eigen::AngleAxisd(2.4, Eigen::Vector3d(-0.3, 0.4, 1.0).normalized()).toRotationMatrix();

TEST(FoeNormalizeTest, TranslationRotationAndScaleAreRemoved) {
    const SpharmModel reference = foe_normalize(asymmetric_model());
    const SpharmModel moved =
        foe_normalize(asymmetric_model(rotation_a, rotation_b, {3.0, -1.0, 7.5}, 2.5));
    ASSERT_TRUE(reference.normalization && moved.normalization);
    EXPECT_TRUE(reference.normalization->warnings.empty());
    EXPECT_LT((reference.coefficients - moved.coefficients).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_NEAR(moved.normalization->scale * 2.5, reference.normalization->scale, 1e-8);
    EXPECT_LT((moved.normalization->translation - Eigen::Vector3d(3.0, -1.0, 7.5)).norm(), 1.0);
}

TEST(FoeNormalizeTest, RotatingCoefficientsEqualsRotatingData) {
    // Rotating a model (coefficients, not a refit) and normalising gives the same model as
    // normalising the original.
    const SpharmModel model = asymmetric_model();
    SpharmModel rotated = model;
    rotated.coefficients = rotate_sh_coefficients(model.coefficients, rotation_a);
    rotated.coefficients = rotated.coefficients * rotation_b.transpose();
    const SpharmModel a = foe_normalize(model), b = foe_normalize(rotated);
    EXPECT_LT((a.coefficients - b.coefficients).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(b.normalization->sign_choice >= 0, true);
}

TEST(FoeNormalizeTest, CanonicalPositionIsTheStatedOne) {
    const SpharmModel n = foe_normalize(asymmetric_model(rotation_a, rotation_b));
    const double k = std::sqrt(3.0 / (4.0 * std::numbers::pi));
    Eigen::Matrix3d a;  // the degree-1 matrix, columns for u_x, u_y, u_z
    a.col(0) = n.coefficients.row(sh_index(1, 1)).transpose();
    a.col(1) = n.coefficients.row(sh_index(1, -1)).transpose();
    a.col(2) = n.coefficients.row(sh_index(1, 0)).transpose();
    a *= k;
    // Diagonal, shortest on x, longest on z, all positive.
    EXPECT_LT((a - Eigen::Matrix3d(a.diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_GT(a(0, 0), 0.0);
    EXPECT_LT(a(0, 0), a(1, 1));
    EXPECT_LT(a(1, 1), a(2, 2));
    EXPECT_NEAR(n.coefficients.row(0).norm(), 0.0, 1e-12);
    EXPECT_GE(n.normalization->third_moments(2), 0.0);
    EXPECT_GE(n.normalization->third_moments(1), 0.0);
    // Unit surface area.
    EXPECT_NEAR(surface_area(spharm_reconstruct(n, 5)), 1.0, 1e-9);
    // The semi-axes are in the input's units, longest first.
    const Eigen::Vector3d axes = n.normalization->semi_axes;
    EXPECT_GT(axes(0), axes(1));
    EXPECT_GT(axes(1), axes(2));
}

TEST(FoeNormalizeTest, RecordMapsRawDataOntoTheNormalisedModel) {
    const TriMesh sphere = icosphere(3);
    TriMesh object = sphere;
    for (Eigen::Index i = 0; i < sphere.V.rows(); ++i) {
        const Eigen::Vector3d u = sphere.V.row(i).transpose();
        object.V.row(i) << 3.0 * u.x() + 0.4 * u.z() * u.z() + 1.0,
            2.0 * u.y() + 0.3 * u.x() * u.x(), u.z() + 0.2 * u.y() * u.y() - 2.0;
    }
    const SpharmModel normalised = foe_normalize(spharm_fit(object, sphere.V, {.degree = 3}).model);
    Vertices v = object.V, s = sphere.V;
    apply_normalization(*normalised.normalization, v, s);
    EXPECT_LT((spharm_evaluate(normalised, s) - v).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(FoeNormalizeTest, WarnsAboutANearlyRoundEllipsoid) {
    const TriMesh sphere = icosphere(3);
    TriMesh object = sphere;
    object.V.col(2) *= 1.01;  // a sphere stretched by 1%: two equal axes, a third within 1%
    const SpharmModel n = foe_normalize(spharm_fit(object, sphere.V, {.degree = 2}).model);
    EXPECT_GE(n.normalization->warnings.size(), 2u);
}

TEST(FoeNormalizeTest, PartsCanBeSwitchedOff) {
    const SpharmModel model =
        asymmetric_model(Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity(), {1.0, 2.0, 3.0});
    FoeOptions options;
    options.rotation = false;
    options.scale = ScaleNormalization::none;
    const SpharmModel n = foe_normalize(model, options);
    EXPECT_NEAR(n.coefficients.row(0).norm(), 0.0, 1e-15);
    EXPECT_LT((n.coefficients.bottomRows(n.coefficients.rows() - 1) -
               model.coefficients.bottomRows(model.coefficients.rows() - 1))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-15);
    EXPECT_FALSE(n.normalization->rotation_applied);
}

TEST(FoeNormalizeTest, RefusesAFlatEllipsoidAndDegreeZero) {
    SpharmModel flat{.degree = 1, .coefficients = Eigen::MatrixXd::Zero(4, 3), .normalization = {}};
    flat.coefficients(sh_index(1, 1), 0) = 1.0;  // a segment, not an ellipsoid
    EXPECT_THROW((void)foe_normalize(flat), InvalidArgumentError);
    SpharmModel point{
        .degree = 0, .coefficients = Eigen::MatrixXd::Ones(1, 3), .normalization = {}};
    EXPECT_THROW((void)foe_normalize(point), InvalidArgumentError);
}

TEST(FoeNormalizeTest, EllipsoidIsDescribedByDegreeOne) {
    // On the natural parameterisation u -> diag(radii) u the degree-1 part is the ellipsoid.
    const Eigen::Vector3d radii(1.6, 1.25, 1.0);
    const TriMesh natural = ellipsoid(radii, 3);
    FoeOptions options;
    options.scale = ScaleNormalization::none;
    const SpharmModel exact =
        foe_normalize(spharm_fit(natural, icosphere(3).V, {.degree = 1}).model, options);
    EXPECT_LT((exact.normalization->semi_axes - radii).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(FoeNormalizeTest, EllipsoidMappedByCaldIsDescribedByDegreeOne) {
    // An equal-area map is not the natural parameterisation: it spreads the long axis' ends over
    // more of the sphere, which biases the degree-1 semi-axes towards each other by about 0.1 of
    // the elongation (1.8% here, 4.7% for radii 1.6, 1.25, 1; measured, see issue notes). The
    // full model still describes the surface closely.
    const Eigen::Vector3d radii(1.2, 1.1, 1.0);
    const GenusZeroMesh mesh(ellipsoid(radii, 3));
    const CaldResult map = cald_map(mesh);
    FoeOptions options;
    options.scale = ScaleNormalization::none;
    const SpharmModel n =
        foe_normalize(spharm_fit(mesh.mesh(), map.points, {.degree = 1}).model, options);
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(n.normalization->semi_axes(i), radii(i), 0.02 * radii(i)) << i;
    }
    const SpharmFit fine = spharm_fit(mesh.mesh(), map.points, {.degree = 12});
    EXPECT_LT(fine.errors.back().mean, 0.002 * bounding_box_diagonal(mesh.mesh()));
}

}  // namespace
}  // namespace cald
