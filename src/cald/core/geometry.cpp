#include "cald/core/geometry.h"

#include <Eigen/Geometry>
#include <algorithm>

namespace cald {
namespace {

Eigen::Vector3d corner(const TriMesh& m, Eigen::Index f, int k) {
    return m.V.row(m.F(f, k)).transpose();
}

Eigen::Vector3d doubled_area_vector(const TriMesh& m, Eigen::Index f) {
    const Eigen::Vector3d a = corner(m, f, 0);
    return (corner(m, f, 1) - a).cross(corner(m, f, 2) - a);
}

}  // namespace

Eigen::VectorXd face_areas(const TriMesh& mesh) {
    Eigen::VectorXd areas(mesh.num_faces());
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        areas(f) = 0.5 * doubled_area_vector(mesh, f).norm();
    }
    return areas;
}

Eigen::VectorXd lumped_vertex_areas(const TriMesh& mesh) {
    return lumped_vertex_areas(mesh, face_areas(mesh));
}

Eigen::VectorXd lumped_vertex_areas(const TriMesh& mesh, const Eigen::VectorXd& face_area) {
    Eigen::VectorXd lumped = Eigen::VectorXd::Zero(mesh.num_vertices());
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        const double third = face_area(f) / 3.0;
        for (int k = 0; k < 3; ++k) lumped(mesh.F(f, k)) += third;
    }
    return lumped;
}

Eigen::Matrix<double, Eigen::Dynamic, 3> face_normals(const TriMesh& mesh) {
    Eigen::Matrix<double, Eigen::Dynamic, 3> normals(mesh.num_faces(), 3);
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        const Eigen::Vector3d n = doubled_area_vector(mesh, f);
        const double len = n.norm();
        normals.row(f) = len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
    }
    return normals;
}

Eigen::Matrix<double, Eigen::Dynamic, 3> vertex_normals(const TriMesh& mesh) {
    Eigen::Matrix<double, Eigen::Dynamic, 3> normals =
        Eigen::Matrix<double, Eigen::Dynamic, 3>::Zero(mesh.num_vertices(), 3);
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        const Eigen::RowVector3d n = doubled_area_vector(mesh, f).transpose();
        for (int k = 0; k < 3; ++k) normals.row(mesh.F(f, k)) += n;
    }
    for (Eigen::Index v = 0; v < normals.rows(); ++v) {
        const double len = normals.row(v).norm();
        if (len > 0.0) normals.row(v) /= len;
    }
    return normals;
}

double surface_area(const TriMesh& mesh) { return face_areas(mesh).sum(); }

double signed_volume(const TriMesh& mesh) {
    double six_volume = 0.0;
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        six_volume += corner(mesh, f, 0).dot(corner(mesh, f, 1).cross(corner(mesh, f, 2)));
    }
    return six_volume / 6.0;
}

Eigen::Matrix<double, Eigen::Dynamic, 3> face_edge_lengths(const TriMesh& mesh) {
    Eigen::Matrix<double, Eigen::Dynamic, 3> lengths(mesh.num_faces(), 3);
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k) {
            lengths(f, k) = (corner(mesh, f, (k + 1) % 3) - corner(mesh, f, k)).norm();
        }
    }
    return lengths;
}

double corner_cotangent(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& r) {
    const Eigen::Vector3d x = q - p, y = r - p;
    return x.dot(y) / x.cross(y).norm();
}

Eigen::Matrix<double, Eigen::Dynamic, 3> corner_cotangents(const TriMesh& mesh) {
    Eigen::Matrix<double, Eigen::Dynamic, 3> cot(mesh.num_faces(), 3);
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k) {
            cot(f, k) = corner_cotangent(corner(mesh, f, k), corner(mesh, f, (k + 1) % 3),
                                         corner(mesh, f, (k + 2) % 3));
        }
    }
    return cot;
}

Eigen::Vector3d surface_centroid(const TriMesh& mesh) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double total = 0.0;
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        const double area = 0.5 * doubled_area_vector(mesh, f).norm();
        sum += area * (corner(mesh, f, 0) + corner(mesh, f, 1) + corner(mesh, f, 2)) / 3.0;
        total += area;
    }
    return total > 0.0 ? Eigen::Vector3d(sum / total) : Eigen::Vector3d::Zero();
}

double bounding_box_diagonal(const TriMesh& mesh) {
    if (mesh.num_vertices() == 0) return 0.0;
    return (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
}

double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    // The projection onto the plane if it falls inside, else the nearest of the three edges.
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.squaredNorm() > 0.0) {
        const Eigen::Vector3d q = p - n.dot(p - a) / n.squaredNorm() * n;
        const auto inside = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
            return (v - u).cross(q - u).dot(n) >= 0.0;
        };
        if (inside(a, b) && inside(b, c) && inside(c, a)) return (p - q).norm();
    }
    const auto segment = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
        const double length = (v - u).squaredNorm();
        const double t = length > 0.0 ? std::clamp((p - u).dot(v - u) / length, 0.0, 1.0) : 0.0;
        return (p - (u + t * (v - u))).norm();
    };
    return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

}  // namespace cald
