// Taubin 1995, Section 4 (the lambda|mu algorithm) with umbrella weights.

#include "cald/volume/smooth.h"

#include <string>

#include "cald/core/errors.h"
#include "cald/core/topology.h"

namespace cald {
namespace {

void laplacian_step(const Adjacency& neighbours, const Vertices& from, Vertices& to,
                    double factor) {
    for (Eigen::Index v = 0; v < from.rows(); ++v) {
        const auto ring = neighbours[static_cast<std::size_t>(v)];
        if (ring.empty()) {
            to.row(v) = from.row(v);
            continue;
        }
        Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
        for (const int w : ring) mean += from.row(w);
        mean /= static_cast<double>(ring.size());
        to.row(v) = from.row(v) + factor * (mean - from.row(v));
    }
}

}  // namespace

TriMesh taubin_smooth(const TriMesh& mesh, const TaubinOptions& options) {
    if (options.iterations < 0)
        throw InvalidArgumentError("taubin_smooth: iterations is " +
                                   std::to_string(options.iterations) + ", it must be >= 0");
    if (!(options.lambda > 0.0 && options.lambda < 1.0))
        throw InvalidArgumentError("taubin_smooth: lambda is " + std::to_string(options.lambda) +
                                   ", it must lie in (0, 1)");
    if (!(options.mu < -options.lambda && options.mu > -1.0))
        throw InvalidArgumentError("taubin_smooth: mu is " + std::to_string(options.mu) +
                                   ", it must lie in (-1, -lambda)");
    TriMesh out = mesh;
    if (options.iterations == 0) return out;
    const Topology topology(mesh);
    const Adjacency& neighbours = topology.vertex_neighbors();
    Vertices scratch(mesh.V.rows(), 3);
    for (int it = 0; it < options.iterations; ++it) {
        laplacian_step(neighbours, out.V, scratch, options.lambda);
        laplacian_step(neighbours, scratch, out.V, options.mu);
    }
    return out;
}

}  // namespace cald
