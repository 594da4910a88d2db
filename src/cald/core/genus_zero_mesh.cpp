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

GenusZeroMesh::GenusZeroMesh(TriMesh mesh, const CheckOptions& options) : mesh_(std::move(mesh)) {
    CheckedMesh checked = check_mesh_with_topology(mesh_, options);
    report_ = std::make_shared<MeshReport>(std::move(checked.report));
    if (!report_->can_map_to_sphere) {
        const MeshProblem& first = report_->problems.front();
        throw InvalidMeshError("GenusZeroMesh: " + first.check + ": " + first.message, report_);
    }
    if (report_->orientation == "inward") {
        mesh_.F = reversed(mesh_.F);
        reoriented_ = true;
        topology_ = std::make_shared<const Topology>(mesh_);  // the faces' corners changed
    } else {
        topology_ = std::make_shared<const Topology>(std::move(checked.topology));
    }
    one_rings_ = ordered_one_rings(mesh_, *topology_);
}

Faces GenusZeroMesh::input_faces() const { return reoriented_ ? reversed(mesh_.F) : mesh_.F; }

}  // namespace cald
