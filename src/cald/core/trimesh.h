#pragma once
// The triangle mesh every stage of cald passes along: plain arrays, as libigl and numpy use them.

#include <Eigen/Core>

namespace cald {

/// #V by 3 vertex positions, one row per vertex.
using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3>;
/// #F by 3 zero-based vertex indices, one row per triangle, counter-clockwise seen from outside.
using Faces = Eigen::Matrix<int, Eigen::Dynamic, 3>;

/// A triangle mesh as plain data. Nothing is guaranteed about it: check_mesh() says what it is,
/// and GenusZeroMesh is the type that carries the guarantee the mapping code needs.
struct TriMesh {
    Vertices V;
    Faces F;

    [[nodiscard]] Eigen::Index num_vertices() const { return V.rows(); }
    [[nodiscard]] Eigen::Index num_faces() const { return F.rows(); }
};

}  // namespace cald
