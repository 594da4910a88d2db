#pragma once
// read_mesh / write_mesh: the file formats of the field, chosen by file extension.
//
// clang-format off
//   .off                    Object File Format (also COFF/NOFF; polygons triangulated)
//   .obj                    Wavefront OBJ; MNI BIC .obj (first token "P") is recognised and read
//   .ply                    Stanford PLY, ASCII and binary (either byte order); vertex attributes
//   .stl                    STL, ASCII and binary; identical points are welded into shared vertices
//   .vtk                    legacy VTK POLYDATA, ASCII and binary (SPHARM-PDM, SlicerSALT);
//                           POINT_DATA arrays as vertex attributes
//   .gii, .surf.gii         GIfTI surface (FreeSurfer, nilearn, HCP), through libgiftiio
//   lh.white, rh.pial, ...  FreeSurfer binary triangle surface (also .white .pial .sphere ...)
//   .byu, .g                BYU / Movie.BYU
// clang-format on
//
// Any input may be gzip-compressed with ".gz" appended to the name. Polygons are split into
// triangles (ReadInfo says how many); vertex order is kept as in the file, so per-vertex
// attributes stay row for row with the vertices.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cald/core/trimesh.h"

namespace cald {

enum class MeshFormat { off, obj, mni_obj, ply, stl, vtk, gifti, freesurfer, byu };

/// Lower-case name of a format ("off", "obj", "mni_obj", ...).
[[nodiscard]] std::string_view format_name(MeshFormat format);

/// The format a path names by its extension (".gz" stripped first), or the FreeSurfer surface
/// names (lh.white, rh.pial, *.sphere, ...).
/// \throw IoError naming the path and the formats known, if the name says none of them
[[nodiscard]] MeshFormat format_from_path(const std::filesystem::path& path);

/// What the reader met on the way, besides the mesh.
struct ReadInfo {
    MeshFormat format = MeshFormat::off;
    bool gzipped = false;
    std::size_t polygons_triangulated = 0;  ///< faces with more than three corners
    std::size_t largest_polygon = 0;        ///< most corners of any face in the file
    std::size_t vertices_welded = 0;        ///< STL: corners merged into shared vertices
    std::vector<std::string> notes;         ///< anything else worth telling the user
};

/// A named quantity with one row per vertex (a thickness, a label, a colour, a normal), as a
/// file stores it. Plain data: resampling a mesh resamples its attributes row for row.
struct VertexAttribute {
    std::string name;
    Eigen::MatrixXd values;  ///< #V by k, k >= 1 columns, values as in the file (not normalised)
};

struct LoadedMesh {
    TriMesh mesh;
    ReadInfo info;
    /// Per-vertex attributes in file order, each with mesh.num_vertices() rows. Only PLY and
    /// legacy VTK fill them (see format_carries_attributes); other formats leave this empty.
    ///
    /// PLY: every scalar vertex property besides x, y, z. red, green, blue (and alpha) become
    /// "color" (3 or 4 columns, values as stored, e.g. 0-255 for uchar); nx, ny, nz "normal";
    /// s, t (or u, v, texture_u, texture_v, texture_s, texture_t) "texcoord"; a run
    /// NAME_0, NAME_1, ... (what write_mesh makes of a k-column attribute) one attribute NAME;
    /// any other property an attribute named after it. A group is formed only if no property
    /// already has its name. List properties on vertices and repeated names are skipped, with a
    /// note.
    ///
    /// VTK: the arrays of POINT_DATA, named as in the file (%XX escapes decoded): SCALARS
    /// (1-4 components), COLOR_SCALARS (as floats in [0, 1], as VTK's ASCII form has them),
    /// VECTORS and NORMALS (3), TEXTURE_COORDINATES (1-3), TENSORS (9), TENSORS6 (6) and FIELD
    /// arrays (any component count). CELL_DATA, lookup tables, GLOBAL_IDS and PEDIGREE_IDS are
    /// skipped, with a note.
    std::vector<VertexAttribute> attributes;
};

/// Reads a triangle mesh. Every index is checked against the vertex count.
/// \throw IoError naming the file, the line or byte offset and what was expected
[[nodiscard]] LoadedMesh read_mesh(const std::filesystem::path& path);

/// Reads a mesh from bytes already in memory (gzip-compressed bytes are accepted for every
/// format). `source` names the bytes in messages.
/// \throw IoError as read_mesh
[[nodiscard]] LoadedMesh read_mesh_from_memory(std::string_view bytes, MeshFormat format,
                                               std::string_view source = "<memory>");

/// True for the formats that write_mesh writes vertex attributes to (PLY and VTK) and
/// read_mesh reads them from. Every other format drops attributes given to write_mesh, so a
/// caller that must not lose them asks this first.
[[nodiscard]] bool format_carries_attributes(MeshFormat format);

struct WriteOptions {
    /// PLY, STL and VTK: binary (little-endian PLY and STL, big-endian VTK as the format says)
    /// or ASCII.
    bool binary = true;
};

/// Writes the mesh in the format its name says, atomically: to a temporary file in the same
/// folder, renamed into place once complete, so no half-written file is left under the name.
/// \throw IoError if the folder cannot be written or the format cannot hold the mesh
void write_mesh(const std::filesystem::path& path, const TriMesh& mesh,
                const WriteOptions& options = {});

/// write_mesh with per-vertex attributes, written where format_carries_attributes says so and
/// dropped elsewhere. Reading the file back gives the same attributes (names, columns and
/// values, exactly) in both encodings:
///   PLY  each attribute as vertex properties after x, y, z: a 3- or 4-column "color" as
///        red, green, blue (, alpha), uchar if every value is an integer in [0, 255];
///        a 3-column "normal" as nx, ny, nz; a 2-column "texcoord" as s, t; any other
///        1-column attribute as a property of its name, a k-column one as NAME_0 .. NAME_k-1;
///        float where every value is exactly a float, else double.
///   VTK  POINT_DATA after the polygons: a 1-column attribute as SCALARS NAME double, a run of
///        k-column ones as FIELD arrays; bytes of names outside printable ASCII, space and '%'
///        as %XX, as VTK does.
/// \throw InvalidArgumentError if an attribute has no name, no columns or not one row per
///        vertex (naming the attribute), whatever the format
/// \throw IoError as write_mesh, or if PLY cannot tell the attributes apart on reading (a name
///        with white space, a repeated name, a name of x, y, z or of another attribute's
///        properties, or names such as red, green, blue that would read back as one "color")
/// (A bare `{}` as the third argument matches both write_mesh overloads; name the type.)
void write_mesh(const std::filesystem::path& path, const TriMesh& mesh,
                const std::vector<VertexAttribute>& attributes, const WriteOptions& options = {});

/// The bytes write_mesh would write, in any format (MeshFormat::mni_obj writes MNI BIC OBJ).
/// \throw IoError if the format cannot hold the mesh
[[nodiscard]] std::string write_mesh_to_memory(const TriMesh& mesh, MeshFormat format,
                                               const WriteOptions& options = {});

/// The bytes write_mesh would write with attributes.
/// \throw InvalidArgumentError, IoError as write_mesh with attributes
[[nodiscard]] std::string write_mesh_to_memory(const TriMesh& mesh,
                                               const std::vector<VertexAttribute>& attributes,
                                               MeshFormat format, const WriteOptions& options = {});

}  // namespace cald
