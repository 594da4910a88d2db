// Based on: Praun & Hoppe 2003 (spherical parametrization by progressive meshes); Shapiro & Tal
// 1998. See progressive_map.h.

#include "cald/param/progressive_map.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cassert>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <omp.h>

#include "cald/core/check.h"
#include "cald/core/collapse_hierarchy.h"
#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/core/sphere.h"
#include "cald/param/authalic.h"
#include "cald/param/authalic_energy.h"
#include "cald/param/authalic_prepared.h"
#include "cald/param/sobolev_metric.h"
#include "cald/param/threads.h"
#include "cald/param/tutte_map.h"
#include "cald/param/vertex_fan.h"

namespace cald {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

double triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    return 0.5 * (b - a).cross(c - a).norm();
}

using param_detail::FanFace;
using param_detail::VertexFan;

/// The splitter's current level as a mesh of its own, vertices in increasing original index
/// (`vertices` gets their original indices).
TriMesh level_mesh(const TriMesh& mesh, const VertexSplitter& splitter,
                   std::vector<int>& vertices) {
    const auto& alive = splitter.vertex_alive();
    std::vector<int> index(alive.size(), -1);
    vertices.clear();
    for (std::size_t v = 0; v < alive.size(); ++v) {
        if (!alive[v]) continue;
        index[v] = static_cast<int>(vertices.size());
        vertices.push_back(static_cast<int>(v));
    }
    TriMesh level;
    level.V.resize(static_cast<Eigen::Index>(vertices.size()), 3);
    for (std::size_t i = 0; i < vertices.size(); ++i) {
        level.V.row(static_cast<Eigen::Index>(i)) = mesh.V.row(vertices[i]);
    }
    const auto& F = splitter.faces();
    const auto& face_alive = splitter.face_alive();
    level.F.resize(std::count(face_alive.begin(), face_alive.end(), char{1}), 3);
    Eigen::Index row = 0;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
        if (!face_alive[static_cast<std::size_t>(f)]) continue;
        for (int k = 0; k < 3; ++k) level.F(row, k) = index[static_cast<std::size_t>(F(f, k))];
        ++row;
    }
    return level;
}

/// A level of the start made ready for its descent: its mesh, energy and factored metric. They
/// depend on the object and the collapses alone, not on the map, so they are made ahead.
struct PreparedLevel {
    TriMesh mesh;
    std::vector<int> vertices;  ///< original index of each level vertex
    AuthalicEnergy energy;
    param_detail::FactoredMetric metric;
};

/// Makes the levels in order, with a splitter of its own that runs ahead of the Refiner's
/// (splits are combinatorial: its level meshes are the Refiner's, bit for bit).
class LevelFactory {
  public:
    LevelFactory(const TriMesh& mesh, const CollapseHierarchy& hierarchy, double shape_weight)
        : mesh_(mesh), splitter_(hierarchy), shape_weight_(shape_weight) {}

    /// The next level, of `vertices` vertices, made with this factory's splitter.
    PreparedLevel make(Eigen::Index vertices) {
        while (splitter_.alive_vertices() < vertices) (void)splitter_.split();
        PreparedLevel level = prepare(splitter_);
        // On a thread of its own, the factorisation's temporaries were freed in that thread's
        // arena, which the splits' thread does not draw on (threads.h); made in turn, they are
        // the splits' thread's to reuse.
        if (std::this_thread::get_id() != owner_) param_detail::trim_free_memory();
        return level;
    }

    /// The current level of any splitter of the same hierarchy (a rescue's, on the caller's
    /// thread; it reads nothing that make() changes).
    [[nodiscard]] PreparedLevel prepare(const VertexSplitter& splitter) const {
        std::vector<int> original;
        TriMesh level = level_mesh(mesh_, splitter, original);
        AuthalicEnergy energy(level, shape_weight_);
        param_detail::FactoredMetric metric = param_detail::factor_sobolev_metric(
            level, energy.object_areas(), AuthalicOptions{}.preconditioner_shift,
            "progressive_sphere_map");
        return {std::move(level), std::move(original), std::move(energy), std::move(metric)};
    }

  private:
    const TriMesh& mesh_;
    VertexSplitter splitter_;
    double shape_weight_;
    std::thread::id owner_ = std::this_thread::get_id();  ///< the Refiner's thread
};

class Refiner {
  public:
    Refiner(const GenusZeroMesh& mesh, const CollapseHierarchy& hierarchy,
            const ProgressiveMapOptions& options)
        : mesh_(mesh.mesh()),
          hierarchy_(hierarchy),
          options_(options),
          splitter_(hierarchy),
          points_(Vertices::Zero(mesh.mesh().num_vertices(), 3)),
          fan_(points_, options.placement_shape_weight),
          factory_(mesh_, hierarchy, options.shape_weight) {}
    Refiner(const Refiner&) = delete;  // fan_ points into points_
    Refiner& operator=(const Refiner&) = delete;

    ProgressiveMap run(ProgressiveMap out) {
        place_base(out);
        level_area_ = 0.0;
        for (Eigen::Index f = 0; f < mesh_.num_faces(); ++f) {
            if (splitter_.face_alive()[static_cast<std::size_t>(f)]) level_area_ += face_area(f);
        }
        // The levels come where the mesh has grown by level_growth, which the collapses alone
        // decide: each one's mesh, energy and metric are made on a second thread during the
        // splits and the descent before it (async | deferred: with no thread, in get()).
        // A level within two growth steps of the full mesh is left to the caller's descent of
        // the full mesh, which would redo its work: within one, at 1M vertices it was a third of
        // the start; within two, the 410k level of the 1M hippocampus (its ordering,
        // factorisation and descent) cost 10 s of a 33 s map and saved the final descent none of
        // its 10 iterations (session 19).
        const std::vector<Eigen::Index> levels = level_sizes();
        std::size_t next = 0;
        std::future<PreparedLevel> prepared;
        const bool ahead = options_.prepare_levels_ahead && param_detail::threads_to_spare();
        const auto prepare = [&] {
            if (next < levels.size()) {
                prepared = std::async(param_detail::ahead_or_in_turn(ahead),
                                      [this, n = levels[next]] { return factory_.make(n); });
            }
        };
        prepare();
        incident_.assign(static_cast<std::size_t>(mesh_.num_vertices()), {});
        in_region_.assign(static_cast<std::size_t>(mesh_.num_vertices()), 0);
        in_batch_.assign(static_cast<std::size_t>(mesh_.num_vertices()), 0);
        const auto& F = splitter_.faces();
        for (Eigen::Index f = 0; f < F.rows(); ++f) {
            if (!splitter_.face_alive()[static_cast<std::size_t>(f)]) continue;
            for (int k = 0; k < 3; ++k) {
                incident_[static_cast<std::size_t>(F(f, k))].push_back(static_cast<int>(f));
            }
        }
        while (splitter_.remaining() > 0) {
            // Splits whose placements are independent are placed together (place_batch); the
            // first that needs more than its placement, and any split taken alone, is settled
            // here.
            if (!options_.parallel_splits ||
                !place_batch(out, next < levels.size() ? levels[next] : -1)) {
                const HalfEdgeCollapse& c = split();
                settle(c, place(c, level_area_after(c, level_area_), fan_, fan_ids_), out);
            }
            if (next < levels.size() && splitter_.alive_vertices() == levels[next]) {
                const auto t_wait = Clock::now();
                if (next == 0) out.levels_prepared_ahead = param_detail::runs_ahead(prepared);
                PreparedLevel level = prepared.get();
                out.seconds_level_preparation += seconds_since(t_wait);
                ++next;
                prepare();
                out.level_iterations += optimise_level(out, &level);
                ++out.levels;
            }
        }
        out.points = std::move(points_);
        return out;
    }

  private:
    [[nodiscard]] Eigen::Vector3d object(int v) const { return mesh_.V.row(v).transpose(); }
    [[nodiscard]] Eigen::Vector3d point(int v) const { return points_.row(v).transpose(); }

    double face_area(Eigen::Index f) const {
        const auto& F = splitter_.faces();
        return triangle_area(object(F(f, 0)), object(F(f, 1)), object(F(f, 2)));
    }

    const HalfEdgeCollapse& split() {
        const HalfEdgeCollapse& c = splitter_.split();
        for (int i = 0; i < c.corner_count; ++i) {
            const int f =
                hierarchy_.changed_corners[static_cast<std::size_t>(c.first_corner + i)] / 3;
            move_incidence(f, c.kept, c.removed);
        }
        const auto& F = splitter_.faces();
        for (const int f : c.removed_faces) {
            for (int k = 0; k < 3; ++k) incident_[static_cast<std::size_t>(F(f, k))].push_back(f);
        }
        return c;
    }

    void unsplit(const HalfEdgeCollapse& c) {
        const auto& F = splitter_.faces();
        for (const int f : c.removed_faces) {
            for (int k = 0; k < 3; ++k) move_incidence(f, F(f, k), -1);
        }
        for (int i = 0; i < c.corner_count; ++i) {
            const int f =
                hierarchy_.changed_corners[static_cast<std::size_t>(c.first_corner + i)] / 3;
            move_incidence(f, c.removed, c.kept);
        }
        splitter_.unsplit();
    }

    /// Face f leaves the faces of vertex `from` and, if `to` >= 0, joins those of `to`.
    void move_incidence(int f, int from, int to) {
        std::vector<int>& list = incident_[static_cast<std::size_t>(from)];
        const auto it = std::find(list.begin(), list.end(), f);
        assert(it != list.end() && "a face leaves a vertex it is not on");
        list.erase(it);
        if (to >= 0) incident_[static_cast<std::size_t>(to)].push_back(f);
    }

    void place_base(ProgressiveMap& out) {
        const auto& alive = splitter_.vertex_alive();
        std::vector<int> base;
        for (std::size_t v = 0; v < alive.size(); ++v) {
            if (alive[v]) base.push_back(static_cast<int>(v));
        }
        out.base_vertices = static_cast<Eigen::Index>(base.size());
        if (base.size() == 4) {
            // The regular tetrahedron, mirrored if the first face would run clockwise.
            const double s = 1.0 / std::sqrt(3.0);
            const std::array<Eigen::Vector3d, 4> corner{
                Eigen::Vector3d(s, s, s), Eigen::Vector3d(s, -s, -s), Eigen::Vector3d(-s, s, -s),
                Eigen::Vector3d(-s, -s, s)};
            for (std::size_t i = 0; i < 4; ++i) points_.row(base[i]) = corner[i].transpose();
            const auto& F = splitter_.faces();
            for (Eigen::Index f = 0; f < F.rows(); ++f) {
                if (!splitter_.face_alive()[static_cast<std::size_t>(f)]) continue;
                if (spherical_orientation(point(F(f, 0)), point(F(f, 1)), point(F(f, 2))) < 0.0) {
                    points_.row(base[0]) = corner[1].transpose();
                    points_.row(base[1]) = corner[0].transpose();
                }
                break;
            }
            return;
        }
        // The collapses stopped above a tetrahedron (every collapse left would give a face of
        // zero area): map the base by the Tutte start, which a mesh this coarse does not
        // defeat. Its check may reverse the faces (a negative volume after forced collapses),
        // which mirrors the map; the certificate on the splitter's faces says so.
        std::vector<int> vertices;
        TriMesh coarse = level_mesh(mesh_, splitter_, vertices);
        const Faces faces = coarse.F;
        Vertices points;
        try {
            CheckOptions check;
            check.degenerate_tolerance = 0.0;
            points = tutte_sphere_map(GenusZeroMesh(std::move(coarse), check)).points;
        } catch (const std::exception& e) {
            throw NumericalError(
                "progressive_sphere_map: the " + std::to_string(base.size()) +
                "-vertex base the collapses stopped at could not be mapped: " + e.what());
        }
        if (certify_spherical_map(faces, points).degree == -1) points.col(0) *= -1.0;
        for (std::size_t i = 0; i < base.size(); ++i) {
            points_.row(base[i]) = points.row(static_cast<Eigen::Index>(i));
        }
    }

    /// The vertex counts at which levels are optimised: each first reached where the mesh has
    /// grown by level_growth since the last, from first_level to #V / level_growth^2 (the first
    /// one to #V / level_growth; ProgressiveMapOptions::first_level says why).
    [[nodiscard]] std::vector<Eigen::Index> level_sizes() const {
        std::vector<Eigen::Index> sizes;
        double next_level = static_cast<double>(options_.first_level);
        const double growth = options_.level_growth;
        const auto full = static_cast<double>(mesh_.num_vertices());
        for (Eigen::Index n = splitter_.alive_vertices() + 1;
             static_cast<double>(n) <= full / growth; ++n) {
            const auto alive = static_cast<double>(n);
            if (alive >= next_level) {
                if (!sizes.empty() && alive > full / (growth * growth)) break;
                sizes.push_back(n);
                while (next_level <= alive) next_level *= growth;
            }
        }
        return sizes;
    }

    /// The authalic descent of the current level: of `prepared` if given (made for this
    /// level), else of a level made here (a rescue's).
    int optimise_level(ProgressiveMap& out, PreparedLevel* prepared = nullptr) {
        const auto t0 = Clock::now();
        std::optional<PreparedLevel> own;
        if (prepared == nullptr) {
            own.emplace(factory_.prepare(splitter_));
            prepared = &*own;
        }
        const std::vector<int>& vertices = prepared->vertices;
        Vertices start(static_cast<Eigen::Index>(vertices.size()), 3);
        for (std::size_t i = 0; i < vertices.size(); ++i) {
            start.row(static_cast<Eigen::Index>(i)) = points_.row(vertices[i]);
        }
        AuthalicOptions o;
        o.shape_weight = options_.shape_weight;
        o.max_iterations = options_.level_iterations;
        // The levels keep the Sobolev metric, factored beside the splits: their descents are
        // short (level_iterations).
        o.gauss_newton_max_vertices = 0;
        // Every split kept the level certified, so it is not certified again here.
        const AuthalicResult r = param_detail::authalic_descent_prepared(
            prepared->mesh, prepared->energy, *prepared->metric.factor, std::move(start), o);
        for (std::size_t i = 0; i < vertices.size(); ++i) {
            points_.row(vertices[i]) = r.points.row(static_cast<Eigen::Index>(i));
        }
        out.seconds_levels += seconds_since(t0);
        return r.iterations;
    }

    /// Where a split's vertex goes, found in the current state and not yet written.
    struct Placement {
        Eigen::Vector3d point = Eigen::Vector3d::Zero();
        double level_area = 0.0;  ///< the level's object area with the split made
        bool placed = false;      ///< false: rounding left no point that keeps every face positive
        bool squeezed = false;    ///< a face of the placed fan is below relax_ratio
    };

    /// The object's faces of the split's vertex v: the changed ones first, then the two on uv.
    void fan_faces(const HalfEdgeCollapse& c, std::vector<int>& ids) const {
        ids.clear();
        for (int i = 0; i < c.corner_count + 2; ++i) ids.push_back(fan_face_id(c, i));
    }

    /// The i-th of fan_faces(c), without the list.
    [[nodiscard]] int fan_face_id(const HalfEdgeCollapse& c, int i) const {
        return i < c.corner_count
                   ? hierarchy_.changed_corners[static_cast<std::size_t>(c.first_corner + i)] / 3
                   : c.removed_faces[static_cast<std::size_t>(i - c.corner_count)];
    }

    /// The level's object area after split c (made), from `level_area` before it: v's faces in,
    /// the changed faces with u in v's place out (the two new faces had none). It depends on the
    /// collapses alone.
    [[nodiscard]] double level_area_after(const HalfEdgeCollapse& c, double level_area) const {
        const auto changed = static_cast<std::size_t>(c.corner_count);
        double area_before = 0.0, area_after = 0.0;
        const auto& F = splitter_.faces();
        for (std::size_t i = 0; i < changed + 2; ++i) {
            const int f = fan_face_id(c, static_cast<int>(i));
            int k = 0;
            while (F(f, k) != c.removed) ++k;
            const int b = F(f, (k + 1) % 3), cc = F(f, (k + 2) % 3);
            area_after += triangle_area(object(c.removed), object(b), object(cc));
            if (i < changed) area_before += triangle_area(object(c.kept), object(b), object(cc));
        }
        return level_area + area_after - area_before;
    }

    /// Where the vertex of split c (made) goes so that all its faces stay positive, with the
    /// level's area `level_area` after it. Reads the points of v's ring and writes nothing but
    /// `fan` and `ids`, so splits whose rings hold no vertex of each other's can be placed at
    /// once.
    Placement place(const HalfEdgeCollapse& c, double level_area, VertexFan& fan,
                    std::vector<int>& ids) const {
        const int v = c.removed, u = c.kept;
        fan_faces(c, ids);
        const auto changed = static_cast<std::size_t>(c.corner_count);
        // The fan's spherical area before the split: the changed faces with u in v's place.
        // Moving v inside the fan cannot change it.
        double fan_area = 0.0;
        std::vector<FanFace>& faces = fan.faces();
        faces.clear();
        for (std::size_t i = 0; i < ids.size(); ++i) {
            const FanFace ff = fan_face(ids[i], v);
            if (i < changed)
                fan_area += spherical_triangle_area(point(u), point(ff.b), point(ff.c));
            faces.push_back(ff);
        }
        scale_fan(fan, level_area, fan_area);
        Placement out;
        out.level_area = level_area;

        // A valid start: the fan's centroid if it is one (or the kernel's centre, below), else a
        // point near u inside the wedge of the two new faces, moved closer to u until every face
        // is positive.
        Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
        for (const FanFace& ff : faces) centroid += point(ff.b) + point(ff.c);
        Eigen::Vector3d p = centroid.normalized();
        double e = std::numeric_limits<double>::infinity();
        if (fan.positive(p)) e = fan.value(p, nullptr, fan_area);
        // On the coarse levels the centroid can fall on u itself (a ring round the sphere),
        // which leaves a face of no area: the kernel's centre is then the better start.
        if (!std::isfinite(e) || fan.worst_ratio(p) < options_.relax_ratio) {
            better_start(fan, p, e, fan_area);
        }
        if (!std::isfinite(e)) {
            const Eigen::Vector3d pu = point(u);
            Eigen::Vector3d d = Eigen::Vector3d::Zero();
            double reach = std::numeric_limits<double>::infinity();
            for (std::size_t i = changed; i < faces.size(); ++i) {
                const Eigen::Vector3d n = point(faces[i].b).cross(point(faces[i].c));
                d += n.normalized();
            }
            for (const FanFace& ff : faces) {
                for (const int w : {ff.b, ff.c}) {
                    if (w != u) reach = std::min(reach, (point(w) - pu).norm());
                }
            }
            d -= d.dot(pu) * pu;
            if (!(d.norm() > 0.0)) d = pu.unitOrthogonal();
            d.normalize();
            double t = 0.5 * reach;
            for (int halving = 0; halving < 200 && !std::isfinite(e); ++halving, t *= 0.5) {
                p = (pu + t * d).normalized();
                if (p == pu) break;
                if (fan.positive(p)) e = fan.value(p, nullptr, fan_area);
            }
            if (!std::isfinite(e)) return out;
        }
        out.point = fan.descend(p, fan_area, options_.placement_steps);
        out.placed = true;
        // A fan left with a face far below its share of the sphere is opened by moving its
        // ring too (settle): a squeeze left in place compounds with the splits that follow
        // inside it.
        out.squeezed =
            options_.relax_sweeps > 0 && fan.worst_ratio(out.point) < options_.relax_ratio;
        return out;
    }

    /// Finishes split c (made), placed at `p` in the current state: rescues if it could not be
    /// placed, then its point, then its ring's moves if it is squeezed.
    void settle(const HalfEdgeCollapse& c, Placement p, ProgressiveMap& out) {
        // Where earlier splits have squeezed the fan below rounding, go back to the level before
        // this split (certified), open the region round u by moving its vertices (1, 2, then 4
        // rings), then by optimising the level as a whole, and try again.
        for (int rescue = 0; !p.placed; ++rescue) {
            if (rescue == 5) {
                throw NumericalError(
                    "progressive_sphere_map: vertex " + std::to_string(c.removed) +
                    " cannot be put back beside vertex " + std::to_string(c.kept) +
                    " without folding a face, even after 5 rescues (its neighbourhood "
                    "moved 3 times, the level optimised twice; rounding)");
            }
            unsplit(c);
            if (rescue < 3 && options_.relax_sweeps > 0) {
                relax_region(c.kept, 1 << rescue);
            } else {
                out.level_iterations += optimise_level(out);
            }
            ++out.rescues;
            split();
            p = place(c, level_area_after(c, level_area_), fan_, fan_ids_);
        }
        points_.row(c.removed) = p.point.transpose();
        level_area_ = p.level_area;
        if (p.squeezed) {
            relax_region(c.removed, 1);
            ++out.relaxed_splits;
        }
    }

    /// Makes the next splits while no split's ring holds the vertex of an earlier one in the
    /// batch (each placement then reads only points that the others do not write), up to
    /// kBatch or the level size `stop`; places them at once, on OpenMP's threads; and writes
    /// them in order. At the first that needs a rescue or a move of its ring, the later ones are
    /// undone and it is settled alone, so the map is the one-at-a-time map, bit for bit, for any
    /// thread count. Returns false, with nothing made, where fewer than two splits would go.
    bool place_batch(ProgressiveMap& out, Eigen::Index stop) {
        constexpr std::size_t kBatch = 256;
        batch_.clear();
        const auto& F = splitter_.faces();
        double level_area = level_area_;
        while (splitter_.remaining() > 0 && batch_.size() < kBatch &&
               splitter_.alive_vertices() != stop) {
            const HalfEdgeCollapse& c = hierarchy_.collapses[splitter_.remaining() - 1];
            // v's faces before the split: the changed ones (u in v's slot) and the two on uv.
            fan_faces(c, fan_ids_);
            bool independent = true;
            for (const int f : fan_ids_) {
                for (int k = 0; k < 3 && independent; ++k) {
                    independent = in_batch_[static_cast<std::size_t>(F(f, k))] == 0;
                }
            }
            if (!independent) break;
            (void)split();
            level_area = level_area_after(c, level_area);
            batch_.push_back({&c, level_area});
            in_batch_[static_cast<std::size_t>(c.removed)] = 1;
        }
        for (const Batched& b : batch_) in_batch_[static_cast<std::size_t>(b.split->removed)] = 0;
        if (batch_.size() < 2) {
            if (!batch_.empty()) unsplit(*batch_.back().split);
            return false;
        }
        const auto n = static_cast<std::ptrdiff_t>(batch_.size());
        placements_.resize(batch_.size());
        // A fan per thread, for as many as OpenMP may start now (the count can change).
        for (auto t = static_cast<int>(thread_fans_.size()); t < omp_get_max_threads(); ++t) {
            thread_fans_.push_back(
                std::make_unique<VertexFan>(points_, options_.placement_shape_weight));
            thread_ids_.emplace_back();
        }
#pragma omp parallel for schedule(dynamic, 4)
        for (std::ptrdiff_t i = 0; i < n; ++i) {
            const auto t = static_cast<std::size_t>(omp_get_thread_num());
            const Batched& b = batch_[static_cast<std::size_t>(i)];
            placements_[static_cast<std::size_t>(i)] =
                place(*b.split, b.level_area, *thread_fans_[t], thread_ids_[t]);
        }
        for (std::size_t i = 0; i < batch_.size(); ++i) {
            const Placement& p = placements_[i];
            if (!p.placed || p.squeezed) {
                for (std::size_t j = batch_.size(); j-- > i + 1;) unsplit(*batch_[j].split);
                settle(*batch_[i].split, p, out);
                return true;
            }
            points_.row(batch_[i].split->removed) = p.point.transpose();
            level_area_ = p.level_area;
            ++out.batched_splits;
        }
        return true;
    }

    /// Face f turned so that w is its first corner, with its object area (unscaled) and
    /// cotangents.
    [[nodiscard]] FanFace fan_face(int f, int w) const {
        const auto& F = splitter_.faces();
        int k = 0;
        while (F(f, k) != w) ++k;
        FanFace ff;
        ff.slot = k;
        ff.b = F(f, (k + 1) % 3);
        ff.c = F(f, (k + 2) % 3);
        const Eigen::Vector3d corners[3] = {object(w), object(ff.b), object(ff.c)};
        ff.area = triangle_area(corners[0], corners[1], corners[2]);
        for (int j = 0; j < 3; ++j) {
            // A face of zero object area (rounding, on a coarse level) has no angles: 0 leaves
            // its shape term out, and its area floor (scale_fan) keeps the area term finite.
            const double cot =
                corner_cotangent(corners[j], corners[(j + 1) % 3], corners[(j + 2) % 3]);
            ff.cot[static_cast<std::size_t>(j)] = std::isfinite(cot) ? cot : 0.0;
        }
        return ff;
    }

    /// The fan's object areas scaled to a level of total area `level_area` on 4 pi. A face of
    /// zero object area (possible on the coarse levels only through rounding) would make
    /// log(a / A) infinite; it gets a floor that leaves the others in charge.
    static void scale_fan(VertexFan& fan, double level_area, double fan_area) {
        const double scale = 4.0 * std::numbers::pi / level_area;
        for (FanFace& ff : fan.faces()) ff.area = std::max(ff.area * scale, 1e-12 * fan_area);
    }

    /// Moves each vertex within `rings` rings of v (v too) down its own fan's energy, in
    /// Gauss-Seidel sweeps in a fixed order.
    void relax_region(int v, int rings) {
        const auto& F = splitter_.faces();
        region_.assign(1, v);
        in_region_[static_cast<std::size_t>(v)] = 1;
        for (std::size_t begin = 0, ring = 0; ring < static_cast<std::size_t>(rings); ++ring) {
            const std::size_t end = region_.size();
            for (std::size_t i = begin; i < end; ++i) {
                for (const int f : incident_[static_cast<std::size_t>(region_[i])]) {
                    for (int k = 0; k < 3; ++k) {
                        const int w = F(f, k);
                        if (in_region_[static_cast<std::size_t>(w)] == 0) {
                            in_region_[static_cast<std::size_t>(w)] = 1;
                            region_.push_back(w);
                        }
                    }
                }
            }
            begin = end;
        }
        for (const int w : region_) in_region_[static_cast<std::size_t>(w)] = 0;
        std::sort(region_.begin(), region_.end());
        for (int sweep = 0; sweep < options_.relax_sweeps; ++sweep) {
            for (const int w : region_) relax(w);
        }
    }

    void relax(int w) {
        std::vector<FanFace>& fan = fan_.faces();
        fan.clear();
        // In face order: a list's order depends on the splits made and undone before (a batch's,
        // a rescue's), and the energy's sums on the fan's order.
        fan_ids_ = incident_[static_cast<std::size_t>(w)];
        std::sort(fan_ids_.begin(), fan_ids_.end());
        for (const int f : fan_ids_) fan.push_back(fan_face(f, w));
        Eigen::Vector3d p = point(w);
        const double fan_area = fan_.spherical_area(p);
        scale_fan(fan_, level_area_, fan_area);
        double e = fan_.value(p, nullptr, fan_area);
        const double worst = fan_.worst_ratio(p);
        if (worst < options_.relax_ratio) better_start(fan_, p, e, fan_area, worst);
        points_.row(w) = fan_.descend(p, fan_area, options_.placement_steps, true).transpose();
    }

    /// Moves p (energy e, +infinity if not valid) to the centre of the fan's kernel if that
    /// is valid and lower, and its smallest area ratio is at least `worst`.
    static void better_start(const VertexFan& fan, Eigen::Vector3d& p, double& e, double fan_area,
                             double worst = 0.0) {
        const Eigen::Vector3d q = fan.kernel_centre();
        if (q.isZero() || !fan.positive(q)) return;
        const double eq = fan.value(q, nullptr, fan_area);
        if (eq < e && fan.worst_ratio(q) >= worst) {
            p = q;
            e = eq;
        }
    }

    const TriMesh& mesh_;
    const CollapseHierarchy& hierarchy_;
    const ProgressiveMapOptions options_;
    VertexSplitter splitter_;
    Vertices points_;
    VertexFan fan_;
    double level_area_ = 0.0;
    std::vector<int> fan_ids_, region_;
    std::vector<char> in_region_;
    /// place_batch's splits, made, each with the level's area after it; their placements; the
    /// vertices they put back; and a fan per OpenMP thread.
    struct Batched {
        const HalfEdgeCollapse* split;
        double level_area;
    };
    std::vector<Batched> batch_;
    std::vector<Placement> placements_;
    std::vector<char> in_batch_;
    std::vector<std::unique_ptr<VertexFan>> thread_fans_;
    std::vector<std::vector<int>> thread_ids_;
    std::vector<std::vector<int>> incident_;  ///< alive faces of each alive vertex
    LevelFactory factory_;  ///< used by one thread at a time (run's futures, in turn)
};

}  // namespace

ProgressiveMap progressive_sphere_map(const GenusZeroMesh& mesh,
                                      const ProgressiveMapOptions& options) {
    const auto refuse = [](const std::string& what) {
        throw InvalidArgumentError("progressive_sphere_map: " + what);
    };
    if (!(options.shape_weight >= 0.0) || !(options.placement_shape_weight >= 0.0)) {
        refuse("shape_weight and placement_shape_weight must be >= 0, not " +
               std::to_string(options.shape_weight) + " and " +
               std::to_string(options.placement_shape_weight));
    }
    if (options.first_level < 4) {
        refuse("first_level must be >= 4, not " + std::to_string(options.first_level));
    }
    // Below 1.1 the levels come at almost every split: a descent per vertex.
    if (!(options.level_growth >= 1.1)) {
        refuse("level_growth must be >= 1.1, not " + std::to_string(options.level_growth));
    }
    if (options.level_iterations < 0 || options.placement_steps < 0) {
        refuse("level_iterations and placement_steps must be >= 0, not " +
               std::to_string(options.level_iterations) + " and " +
               std::to_string(options.placement_steps));
    }
    if (!(options.relax_ratio >= 0.0) || options.relax_sweeps < 0) {
        refuse("relax_ratio and relax_sweeps must be >= 0, not " +
               std::to_string(options.relax_ratio) + " and " +
               std::to_string(options.relax_sweeps));
    }
    ProgressiveMap out;
    auto t0 = Clock::now();
    const CollapseHierarchy hierarchy = build_collapse_hierarchy(mesh);
    out.forced_collapses = hierarchy.forced_collapses;
    out.seconds_hierarchy = seconds_since(t0);
    t0 = Clock::now();
    out = Refiner(mesh, hierarchy, options).run(std::move(out));
    out.seconds_refine = seconds_since(t0);
    out.certificate = certify_spherical_map(mesh.mesh().F, out.points);
    if (!out.certificate.bijective()) {
        throw NumericalError("progressive_sphere_map: the map folds " +
                             std::to_string(out.certificate.folded_faces) + " faces (first: face " +
                             std::to_string(out.certificate.first_folded) +
                             "); every split kept its faces positive, so this is rounding");
    }
    return out;
}

}  // namespace cald
