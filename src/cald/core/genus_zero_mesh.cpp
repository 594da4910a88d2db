#include "cald/core/genus_zero_mesh.h"

#include "cald/core/errors.h"

namespace cald {
namespace {

Faces reversed(const Faces& faces) {
    Faces out = faces;
    out.col(1) = faces.col(2);
    out.col(2) = faces.col(1);
    return out;
}

}  // namespace

GenusZeroMesh::GenusZeroMesh(TriMesh mesh, const CheckOptions& options)
    : mesh_(std::move(mesh)), report_(std::make_shared<MeshReport>(check_mesh(mesh_, options))) {
    if (!report_->can_map_to_sphere) {
        const MeshProblem& first = report_->problems.front();
        throw InvalidMeshError("GenusZeroMesh: " + first.check + ": " + first.message, report_);
    }
    if (report_->orientation == "inward") {
        mesh_.F = reversed(mesh_.F);
        reoriented_ = true;
    }
    topology_ = std::make_shared<const Topology>(mesh_);
    one_rings_ = ordered_one_rings(mesh_, *topology_);
}

Faces GenusZeroMesh::input_faces() const { return reoriented_ ? reversed(mesh_.F) : mesh_.F; }

}  // namespace cald
