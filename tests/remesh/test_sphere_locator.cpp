#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/remesh/sphere_locator.h"

namespace cald {
namespace {

Vertices random_directions(Eigen::Index n, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal;
    Vertices p(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
        p.row(i) = Eigen::RowVector3d(normal(rng), normal(rng), normal(rng)).normalized();
    }
    return p;
}

// Brute force: the smallest gnomonic coordinate of q in every face; the containing faces are
// those where it is >= 0.
double brute_min_coordinate(const TriMesh& s, Eigen::Index f, const Eigen::Vector3d& q) {
    const Eigen::Vector3d a = s.V.row(s.F(f, 0)), b = s.V.row(s.F(f, 1)), c = s.V.row(s.F(f, 2));
    const Eigen::Vector3d x(q.dot(b.cross(c)), a.dot(q.cross(c)), a.dot(b.cross(q)));
    return x.sum() > 0 ? x.minCoeff() / x.sum() : -1.0;
}

TEST(SphereLocatorTest, AgreesWithBruteForceOnRandomPoints) {
    const TriMesh s = icosphere(3);
    const SphereLocator locator(s.V, s.F);
    const Vertices q = random_directions(3000, 1);
    for (Eigen::Index i = 0; i < q.rows(); ++i) {
        const Eigen::Vector3d p = q.row(i).transpose();
        const SphereHit hit = locator.locate(p);
        ASSERT_GE(hit.face, 0);
        // The hit contains the point, and no face contains it by more.
        double best = -1.0;
        for (Eigen::Index f = 0; f < s.num_faces(); ++f) {
            best = std::max(best, brute_min_coordinate(s, f, p));
        }
        EXPECT_NEAR(brute_min_coordinate(s, hit.face, p), best, 1e-12) << i;
        EXPECT_GE(hit.barycentric.minCoeff(), 0.0);
        EXPECT_NEAR(hit.barycentric.sum(), 1.0, 1e-12);
        // The gnomonic rule: the barycentric point of the chord triangle projects onto q.
        const Eigen::Vector3d a = s.V.row(s.F(hit.face, 0)), b = s.V.row(s.F(hit.face, 1)),
                              c = s.V.row(s.F(hit.face, 2));
        const Eigen::Vector3d back =
            (hit.barycentric(0) * a + hit.barycentric(1) * b + hit.barycentric(2) * c).normalized();
        EXPECT_LT((back - p).norm(), 1e-12) << i;
    }
}

TEST(SphereLocatorTest, PointsOnVerticesAndEdgesAreFoundExactly) {
    const TriMesh s = icosphere(2);
    const SphereLocator locator(s.V, s.F);
    for (Eigen::Index v = 0; v < s.num_vertices(); ++v) {
        const SphereHit hit = locator.locate(s.V.row(v).transpose());
        // The face has v as a corner with weight 1.
        int corner = -1;
        for (int k = 0; k < 3; ++k) {
            if (s.F(hit.face, k) == v) corner = k;
        }
        ASSERT_GE(corner, 0) << "vertex " << v << " located in face " << hit.face;
        EXPECT_NEAR(hit.barycentric(corner), 1.0, 1e-12);
    }
    for (Eigen::Index f = 0; f < s.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k) {
            const Eigen::Vector3d a = s.V.row(s.F(f, k)), b = s.V.row(s.F(f, (k + 1) % 3));
            const Eigen::Vector3d m = (0.3 * a + 0.7 * b).normalized();
            const SphereHit hit = locator.locate(m);
            // One of the two faces of the edge, with the third coordinate ~0.
            EXPECT_LT(hit.barycentric.minCoeff(), 1e-12);
            EXPECT_GE(brute_min_coordinate(s, hit.face, m), -1e-12);
        }
    }
}

TEST(SphereLocatorTest, WorksOnMapsWithFewHugeTriangles) {
    const TriMesh t = tetrahedron();
    TriMesh s = t;
    for (Eigen::Index v = 0; v < s.num_vertices(); ++v) s.V.row(v).normalize();
    const SphereLocator locator(s.V, s.F);
    const Vertices q = random_directions(500, 2);
    for (Eigen::Index i = 0; i < q.rows(); ++i) {
        const SphereHit hit = locator.locate(q.row(i).transpose());
        EXPECT_GE(brute_min_coordinate(s, hit.face, q.row(i).transpose()), -1e-12) << i;
    }
}

TEST(SphereLocatorTest, AMapOfAnInwardFacingMeshIsLocatedOnTheRightSide) {
    TriMesh s = icosphere(3);
    s.F.col(1).swap(s.F.col(2));  // every face clockwise seen from outside
    const SphereLocator locator(s.V, s.F);
    const Vertices q = random_directions(500, 4);
    for (Eigen::Index i = 0; i < q.rows(); ++i) {
        const Eigen::Vector3d p = q.row(i).transpose();
        const SphereHit hit = locator.locate(p);
        const Eigen::Vector3d back = (hit.barycentric(0) * s.V.row(s.F(hit.face, 0)) +
                                      hit.barycentric(1) * s.V.row(s.F(hit.face, 1)) +
                                      hit.barycentric(2) * s.V.row(s.F(hit.face, 2)))
                                         .transpose()
                                         .normalized();
        EXPECT_LT((back - p).norm(), 1e-12) << i;
    }
}

TEST(SphereLocatorTest, AFoldedTriangleOnTheFarSideNeverAnswers) {
    TriMesh s = icosphere(2);
    // Fold one triangle: swap two of its corners' positions would break neighbours, so fold it
    // by reversing its vertex order alone (it is now clockwise).
    s.F.row(0) = Eigen::RowVector3i(s.F(0, 0), s.F(0, 2), s.F(0, 1));
    const SphereLocator locator(s.V, s.F);
    const Eigen::Vector3d far =
        -(s.V.row(s.F(0, 0)) + s.V.row(s.F(0, 1)) + s.V.row(s.F(0, 2))).transpose().normalized();
    const SphereHit hit = locator.locate(far);
    EXPECT_NE(hit.face, 0);
    EXPECT_GE(brute_min_coordinate(s, hit.face, far), -1e-12);
}

TEST(SphereLocatorTest, RefusesBadMapsAndQueries) {
    const TriMesh s = icosphere(1);
    Vertices off = s.V;
    off.row(7) *= 2.0;
    try {
        const SphereLocator bad(off, s.F);
        FAIL();
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("sphere vertex 7"), std::string::npos) << e.what();
    }
    Faces f = s.F;
    f(3, 1) = 1000;
    EXPECT_THROW(SphereLocator(s.V, f), InvalidArgumentError);
    const SphereLocator locator(s.V, s.F);
    EXPECT_THROW((void)locator.locate(Eigen::Vector3d::Zero()), InvalidArgumentError);
    EXPECT_THROW((void)locator.locate(Eigen::Vector3d(NAN, 0, 1)), InvalidArgumentError);
    Vertices rows = random_directions(5, 1);
    rows.row(3).setZero();
    try {
        (void)locator.locate_all(rows);
        FAIL();
    } catch (const InvalidArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("direction 3"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace cald
