#pragma once
// Based on: Praun & Hoppe 2003 (a vertex inside its ring's kernel).
//
// The faces around one vertex of a spherical map, and the descent of that vertex alone on their
// authalic energy (authalic_energy.h): how the coarse-to-fine start (progressive_map.h) puts a
// vertex back after a split and moves the ring of a squeezed one. The descent is BFGS
// (Nocedal & Wright, Numerical Optimization, 2nd ed., ch. 6: eq. 6.17, the first pair scaling
// as eq. 6.20) on the two coordinates of a gnomonic chart.
//
// Each step is refused if it folds a face (by the certificate's orientation test, bijectivity.h,
// with the corners in the order the face stores them) or does not lower the energy, so a vertex
// that starts inside the kernel of its ring stays inside it.

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "cald/core/trimesh.h"

namespace cald::param_detail {

/// One face of the vertex, turned so that the vertex is its first corner.
struct FanFace {
    int b = -1, c = -1;
    int slot = 0;       ///< the vertex's corner in the face as stored, (slot + 1) % 3 is b
    double area = 0.0;  ///< object area, on the scale where the object's total is 4 pi
    std::array<double, 3> cot{};  ///< object cotangents at (v, b, c)
};

class VertexFan {
  public:
    /// \pre points outlives the fan (it is referred to, not copied)
    VertexFan(const Vertices& points, double shape_weight) : points_(&points), mu_(shape_weight) {}

    std::vector<FanFace>& faces() { return faces_; }
    [[nodiscard]] const std::vector<FanFace>& faces() const { return faces_; }

    /// The energy of the faces with the vertex at p, and its gradient in p (tangent to the
    /// sphere); +infinity if a face folds or the faces' area is not `area` (they wrapped round
    /// the sphere).
    double value(const Eigen::Vector3d& p, Eigen::Vector3d* gradient, double area) const;

    /// Every face positively oriented, by the certificate's test in stored corner order: rotated,
    /// a nearly flat triangle can round to the other sign.
    [[nodiscard]] bool positive(const Eigen::Vector3d& p) const;

    /// The smallest ratio of sphere to object area over the faces at p.
    [[nodiscard]] double worst_ratio(const Eigen::Vector3d& p) const;

    /// Sum of the faces' spherical areas at p.
    [[nodiscard]] double spherical_area(const Eigen::Vector3d& p) const;

    /// The point deepest inside the fan's kernel: the unit p that maximises the smallest
    /// p . (b x c) / |b x c| over the faces, the axis of the smallest cap holding their normals
    /// (hemispheres_centre, core/sphere.h: exact for up to 24 faces). A start where the ring's
    /// centroid lies on one of its vertices or edges; check it with positive() (the test in
    /// stored corner order). Zero if none is found.
    [[nodiscard]] Eigen::Vector3d kernel_centre() const;

    /// Up to `steps` quasi-Newton (BFGS) steps from p, whose faces cover `area`, ending sooner
    /// where a step moves p by less than a thousandth of the fan's reach; returns where it
    /// stopped (p itself if p is not valid or no step lowers the energy). With `keep_worst`, a step
    /// must not lower the smallest ratio of sphere to object area either: the energy grows
    /// only as log^2 of a face's ratio, so it may trade one squeezed face for many better ones.
    [[nodiscard]] Eigen::Vector3d descend(Eigen::Vector3d p, double area, int steps,
                                          bool keep_worst = false) const;

  private:
    [[nodiscard]] Eigen::Vector3d point(int v) const { return points_->row(v).transpose(); }

    const Vertices* points_;
    double mu_;
    std::vector<FanFace> faces_;
};

}  // namespace cald::param_detail
