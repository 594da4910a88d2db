// Based on: Hoppe 1996 (progressive meshes); Garland & Heckbert 1997 (quadric error metrics);
// Dey, Edelsbrunner, Guha & Nekhayev 1999 (the link condition). See collapse_hierarchy.h.

#include "cald/core/collapse_hierarchy.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <memory_resource>
#include <optional>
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

/// A collapse of `from` into `to` at `cost`. Ordered by (cost, from, to), a total order for
/// finite costs (the mesh checks refuse non-finite coordinates), so the
/// run is the same every time.
struct Candidate {
    double cost;
    int from, to;
    bool operator<(const Candidate& o) const {
        if (cost != o.cost) return cost < o.cost;
        if (from != o.from) return from < o.from;
        return to < o.to;
    }
};

/// One way out of a vertex: its collapse into the neighbour `to`.
struct Option {
    double cost;
    int to;
    /// Popped and refused (the link condition, or the geometric test; in the later passes, the
    /// test for faces of no area) since its cost was set: it comes back when an end of its edge
    /// changes, or at the next pass.
    bool spent;
};

/// A 4-ary min-heap of vertices, each keyed by its best option, with each vertex's place in
/// the heap kept so that its key can change where it is. Before, the queue held a candidate for
/// each half-edge, and every collapse pushed new ones for the half-edges round the kept vertex
/// and left the old ones in the heap, stale: about ten million at a million vertices, whose
/// sift-downs were mostly cache misses. This one holds at most one entry a vertex and none stale.
class VertexQueue {
  public:
    explicit VertexQueue(std::size_t vertices) : place_(vertices, kAbsent) {}

    [[nodiscard]] bool empty() const { return heap_.empty(); }
    [[nodiscard]] const Candidate& top() const { return heap_.front(); }
    void clear() {
        for (const Candidate& c : heap_) place_[static_cast<std::size_t>(c.from)] = kAbsent;
        heap_.clear();
    }
    /// Puts c.from in the queue with the key c, or changes its key to c.
    void set(const Candidate& c) {
        const std::size_t i = place_[static_cast<std::size_t>(c.from)];
        if (i == kAbsent) {
            heap_.push_back(c);
            sift_up(heap_.size() - 1, c);
        } else {
            replace(i, c);
        }
    }
    /// Takes v out of the queue, if it is in.
    void erase(int v) {
        const std::size_t i = place_[static_cast<std::size_t>(v)];
        if (i == kAbsent) return;
        place_[static_cast<std::size_t>(v)] = kAbsent;
        const Candidate last = heap_.back();
        heap_.pop_back();
        if (i < heap_.size()) replace(i, last);
    }

  private:
    static constexpr std::size_t kAbsent = static_cast<std::size_t>(-1);

    /// c in the place of the entry at i, sifted whichever way its key moved.
    void replace(std::size_t i, const Candidate& c) {
        if (c < heap_[i]) {
            sift_up(i, c);
        } else {
            sift_down(i, c);
        }
    }
    void put(std::size_t i, const Candidate& c) {
        heap_[i] = c;
        place_[static_cast<std::size_t>(c.from)] = i;
    }
    void sift_up(std::size_t i, const Candidate c) {
        while (i > 0) {
            const std::size_t parent = (i - 1) / 4;
            if (!(c < heap_[parent])) break;
            put(i, heap_[parent]);
            i = parent;
        }
        put(i, c);
    }
    void sift_down(std::size_t i, const Candidate c) {
        const std::size_t n = heap_.size();
        for (;;) {
            const std::size_t first = 4 * i + 1;
            if (first >= n) break;
            std::size_t best = first;
            const std::size_t end = std::min(first + 4, n);
            for (std::size_t k = first + 1; k < end; ++k) {
                if (heap_[k] < heap_[best]) best = k;
            }
            if (!(heap_[best] < c)) break;
            put(i, heap_[best]);
            i = best;
        }
        put(i, c);
    }

    std::vector<Candidate> heap_;
    std::vector<std::size_t> place_;
};

class Collapser {
  public:
    explicit Collapser(const TriMesh& mesh)
        : lists_(list_bytes(mesh)),
          V_(mesh.V),
          F_(mesh.F),
          vertex_faces_(static_cast<std::size_t>(mesh.num_vertices()), &lists_),
          quadric_(static_cast<std::size_t>(mesh.num_vertices())),
          mark_(static_cast<std::size_t>(mesh.num_vertices()), 0),
          lock_(static_cast<std::size_t>(mesh.num_vertices()), 0),
          deferred_flag_(static_cast<std::size_t>(mesh.num_vertices()), 0),
          options_(static_cast<std::size_t>(mesh.num_vertices()), &lists_),
          face_alive_(static_cast<std::size_t>(mesh.num_faces()), 1),
          vertex_alive_(static_cast<std::size_t>(mesh.num_vertices()), 1),
          queue_(static_cast<std::size_t>(mesh.num_vertices())),
          alive_(mesh.num_vertices()) {
        const Eigen::VectorXd area = face_areas(mesh);
        mean_area_ = area.mean();
        {
            std::vector<int> count(vertex_faces_.size(), 0);
            for (Eigen::Index f = 0; f < F_.rows(); ++f) {
                for (int k = 0; k < 3; ++k) ++count[static_cast<std::size_t>(F_(f, k))];
            }
            for (std::size_t v = 0; v < count.size(); ++v) vertex_faces_[v].reserve(count[v]);
        }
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
        // collapse elsewhere opens its separating triangle, but is tried again only when one of
        // its own ends changes.
        bool progress = true;
        for (int pass = 0; alive_ > target && (pass < 2 || progress); ++pass) {
            geometric_ = pass == 0;
            queue_.clear();
            for (const int v : deferred_) deferred_flag_[static_cast<std::size_t>(v)] = 0;
            deferred_.clear();
            for (Eigen::Index v = 0; v < V_.rows(); ++v) {
                if (!vertex_alive_[static_cast<std::size_t>(v)]) continue;
                (void)fill_options(static_cast<int>(v));
                requeue(static_cast<int>(v));
            }
            progress = false;
            ++epoch_;
            epoch_collapses_ = 0;
            while (alive_ > target && (!queue_.empty() || !deferred_.empty())) {
                // An epoch ends after kEpoch collapses, or when only deferred vertices are left:
                // its locks go, and the vertices it deferred come back.
                if (epoch_collapses_ == kEpoch || queue_.empty()) {
                    ++epoch_;
                    epoch_collapses_ = 0;
                    for (const int v : deferred_) {
                        deferred_flag_[static_cast<std::size_t>(v)] = 0;
                        requeue(v);
                    }
                    deferred_.clear();
                }
                if (queue_.empty()) continue;  // the pass ends
                const Candidate c = queue_.top();
                if (lock_[static_cast<std::size_t>(c.from)] == epoch_) {
                    // None of its options may be taken in this epoch; they all wait for the next.
                    queue_.erase(c.from);
                    deferred_flag_[static_cast<std::size_t>(c.from)] = 1;
                    deferred_.push_back(c.from);
                    continue;
                }
                if (!collapsible(c.from, c.to)) {
                    for (Option& o : options_[static_cast<std::size_t>(c.from)]) {
                        if (o.to == c.to) o.spent = true;
                    }
                    requeue(c.from);
                    continue;
                }
                collapse(c.from, c.to, out);
                ++epoch_collapses_;
                progress = true;
                if (!geometric_) ++out.forced_collapses;
            }
        }
        out.faces = F_;
        out.face_alive = std::move(face_alive_);
        out.vertex_alive = std::move(vertex_alive_);
    }

  private:
    [[nodiscard]] Eigen::Vector3d position(int v) const { return V_.row(v).transpose(); }

    [[nodiscard]] double cost(int from, int to) const {
        Quadric q = quadric_[static_cast<std::size_t>(from)];
        q += quadric_[static_cast<std::size_t>(to)];
        const Eigen::Vector3d x = position(to);
        // The length term orders collapses where the quadric is flat (zero on a plane), short
        // edges first, so that flat regions coarsen evenly instead of in index order.
        return std::max(q(x), 0.0) + 0.05 * mean_area_ * (x - position(from)).squaredNorm();
    }

    [[nodiscard]] double option_cost(int from, int to) const {
        return geometric_ ? cost(from, to) : (position(to) - position(from)).squaredNorm();
    }

    /// v's options made afresh, one into each neighbour, none spent; returns the neighbours.
    const std::vector<int>& fill_options(int v) {
        auto& options = options_[static_cast<std::size_t>(v)];
        options.clear();
        const auto& around = neighbours(v, ++stamp_, scratch_a_);
        options.reserve(around.size());
        for (const int w : around) options.push_back({option_cost(v, w), w, false});
        return around;
    }

    /// Keys v in the queue by its best option not spent (out of the queue if it has none), unless
    /// it waits for the next epoch.
    void requeue(int v) {
        if (deferred_flag_[static_cast<std::size_t>(v)]) return;
        std::optional<Candidate> best;
        for (const Option& o : options_[static_cast<std::size_t>(v)]) {
            const Candidate c{o.cost, v, o.to};
            if (!o.spent && (!best || c < *best)) best = c;
        }
        if (best) {
            queue_.set(*best);
        } else {
            queue_.erase(v);
        }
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
        out.collapses.push_back(c);
        queue_.erase(from);
        options_[static_cast<std::size_t>(from)].clear();
        // What the collapse changed: the options into `from` go, and every option out of or into
        // `to` gets a new cost (its quadric grew) and may be tried again. The rest keep theirs;
        // their ends' quadrics and positions are as they were.
        for (const int w : fill_options(to)) {
            auto& options = options_[static_cast<std::size_t>(w)];
            bool into_to = false;
            for (std::size_t i = 0; i < options.size();) {
                if (options[i].to == from) {
                    options[i] = options.back();
                    options.pop_back();
                    continue;
                }
                if (options[i].to == to) {
                    options[i] = {option_cost(w, to), to, false};
                    into_to = true;
                }
                ++i;
            }
            if (!into_to) options.push_back({option_cost(w, to), to, false});
            requeue(w);
        }
        requeue(to);
    }

    /// The resource's first buffer: twice what the lists take at the start (a face in three, an
    /// option for each half-edge, and their headers). A monotonic resource does not reuse what a
    /// list gives up when it grows (the kept vertices' lists, the lists rebuilt at a pass), and
    /// the lists asked for about 1.5x the start's in all on the meshes a review measured; with
    /// half of it, a second buffer of 1.5x came after the first. Only the pages touched are
    /// resident.
    static std::size_t list_bytes(const TriMesh& mesh) {
        const auto v = static_cast<std::size_t>(mesh.num_vertices());
        const auto f = static_cast<std::size_t>(mesh.num_faces());
        return 2 * (3 * f * sizeof(int) + 3 * f * sizeof(Option) +
                    2 * v * sizeof(std::pmr::vector<int>));
    }

    /// The vertices' face and option lists, a few dozen bytes each, come from a few large
    /// buffers released whole with the collapser. From the general heap, a million small
    /// blocks, freed, stayed resident (140 MB after the hierarchy at a million vertices, seen in
    /// the map's peak).
    std::pmr::monotonic_buffer_resource lists_;
    // Row-major copies: a vertex's position, and a face's corners, in one cache line each (most
    // of the time here is waiting for memory: column-major, each was three lines).
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> V_;
    Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> F_;
    std::pmr::vector<std::pmr::vector<int>> vertex_faces_;
    std::vector<Quadric> quadric_;
    std::vector<unsigned> mark_;
    /// Epochs of kEpoch collapses: a vertex next to one removed in this epoch is locked (lock_ ==
    /// epoch_), and a locked vertex whose best option comes to the top waits, out of the queue,
    /// in deferred_ for the next epoch.
    static constexpr int kEpoch = 64;
    std::vector<unsigned> lock_;
    /// The vertices out of the queue until the epoch ends (deferred_flag_[v] for each).
    std::vector<int> deferred_;
    std::vector<char> deferred_flag_;
    std::pmr::vector<std::pmr::vector<Option>> options_;
    unsigned epoch_ = 0;
    int epoch_collapses_ = 0;
    std::vector<char> face_alive_, vertex_alive_;
    std::vector<int> scratch_a_;
    VertexQueue queue_;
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
