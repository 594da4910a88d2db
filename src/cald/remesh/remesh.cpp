#include "cald/remesh/remesh.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <string>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"

namespace cald {

Remeshed remesh(const TriMesh& object, const Vertices& sphere, const TriMesh& template_sphere) {
    if (object.num_vertices() != sphere.rows()) {
        throw InvalidArgumentError("remesh: the object has " +
                                   std::to_string(object.num_vertices()) +
                                   " vertices but its map " + std::to_string(sphere.rows()) +
                                   "; the sphere must be the map of this mesh, vertex for vertex");
    }
    const SphereLocator locator(sphere, object.F);
    Remeshed out;
    out.hits = locator.locate_all(template_sphere.V);
    out.mesh.F = template_sphere.F;
    out.mesh.V.resize(template_sphere.num_vertices(), 3);
    for (std::size_t i = 0; i < out.hits.size(); ++i) {
        out.mesh.V.row(static_cast<Eigen::Index>(i)) = inverse_map(object, out.hits[i]).transpose();
    }
    return out;
}

Remeshed remesh_icosphere(const TriMesh& object, const Vertices& sphere, int level) {
    if (level < 0 || level > 10) {
        throw InvalidArgumentError("remesh_icosphere: level must be in [0, 10], got " +
                                   std::to_string(level));
    }
    return remesh(object, sphere, icosphere(level));
}

Vertices rigid_align(const Vertices& moving, const Vertices& fixed) {
    if (moving.rows() != fixed.rows()) {
        throw InvalidArgumentError("rigid_align: " + std::to_string(moving.rows()) + " and " +
                                   std::to_string(fixed.rows()) +
                                   " vertices: the meshes must correspond vertex for vertex");
    }
    if (moving.rows() == 0) return moving;
    const Eigen::RowVector3d cm = moving.colwise().mean(), cf = fixed.colwise().mean();
    const Eigen::Matrix3d h = (moving.rowwise() - cm).transpose() * (fixed.rowwise() - cf);
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    // Kabsch: R = V diag(1, 1, d) U^T, with d fixing a reflection into a rotation.
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
    Vertices out = ((moving.rowwise() - cm) * r.transpose()).rowwise() + cf;
    return out;
}

std::vector<TriMesh> morph(const TriMesh& a, const TriMesh& b, int frames, bool align) {
    if (frames < 2) {
        throw InvalidArgumentError("morph: need at least 2 frames (the two inputs), got " +
                                   std::to_string(frames));
    }
    if (a.num_vertices() != b.num_vertices() || a.F.rows() != b.F.rows() || a.F != b.F) {
        throw InvalidArgumentError("morph: the two meshes do not share connectivity (" +
                                   std::to_string(a.num_vertices()) + " and " +
                                   std::to_string(b.num_vertices()) +
                                   " vertices); remesh both on the same template first");
    }
    const Vertices target = align ? rigid_align(b.V, a.V) : b.V;
    std::vector<TriMesh> out(static_cast<std::size_t>(frames));
    for (int i = 0; i < frames; ++i)
        out[static_cast<std::size_t>(i)] = morph_frame(a, target, i, frames);
    return out;
}

TriMesh morph_frame(const TriMesh& a, const Vertices& target, int index, int frames) {
    if (frames < 2 || index < 0 || index >= frames || target.rows() != a.num_vertices()) {
        throw InvalidArgumentError("morph_frame: frame " + std::to_string(index) + " of " +
                                   std::to_string(frames) + " with " +
                                   std::to_string(target.rows()) + " target vertices for " +
                                   std::to_string(a.num_vertices()));
    }
    TriMesh m;
    m.F = a.F;
    if (index == 0) {
        m.V = a.V;
    } else if (index == frames - 1) {
        m.V = target;
    } else {
        const double t = static_cast<double>(index) / (frames - 1);
        m.V = (1.0 - t) * a.V + t * target;
    }
    return m;
}

}  // namespace cald
