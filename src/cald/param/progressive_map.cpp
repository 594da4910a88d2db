// Based on: Praun & Hoppe 2003 (spherical parametrization by progressive meshes); Shapiro & Tal
// 1998. See progressive_map.h.

#include "cald/param/progressive_map.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "cald/core/check.h"
#include "cald/core/collapse_hierarchy.h"
#include "cald/core/errors.h"
#include "cald/core/sphere.h"
#include "cald/param/authalic.h"
#include "cald/param/authalic_face.h"
#include "cald/param/tutte_map.h"

namespace cald {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

double triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    return 0.5 * (b - a).cross(c - a).norm();
}

/// One face of the vertex being placed, turned so that the vertex is its first corner.
struct FanFace {
    int b = -1, c = -1;
    int slot = 0;       ///< the vertex's corner in the face as stored, (slot + 1) % 3 is b
    double area = 0.0;  ///< object area, the level scaled to 4 pi
    std::array<double, 3> cot{};  ///< object cotangents at (v, b, c)
};

/// The energy of the faces around a vertex at p (authalic_energy.h), and its gradient in p.
class Fan {
  public:
    Fan(const Vertices& points, double shape_weight) : points_(&points), mu_(shape_weight) {}

    std::vector<FanFace>& faces() { return faces_; }

    /// +infinity if a face folds or the fan's area is not `area` (it wrapped round the sphere).
    double value(const Eigen::Vector3d& p, Eigen::Vector3d* gradient, double area) const {
        double e = 0.0, omega_sum = 0.0;
        if (gradient != nullptr) gradient->setZero();
        for (const FanFace& f : faces_) {
            const Eigen::Vector3d b = points_->row(f.b).transpose();
            const Eigen::Vector3d c = points_->row(f.c).transpose();
            double omega = 0.0;
            std::array<Eigen::Vector3d, 3> g;
            const double ef = gradient != nullptr
                                  ? param_detail::face_energy<true>(p, b, c, f.area, f.cot.data(),
                                                                    mu_, omega, g.data())
                                  : param_detail::face_energy<false>(p, b, c, f.area, f.cot.data(),
                                                                     mu_, omega, nullptr);
            if (!std::isfinite(ef)) return std::numeric_limits<double>::infinity();
            e += ef;
            omega_sum += omega;
            if (gradient != nullptr) *gradient += g[0];
        }
        if (std::abs(omega_sum - area) > 0.5 * std::numbers::pi) {
            return std::numeric_limits<double>::infinity();
        }
        if (gradient != nullptr) *gradient -= gradient->dot(p) * p;
        return e;
    }

    /// Every face positively oriented, by the test of the certificate (bijectivity.h) with the
    /// corners in the order the face stores them: rotated, a nearly flat triangle can round
    /// to the other sign.
    [[nodiscard]] bool positive(const Eigen::Vector3d& p) const {
        for (const FanFace& f : faces_) {
            Eigen::Vector3d x[3];
            x[f.slot] = p;
            x[(f.slot + 1) % 3] = points_->row(f.b).transpose();
            x[(f.slot + 2) % 3] = points_->row(f.c).transpose();
            if (!(spherical_orientation(x[0], x[1], x[2]) > 0.0)) return false;
        }
        return true;
    }

  private:
    const Vertices* points_;
    double mu_;
    std::vector<FanFace> faces_;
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
          fan_(points_, options.shape_weight) {}
    Refiner(const Refiner&) = delete;  // fan_ points into points_
    Refiner& operator=(const Refiner&) = delete;

    ProgressiveMap run(ProgressiveMap out) {
        place_base(out);
        level_area_ = 0.0;
        for (Eigen::Index f = 0; f < mesh_.num_faces(); ++f) {
            if (splitter_.face_alive()[static_cast<std::size_t>(f)]) level_area_ += face_area(f);
        }
        double next_level = static_cast<double>(options_.first_level);
        // A level within one growth step of the full mesh is left to the caller's descent of the
        // full mesh, which would redo its work (at 1M vertices it was a third of the start).
        const double last_level = static_cast<double>(mesh_.num_vertices()) / options_.level_growth;
        while (splitter_.remaining() > 0) {
            const HalfEdgeCollapse& c = splitter_.split();
            // Where earlier splits have squeezed the fan below rounding, go back to the level
            // before this split (certified), let the descent open it, and try again.
            for (int rescue = 0; !put_back(c); ++rescue) {
                if (rescue == 3) {
                    throw NumericalError(
                        "progressive_sphere_map: vertex " + std::to_string(c.removed) +
                        " cannot be put back beside vertex " + std::to_string(c.kept) +
                        " without folding a face, even after optimising the level " +
                        std::to_string(rescue) + " times (rounding)");
                }
                splitter_.unsplit();
                out.level_iterations += optimise_level();
                ++out.rescues;
                splitter_.split();
            }
            const auto alive = static_cast<double>(splitter_.alive_vertices());
            if (alive >= next_level && alive <= last_level) {
                out.level_iterations += optimise_level();
                ++out.levels;
                while (next_level <= alive) next_level *= options_.level_growth;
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
        TriMesh coarse = level_mesh();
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

    /// The current level as a mesh of its own, vertices in increasing original index.
    TriMesh level_mesh() {
        const auto& alive = splitter_.vertex_alive();
        level_index_.assign(alive.size(), -1);
        level_vertices_.clear();
        for (std::size_t v = 0; v < alive.size(); ++v) {
            if (!alive[v]) continue;
            level_index_[v] = static_cast<int>(level_vertices_.size());
            level_vertices_.push_back(static_cast<int>(v));
        }
        TriMesh level;
        level.V.resize(static_cast<Eigen::Index>(level_vertices_.size()), 3);
        for (std::size_t i = 0; i < level_vertices_.size(); ++i) {
            level.V.row(static_cast<Eigen::Index>(i)) = mesh_.V.row(level_vertices_[i]);
        }
        const auto& F = splitter_.faces();
        const auto& face_alive = splitter_.face_alive();
        level.F.resize(std::count(face_alive.begin(), face_alive.end(), char{1}), 3);
        Eigen::Index row = 0;
        for (Eigen::Index f = 0; f < F.rows(); ++f) {
            if (!face_alive[static_cast<std::size_t>(f)]) continue;
            for (int k = 0; k < 3; ++k) {
                level.F(row, k) = level_index_[static_cast<std::size_t>(F(f, k))];
            }
            ++row;
        }
        return level;
    }

    int optimise_level() {
        const TriMesh level = level_mesh();
        Vertices start(level.num_vertices(), 3);
        for (std::size_t i = 0; i < level_vertices_.size(); ++i) {
            start.row(static_cast<Eigen::Index>(i)) = points_.row(level_vertices_[i]);
        }
        AuthalicOptions o;
        o.shape_weight = options_.shape_weight;
        o.max_iterations = options_.level_iterations;
        const AuthalicResult r = authalic_descent(level, std::move(start), o);
        for (std::size_t i = 0; i < level_vertices_.size(); ++i) {
            points_.row(level_vertices_[i]) = r.points.row(static_cast<Eigen::Index>(i));
        }
        return r.iterations;
    }

    /// Puts the vertex of a split on the sphere so that all its faces stay positive; false
    /// (and nothing changed) if rounding leaves no such point.
    bool put_back(const HalfEdgeCollapse& c) {
        const int v = c.removed, u = c.kept;
        const auto& F = splitter_.faces();
        std::vector<int>& ids = fan_ids_;
        ids.clear();
        for (int i = 0; i < c.corner_count; ++i) {
            ids.push_back(hierarchy_.changed_corners[static_cast<std::size_t>(c.first_corner + i)] /
                          3);
        }
        const std::size_t changed = ids.size();
        ids.push_back(c.removed_faces[0]);
        ids.push_back(c.removed_faces[1]);

        // The fan's area before the split: the changed faces with u in v's place (the two new
        // faces had none). Moving v inside the fan cannot change it.
        double fan_area = 0.0, area_before = 0.0, area_after = 0.0;
        std::vector<FanFace>& fan = fan_.faces();
        fan.clear();
        for (std::size_t i = 0; i < ids.size(); ++i) {
            const int f = ids[i];
            int k = 0;
            while (F(f, k) != v) ++k;
            FanFace ff;
            ff.slot = k;
            ff.b = F(f, (k + 1) % 3);
            ff.c = F(f, (k + 2) % 3);
            const Eigen::Vector3d pv = object(v), pb = object(ff.b), pc = object(ff.c);
            const double a = triangle_area(pv, pb, pc);
            area_after += a;
            if (i < changed) {
                area_before += triangle_area(object(u), pb, pc);
                fan_area += spherical_triangle_area(point(u), point(ff.b), point(ff.c));
            }
            ff.area = a;
            const Eigen::Vector3d corners[3] = {pv, pb, pc};
            for (int j = 0; j < 3; ++j) {
                const Eigen::Vector3d x = corners[(j + 1) % 3] - corners[j];
                const Eigen::Vector3d y = corners[(j + 2) % 3] - corners[j];
                const double cross = x.cross(y).norm();
                ff.cot[static_cast<std::size_t>(j)] = cross > 0.0 ? x.dot(y) / cross : 0.0;
            }
            fan.push_back(ff);
        }
        const double level_area = level_area_ + area_after - area_before;
        const double scale = 4.0 * std::numbers::pi / level_area;
        // A face of zero object area (possible on the coarse levels only through rounding)
        // would make log(a / A) infinite; it gets a floor that leaves the others in charge.
        for (FanFace& ff : fan) ff.area = std::max(ff.area * scale, 1e-12 * fan_area);

        // A valid start: the fan's centroid if it is one, else a point near u inside the wedge of
        // the two new faces, moved closer to u until every face is positive.
        Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
        for (const FanFace& ff : fan) centroid += point(ff.b) + point(ff.c);
        Eigen::Vector3d p = centroid.normalized();
        double e = std::numeric_limits<double>::infinity();
        if (fan_.positive(p)) e = fan_.value(p, nullptr, fan_area);
        if (!std::isfinite(e)) {
            const Eigen::Vector3d pu = point(u);
            Eigen::Vector3d d = Eigen::Vector3d::Zero();
            double reach = std::numeric_limits<double>::infinity();
            for (std::size_t i = changed; i < fan.size(); ++i) {
                const Eigen::Vector3d n = point(fan[i].b).cross(point(fan[i].c));
                d += n.normalized();
            }
            for (const FanFace& ff : fan) {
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
                if (fan_.positive(p)) e = fan_.value(p, nullptr, fan_area);
            }
            if (!std::isfinite(e)) {
                return false;
            }
        }
        // A few descent steps on the fan's energy; a step that folds a face is infinite, so it is
        // halved, and p stays valid.
        Eigen::Vector3d g;
        e = fan_.value(p, &g, fan_area);
        for (int step = 0; step < options_.placement_steps; ++step) {
            const double gn = g.norm();
            if (!(gn > 0.0)) break;
            // The first trial moves p by half the fan's mean radius: a point put in beside u
            // must be able to leave it in one step. Folding trials are infinite and halved.
            double radius = 0.0;
            for (const FanFace& ff : fan) radius += (point(ff.b) - p).norm();
            double t = 0.5 * radius / static_cast<double>(fan.size()) / gn;
            bool moved = false;
            // Plain decrease rather than Armijo's: next to a nearly flat face the barrier's
            // gradient is so large (1e31 was seen) that the linear model asks for more decrease
            // than the energy has, and only a step below the face's height, 60 halvings down,
            // would pass.
            for (int halving = 0; halving < 80; ++halving, t *= 0.5) {
                const Eigen::Vector3d q = (p - t * g).normalized();
                Eigen::Vector3d gq;
                const double eq = fan_.value(q, &gq, fan_area);
                if (eq < e && fan_.positive(q)) {
                    p = q;
                    e = eq;
                    g = gq;
                    moved = true;
                    break;
                }
            }
            if (!moved) break;
        }
        points_.row(v) = p.transpose();
        level_area_ = level_area;
        return true;
    }

    const TriMesh& mesh_;
    const CollapseHierarchy& hierarchy_;
    const ProgressiveMapOptions options_;
    VertexSplitter splitter_;
    Vertices points_;
    Fan fan_;
    double level_area_ = 0.0;
    std::vector<int> fan_ids_, level_index_, level_vertices_;
};

}  // namespace

ProgressiveMap progressive_sphere_map(const GenusZeroMesh& mesh,
                                      const ProgressiveMapOptions& options) {
    const auto refuse = [](const std::string& what) {
        throw InvalidArgumentError("progressive_sphere_map: " + what);
    };
    if (!(options.shape_weight >= 0.0)) {
        refuse("shape_weight must be >= 0, not " + std::to_string(options.shape_weight));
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
