#pragma once
// read_mesh / write_mesh: the file formats of the field, chosen by file extension.
//
//   .off                     Object File Format (also COFF/NOFF; polygons triangulated)
//   .obj                     Wavefront OBJ; MNI BIC .obj (first token "P") is recognised and read
//   .ply                     Stanford PLY, ASCII and binary (either byte order)
//   .stl                     STL, ASCII and binary; identical points are welded into shared
//   vertices .vtk                     legacy VTK POLYDATA, ASCII and binary (SPHARM-PDM,
//   SlicerSALT) .gii, .surf.gii          GIfTI surface (FreeSurfer, nilearn, HCP), through
//   libgiftiio lh.white, rh.pial, ...   FreeSurfer binary triangle surface (also .white .pial
//   .sphere ...) .byu, .g                 BYU / Movie.BYU
//
// Any input may be gzip-compressed with ".gz" appended to the name. Polygons are split into
// triangles (ReadInfo says how many); vertex order is kept as in the file.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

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

struct LoadedMesh {
    TriMesh mesh;
    ReadInfo info;
};

/// Reads a triangle mesh. Every index is checked against the vertex count.
/// \throw IoError naming the file, the line or byte offset and what was expected
[[nodiscard]] LoadedMesh read_mesh(const std::filesystem::path& path);

/// Reads a mesh from bytes already in memory (gzip-compressed bytes are accepted for every
/// format). `source` names the bytes in messages.
/// \throw IoError as read_mesh
[[nodiscard]] LoadedMesh read_mesh_from_memory(std::string_view bytes, MeshFormat format,
                                               std::string_view source = "<memory>");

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

/// The bytes write_mesh would write, in any format (MeshFormat::mni_obj writes MNI BIC OBJ).
/// \throw IoError if the format cannot hold the mesh
[[nodiscard]] std::string write_mesh_to_memory(const TriMesh& mesh, MeshFormat format,
                                               const WriteOptions& options = {});

}  // namespace cald
