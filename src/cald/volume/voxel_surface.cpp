// The (6,26) voxel-face surface; see voxel_surface.h for what it is and why. Index space here
// is the cropped box: voxel centres at integers, voxel corners at half-integers, a corner stored
// by the integer index of the voxel above it (corner (ci, cj, ck) is at (ci, cj, ck) - 0.5).

#include "cald/volume/voxel_surface.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_map>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "cald/core/errors.h"
#include "cald/volume/select.h"

namespace cald {
namespace {

using Int3 = std::array<int, 3>;

Int3 unit(int axis, int sign) {
    Int3 u{0, 0, 0};
    u[axis] = sign;
    return u;
}
Int3 add(const Int3& a, const Int3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Int3 negate(const Int3& a) { return {-a[0], -a[1], -a[2]}; }

/// A boundary face: the object voxel it belongs to and its outward direction (axis 2 + sign).
struct Face {
    Int3 voxel;
    int dir;  ///< 2 * axis + (sign > 0)
    [[nodiscard]] int axis() const { return dir / 2; }
    [[nodiscard]] int sign() const { return dir % 2 == 1 ? 1 : -1; }
};

int direction_of(const Int3& d) {
    for (int a = 0; a < 3; ++a)
        if (d[a] != 0) return 2 * a + (d[a] > 0);
    return -1;
}

class Builder {
  public:
    explicit Builder(const BinaryMask& m) : mask_(m), g_(m.grid) {}

    [[nodiscard]] bool inside(const Int3& p) const {
        return g_.contains(p[0], p[1], p[2]) && mask_.inside[g_.index(p[0], p[1], p[2])] != 0;
    }
    [[nodiscard]] std::int64_t key(const Int3& voxel, int dir) const {
        return g_.index(voxel[0], voxel[1], voxel[2]) * 6 + dir;
    }
    [[nodiscard]] std::int64_t corner_key(const Int3& c) const {
        return c[0] + std::int64_t{g_.size[0] + 1} * (c[1] + std::int64_t{g_.size[1] + 1} * c[2]);
    }

    void collect_faces() {
        for (int k = 0; k < g_.size[2]; ++k)
            for (int j = 0; j < g_.size[1]; ++j)
                for (int i = 0; i < g_.size[0]; ++i) {
                    const Int3 v{i, j, k};
                    if (!inside(v)) continue;
                    for (int dir = 0; dir < 6; ++dir) {
                        const Int3 d = unit(dir / 2, dir % 2 == 1 ? 1 : -1);
                        if (inside(add(v, d))) continue;
                        faces_.push_back({v, dir});
                        keys_.push_back(key(v, dir));  // increasing: voxels, then directions
                    }
                }
    }

    [[nodiscard]] std::size_t find(const Int3& voxel, int dir) const {
        const std::int64_t k = key(voxel, dir);
        const auto it = std::lower_bound(keys_.begin(), keys_.end(), k);
        if (it == keys_.end() || *it != k)
            throw NumericalError("voxel_surface: internal error: a partner face is missing");
        return static_cast<std::size_t>(it - keys_.begin());
    }

    /// The four corners of a face, counter-clockwise seen from outside.
    [[nodiscard]] std::array<Int3, 4> corners(const Face& f) const {
        const int a = f.axis(), b = (a + 1) % 3, c = (a + 2) % 3;
        static constexpr int plus[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        static constexpr int minus[4][2] = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
        const auto& order = f.sign() > 0 ? plus : minus;
        std::array<Int3, 4> out{};
        for (int n = 0; n < 4; ++n) {
            Int3 p = f.voxel;
            p[a] += f.sign() > 0 ? 1 : 0;
            p[b] += order[n][0];
            p[c] += order[n][1];
            out[n] = p;
        }
        return out;
    }

    /// Across edge `e` (corners e, e+1) of face f: the face that continues the surface, and
    /// whether the edge has four faces. (6,26): object voxels diagonal across an edge are kept
    /// apart, so each keeps its own pair of faces there.
    [[nodiscard]] std::pair<std::size_t, bool> partner(std::size_t fi, int e) const {
        const Face& f = faces_[fi];
        const auto cs = corners(f);
        const Int3& p = cs[e];
        const Int3& q = cs[(e + 1) % 4];
        const int a = f.axis();
        // The side of the square the edge lies on: the coordinate other than a that p and q share
        // and that equals the voxel's (side -1) or the voxel's + 1 (side +1).
        Int3 s{0, 0, 0};
        for (int x = 0; x < 3; ++x) {
            if (x == a || p[x] != q[x]) continue;
            s[x] = p[x] == f.voxel[x] ? -1 : 1;
        }
        const Int3 d = unit(a, f.sign());
        const Int3 beside = add(f.voxel, s);
        const Int3 across = add(beside, d);
        if (inside(across)) {
            if (inside(beside)) return {find(across, direction_of(negate(s))), false};
            return {find(f.voxel, direction_of(s)), true};
        }
        if (inside(beside)) return {find(beside, f.dir), false};
        return {find(f.voxel, direction_of(s)), false};
    }

    const BinaryMask& mask_;
    const VoxelGrid& g_;
    std::vector<Face> faces_;
    std::vector<std::int64_t> keys_;
};

struct UnionFind {
    std::vector<std::int64_t> parent;
    explicit UnionFind(std::size_t n) : parent(n) {
        std::iota(parent.begin(), parent.end(), std::int64_t{0});
    }
    std::int64_t root(std::int64_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void unite(std::int64_t a, std::int64_t b) {
        a = root(a);
        b = root(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
};

Eigen::Vector3d corner_point(const Int3& c) {
    return Eigen::Vector3d(c[0] - 0.5, c[1] - 0.5, c[2] - 0.5);
}
Eigen::Vector3d voxel_point(const Int3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

}  // namespace

VoxelSurface voxel_surface(const BinaryMask& input, const VoxelSurfaceOptions& options) {
    if (static_cast<std::int64_t>(input.inside.size()) != input.grid.num_voxels())
        throw InvalidArgumentError("voxel_surface: the mask has " +
                                   std::to_string(input.inside.size()) + " voxels, its grid " +
                                   std::to_string(input.grid.num_voxels()));
    if (!(options.split_offset >= 0.0 && options.split_offset <= 0.25))
        throw InvalidArgumentError("voxel_surface: split_offset is " +
                                   std::to_string(options.split_offset) +
                                   " voxels; it must lie in [0, 0.25]");
    const Eigen::Matrix3d linear = input.grid.index_to_world.topLeftCorner<3, 3>();
    const double det = linear.determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-300)
        throw InvalidArgumentError("voxel_surface: the image's affine is singular (determinant " +
                                   std::to_string(det) + "); its voxels have no volume");

    const CroppedMask crop = crop_to_object(input, 1);
    Builder b(crop.mask);
    b.collect_faces();
    const std::size_t nf = b.faces_.size();

    // Link the corners of faces that continue each other across an edge: each class of
    // (face, corner) pairs is one vertex.
    UnionFind uf(4 * nf);
    std::vector<std::array<std::int64_t, 4>> partner_of(nf);
    std::vector<std::array<bool, 4>> ambiguous(nf);
    std::vector<std::array<Int3, 4>> corner_of(nf);
    for (std::size_t f = 0; f < nf; ++f) corner_of[f] = b.corners(b.faces_[f]);
    const auto slot_of = [&](std::size_t f, const Int3& c) {
        for (int n = 0; n < 4; ++n)
            if (corner_of[f][n] == c) return n;
        throw NumericalError("voxel_surface: internal error: partner faces share no corner");
    };
    for (std::size_t f = 0; f < nf; ++f)
        for (int e = 0; e < 4; ++e) {
            const auto [g, four] = b.partner(f, e);
            partner_of[f][e] = static_cast<std::int64_t>(g);
            ambiguous[f][e] = four;
            for (const int n : {e, (e + 1) % 4})
                uf.unite(4 * static_cast<std::int64_t>(f) + n,
                         4 * static_cast<std::int64_t>(g) + slot_of(g, corner_of[f][n]));
        }

    VoxelSurface out;
    out.voxel_faces = static_cast<std::int64_t>(nf);
    std::vector<Eigen::Vector3d> points, anchors, separations;
    std::vector<std::int64_t> vertex_of_node(4 * nf, -1);
    std::vector<Eigen::Vector3d> pull;  // per corner vertex: sum of directions to its voxels
    for (std::size_t node = 0; node < 4 * nf; ++node) {
        const std::int64_t r = uf.root(static_cast<std::int64_t>(node));
        if (vertex_of_node[r] < 0) {
            vertex_of_node[r] = static_cast<std::int64_t>(points.size());
            const Eigen::Vector3d c = corner_point(corner_of[node / 4][node % 4]);
            points.push_back(c);
            anchors.push_back(c);
            separations.push_back(Eigen::Vector3d::Zero());
            pull.push_back(Eigen::Vector3d::Zero());
        }
        const std::int64_t v = vertex_of_node[node] = vertex_of_node[r];
        pull[v] += voxel_point(b.faces_[node / 4].voxel) - anchors[v];
    }

    // Corners with several copies: move each into its own part.
    {
        std::vector<std::pair<std::int64_t, std::int64_t>> by_corner;  // (corner key, vertex)
        by_corner.reserve(4 * nf);
        for (std::size_t node = 0; node < 4 * nf; ++node)
            by_corner.emplace_back(b.corner_key(corner_of[node / 4][node % 4]),
                                   vertex_of_node[node]);
        std::sort(by_corner.begin(), by_corner.end());
        by_corner.erase(std::unique(by_corner.begin(), by_corner.end()), by_corner.end());
        for (std::size_t i = 0; i < by_corner.size();) {
            std::size_t j = i;
            while (j < by_corner.size() && by_corner[j].first == by_corner[i].first) ++j;
            if (j - i > 1) {
                ++out.split_corners;
                for (std::size_t t = i; t < j; ++t) {
                    const std::int64_t v = by_corner[t].second;
                    const Eigen::Vector3d dir = pull[v].normalized();
                    separations[v] = dir;
                    points[v] += options.split_offset * dir;
                }
            }
            i = j;
        }
    }

    // Edges with four faces: one midpoint per object voxel's pair of faces.
    std::vector<std::array<std::int64_t, 4>> midpoint(nf, {-1, -1, -1, -1});
    for (std::size_t f = 0; f < nf; ++f)
        for (int e = 0; e < 4; ++e) {
            if (!ambiguous[f][e] || midpoint[f][e] >= 0) continue;
            const auto g = static_cast<std::size_t>(partner_of[f][e]);
            const Int3& p = corner_of[f][e];
            const Int3& q = corner_of[f][(e + 1) % 4];
            const Eigen::Vector3d mid = 0.5 * (corner_point(p) + corner_point(q));
            const Eigen::Vector3d dir = (voxel_point(b.faces_[f].voxel) - mid).normalized();
            const auto id = static_cast<std::int64_t>(points.size());
            points.push_back(mid + options.split_offset * dir);
            anchors.push_back(mid);
            separations.push_back(dir);
            midpoint[f][e] = id;
            // The partner walks the same edge the other way round.
            const int gp = slot_of(g, q);
            if (corner_of[g][(gp + 1) % 4] != p)
                throw NumericalError("voxel_surface: internal error: partner edge mismatch");
            midpoint[g][gp] = id;
            ++out.split_edges;
        }
    out.split_edges /= 2;  // each such edge carries two pairs

    // Corners whose 2x2x2 block has exactly two background voxels, at opposite corners of the
    // block: under (6,26) the background passes through the corner point, so the surface there
    // is a short tube, the six side faces of a small octahedron around the corner, instead of
    // two cones that touch (which would close a tunnel that the mask has).
    struct Tube {
        std::array<int, 6> q{};  ///< vertex on the edge from the corner along 2 axis + (sign > 0)
        Int3 open{};             ///< sign vector of one of the two background octants
    };
    std::unordered_map<std::int64_t, Tube> tubes;
    {
        std::vector<std::int64_t> seen;
        seen.reserve(4 * nf);
        for (std::size_t node = 0; node < 4 * nf; ++node)
            seen.push_back(b.corner_key(corner_of[node / 4][node % 4]));
        std::sort(seen.begin(), seen.end());
        seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
        const std::int64_t sx = b.g_.size[0] + 1, sy = b.g_.size[1] + 1;
        for (const std::int64_t key : seen) {
            const Int3 c{static_cast<int>(key % sx), static_cast<int>(key / sx % sy),
                         static_cast<int>(key / (sx * sy))};
            int background = 0;
            Int3 first{};
            bool opposite = false;
            for (int o = 0; o < 8; ++o) {
                const Int3 off{o & 1, (o >> 1) & 1, (o >> 2) & 1};
                const Int3 voxel{c[0] - 1 + off[0], c[1] - 1 + off[1], c[2] - 1 + off[2]};
                if (b.inside(voxel)) continue;
                const Int3 sign{2 * off[0] - 1, 2 * off[1] - 1, 2 * off[2] - 1};
                if (background == 0) first = sign;
                if (background == 1) opposite = sign == negate(first);
                ++background;
            }
            if (background != 2 || !opposite) continue;
            Tube t;
            t.open = first;
            const Eigen::Vector3d centre = corner_point(c);
            for (int d = 0; d < 6; ++d) {
                Eigen::Vector3d dir = Eigen::Vector3d::Zero();
                dir[d / 2] = d % 2 == 1 ? 1.0 : -1.0;
                t.q[d] = static_cast<int>(points.size());
                points.push_back(centre + 0.25 * dir);
                anchors.push_back(centre);
                separations.push_back(dir);
            }
            tubes.emplace(key, t);
        }
        out.tube_corners = static_cast<std::int64_t>(tubes.size());
    }

    std::vector<Eigen::Vector3i> triangles;
    triangles.reserve(2 * nf);
    for (const auto& [key, t] : tubes) {
        const std::int64_t sx = b.g_.size[0] + 1, sy = b.g_.size[1] + 1;
        const Eigen::Vector3d centre =
            corner_point({static_cast<int>(key % sx), static_cast<int>(key / sx % sy),
                          static_cast<int>(key / (sx * sy))});
        for (int o = 0; o < 8; ++o) {
            const Int3 sign{(o & 1) ? 1 : -1, (o & 2) ? 1 : -1, (o & 4) ? 1 : -1};
            if (sign == t.open || sign == negate(t.open)) continue;
            int v[3];
            for (int a = 0; a < 3; ++a) v[a] = t.q[2 * a + (sign[a] > 0)];
            // The face of octant `sign` is object on the outside and background at the
            // corner, so its normal points towards the corner.
            const Eigen::Vector3d n =
                (points[v[1]] - points[v[0]]).cross(points[v[2]] - points[v[0]]);
            const Eigen::Vector3d towards =
                centre - (points[v[0]] + points[v[1]] + points[v[2]]) / 3.0;
            if (n.dot(towards) > 0)
                triangles.emplace_back(v[0], v[1], v[2]);
            else
                triangles.emplace_back(v[0], v[2], v[1]);
        }
    }
    const auto tube_vertex = [&](const Int3& corner, const Int3& towards) {
        const Tube& t = tubes.at(b.corner_key(corner));
        for (int a = 0; a < 3; ++a)
            if (towards[a] != corner[a]) return t.q[2 * a + (towards[a] > corner[a])];
        throw NumericalError("voxel_surface: internal error: a tube edge has no direction");
    };
    for (std::size_t f = 0; f < nf; ++f) {
        std::array<int, 4> c{};
        for (int n = 0; n < 4; ++n) c[n] = static_cast<int>(vertex_of_node[4 * f + n]);
        std::array<bool, 4> at_tube{};
        for (int n = 0; n < 4; ++n)
            at_tube[n] = !tubes.empty() && tubes.count(b.corner_key(corner_of[f][n])) > 0;
        const bool plain = std::all_of(midpoint[f].begin(), midpoint[f].end(),
                                       [](std::int64_t m) { return m < 0; }) &&
                           std::none_of(at_tube.begin(), at_tube.end(), [](bool x) { return x; });
        if (plain) {
            triangles.emplace_back(c[0], c[1], c[2]);
            triangles.emplace_back(c[0], c[2], c[3]);
            continue;
        }
        const auto centre = static_cast<int>(points.size());
        Eigen::Vector3d mid = Eigen::Vector3d::Zero();
        for (int n = 0; n < 4; ++n) mid += corner_point(corner_of[f][n]) / 4.0;
        points.push_back(mid);
        anchors.push_back(mid);
        separations.push_back(Eigen::Vector3d::Zero());
        std::vector<int> ring;
        for (int n = 0; n < 4; ++n) {
            if (at_tube[n]) {
                // The corner itself is open: the face ends on the tube's two edge vertices.
                ring.push_back(tube_vertex(corner_of[f][n], corner_of[f][(n + 3) % 4]));
                ring.push_back(tube_vertex(corner_of[f][n], corner_of[f][(n + 1) % 4]));
            } else {
                ring.push_back(c[n]);
            }
            if (midpoint[f][n] >= 0) ring.push_back(static_cast<int>(midpoint[f][n]));
        }
        for (std::size_t t = 0; t < ring.size(); ++t)
            triangles.emplace_back(centre, ring[t], ring[(t + 1) % ring.size()]);
    }

    // The two cone copies of each tube corner are not used by any triangle: drop them.
    std::vector<int> new_index(points.size(), -1);
    for (const Eigen::Vector3i& t : triangles)
        for (int k = 0; k < 3; ++k) new_index[t[k]] = 0;
    int used = 0;
    for (int& x : new_index)
        if (x == 0) x = used++;
    for (Eigen::Vector3i& t : triangles)
        for (int k = 0; k < 3; ++k) t[k] = new_index[t[k]];
    {
        std::size_t w = 0;
        for (std::size_t v = 0; v < points.size(); ++v) {
            if (new_index[v] < 0) continue;
            points[w] = points[v];
            anchors[w] = anchors[v];
            separations[w] = separations[v];
            ++w;
        }
        points.resize(w);
        anchors.resize(w);
        separations.resize(w);
    }

    const auto nv = static_cast<Eigen::Index>(points.size());
    const Eigen::Vector3d shift(crop.offset[0], crop.offset[1], crop.offset[2]);
    out.index_points.resize(nv, 3);
    out.anchors.resize(nv, 3);
    out.separations.resize(nv, 3);
    out.mesh.V.resize(nv, 3);
    for (Eigen::Index v = 0; v < nv; ++v) {
        out.index_points.row(v) = (points[v] + shift).transpose();
        out.anchors.row(v) = (anchors[v] + shift).transpose();
        out.separations.row(v) = separations[v].transpose();
        out.mesh.V.row(v) = input.grid.to_world(points[v] + shift).transpose();
    }
    // A left-handed affine (det < 0, e.g. radiological storage) mirrors the surface, which
    // turns counter-clockwise into clockwise: flip so the normals point out in physical space.
    const bool flip = det < 0;
    out.mesh.F.resize(static_cast<Eigen::Index>(triangles.size()), 3);
    for (std::size_t t = 0; t < triangles.size(); ++t) {
        const Eigen::Vector3i& tri = triangles[t];
        out.mesh.F.row(static_cast<Eigen::Index>(t)) =
            flip ? Eigen::RowVector3i(tri[0], tri[2], tri[1]) : tri.transpose();
    }
    return out;
}

}  // namespace cald
