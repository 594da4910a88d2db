#pragma once
// GenusZeroMesh: the only input the mapping code accepts. It can be made only from a mesh that
// passed check_mesh, so "this mesh is closed, manifold, connected, genus zero and consistently
// oriented" is a fact of the type, not a convention of the caller.

#include <memory>

#include "cald/core/check.h"
#include "cald/core/topology.h"
#include "cald/core/trimesh.h"

namespace cald {

class GenusZeroMesh {
  public:
    /// Checks the mesh; a mesh that faces inward is accepted and its faces reversed.
    /// \throw InvalidMeshError (with the report attached) if any check fails
    explicit GenusZeroMesh(TriMesh mesh, const CheckOptions& options = {});

    /// The mesh with faces counter-clockwise seen from outside (positive volume).
    [[nodiscard]] const TriMesh& mesh() const { return mesh_; }
    [[nodiscard]] const Topology& topology() const { return *topology_; }
    [[nodiscard]] const OrderedOneRings& one_rings() const { return one_rings_; }
    [[nodiscard]] const MeshReport& report() const { return *report_; }
    /// True when the input faced inward and its faces were reversed.
    [[nodiscard]] bool reoriented() const { return reoriented_; }
    /// The faces as the input gave them (reversed back if reoriented()).
    [[nodiscard]] Faces input_faces() const;

  private:
    TriMesh mesh_;
    std::shared_ptr<const MeshReport> report_;
    std::shared_ptr<const Topology> topology_;
    OrderedOneRings one_rings_;
    bool reoriented_ = false;
};

}  // namespace cald
