// Constrained elastic surface nets (Gibson 1998, Section 2): relaxation in index space, where
// each cell is the unit cube around a voxel corner, then the grid's affine.

#include "cald/volume/surface_nets.h"

#include <algorithm>
#include <string>

#include "cald/core/errors.h"
#include "cald/core/topology.h"

namespace cald {

TriMesh surface_nets(const VoxelSurface& surface, const VoxelGrid& grid,
                     const SurfaceNetsOptions& options) {
    if (options.iterations < 0)
        throw InvalidArgumentError("surface_nets: iterations is " +
                                   std::to_string(options.iterations) + ", it must be >= 0");
    if (!(options.relaxation > 0.0 && options.relaxation <= 1.0))
        throw InvalidArgumentError("surface_nets: relaxation is " +
                                   std::to_string(options.relaxation) + ", it must lie in (0, 1]");
    if (!(options.cell_extent > 0.0 && options.cell_extent <= 0.5))
        throw InvalidArgumentError("surface_nets: cell_extent is " +
                                   std::to_string(options.cell_extent) +
                                   " voxels, it must lie in (0, 0.5]");
    if (!(options.separation >= 0.0 && options.separation < options.cell_extent))
        throw InvalidArgumentError("surface_nets: separation is " +
                                   std::to_string(options.separation) +
                                   " voxels, it must lie in [0, cell_extent)");
    const Eigen::Index nv = surface.mesh.V.rows();
    if (surface.index_points.rows() != nv || surface.anchors.rows() != nv ||
        surface.separations.rows() != nv)
        throw InvalidArgumentError("surface_nets: the surface has " + std::to_string(nv) +
                                   " vertices but " + std::to_string(surface.index_points.rows()) +
                                   " index points; pass a VoxelSurface as voxel_surface made it");

    const Topology topology(surface.mesh);
    const Adjacency& neighbours = topology.vertex_neighbors();
    Eigen::Matrix<double, Eigen::Dynamic, 3> p = surface.index_points, next(nv, 3);
    const double h = options.cell_extent;
    const auto constrain = [&](Eigen::Index v, Eigen::RowVector3d x) {
        const Eigen::RowVector3d anchor = surface.anchors.row(v);
        for (int a = 0; a < 3; ++a) x[a] = std::clamp(x[a], anchor[a] - h, anchor[a] + h);
        const Eigen::RowVector3d n = surface.separations.row(v);
        if (n.squaredNorm() > 0.0) {
            // Half-space of the vertex's own part: (x - anchor) . n >= separation. Projecting
            // onto it and then back into the cube could leave it again only at the cube's
            // faces, where the half-space boundary is well inside for unit n along a diagonal.
            const double depth = (x - anchor).dot(n);
            if (depth < options.separation) x += (options.separation - depth) * n;
            for (int a = 0; a < 3; ++a) x[a] = std::clamp(x[a], anchor[a] - h, anchor[a] + h);
        }
        return x;
    };
    for (int it = 0; it < options.iterations; ++it) {
        for (Eigen::Index v = 0; v < nv; ++v) {
            const auto ring = neighbours[static_cast<std::size_t>(v)];
            Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
            for (const int w : ring) mean += p.row(w);
            mean /= static_cast<double>(std::max<std::size_t>(ring.size(), 1));
            next.row(v) = constrain(v, p.row(v) + options.relaxation * (mean - p.row(v)));
        }
        p.swap(next);
    }
    TriMesh out;
    out.F = surface.mesh.F;
    out.V.resize(nv, 3);
    for (Eigen::Index v = 0; v < nv; ++v)
        out.V.row(v) = grid.to_world(p.row(v).transpose()).transpose();
    return out;
}

}  // namespace cald
