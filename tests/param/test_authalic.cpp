#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/genus_zero_mesh.h"
#include "cald/core/geometry.h"
#include "cald/core/shapes.h"
#include "cald/core/sphere.h"
#include "cald/io/mesh_io.h"
#include "cald/param/authalic.h"
#include "cald/param/authalic_energy.h"
#include "cald/param/authalic_face.h"
#include "cald/param/bijectivity.h"
#include "cald/param/metrics.h"
#include "cald/param/progressive_map.h"
#include "cald/param/tutte_map.h"
#include "support/banana.h"
#include "support/hedgehog.h"
#include "support/test_data.h"
#include "support/threads.h"

namespace cald {
namespace {

using test::banana;

Vertices normalized(Vertices v) {
    normalize_rows(v);
    return v;
}

TEST(BijectivityTest, TheIdentityMapOfASphereIsCertified) {
    const TriMesh s = icosphere(2);
    const MapCertificate c = certify_spherical_map(s.F, normalized(s.V));
    EXPECT_TRUE(c.bijective());
    EXPECT_EQ(c.folded_faces, 0u);
    EXPECT_EQ(c.first_folded, -1);
    EXPECT_EQ(c.degree, 1);
    EXPECT_NEAR(c.total_area, 4.0 * std::numbers::pi, 1e-10);
}

TEST(BijectivityTest, AMirroredMapFoldsEveryFace) {
    const TriMesh s = icosphere(1);
    Vertices mirrored = normalized(s.V);
    mirrored.col(0) *= -1.0;
    const MapCertificate c = certify_spherical_map(s.F, mirrored);
    EXPECT_FALSE(c.bijective());
    EXPECT_EQ(c.folded_faces, static_cast<std::size_t>(s.num_faces()));
    EXPECT_EQ(c.first_folded, 0);
    EXPECT_EQ(c.degree, -1);
}

TEST(BijectivityTest, OneVertexPushedAcrossItsRingFoldsItsFacesAndNamesTheFirst) {
    const TriMesh s = icosphere(2);
    Vertices p = normalized(s.V);
    const int v = s.F(7, 1);
    p.row(v) = -p.row(v);  // to the antipode: every face of its star turns over
    const MapCertificate c = certify_spherical_map(s.F, p);
    EXPECT_FALSE(c.bijective());
    EXPECT_GT(c.folded_faces, 0u);
    EXPECT_LE(c.first_folded, 7);
}

TEST(BijectivityTest, OrientationOfATinyTriangleKeepsItsSign) {
    // The plain triple product of three unit vectors 1e-9 apart is all rounding; the
    // cancellation-free form keeps the sign and the value.
    const Eigen::Vector3d a = Eigen::Vector3d(1.0, 2.0, 3.0).normalized();
    const Eigen::Vector3d u = a.unitOrthogonal(), w = a.cross(u);
    const double h = 1e-9;
    const Eigen::Vector3d b = (a + h * u).normalized(), c = (a + h * w).normalized();
    EXPECT_NEAR(spherical_orientation(a, b, c), h * h, 1e-3 * h * h);
    EXPECT_NEAR(spherical_orientation(a, c, b), -h * h, 1e-3 * h * h);
}

class TutteStartTest : public ::testing::TestWithParam<int> {};

TEST_P(TutteStartTest, IsCertifiedOneToOne) {
    const TriMesh shapes[] = {tetrahedron(), cube(3), icosphere(3), banana(3),
                              ellipsoid({1.0, 1.0, 6.0}, 3)};
    const GenusZeroMesh mesh(shapes[GetParam()]);
    const TutteMap t = tutte_sphere_map(mesh);
    EXPECT_TRUE(t.certificate.bijective()) << t.certificate.folded_faces;
    EXPECT_TRUE(certify_spherical_map(mesh.mesh().F, t.points).bijective());
    EXPECT_NEAR((t.points.rowwise().norm().array() - 1.0).abs().maxCoeff(), 0.0, 1e-12);
    // The root of the cut tree lies in the southern cap, the tree's star drawn there.
    EXPECT_LT(t.points(t.puncture, 2), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Shapes, TutteStartTest, ::testing::Range(0, 5));

TEST(TutteStartTest, EveryPunctureGivesABijection) {
    const GenusZeroMesh mesh(banana(2));
    for (int v = 0; v < mesh.mesh().num_vertices(); v += 7) {
        TutteMapOptions o;
        o.puncture = v;
        const TutteMap t = tutte_sphere_map(mesh, o);
        EXPECT_TRUE(t.certificate.bijective()) << "puncture " << v;
        EXPECT_EQ(t.puncture, v);
    }
}

TEST(TutteStartTest, APunctureThatIsNoVertexIsRefusedByName) {
    const GenusZeroMesh mesh(icosphere(1));
    TutteMapOptions o;
    o.puncture = 42;
    try {
        (void)tutte_sphere_map(mesh, o);
        FAIL() << "no exception";
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("puncture vertex 42"), std::string::npos) << e.what();
    }
}

TEST(TutteStartTest, LongThinSpikesLeaveNoCertifiedStartAndItSaysSo) {
    // Spikes seven girths long are drawn below double precision wherever the cut leaves them
    // closed; no tree start, untangling or central projection comes out certified.
    const GenusZeroMesh mesh(test::hedgehog());
    try {
        (void)tutte_sphere_map(mesh);
        FAIL() << "no exception";
    } catch (const NumericalError& e) {
        EXPECT_NE(std::string(e.what()).find("tutte_sphere_map: the embedding lost"),
                  std::string::npos)
            << e.what();
    }
}

TEST(AuthalicEnergyTest, GradientMatchesFiniteDifferencesAlongTheSphere) {
    const GenusZeroMesh mesh(banana(2));
    AuthalicOptions o;
    o.max_iterations = 30;  // away from the start's squeezed regions, where E is stiff
    const Vertices x = authalic_map(mesh, o).points;
    const AuthalicEnergy energy(mesh.mesh(), 0.3);
    Vertices g;
    const double e0 = energy.value_and_gradient(x, g);
    ASSERT_TRUE(std::isfinite(e0));
    std::mt19937 rng(3);
    std::normal_distribution<double> normal;
    for (int trial = 0; trial < 5; ++trial) {
        Vertices d(x.rows(), 3);
        for (Eigen::Index i = 0; i < d.size(); ++i) d.data()[i] = normal(rng);
        for (Eigen::Index i = 0; i < x.rows(); ++i) {
            d.row(i) -= d.row(i).dot(x.row(i)) * x.row(i);  // tangent
        }
        const double h = 1e-7;
        const double plus = energy.value(normalized(x + h * d));
        const double minus = energy.value(normalized(x - h * d));
        const double numeric = (plus - minus) / (2.0 * h);
        const double analytic = (g.array() * d.array()).sum();
        EXPECT_NEAR(analytic, numeric, 1e-5 * (std::abs(numeric) + 1.0)) << trial;
    }
}

TEST(AuthalicEnergyTest, IsInfiniteForAFoldedMapAndZeroForTheIdentityOfASphere) {
    const TriMesh s = icosphere(3);
    const AuthalicEnergy energy(s, 0.0);
    Vertices p = normalized(s.V);
    // The icosphere's flat faces are not exactly area-preserving onto their spherical
    // triangles, but nearly so.
    EXPECT_LT(energy.value(p), 1e-3);
    p.row(s.F(0, 0)) = -p.row(s.F(0, 0));
    EXPECT_EQ(energy.value(p), std::numeric_limits<double>::infinity());
}

namespace {

/// The face (x, y, c) with c lifted by `lift` off the great circle z = 0, opposite x: its chord
/// plane passes at about lift / 2 from the centre.
struct GreatCircleFace {
    explicit GreatCircleFace(double lift) : c(Eigen::Vector3d(-1.0, 0.0, lift).normalized()) {}
    Eigen::Vector3d a = Eigen::Vector3d::UnitX(), b = Eigen::Vector3d::UnitY(), c;
    [[nodiscard]] double plane() const {
        const Eigen::Vector3d n = (b - a).cross(c - a);
        return a.dot(n) / n.norm();
    }
    double energy(Eigen::Vector3d* g = nullptr) const {
        const double cot[3] = {0.5, 0.5, 0.5};
        double omega = 0.0;
        return g != nullptr
                   ? param_detail::face_energy<true>(a, b, c, 0.5, cot, 0.01, omega, g)
                   : param_detail::face_energy<false>(a, b, c, 0.5, cot, 0.01, omega, nullptr);
    }
};

}  // namespace

TEST(AuthalicEnergyTest, AFaceOnAGreatCircleIsRefusedAndOneNearItIsPushedAway) {
    // Positive to the certificate, but its corners are on one great circle to 1e-12, two of
    // them antipodal: its solid angle is rounding.
    const GreatCircleFace flat(1e-12);
    EXPECT_GT(spherical_orientation(flat.a, flat.b, flat.c), 0.0);
    EXPECT_LT(flat.plane(), param_detail::kMinChordPlaneDistance);
    EXPECT_EQ(flat.energy(), std::numeric_limits<double>::infinity());
    // Nearer the great circle, higher: the barrier pushes the corners apart.
    const GreatCircleFace near(0.01), nearer(0.004);
    EXPECT_LT(near.plane(), param_detail::kBarrierPlaneDistance);
    EXPECT_GT(nearer.energy(), near.energy() + 10.0);
    // Its gradient matches finite differences along the sphere, at every corner.
    GreatCircleFace f(0.04);
    ASSERT_LT(f.plane(), param_detail::kBarrierPlaneDistance);
    Eigen::Vector3d g[3];
    (void)f.energy(g);
    std::mt19937 rng(5);
    std::normal_distribution<double> normal;
    for (int corner = 0; corner < 3; ++corner) {
        Eigen::Vector3d* p = corner == 0 ? &f.a : corner == 1 ? &f.b : &f.c;
        const Eigen::Vector3d x = *p;
        Eigen::Vector3d t(normal(rng), normal(rng), normal(rng));
        t -= t.dot(x) * x;
        const double h = 1e-7;
        *p = (x + h * t).normalized();
        const double plus = f.energy();
        *p = (x - h * t).normalized();
        const double minus = f.energy();
        *p = x;
        const double numeric = (plus - minus) / (2.0 * h);
        EXPECT_NEAR(g[corner].dot(t), numeric, 1e-5 * (std::abs(numeric) + 1.0)) << corner;
    }
}

TEST(AuthalicEnergyTest, FacesInChunksSumAsOneLoopOverTheFacesDoes) {
    // 81,920 faces: three chunks of the evaluation, the last one partial.
    const TriMesh s = icosphere(6);
    ASSERT_GT(s.num_faces(), 2 * 32768);
    Vertices p = normalized(s.V);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> jitter(-2e-4, 2e-4);
    for (Eigen::Index i = 0; i < p.size(); ++i) p.data()[i] += jitter(rng);
    p = normalized(p);
    const double mu = 0.05;
    const AuthalicEnergy energy(s, mu);
    Vertices g;
    const double e = energy.value_and_gradient(p, g);
    ASSERT_TRUE(std::isfinite(e));
    // The same sums, one face after another.
    Eigen::VectorXd area = face_areas(s);
    area *= 4.0 * std::numbers::pi / area.sum();
    const Eigen::Matrix<double, Eigen::Dynamic, 3> cot = corner_cotangents(s);
    double reference = 0.0;
    Vertices gradient = Vertices::Zero(p.rows(), 3);
    for (Eigen::Index f = 0; f < s.num_faces(); ++f) {
        const double c[3] = {cot(f, 0), cot(f, 1), cot(f, 2)};
        Eigen::Vector3d gf[3];
        double omega = 0.0;
        reference += param_detail::face_energy<true>(
            p.row(s.F(f, 0)).transpose(), p.row(s.F(f, 1)).transpose(),
            p.row(s.F(f, 2)).transpose(), area(f), c, mu, omega, gf);
        for (int k = 0; k < 3; ++k) gradient.row(s.F(f, k)) += gf[k].transpose();
    }
    for (Eigen::Index i = 0; i < p.rows(); ++i) {
        const Eigen::RowVector3d x = p.row(i);
        gradient.row(i) -= gradient.row(i).dot(x) * x;
    }
    EXPECT_EQ(e, reference);
    EXPECT_EQ(energy.value(p), reference);
    EXPECT_EQ((g - gradient).cwiseAbs().maxCoeff(), 0.0);
}

TEST(AuthalicEnergyTest, EveryFaceKeepsItsOwnBitsWhateverPathItsTermTakes) {
    // The energy runs its faces in blocks of structure-of-arrays loops (face_block); each face's
    // energy, solid angle and gradient must be face_energy's, bit for bit, on every path: the
    // solid angle's series and atan2, the barrier near a great circle, and a refused face.
    struct Paths {
        int series = 0, atan2 = 0, barrier = 0, refused = 0;
    };
    const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
    const double mu = 0.05;
    const auto same_bits = [&](const TriMesh& s, const Vertices& p) {
        Eigen::VectorXd area = face_areas(s);
        area *= 4.0 * std::numbers::pi / area.sum();
        const Eigen::Matrix<double, Eigen::Dynamic, 3> cot = corner_cotangents(s);
        constexpr int B = param_detail::kFaceBlock;
        std::vector<double> energy(B), omega(B), corner(9 * B);
        Paths paths;
        for (Eigen::Index begin = 0; begin < s.num_faces(); begin += B) {
            const auto n = static_cast<int>(std::min<Eigen::Index>(B, s.num_faces() - begin));
            const int refused = param_detail::face_block<true>(
                p, s.F, area, cot, mu, begin, n, energy.data(), omega.data(), corner.data());
            EXPECT_EQ(refused,
                      param_detail::face_block<false>(p, s.F, area, cot, mu, begin, n,
                                                      energy.data(), omega.data(), nullptr));
            for (int i = 0; i < n; ++i) {
                const Eigen::Index f = begin + i;
                const Eigen::Vector3d a = p.row(s.F(f, 0)).transpose(),
                                      b = p.row(s.F(f, 1)).transpose(),
                                      c = p.row(s.F(f, 2)).transpose();
                const Eigen::Vector3d nf = (b - a).cross(c - a);
                const double det = a.dot(nf), denom = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
                ++(denom > 0.0 && std::abs(det / denom) <= kSolidAngleSeriesLimit ? paths.series
                                                                                  : paths.atan2);
                if (det / nf.norm() < param_detail::kBarrierPlaneDistance) ++paths.barrier;
                const double cf[3] = {cot(f, 0), cot(f, 1), cot(f, 2)};
                Eigen::Vector3d g[3];
                double w = 0.0;
                const double e = param_detail::face_energy<true>(a, b, c, area(f), cf, mu, w, g);
                if (!std::isfinite(e)) {
                    ++paths.refused;
                    EXPECT_EQ(bits(energy[static_cast<std::size_t>(i)]), bits(0.0)) << f;
                    EXPECT_EQ(bits(omega[static_cast<std::size_t>(i)]), bits(0.0)) << f;
                    continue;
                }
                EXPECT_EQ(bits(energy[static_cast<std::size_t>(i)]), bits(e)) << f;
                EXPECT_EQ(bits(omega[static_cast<std::size_t>(i)]), bits(w)) << f;
                for (int k = 0; k < 3; ++k) {
                    for (int j = 0; j < 3; ++j) {
                        EXPECT_EQ(bits(corner[static_cast<std::size_t>((3 * k + j) * B + i)]),
                                  bits(g[k](j)))
                            << f << " corner " << k << " component " << j;
                    }
                }
            }
            EXPECT_EQ(refused, paths.refused);
        }
        return paths;
    };
    // A Moebius map of an icosphere (320 faces: two blocks and a partial one) crowds the faces
    // round one pole and spreads those round the other.
    const TriMesh sphere = icosphere(2);
    ASSERT_NE(sphere.num_faces() % param_detail::kFaceBlock, 0);
    // Turned first, so that no vertex is at the pole of the projection.
    Vertices p = normalized(sphere.V) *
                 Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
    for (Eigen::Index i = 0; i < p.rows(); ++i) {
        // Stereographic projection from the north pole, the plane scaled by 0.2, and back.
        const double d = 1.0 - p(i, 2);
        const double u = 0.2 * p(i, 0) / d, v = 0.2 * p(i, 1) / d, r2 = u * u + v * v;
        p.row(i) << 2.0 * u / (r2 + 1.0), 2.0 * v / (r2 + 1.0), (r2 - 1.0) / (r2 + 1.0);
    }
    const Paths moebius = same_bits(sphere, p);
    EXPECT_GT(moebius.series, 0);
    EXPECT_GT(moebius.atan2, 0);
    EXPECT_EQ(moebius.refused, 0);
    // A tetrahedron with its apex at a vertex and the other three 0.03 below the great circle
    // round it: their face is within the barrier.
    const TriMesh tet = tetrahedron();
    Vertices q = normalized(tet.V);
    const Eigen::Vector3d apex = q.row(0).transpose();
    for (int i = 1; i < 4; ++i) {
        Eigen::Vector3d x = q.row(i).transpose();
        x = (x - x.dot(apex) * apex).normalized();
        q.row(i) = (std::sqrt(1.0 - 0.03 * 0.03) * x - 0.03 * apex).transpose();
    }
    const Paths flat = same_bits(tet, q);
    EXPECT_GT(flat.barrier, 0);
    EXPECT_GT(flat.atan2, 0);
    // A vertex of a face in the partial last block turned over: its faces are refused, face by
    // face, and the energy is infinite.
    Vertices folded = p;
    const int v = sphere.F(sphere.num_faces() - 1, 0);
    folded.row(v) = -folded.row(v);
    EXPECT_GT(same_bits(sphere, folded).refused, 0);
    const AuthalicEnergy energy(sphere, mu);
    Vertices g;
    EXPECT_EQ(energy.value(folded), std::numeric_limits<double>::infinity());
    EXPECT_EQ(energy.value_and_gradient(folded, g), std::numeric_limits<double>::infinity());
    // The whole energy and gradient are the same bits on one thread and two.
    Vertices g1, g2;
    const double e1 = test::with_threads(1, [&] { return energy.value_and_gradient(p, g1); });
    const double e2 = test::with_threads(2, [&] { return energy.value_and_gradient(p, g2); });
    EXPECT_EQ(bits(e1), bits(e2));
    EXPECT_TRUE(g1 == g2);
    // A map with the wrong number of points is refused by name.
    EXPECT_THROW((void)energy.value(p.topRows(p.rows() - 1)), InvalidArgumentError);
    try {
        (void)energy.value(p.topRows(p.rows() - 1));
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("161 points for an object of 162 vertices"),
                  std::string::npos)
            << e.what();
    }
}

TEST(AuthalicMapTest, BananaComesOutNearlyAreaPreservingAndCertified) {
    const GenusZeroMesh mesh(banana(3));
    const AuthalicResult r = authalic_map(mesh);
    EXPECT_TRUE(r.certificate.bijective());
    EXPECT_EQ(r.final_metrics.flipped_triangles, 0u);
    EXPECT_LT(r.final_metrics.area_distortion, 1.05);
    EXPECT_LT(r.final_metrics.area_distortion, r.initial_metrics.area_distortion);
    EXPECT_LT(r.final_metrics.area_distortion_object_weighted, 1.05);
    ASSERT_GE(r.history.size(), 2u);
    for (std::size_t i = 1; i < r.history.size(); ++i) {
        EXPECT_LE(r.history[i].energy, r.history[i - 1].energy) << i;  // a descent
    }
}

TEST(AuthalicMapTest, SameInputGivesTheSameMapBitForBit) {
    const GenusZeroMesh mesh(banana(2));
    const AuthalicResult a = authalic_map(mesh);
    const AuthalicResult b = authalic_map(mesh);
    EXPECT_EQ(a.points, b.points);
}

TEST(AuthalicMapTest, WithoutWorkAheadTheMetricIsFactoredInTurnAndTheMapIsTheSame) {
    // 642 vertices: the progressive start optimises one level (200 vertices) on the way.
    const GenusZeroMesh mesh(banana(3));
    AuthalicOptions in_turn;
    in_turn.work_ahead = false;
    const AuthalicResult ahead = test::with_threads(2, [&] { return authalic_map(mesh); });
    const AuthalicResult serial =
        test::with_threads(2, [&] { return authalic_map(mesh, in_turn); });
    // One OpenMP thread turns the work ahead off too (`cald --threads 1`: one core), and so
    // does a caller's parallel loop over maps, whose nested regions OpenMP leaves inactive.
    const AuthalicResult one = test::with_threads(1, [&] { return authalic_map(mesh); });
    // (Nested regions inactive whatever the environment says: OMP_MAX_ACTIVE_LEVELS.)
    std::vector<AuthalicResult> looped(2);
    const int levels = omp_get_max_active_levels();
    omp_set_max_active_levels(1);
    test::with_threads(2, [&] {
#pragma omp parallel for num_threads(2) schedule(static, 1)
        for (int i = 0; i < 2; ++i) looped[static_cast<std::size_t>(i)] = authalic_map(mesh);
        return 0;
    });
    omp_set_max_active_levels(levels);
    EXPECT_EQ(ahead.start_levels, 1);
    EXPECT_TRUE(ahead.worked_ahead);
    for (const AuthalicResult* r :
         std::initializer_list<const AuthalicResult*>{&serial, &one, &looped[0], &looped[1]}) {
        EXPECT_FALSE(r->worked_ahead);
        EXPECT_EQ(r->points, ahead.points);
        EXPECT_EQ(r->start_levels, ahead.start_levels);
        EXPECT_EQ(r->start_level_iterations, ahead.start_level_iterations);
        // In turn, the metric is factored when the descent asks for it, so the descent's wait
        // for it holds the whole factorisation.
        EXPECT_GE(r->seconds_factor_wait, r->seconds_factor);
        EXPECT_GT(r->seconds_factor, 0.0);
    }
}

TEST(AuthalicMapTest, ADescentFarFromAuthalicIsNotEndedByAStaleGaussNewtonMetric) {
    // The hedgehog's spikes stay squeezed. With the metric never refreshed on schedule, its
    // steps under the metric of iteration 81 shrink as the map moves away, and the energy's fall
    // over the window dropped below the tolerance at iteration 132 (Ca 1.177, one update). The
    // end is judged on a fresh metric instead: updated there, and a whole window run on it
    // before the descent may stop (297 iterations, eight updates, Ca 1.157). (From session 19's
    // start; from session 18's: 119 iterations and Ca 1.166 before, 219 and 1.146 after.)
    const int old_end = 132;
    const GenusZeroMesh mesh(test::hedgehog());
    AuthalicOptions o;
    o.area_target = 0.0;
    o.gauss_newton_refresh = std::numeric_limits<int>::max();
    const AuthalicResult r = authalic_map(mesh, o);
    EXPECT_TRUE(r.converged) << r.stop_reason;
    EXPECT_GT(r.gauss_newton_updates, 1);
    EXPECT_GE(r.iterations, old_end + o.window);
    EXPECT_LT(r.final_metrics.area_distortion, 1.17);
    EXPECT_TRUE(r.certificate.bijective());
    // Where the budget cannot hold a window on the fresh metric (the update at old_end + 1, its
    // window to old_end + 1 + window), the descent ends where it did before the rule, converged,
    // rather than spend the budget and end unconverged.
    o.max_iterations = old_end + o.window;
    const AuthalicResult short_budget = authalic_map(mesh, o);
    EXPECT_TRUE(short_budget.converged) << short_budget.stop_reason;
    EXPECT_EQ(short_budget.iterations, old_end);
    EXPECT_EQ(short_budget.gauss_newton_updates, 1);
    EXPECT_GT(short_budget.final_metrics.area_distortion, 1.17);
}

TEST(AuthalicMapTest, StepsThatWouldFoldAreRefusedAndTheMapStaysCertified) {
    // A huge trust cap makes the first trial steps of every iteration fold triangles; the
    // guard halves them until the energy is finite, so the result is still one-to-one.
    const GenusZeroMesh mesh(banana(3));
    AuthalicOptions o;
    o.start_method = AuthalicStart::tutte;  // far from the optimum: long steps fold
    o.max_step = 100.0;
    o.max_iterations = 60;
    const AuthalicResult r = authalic_map(mesh, o);
    EXPECT_GT(r.folding_steps_refused, 0u);
    EXPECT_TRUE(r.certificate.bijective());
    EXPECT_EQ(r.final_metrics.flipped_triangles, 0u);
}

TEST(AuthalicMapTest, ZeroIterationsReturnsTheStart) {
    const GenusZeroMesh mesh(banana(2));
    AuthalicOptions o;
    o.max_iterations = 0;
    const AuthalicResult r = authalic_map(mesh, o);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_EQ(r.stop_reason, "max_iterations");
    EXPECT_EQ(r.points, progressive_sphere_map(mesh).points);
    o.start_method = AuthalicStart::tutte;
    EXPECT_EQ(authalic_map(mesh, o).points, tutte_sphere_map(mesh).points);
}

TEST(AuthalicMapTest, TheResultSaysWhyTheDescentStopped) {
    const GenusZeroMesh mesh(banana(2));
    const AuthalicResult done = authalic_map(mesh);
    EXPECT_TRUE(done.converged);
    EXPECT_TRUE(done.stop_reason == "tolerance" || done.stop_reason == "stall") << done.stop_reason;
    AuthalicOptions o;
    o.max_iterations = 3;
    const AuthalicResult cut = authalic_map(mesh, o);
    EXPECT_FALSE(cut.converged);
    EXPECT_EQ(cut.iterations, 3);
    EXPECT_EQ(cut.stop_reason, "max_iterations");
}

TEST(AuthalicDescentTest, ACertifiedStartTheEnergyRefusesIsReturnedWithItsReason) {
    // A tetrahedron on the sphere whose face (0, 1, 2) holds the northern hemisphere: three
    // corners 1e-12 above the equator, positive to the certificate, but its chord plane passes
    // through the centre, which the energy does not admit (authalic_face.h).
    const TriMesh object = tetrahedron();
    Vertices start(4, 3);
    for (int k = 0; k < 3; ++k) {
        const double angle = 2.0 * std::numbers::pi * k / 3.0;
        start.row(k) = Eigen::RowVector3d(std::cos(angle), std::sin(angle), 1e-12).normalized();
    }
    start.row(3) = Eigen::RowVector3d(0.0, 0.0, -1.0);
    // The tetrahedron's own orientation decides which way the top face must turn.
    if (!certify_spherical_map(object.F, start).bijective()) start.col(1).swap(start.col(2));
    ASSERT_TRUE(certify_spherical_map(object.F, start).bijective());
    const AuthalicResult r = authalic_descent(object, start);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.stop_reason, "start_not_admitted");
    EXPECT_EQ(r.points, start);
}

TEST(AuthalicMapTest, InwardMeshIsMappedWithItsOrientationFixed) {
    TriMesh m = banana(2);
    m.F.col(1).swap(m.F.col(2));
    const GenusZeroMesh mesh(m);
    ASSERT_TRUE(mesh.reoriented());
    const AuthalicResult r = authalic_map(mesh);
    EXPECT_TRUE(certify_spherical_map(mesh.mesh().F, r.points).bijective());
}

/// The map without the area target: the first descent alone.
AuthalicResult untargeted_map(const GenusZeroMesh& mesh) {
    AuthalicOptions off;
    off.area_target = 0.0;
    return authalic_map(mesh, off);
}

/// An area target halfway between the untargeted map's area distortion and none, with up to
/// four rounds.
AuthalicOptions halfway_target(const AuthalicResult& untargeted) {
    AuthalicOptions o;
    o.area_target = 1.0 + 0.5 * (worst_area_distortion(untargeted.final_metrics) - 1.0);
    o.area_target_rounds = 4;
    return o;
}

TEST(AuthalicMapTest, AnAreaTargetTheMapMissesLowersTheShapeWeightUntilMet) {
    const GenusZeroMesh mesh(banana(3));
    const AuthalicResult base = untargeted_map(mesh);
    EXPECT_EQ(base.area_target_rounds, 0);
    EXPECT_EQ(base.shape_weight, AuthalicOptions{}.shape_weight);
    ASSERT_TRUE(base.converged);
    ASSERT_GT(worst_area_distortion(base.final_metrics), 1.001);
    AuthalicOptions o = halfway_target(base);
    const AuthalicResult r = authalic_map(mesh, o);
    ASSERT_GE(r.area_target_rounds, 1);
    EXPECT_LE(r.area_target_rounds, 4);
    EXPECT_DOUBLE_EQ(r.shape_weight, o.shape_weight / std::pow(3.0, r.area_target_rounds));
    EXPECT_LE(worst_area_distortion(r.final_metrics), o.area_target);
    EXPECT_TRUE(r.certificate.bijective());
    EXPECT_EQ(r.final_metrics.flipped_triangles, 0u);
    // The rounds go on from the first descent's map, whose iterations come first in the
    // history; the history runs on, one entry an iteration, and falls throughout (a lighter
    // angle term, which is never negative, gives the same map no more energy).
    EXPECT_GT(r.iterations, base.iterations);
    ASSERT_EQ(r.history.size(), static_cast<std::size_t>(r.iterations) + 1);
    for (std::size_t i = 0; i < r.history.size(); ++i) {
        EXPECT_EQ(r.history[i].iteration, static_cast<int>(i));
        if (i > 0) {
            EXPECT_LE(r.history[i].energy, r.history[i - 1].energy) << i;
        }
        if (i <= static_cast<std::size_t>(base.iterations)) {
            EXPECT_EQ(r.history[i].energy, base.history[i].energy) << i;
        }
    }
}

TEST(AuthalicMapTest, AreaTargetRoundsStartOnTheGaussNewtonMetricOfTheDescentBefore) {
    const GenusZeroMesh mesh(banana(3));
    const AuthalicResult base = untargeted_map(mesh);
    AuthalicOptions o = halfway_target(base);
    o.gauss_newton_after = 0;     // the first descent on the Gauss-Newton metric throughout
    o.gauss_newton_refresh = 10;  // and the carried one refreshed in the rounds
    const AuthalicResult one = test::with_threads(1, [&] { return authalic_map(mesh, o); });
    const AuthalicResult carried = test::with_threads(2, [&] { return authalic_map(mesh, o); });
    ASSERT_GE(carried.area_target_rounds, 1);
    EXPECT_EQ(carried.area_target_rounds_carried, carried.area_target_rounds);
    EXPECT_LE(worst_area_distortion(carried.final_metrics), o.area_target);
    EXPECT_TRUE(carried.converged) << carried.stop_reason;
    EXPECT_TRUE(carried.certificate.bijective());
    // The carried metric's refreshes and solves keep the map the same for any thread count.
    EXPECT_EQ(one.points, carried.points);
    EXPECT_EQ(one.iterations, carried.iterations);
    // The rounds refreshed it (with their weight) beyond the first descent's updates.
    AuthalicOptions first = o;
    first.area_target = 0.0;
    const int first_updates = authalic_map(mesh, first).gauss_newton_updates;
    EXPECT_GT(carried.gauss_newton_updates, first_updates);
    // Never refreshed, the carried metric is the rounds' only one: a round that made its own
    // would factor it at its first iteration (gauss_newton_after 0).
    o.gauss_newton_refresh = std::numeric_limits<int>::max();
    first.gauss_newton_refresh = o.gauss_newton_refresh;
    const AuthalicResult stale = authalic_map(mesh, o);
    ASSERT_GE(stale.area_target_rounds, 1);
    EXPECT_EQ(stale.area_target_rounds_carried, stale.area_target_rounds);
    EXPECT_EQ(stale.gauss_newton_updates, authalic_map(mesh, first).gauss_newton_updates);
    EXPECT_EQ(stale.gauss_newton_updates, 1);
    EXPECT_LE(worst_area_distortion(stale.final_metrics), o.area_target);
    // Without a Gauss-Newton metric there is none to carry: the rounds run on the Sobolev
    // metric, and still meet the target.
    o.gauss_newton_max_vertices = 0;
    const AuthalicResult sobolev = authalic_map(mesh, o);
    ASSERT_GE(sobolev.area_target_rounds, 1);
    EXPECT_EQ(sobolev.area_target_rounds_carried, 0);
    EXPECT_EQ(sobolev.gauss_newton_updates, 0);
    EXPECT_LE(worst_area_distortion(sobolev.final_metrics), o.area_target);
    EXPECT_TRUE(sobolev.certificate.bijective());
}

TEST(AuthalicMapTest, AMetricARoundMadeIsCarriedIntoTheNextRound) {
    // From a converged map the first descent ends before its Gauss-Newton metric comes; the
    // first round, with a lighter weight, goes on long enough to make one from its own energy,
    // which the next rounds carry and refresh (the energy, whose faces and areas the metric
    // reads, is kept for as long).
    const GenusZeroMesh mesh(banana(3));
    const AuthalicResult base = untargeted_map(mesh);
    AuthalicOptions o;
    o.area_target = 1.0 + 0.2 * (worst_area_distortion(base.final_metrics) - 1.0);
    o.area_target_rounds = 4;
    o.gauss_newton_after = 12;
    o.gauss_newton_refresh = 5;
    const AuthalicResult r = authalic_descent(mesh.mesh(), base.points, o);
    ASSERT_GE(r.area_target_rounds, 2);
    EXPECT_EQ(r.area_target_rounds_carried, r.area_target_rounds - 1);  // all but the first
    EXPECT_GT(r.gauss_newton_updates, r.area_target_rounds);
    EXPECT_LE(worst_area_distortion(r.final_metrics), o.area_target);
    EXPECT_TRUE(r.converged) << r.stop_reason;
    EXPECT_TRUE(r.certificate.bijective());
}

TEST(AuthalicMapTest, AnAreaTargetTheMapMeetsChangesNothing) {
    const GenusZeroMesh mesh(banana(2));
    AuthalicOptions loose;
    loose.area_target = 2.0;
    const AuthalicResult a = untargeted_map(mesh);
    const AuthalicResult b = authalic_map(mesh, loose);
    EXPECT_EQ(b.area_target_rounds, 0);
    EXPECT_EQ(b.area_target_rounds_undone, 0);
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.iterations, b.iterations);
}

TEST(AuthalicMapTest, AreaTargetRoundsThatEndShortOfItAreUndone) {
    const GenusZeroMesh mesh(banana(3));
    const AuthalicResult base = untargeted_map(mesh);
    AuthalicOptions o;
    o.area_target = 1.0;  // met only by a perfect map
    o.area_target_rounds = 1;
    const AuthalicResult missed = authalic_map(mesh, o);
    EXPECT_EQ(missed.area_target_rounds, 0);
    EXPECT_EQ(missed.area_target_rounds_undone, 1);
    EXPECT_EQ(missed.shape_weight, o.shape_weight);
    EXPECT_EQ(missed.points, base.points);
    EXPECT_EQ(missed.iterations, base.iterations);
    EXPECT_EQ(missed.history.size(), base.history.size());
    EXPECT_EQ(missed.final_metrics.length_distortion, base.final_metrics.length_distortion);
    EXPECT_TRUE(missed.certificate.bijective());
}

TEST(AuthalicMapTest, AreaTargetRoundsStopAtTheIterationBudgetAndRunFromAGivenStart) {
    const GenusZeroMesh mesh(banana(3));
    const AuthalicResult base = untargeted_map(mesh);
    AuthalicOptions o = halfway_target(base);
    // No iterations left after the first descent: no round, and the first descent's map.
    o.max_iterations = base.iterations;
    const AuthalicResult spent = authalic_map(mesh, o);
    EXPECT_EQ(spent.area_target_rounds, 0);
    EXPECT_EQ(spent.area_target_rounds_undone, 0);
    EXPECT_EQ(spent.points, base.points);
    // A round cut short by the budget has not converged: it is undone, and the result is the
    // first descent's, converged.
    o.max_iterations = base.iterations + 3;
    const AuthalicResult cut = authalic_map(mesh, o);
    EXPECT_EQ(cut.area_target_rounds, 0);
    EXPECT_EQ(cut.area_target_rounds_undone, 1);
    EXPECT_EQ(cut.points, base.points);
    EXPECT_TRUE(cut.converged);
    EXPECT_EQ(cut.stop_reason, base.stop_reason);
    // authalic_descent takes the rounds too, from the start it is given.
    o.max_iterations = AuthalicOptions{}.max_iterations;
    const AuthalicResult given = authalic_descent(mesh.mesh(), base.points, o);
    EXPECT_GE(given.area_target_rounds, 1);
    EXPECT_LE(worst_area_distortion(given.final_metrics), o.area_target);
}

TEST(AuthalicMapTest, OutOfRangeOptionsAreRefused) {
    const GenusZeroMesh mesh(icosphere(1));
    AuthalicOptions o;
    o.shape_weight = -1.0;
    EXPECT_THROW((void)authalic_map(mesh, o), InvalidArgumentError);
    o = {};
    o.window = 0;
    EXPECT_THROW((void)authalic_map(mesh, o), InvalidArgumentError);
    for (const double target : {-1.0, 0.5, std::nan(""), std::numeric_limits<double>::infinity()}) {
        o = {};
        o.area_target = target;
        EXPECT_THROW((void)authalic_map(mesh, o), InvalidArgumentError) << target;
    }
    o = {};
    o.area_target_rounds = -1;
    EXPECT_THROW((void)authalic_map(mesh, o), InvalidArgumentError);
    o = {};
    o.gauss_newton_early_after = -1;
    EXPECT_THROW((void)authalic_map(mesh, o), InvalidArgumentError);
    o = {};
    o.gauss_newton_early_energy = std::nan("");
    EXPECT_THROW((void)authalic_map(mesh, o), InvalidArgumentError);
}

TEST(AuthalicRealDataTest, EverySharedMeshIsMappedOneToOne) {
    CALD_REQUIRE_SHARED_DATA();
    // Bijectivity holds at every iteration, so a short run checks it; the figures of full runs
    // are the benchmark's (bench/bench_map).
    int mapped = 0;
    for (const auto& path : test::shared_files("meshes")) {
        TriMesh m;
        try {
            m = read_mesh(path).mesh;
        } catch (const IoError&) {
            continue;
        }
        if (m.num_vertices() > 15000) continue;
        std::optional<GenusZeroMesh> mesh;
        try {
            mesh.emplace(std::move(m));
        } catch (const InvalidMeshError&) {
            continue;  // the corrupted caudate: refused by the check, as it should be
        }
        AuthalicOptions o;
        o.max_iterations = 30;
        o.progressive.level_iterations = 20;  // the start's levels are most of the cost
        const AuthalicResult r = authalic_map(*mesh, o);
        EXPECT_TRUE(r.certificate.bijective()) << path.filename();
        EXPECT_EQ(r.final_metrics.flipped_triangles, 0u) << path.filename();
        // Progress, not just no harm: at least one step was taken and lowered the energy (the
        // line search refuses any step that does not).
        EXPECT_GT(r.iterations, 0) << path.filename();
        EXPECT_LT(r.history.back().energy, r.history.front().energy) << path.filename();
        ++mapped;
    }
    EXPECT_GT(mapped, 40);
}

TEST(AuthalicRealDataTest, TheSubiculumMeetsTheAreaTargetWithCsBelowTheOriginalCalds) {
    CALD_REQUIRE_SHARED_DATA();
    // Its energy's optimum at the default shape weight has Ca 1.044 (above 1.03); the rounds of
    // a lighter angle term reach the target, with Cs still below the original CALD's 2.781
    // (bench/reference_cald.csv).
    const GenusZeroMesh mesh(
        read_mesh(*test::shared_data() / "meshes" / "med_subiculum_right_cobralab.off").mesh);
    const AuthalicResult base = untargeted_map(mesh);
    ASSERT_GT(base.final_metrics.area_distortion, 1.03);
    const AuthalicResult r = authalic_map(mesh);
    EXPECT_GE(r.area_target_rounds, 1);
    EXPECT_LE(r.final_metrics.area_distortion, 1.03);
    EXPECT_LE(r.final_metrics.area_distortion_object_weighted, 1.03);
    EXPECT_LT(r.final_metrics.length_distortion, 2.781);
    EXPECT_TRUE(r.converged) << r.stop_reason;
    EXPECT_TRUE(r.certificate.bijective());
}

TEST(AuthalicRealDataTest, SharedHippocampusBeatsTheOriginalCaldAndSem) {
    CALD_REQUIRE_SHARED_DATA();
    const GenusZeroMesh mesh(
        read_mesh(*test::shared_data() / "meshes" / "med_hippocampus_spharmpdm_1002v.off").mesh);
    const AuthalicResult r = authalic_map(mesh);
    EXPECT_TRUE(r.certificate.bijective());
    // Issue 6's table: CALD Ca 1.083, Cs 1.613; SEM Ca 1.025.
    EXPECT_LT(r.final_metrics.area_distortion, 1.025);
    EXPECT_LT(r.final_metrics.length_distortion, 1.613);
}

}  // namespace
}  // namespace cald
