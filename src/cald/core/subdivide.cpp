#include "cald/core/subdivide.h"

#include <algorithm>
#include <string>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/core/topology.h"

namespace cald {

TriMesh subdivide_midpoint(const TriMesh& mesh) {
    const Topology topology(mesh);
    const Eigen::Index nv = mesh.num_vertices(), ne = topology.num_edges(), nf = mesh.num_faces();
    TriMesh out;
    out.V.resize(nv + ne, 3);
    out.V.topRows(nv) = mesh.V;
    for (Eigen::Index e = 0; e < ne; ++e) {
        out.V.row(nv + e) =
            0.5 * (mesh.V.row(topology.edges()(e, 0)) + mesh.V.row(topology.edges()(e, 1)));
    }
    out.F.resize(4 * nf, 3);
    for (Eigen::Index f = 0; f < nf; ++f) {
        const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
        // face_edges(f, k) joins corner k and corner k + 1.
        const int ab = static_cast<int>(nv) + topology.face_edges()(f, 0);
        const int bc = static_cast<int>(nv) + topology.face_edges()(f, 1);
        const int ca = static_cast<int>(nv) + topology.face_edges()(f, 2);
        out.F.row(4 * f + 0) << a, ab, ca;
        out.F.row(4 * f + 1) << b, bc, ab;
        out.F.row(4 * f + 2) << c, ca, bc;
        out.F.row(4 * f + 3) << ab, bc, ca;
    }
    return out;
}

TriMesh refine_mesh(const TriMesh& mesh, double max_edge, Eigen::Index min_vertices,
                    int max_passes) {
    if (!(max_edge > 0.0)) {
        throw InvalidArgumentError("refine_mesh: max_edge must be positive, got " +
                                   std::to_string(max_edge));
    }
    TriMesh out = mesh;
    for (int pass = 0; pass < max_passes; ++pass) {
        const double longest = out.num_faces() > 0 ? face_edge_lengths(out).maxCoeff() : 0.0;
        if (longest <= max_edge && out.num_vertices() >= min_vertices) break;
        out = subdivide_midpoint(out);
    }
    return out;
}

}  // namespace cald
