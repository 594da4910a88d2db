// Based on: Hoppe 1996 (progressive meshes); Garland & Heckbert 1997 (quadric error metrics);
// Dey, Edelsbrunner, Guha & Nekhayev 1999 (the link condition). See collapse_hierarchy.h.

#include "cald/core/collapse_hierarchy.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <string>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"

namespace cald {
namespace {

/// The quadric sum_planes w (n . x + d)^2 = x'Ax + 2 b'x + c, A symmetric.
struct Quadric {
    double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0;
    double b0 = 0, b1 = 0, b2 = 0, c = 0;

    void add_plane(const Eigen::Vector3d& n, double d, double w) {
        a00 += w * n.x() * n.x();
        a01 += w * n.x() * n.y();
        a02 += w * n.x() * n.z();
        a11 += w * n.y() * n.y();
        a12 += w * n.y() * n.z();
        a22 += w * n.z() * n.z();
        b0 += w * d * n.x();
        b1 += w * d * n.y();
        b2 += w * d * n.z();
        c += w * d * d;
    }
    Quadric& operator+=(const Quadric& q) {
        a00 += q.a00, a01 += q.a01, a02 += q.a02, a11 += q.a11, a12 += q.a12, a22 += q.a22;
        b0 += q.b0, b1 += q.b1, b2 += q.b2, c += q.c;
        return *this;
    }
    [[nodiscard]] double operator()(const Eigen::Vector3d& x) const {
        const double ax = a00 * x.x() + a01 * x.y() + a02 * x.z();
        const double ay = a01 * x.x() + a11 * x.y() + a12 * x.z();
        const double az = a02 * x.x() + a12 * x.y() + a22 * x.z();
        return x.x() * ax + x.y() * ay + x.z() * az + 2.0 * (b0 * x.x() + b1 * x.y() + b2 * x.z()) +
               c;
    }
};

struct Candidate {
    double cost;
    int from, to;  // collapse from -> to
    unsigned from_version, to_version;
    bool operator>(const Candidate& o) const {
        if (cost != o.cost) return cost > o.cost;
        if (from != o.from) return from > o.from;  // a total order: the same run every time
        return to > o.to;
    }
};

/// A 4-ary min-heap of candidates. Against std::priority_queue (binary): half the levels for
/// a sift to cross, and the four children of a node are adjacent in memory. Candidates with
/// the same key (cost, from, to) can differ only in their versions, and then at most one of
/// them is current; so any heap pops the current candidates in the same sequence.
class CandidateQueue {
  public:
    [[nodiscard]] bool empty() const { return heap_.empty(); }
    [[nodiscard]] std::size_t size() const { return heap_.size(); }
    void clear() { heap_.clear(); }
    void push(const Candidate& c) {
        heap_.push_back(c);
        std::size_t i = heap_.size() - 1;
        while (i > 0) {
            const std::size_t parent = (i - 1) / 4;
            if (!(heap_[parent] > c)) break;
            heap_[i] = heap_[parent];
            i = parent;
        }
        heap_[i] = c;
    }
    Candidate pop() {
        const Candidate top = heap_.front();
        const Candidate last = heap_.back();
        heap_.pop_back();
        if (!heap_.empty()) sift_down(0, last);
        return top;
    }
    /// Drops the candidates `keep` refuses and rebuilds the heap: stale candidates (an end
    /// collapsed or changed since) are never popped as valid, so dropping them early changes
    /// nothing but the heap's size.
    template <class Keep>
    void compact(Keep keep) {
        std::erase_if(heap_, [&](const Candidate& c) { return !keep(c); });
        for (std::size_t i = heap_.size() / 4 + 1; i-- > 0;) {
            if (i < heap_.size()) sift_down(i, heap_[i]);
        }
    }

  private:
    void sift_down(std::size_t i, const Candidate c) {
        const std::size_t n = heap_.size();
        for (;;) {
            const std::size_t first = 4 * i + 1;
            if (first >= n) break;
            std::size_t best = first;
            const std::size_t end = std::min(first + 4, n);
            for (std::size_t k = first + 1; k < end; ++k) {
                if (heap_[best] > heap_[k]) best = k;
            }
            if (!(c > heap_[best])) break;
            heap_[i] = heap_[best];
            i = best;
        }
        heap_[i] = c;
    }
    std::vector<Candidate> heap_;
};

class Collapser {
  public:
    explicit Collapser(const TriMesh& mesh)
        : V_(mesh.V),
          F_(mesh.F),
          vertex_faces_(static_cast<std::size_t>(mesh.num_vertices())),
          quadric_(static_cast<std::size_t>(mesh.num_vertices())),
          version_(static_cast<std::size_t>(mesh.num_vertices()), 0),
          mark_(static_cast<std::size_t>(mesh.num_vertices()), 0),
          lock_(static_cast<std::size_t>(mesh.num_vertices()), 0),
          face_alive_(static_cast<std::size_t>(mesh.num_faces()), 1),
          vertex_alive_(static_cast<std::size_t>(mesh.num_vertices()), 1),
          alive_(mesh.num_vertices()) {
        const Eigen::VectorXd area = face_areas(mesh);
        mean_area_ = area.mean();
        for (Eigen::Index f = 0; f < F_.rows(); ++f) {
            const Eigen::Vector3d p = V_.row(F_(f, 0)).transpose();
            Eigen::Vector3d n =
                (V_.row(F_(f, 1)).transpose() - p).cross(V_.row(F_(f, 2)).transpose() - p);
            const double norm = n.norm();
            if (norm > 0.0) n /= norm;
            const double d = -n.dot(p);
            for (int k = 0; k < 3; ++k) {
                const auto v = static_cast<std::size_t>(F_(f, k));
                vertex_faces_[v].push_back(static_cast<int>(f));
                quadric_[v].add_plane(n, d, area(f));
            }
        }
    }

    void run(Eigen::Index target, CollapseHierarchy& out) {
        // Pass 0 keeps the geometric test; later passes drop it, and run again as long as they
        // collapse something: an edge refused by the link condition becomes collapsible when a
        // collapse elsewhere opens its separating triangle, but is queued again only when one
        // of its own ends changes.
        bool progress = true;
        for (int pass = 0; alive_ > target && (pass < 2 || progress); ++pass) {
            geometric_ = pass == 0;
            queue_.clear();
            for (Eigen::Index v = 0; v < V_.rows(); ++v) {
                if (!vertex_alive_[static_cast<std::size_t>(v)]) continue;
                for (const int w : neighbours(static_cast<int>(v), ++stamp_, scratch_a_)) {
                    push(static_cast<int>(v), w);
                }
            }
            progress = false;
            deferred_.clear();
            ++epoch_;
            epoch_collapses_ = 0;
            while (alive_ > target && (!queue_.empty() || !deferred_.empty())) {
                // An epoch ends after kEpoch collapses, or when only deferred candidates are
                // left: its locks go, and the candidates it deferred come back.
                if (epoch_collapses_ == kEpoch || queue_.empty()) {
                    for (const Candidate& d : deferred_) queue_.push(d);
                    deferred_.clear();
                    ++epoch_;
                    epoch_collapses_ = 0;
                }
                // Most of the queue goes stale (each collapse re-queues the edges round the
                // kept vertex). At most one candidate per half-edge is current, 2E < 6 alive, so
                // compacting at 16 alive frees at least 10 alive each time. Measured on the
                // shipped hippocampus subdivided to 256k vertices: the hierarchy 5.05 s -> 1.23
                // s with the 4-ary heap and this, the same collapses.
                if (queue_.size() > 16 * static_cast<std::size_t>(alive_)) {
                    queue_.compact([this](const Candidate& c) { return current(c); });
                }
                if (queue_.empty()) continue;  // the deferred come back above, or the pass ends
                const Candidate c = queue_.pop();
                if (!current(c)) continue;
                if (lock_[static_cast<std::size_t>(c.from)] == epoch_) {
                    deferred_.push_back(c);
                    continue;
                }
                if (!collapsible(c.from, c.to)) continue;
                collapse(c.from, c.to, out);
                ++epoch_collapses_;
                progress = true;
                if (!geometric_) ++out.forced_collapses;
            }
        }
        out.faces = std::move(F_);
        out.face_alive = std::move(face_alive_);
        out.vertex_alive = std::move(vertex_alive_);
    }

  private:
    [[nodiscard]] Eigen::Vector3d position(int v) const { return V_.row(v).transpose(); }

    [[nodiscard]] bool current(const Candidate& c) const {
        const auto f = static_cast<std::size_t>(c.from), t = static_cast<std::size_t>(c.to);
        return vertex_alive_[f] && vertex_alive_[t] && version_[f] == c.from_version &&
               version_[t] == c.to_version;
    }

    [[nodiscard]] double cost(int from, int to) const {
        Quadric q = quadric_[static_cast<std::size_t>(from)];
        q += quadric_[static_cast<std::size_t>(to)];
        const Eigen::Vector3d x = position(to);
        // The length term orders collapses where the quadric is flat (zero on a plane), short
        // edges first, so that flat regions coarsen evenly instead of in index order.
        return std::max(q(x), 0.0) + 0.05 * mean_area_ * (x - position(from)).squaredNorm();
    }

    void push(int from, int to) {
        queue_.push({geometric_ ? cost(from, to) : (position(to) - position(from)).squaredNorm(),
                     from, to, version_[static_cast<std::size_t>(from)],
                     version_[static_cast<std::size_t>(to)]});
    }

    /// Marks the neighbours of v with `stamp` and returns them.
    std::vector<int>& neighbours(int v, unsigned stamp, std::vector<int>& out) {
        out.clear();
        for (const int f : vertex_faces_[static_cast<std::size_t>(v)]) {
            for (int k = 0; k < 3; ++k) {
                const int w = F_(f, k);
                if (w != v && mark_[static_cast<std::size_t>(w)] != stamp) {
                    mark_[static_cast<std::size_t>(w)] = stamp;
                    out.push_back(w);
                }
            }
        }
        return out;
    }

    void push_from(int v) {
        for (const int w : neighbours(v, ++stamp_, scratch_a_)) {
            push(v, w);
            push(w, v);
        }
    }

    [[nodiscard]] bool collapsible(int from, int to) {
        // Edge from-to must exist, and the link condition hold: the common neighbours of the two
        // ends are exactly the two vertices opposite the edge.
        const unsigned s_from = ++stamp_;
        neighbours(from, s_from, scratch_a_);
        if (mark_[static_cast<std::size_t>(to)] != s_from) return false;
        int common = 0;
        for (const int f : vertex_faces_[static_cast<std::size_t>(to)]) {
            for (int k = 0; k < 3; ++k) {
                const int w = F_(f, k);
                if (w != to && w != from && mark_[static_cast<std::size_t>(w)] == s_from) {
                    mark_[static_cast<std::size_t>(w)] = 0;  // count each once
                    ++common;
                }
            }
        }
        if (common != 2) return false;
        if (!geometric_) return !degenerates(from, to);
        // No face of `from` may turn over or collapse when `to` takes its place.
        for (const int f : vertex_faces_[static_cast<std::size_t>(from)]) {
            if (F_(f, 0) == to || F_(f, 1) == to || F_(f, 2) == to) continue;
            Eigen::Vector3d p[3], q[3];
            for (int k = 0; k < 3; ++k) {
                p[k] = position(F_(f, k));
                q[k] = F_(f, k) == from ? position(to) : p[k];
            }
            const Eigen::Vector3d n0 = (p[1] - p[0]).cross(p[2] - p[0]);
            const Eigen::Vector3d n1 = (q[1] - q[0]).cross(q[2] - q[0]);
            if (!(n0.dot(n1) > 0.0)) return false;
            const double scale = (q[1] - q[0]).squaredNorm() + (q[2] - q[1]).squaredNorm() +
                                 (q[0] - q[2]).squaredNorm();
            if (!(n1.norm() > 1e-6 * scale)) return false;
        }
        return true;
    }

    /// Whether a face of `from` gets zero area (in 3D) when `to` takes its place.
    [[nodiscard]] bool degenerates(int from, int to) const {
        for (const int f : vertex_faces_[static_cast<std::size_t>(from)]) {
            if (F_(f, 0) == to || F_(f, 1) == to || F_(f, 2) == to) continue;
            Eigen::Vector3d q[3];
            for (int k = 0; k < 3; ++k) q[k] = F_(f, k) == from ? position(to) : position(F_(f, k));
            if (!((q[1] - q[0]).cross(q[2] - q[0]).norm() > 0.0)) return true;
        }
        return false;
    }

    void collapse(int from, int to, CollapseHierarchy& out) {
        // No later collapse of this epoch removes a neighbour of `from`: undone in reverse, the
        // epoch's splits then place their vertices independently (progressive_map.cpp).
        for (const int w : neighbours(from, ++stamp_, scratch_a_)) {
            lock_[static_cast<std::size_t>(w)] = epoch_;
        }
        HalfEdgeCollapse c;
        c.removed = from;
        c.kept = to;
        c.first_corner = static_cast<int>(out.changed_corners.size());
        int removed = 0;
        auto& to_faces = vertex_faces_[static_cast<std::size_t>(to)];
        for (const int f : vertex_faces_[static_cast<std::size_t>(from)]) {
            int slot = -1;
            bool has_to = false;
            for (int k = 0; k < 3; ++k) {
                if (F_(f, k) == from) slot = k;
                if (F_(f, k) == to) has_to = true;
            }
            if (has_to) {
                assert(removed < 2);
                c.removed_faces[static_cast<std::size_t>(removed++)] = f;
                face_alive_[static_cast<std::size_t>(f)] = 0;
                for (int k = 0; k < 3; ++k) {
                    if (F_(f, k) == from) continue;
                    auto& list = vertex_faces_[static_cast<std::size_t>(F_(f, k))];
                    list.erase(std::find(list.begin(), list.end(), f));
                }
            } else {
                F_(f, slot) = to;
                out.changed_corners.push_back(3 * f + slot);
                to_faces.push_back(f);
            }
        }
        c.corner_count = static_cast<int>(out.changed_corners.size()) - c.first_corner;
        vertex_faces_[static_cast<std::size_t>(from)].clear();
        vertex_alive_[static_cast<std::size_t>(from)] = 0;
        --alive_;
        quadric_[static_cast<std::size_t>(to)] += quadric_[static_cast<std::size_t>(from)];
        ++version_[static_cast<std::size_t>(to)];
        out.collapses.push_back(c);
        push_from(to);
    }

    const Vertices& V_;
    Faces F_;
    std::vector<std::vector<int>> vertex_faces_;
    std::vector<Quadric> quadric_;
    std::vector<unsigned> version_, mark_;
    /// Epochs of kEpoch collapses: a vertex next to one removed in this epoch is locked (lock_ ==
    /// epoch_), and candidates that would remove it wait in deferred_ for the next epoch.
    static constexpr int kEpoch = 64;
    std::vector<unsigned> lock_;
    std::vector<Candidate> deferred_;
    unsigned epoch_ = 0;
    int epoch_collapses_ = 0;
    std::vector<char> face_alive_, vertex_alive_;
    std::vector<int> scratch_a_;
    CandidateQueue queue_;
    Eigen::Index alive_;
    double mean_area_ = 0.0;
    unsigned stamp_ = 0;
    bool geometric_ = true;
};

}  // namespace

CollapseHierarchy build_collapse_hierarchy(const GenusZeroMesh& mesh,
                                           const CollapseOptions& options) {
    if (options.target_vertices < 4) {
        throw InvalidArgumentError(
            "build_collapse_hierarchy: target_vertices must be at least 4, not " +
            std::to_string(options.target_vertices));
    }
    CollapseHierarchy out;
    Collapser collapser(mesh.mesh());
    collapser.run(options.target_vertices, out);
    return out;
}

VertexSplitter::VertexSplitter(const CollapseHierarchy& hierarchy)
    : hierarchy_(&hierarchy),
      next_(hierarchy.collapses.size()),
      faces_(hierarchy.faces),
      face_alive_(hierarchy.face_alive),
      vertex_alive_(hierarchy.vertex_alive),
      alive_vertices_(std::count(vertex_alive_.begin(), vertex_alive_.end(), char{1})) {}

const HalfEdgeCollapse& VertexSplitter::split() {
    assert(next_ > 0);
    const HalfEdgeCollapse& c = hierarchy_->collapses[--next_];
    for (const int f : c.removed_faces) face_alive_[static_cast<std::size_t>(f)] = 1;
    for (int i = 0; i < c.corner_count; ++i) {
        const int corner =
            hierarchy_->changed_corners[static_cast<std::size_t>(c.first_corner + i)];
        faces_(corner / 3, corner % 3) = c.removed;
    }
    vertex_alive_[static_cast<std::size_t>(c.removed)] = 1;
    ++alive_vertices_;
    return c;
}

void VertexSplitter::unsplit() {
    assert(next_ < hierarchy_->collapses.size());
    const HalfEdgeCollapse& c = hierarchy_->collapses[next_++];
    for (const int f : c.removed_faces) face_alive_[static_cast<std::size_t>(f)] = 0;
    for (int i = 0; i < c.corner_count; ++i) {
        const int corner =
            hierarchy_->changed_corners[static_cast<std::size_t>(c.first_corner + i)];
        faces_(corner / 3, corner % 3) = c.kept;
    }
    vertex_alive_[static_cast<std::size_t>(c.removed)] = 0;
    --alive_vertices_;
}

}  // namespace cald
