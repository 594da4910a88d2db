// Based on: the degree argument of branched coverings (Riemann-Hurwitz), as stated in
// bijectivity.h; orientation by the cancellation-free triple product of core/sphere.h.

#include "cald/param/bijectivity.h"

#include <cmath>
#include <numbers>

#include "cald/core/sphere.h"

namespace cald {

MapCertificate certify_spherical_map(const Faces& faces, const Vertices& points) {
    MapCertificate c;
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
        const Eigen::Vector3d a = points.row(faces(f, 0)).transpose();
        const Eigen::Vector3d b = points.row(faces(f, 1)).transpose();
        const Eigen::Vector3d p = points.row(faces(f, 2)).transpose();
        if (!(spherical_orientation(a, b, p) > 0.0)) {
            if (c.folded_faces++ == 0) c.first_folded = f;
        }
        c.total_area += spherical_triangle_area(a, b, p);
    }
    const double turns = c.total_area / (4.0 * std::numbers::pi);
    c.degree = std::isfinite(turns) ? std::lround(turns) : 0;
    return c;
}

}  // namespace cald
