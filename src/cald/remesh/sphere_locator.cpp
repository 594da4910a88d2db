#include "cald/remesh/sphere_locator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>

#include "cald/core/errors.h"
#include "cald/core/sphere.h"

namespace cald {
namespace {

constexpr int leaf_size = 4;

// Bounding box of the spherical cap {x : |x| = 1, x . c >= cos r}: along each axis the cap
// reaches cos(angle(c, e) - r) when the axis is outside it and 1 when inside.
void cap_box(const Eigen::Vector3d& c, double r, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
    for (int k = 0; k < 3; ++k) {
        const double a = std::acos(std::clamp(c(k), -1.0, 1.0));  // angle to +e_k
        hi(k) = a <= r ? 1.0 : std::cos(a - r);
        lo(k) = a + r >= std::numbers::pi ? -1.0 : std::cos(a + r);
    }
}

}  // namespace

SphereLocator::SphereLocator(const Vertices& sphere, const Faces& faces)
    : sphere_(sphere), faces_(faces) {
    if (faces.rows() == 0) throw InvalidArgumentError("SphereLocator: the map has no faces");
    for (Eigen::Index v = 0; v < sphere.rows(); ++v) {
        const double n = sphere.row(v).norm();
        if (!(std::abs(n - 1.0) <= 1e-6)) {
            throw InvalidArgumentError("SphereLocator: sphere vertex " + std::to_string(v) +
                                       " has length " + std::to_string(n) +
                                       ", not 1: this is not a map onto the unit sphere");
        }
    }
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
        for (int c = 0; c < 3; ++c) {
            if (faces(f, c) < 0 || faces(f, c) >= sphere.rows()) {
                throw InvalidArgumentError("SphereLocator: face " + std::to_string(f) +
                                           " refers to vertex " + std::to_string(faces(f, c)) +
                                           " of " + std::to_string(sphere.rows()));
            }
        }
    }
    // A map of an inward-facing mesh has every face clockwise seen from outside: the containment
    // test below flips its signs, so that the far side of the sphere never answers.
    double total = 0.0;
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
        total += spherical_triangle_area(sphere.row(faces(f, 0)).transpose(),
                                         sphere.row(faces(f, 1)).transpose(),
                                         sphere.row(faces(f, 2)).transpose());
    }
    orientation_ = total < 0.0 ? -1.0 : 1.0;
    const auto nf = static_cast<std::size_t>(faces.rows());
    lo_.resize(nf);
    hi_.resize(nf);
    std::vector<Eigen::Vector3d> centre(nf);
    for (std::size_t f = 0; f < nf; ++f) {
        const auto fi = static_cast<Eigen::Index>(f);
        const Eigen::Vector3d a = sphere.row(faces(fi, 0)).transpose();
        const Eigen::Vector3d b = sphere.row(faces(fi, 1)).transpose();
        const Eigen::Vector3d c = sphere.row(faces(fi, 2)).transpose();
        Eigen::Vector3d m = a + b + c;
        // A triangle whose vertex sum vanishes spans a great circle, and a cap wider than a
        // hemisphere is not convex: only the whole sphere bounds those for sure.
        double r = std::numbers::pi;
        if (m.norm() > 1e-12) {
            m.normalize();
            r = 0.0;
            // The chord form keeps its precision for tiny triangles, where acos(m . p) rounds
            // to zero.
            for (const Eigen::Vector3d* p : {&a, &b, &c}) {
                r = std::max(r, 2.0 * std::asin(std::min(1.0, 0.5 * (*p - m).norm())));
            }
            r = r * (1.0 + 1e-9) + 1e-15;  // rounding must not shrink the cap
            if (r > 0.5 * std::numbers::pi) r = std::numbers::pi;
        } else {
            m = a;
        }
        cap_box(m, r, lo_[f], hi_[f]);
        centre[f] = 0.5 * (lo_[f] + hi_[f]);
    }
    order_.resize(nf);
    std::iota(order_.begin(), order_.end(), 0);
    // Sort once per level by the longest axis of the node's box (median split).
    nodes_.reserve(2 * nf / leaf_size + 2);
    struct Builder {
        SphereLocator& self;
        const std::vector<Eigen::Vector3d>& centre;
        int operator()(int first, int count) {
            const int index = static_cast<int>(self.nodes_.size());
            self.nodes_.push_back({});
            Eigen::Vector3d lo = Eigen::Vector3d::Constant(2.0),
                            hi = Eigen::Vector3d::Constant(-2.0);
            for (int i = first; i < first + count; ++i) {
                const auto f = static_cast<std::size_t>(self.order_[static_cast<std::size_t>(i)]);
                lo = lo.cwiseMin(self.lo_[f]);
                hi = hi.cwiseMax(self.hi_[f]);
            }
            self.nodes_[static_cast<std::size_t>(index)].lo = lo;
            self.nodes_[static_cast<std::size_t>(index)].hi = hi;
            if (count <= leaf_size) {
                self.nodes_[static_cast<std::size_t>(index)].first = first;
                self.nodes_[static_cast<std::size_t>(index)].count = count;
                return index;
            }
            int axis = 0;
            (hi - lo).maxCoeff(&axis);
            const int half = count / 2;
            auto begin = self.order_.begin() + first;
            std::nth_element(begin, begin + half, begin + count, [&](int x, int y) {
                const double cx = centre[static_cast<std::size_t>(x)](axis);
                const double cy = centre[static_cast<std::size_t>(y)](axis);
                return cx < cy || (cx == cy && x < y);
            });
            // Children are stored as left, then right subtree; the node keeps the index of the
            // right one in `first` (the left child is always index + 1).
            (*this)(first, half);
            const int right = (*this)(first + half, count - half);
            self.nodes_[static_cast<std::size_t>(index)].first = right;
            self.nodes_[static_cast<std::size_t>(index)].count = 0;
            return index;
        }
    };
    Builder{*this, centre}(0, static_cast<int>(nf));
}

double SphereLocator::coordinates(Eigen::Index f, const Eigen::Vector3d& q,
                                  Eigen::Vector3d& barycentric) const {
    const Eigen::Vector3d a = sphere_.row(faces_(f, 0)).transpose();
    const Eigen::Vector3d b = sphere_.row(faces_(f, 1)).transpose();
    const Eigen::Vector3d c = sphere_.row(faces_(f, 2)).transpose();
    // Cramer's rule for [a b c] x = q: each coordinate is a triple product, so the test is the
    // same orientation predicate on both sides of a shared edge and no point falls between.
    // Only a triangle oriented like the map counts (a folded one is a last resort, through the
    // fallback), and only on q's side of the sphere: its coordinates must sum to a positive.
    const Eigen::Vector3d x =
        orientation_ * Eigen::Vector3d(q.dot(b.cross(c)), a.dot(q.cross(c)), a.dot(b.cross(q)));
    const double det = orientation_ * a.dot(b.cross(c));
    const double sum = x.sum();
    if (!(det > 0.0) || !(sum > 0.0)) {
        barycentric = Eigen::Vector3d::Constant(1.0 / 3.0);
        return -1e300;  // finite, so that some face is always chosen
    }
    barycentric = x / sum;
    return barycentric.minCoeff();
}

SphereHit SphereLocator::locate(const Eigen::Vector3d& direction) const {
    const double n = direction.norm();
    if (!(n > 0.0) || !std::isfinite(n)) {
        throw InvalidArgumentError("SphereLocator::locate: the direction is zero or not finite");
    }
    const Eigen::Vector3d q = direction / n;
    SphereHit best;
    double best_score = -INFINITY;
    Eigen::Vector3d bary;
    // Depth-first over boxes that contain q; the first triangle with every coordinate >= 0 wins
    // unless a later one is inside by more (deterministic: the traversal order is fixed).
    int stack[256];  // the tree is balanced (median splits): depth ~ log2(faces / 4)
    int top = 0;
    stack[top++] = 0;
    const double slack = 1e-12;
    while (top > 0) {
        const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
        if ((q.array() < node.lo.array() - slack).any() ||
            (q.array() > node.hi.array() + slack).any()) {
            continue;
        }
        if (node.count > 0) {
            for (int i = node.first; i < node.first + node.count; ++i) {
                const int f = order_[static_cast<std::size_t>(i)];
                const double score = coordinates(f, q, bary);
                if (score > best_score || (score == best_score && f < best.face)) {
                    best_score = score;
                    best.face = f;
                    best.barycentric = bary;
                }
            }
            continue;
        }
        const int self = static_cast<int>(&node - nodes_.data());
        assert(top + 2 <= 256);
        stack[top++] = node.first;  // right
        stack[top++] = self + 1;    // left, visited first
    }
    if (best_score < -1e-9) {
        // Rounding or a fold left q outside every nearby triangle: take the one it is least
        // outside of, over the whole map.
        for (Eigen::Index f = 0; f < faces_.rows(); ++f) {
            const double score = coordinates(f, q, bary);
            if (score > best_score) {
                best_score = score;
                best.face = f;
                best.barycentric = bary;
            }
        }
    }
    // Clamp rounding noise so the coordinates are a convex combination.
    best.barycentric = best.barycentric.cwiseMax(0.0);
    best.barycentric /= best.barycentric.sum();
    return best;
}

std::vector<SphereHit> SphereLocator::locate_all(const Vertices& directions) const {
    std::vector<SphereHit> hits(static_cast<std::size_t>(directions.rows()));
    for (Eigen::Index i = 0; i < directions.rows(); ++i) {
        const Eigen::Vector3d d = directions.row(i).transpose();
        if (!(d.norm() > 0.0) || !d.allFinite()) {
            throw InvalidArgumentError("SphereLocator::locate_all: direction " + std::to_string(i) +
                                       " is zero or not finite");
        }
        hits[static_cast<std::size_t>(i)] = locate(d);
    }
    return hits;
}

Eigen::Vector3d inverse_map(const TriMesh& object, const SphereHit& hit) {
    const auto f = hit.face;
    return hit.barycentric(0) * object.V.row(object.F(f, 0)).transpose() +
           hit.barycentric(1) * object.V.row(object.F(f, 1)).transpose() +
           hit.barycentric(2) * object.V.row(object.F(f, 2)).transpose();
}

Eigen::MatrixXd interpolate(const Eigen::MatrixXd& values, const Faces& faces,
                            const std::vector<SphereHit>& hits) {
    Eigen::MatrixXd out(static_cast<Eigen::Index>(hits.size()), values.cols());
    for (std::size_t i = 0; i < hits.size(); ++i) {
        const SphereHit& h = hits[i];
        if (h.face < 0 || h.face >= faces.rows()) {
            throw InvalidArgumentError("interpolate: hit " + std::to_string(i) + " has face " +
                                       std::to_string(h.face) + " of " +
                                       std::to_string(faces.rows()));
        }
        out.row(static_cast<Eigen::Index>(i)) = h.barycentric(0) * values.row(faces(h.face, 0)) +
                                                h.barycentric(1) * values.row(faces(h.face, 1)) +
                                                h.barycentric(2) * values.row(faces(h.face, 2));
    }
    return out;
}

}  // namespace cald
