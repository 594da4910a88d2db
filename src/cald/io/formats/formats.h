#pragma once
// One reader and one writer per format; mesh_io.cpp dispatches to them. Readers take the whole
// (already decompressed) file as bytes and a source name for messages; writers return bytes.
// Internal to cald::io.

#include <string>
#include <string_view>
#include <vector>

#include "cald/io/mesh_io.h"

namespace cald::io_detail {

LoadedMesh read_off(std::string_view bytes, std::string_view source);
std::string write_off(const TriMesh& mesh, const WriteOptions& options);

/// Reads Wavefront OBJ, or MNI BIC OBJ when the first token is "P" (sets info.format).
LoadedMesh read_obj(std::string_view bytes, std::string_view source);
std::string write_obj(const TriMesh& mesh, const WriteOptions& options);
LoadedMesh read_mni_obj(std::string_view bytes, std::string_view source);
std::string write_mni_obj(const TriMesh& mesh, const WriteOptions& options);
/// True if the bytes start (after white space) with the MNI polygon marker "P".
bool looks_like_mni_obj(std::string_view bytes);

LoadedMesh read_ply(std::string_view bytes, std::string_view source);
/// \pre every attribute has a name, at least one column and one row per vertex
std::string write_ply(const TriMesh& mesh, const std::vector<VertexAttribute>& attributes,
                      const WriteOptions& options);

LoadedMesh read_stl(std::string_view bytes, std::string_view source);
std::string write_stl(const TriMesh& mesh, const WriteOptions& options);

LoadedMesh read_vtk(std::string_view bytes, std::string_view source);
/// \pre as write_ply
std::string write_vtk(const TriMesh& mesh, const std::vector<VertexAttribute>& attributes,
                      const WriteOptions& options);

LoadedMesh read_gifti(std::string_view bytes, std::string_view source);
std::string write_gifti(const TriMesh& mesh, const WriteOptions& options);

LoadedMesh read_freesurfer(std::string_view bytes, std::string_view source);
std::string write_freesurfer(const TriMesh& mesh, const WriteOptions& options);

LoadedMesh read_byu(std::string_view bytes, std::string_view source);
std::string write_byu(const TriMesh& mesh, const WriteOptions& options);

}  // namespace cald::io_detail
