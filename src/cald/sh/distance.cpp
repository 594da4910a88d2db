#include "cald/sh/distance.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "cald/core/errors.h"
#include "cald/sh/basis.h"

namespace cald {

SpharmDistance spharm_distance(const SpharmModel& a, const SpharmModel& b, int degree) {
    validate_model(a, "spharm_distance");
    validate_model(b, "spharm_distance");
    if (degree < -1 || degree > 200) {
        throw InvalidArgumentError("spharm_distance: degree must be -1 or in [0, 200], got " +
                                   std::to_string(degree));
    }
    if (degree < 0) degree = std::max(a.degree, b.degree);
    double sum = 0.0;
    for (int k = 0; k < sh_count(degree); ++k) {
        const Eigen::Vector3d ca = k < a.coefficients.rows()
                                       ? Eigen::Vector3d(a.coefficients.row(k).transpose())
                                       : Eigen::Vector3d::Zero();
        const Eigen::Vector3d cb = k < b.coefficients.rows()
                                       ? Eigen::Vector3d(b.coefficients.row(k).transpose())
                                       : Eigen::Vector3d::Zero();
        sum += (ca - cb).squaredNorm();
    }
    SpharmDistance d;
    d.degree = degree;
    d.msd = sum / (4.0 * std::numbers::pi);
    d.rms = std::sqrt(d.msd);
    return d;
}

}  // namespace cald
