#include "cald/io/mesh_io.h"

#include <algorithm>
#include <array>

#include "cald/core/errors.h"
#include "cald/io/detail/file_bytes.h"
#include "cald/io/files.h"
#include "cald/io/formats/formats.h"

namespace cald {
namespace {

using namespace io_detail;

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

bool ends_with(const std::string& s, std::string_view suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

constexpr std::array freesurfer_suffixes = {".white",   ".pial",     ".sphere",    ".inflated",
                                            ".orig",    ".smoothwm", ".reg",       ".midthickness",
                                            ".graymid", ".qsphere",  ".sphere.reg"};

}  // namespace

std::string_view format_name(MeshFormat format) {
    switch (format) {
        case MeshFormat::off:
            return "off";
        case MeshFormat::obj:
            return "obj";
        case MeshFormat::mni_obj:
            return "mni_obj";
        case MeshFormat::ply:
            return "ply";
        case MeshFormat::stl:
            return "stl";
        case MeshFormat::vtk:
            return "vtk";
        case MeshFormat::gifti:
            return "gifti";
        case MeshFormat::freesurfer:
            return "freesurfer";
        case MeshFormat::byu:
            return "byu";
    }
    return "unknown";
}

MeshFormat format_from_path(const std::filesystem::path& path) {
    std::string name = lower(path.filename().string());
    if (ends_with(name, ".gz")) name.resize(name.size() - 3);
    if (ends_with(name, ".off")) return MeshFormat::off;
    if (ends_with(name, ".obj")) return MeshFormat::obj;
    if (ends_with(name, ".ply")) return MeshFormat::ply;
    if (ends_with(name, ".stl")) return MeshFormat::stl;
    if (ends_with(name, ".vtk")) return MeshFormat::vtk;
    if (ends_with(name, ".gii")) return MeshFormat::gifti;
    if (ends_with(name, ".byu") || ends_with(name, ".g")) return MeshFormat::byu;
    if (name.starts_with("lh.") || name.starts_with("rh.")) return MeshFormat::freesurfer;
    for (const std::string_view suffix : freesurfer_suffixes) {
        if (ends_with(name, suffix)) return MeshFormat::freesurfer;
    }
    if (ends_with(name, ".nii") || ends_with(name, ".mgz") || ends_with(name, ".nrrd") ||
        ends_with(name, ".mha"))
        throw IoError("format_from_path: " + path.string() +
                      " is an image, not a mesh; turn a label map into a surface with `cald "
                      "surface` (NIfTI .nii, .nii.gz), or give it to `cald shape`, which does "
                      "that first");
    throw IoError("format_from_path: " + path.string() +
                  ": unknown mesh format; use one of .off .obj .ply .stl .vtk .gii .byu, a "
                  "FreeSurfer surface name (lh.white, rh.pial, *.sphere, ...), optionally + .gz");
}

LoadedMesh read_mesh_from_memory(std::string_view bytes, MeshFormat format,
                                 std::string_view source) {
    std::string inflated;
    const bool gzipped = is_gzip(bytes);
    if (gzipped) {
        inflated = gunzip(bytes, source);
        bytes = inflated;
    }
    LoadedMesh loaded = [&] {
        switch (format) {
            case MeshFormat::off:
                return read_off(bytes, source);
            case MeshFormat::obj:
                return looks_like_mni_obj(bytes) ? read_mni_obj(bytes, source)
                                                 : read_obj(bytes, source);
            case MeshFormat::mni_obj:
                return read_mni_obj(bytes, source);
            case MeshFormat::ply:
                return read_ply(bytes, source);
            case MeshFormat::stl:
                return read_stl(bytes, source);
            case MeshFormat::vtk:
                return read_vtk(bytes, source);
            case MeshFormat::gifti:
                return read_gifti(bytes, source);
            case MeshFormat::freesurfer:
                return read_freesurfer(bytes, source);
            case MeshFormat::byu:
                return read_byu(bytes, source);
        }
        throw IoError("read_mesh: " + std::string(source) + ": unknown format");
    }();
    loaded.info.gzipped = gzipped;
    return loaded;
}

LoadedMesh read_mesh(const std::filesystem::path& path) {
    const MeshFormat format = format_from_path(path);
    const std::string bytes = read_file(path);
    if (bytes.empty()) throw IoError("read_mesh: " + path.string() + ": the file is empty");
    return read_mesh_from_memory(bytes, format, path.string());
}

bool format_carries_attributes(MeshFormat format) {
    return format == MeshFormat::ply || format == MeshFormat::vtk;
}

std::string write_mesh_to_memory(const TriMesh& mesh, MeshFormat format,
                                 const WriteOptions& options) {
    return write_mesh_to_memory(mesh, {}, format, options);
}

std::string write_mesh_to_memory(const TriMesh& mesh,
                                 const std::vector<VertexAttribute>& attributes, MeshFormat format,
                                 const WriteOptions& options) {
    // Checked for every format, so that a caller's mistake does not hide behind a format that
    // happens to drop attributes.
    for (std::size_t a = 0; a < attributes.size(); ++a) {
        const VertexAttribute& attribute = attributes[a];
        const std::string which = "attribute " + std::to_string(a) +
                                  (attribute.name.empty() ? "" : " '" + attribute.name + "'");
        if (attribute.name.empty()) {
            throw InvalidArgumentError("write_mesh: " + which + " has no name");
        }
        if (attribute.values.cols() < 1) {
            throw InvalidArgumentError("write_mesh: " + which + " has no columns");
        }
        if (attribute.values.rows() != mesh.num_vertices()) {
            throw InvalidArgumentError(
                "write_mesh: " + which + " has " + std::to_string(attribute.values.rows()) +
                " rows, but the mesh has " + std::to_string(mesh.num_vertices()) + " vertices");
        }
    }
    // Every writer may then read positions through the faces.
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
        for (int k = 0; k < 3; ++k) {
            if (mesh.F(f, k) < 0 || mesh.F(f, k) >= mesh.num_vertices()) {
                throw IoError("write_mesh: face " + std::to_string(f) + " uses vertex " +
                              std::to_string(mesh.F(f, k)) + ", but the mesh has " +
                              std::to_string(mesh.num_vertices()) + " vertices");
            }
        }
    }
    switch (format) {
        case MeshFormat::off:
            return write_off(mesh, options);
        case MeshFormat::obj:
            return write_obj(mesh, options);
        case MeshFormat::mni_obj:
            return write_mni_obj(mesh, options);
        case MeshFormat::ply:
            return write_ply(mesh, attributes, options);
        case MeshFormat::stl:
            return write_stl(mesh, options);
        case MeshFormat::vtk:
            return write_vtk(mesh, attributes, options);
        case MeshFormat::gifti:
            return write_gifti(mesh, options);
        case MeshFormat::freesurfer:
            return write_freesurfer(mesh, options);
        case MeshFormat::byu:
            return write_byu(mesh, options);
    }
    throw IoError("write_mesh: unknown format");
}

void write_mesh(const std::filesystem::path& path, const TriMesh& mesh,
                const WriteOptions& options) {
    write_mesh(path, mesh, {}, options);
}

void write_mesh(const std::filesystem::path& path, const TriMesh& mesh,
                const std::vector<VertexAttribute>& attributes, const WriteOptions& options) {
    const MeshFormat format = format_from_path(path);
    if (ends_with(lower(path.filename().string()), ".gz")) {
        throw IoError("write_mesh: " + path.string() +
                      ": writing .gz is not supported; give the name without .gz");
    }
    std::string bytes;
    try {
        bytes = write_mesh_to_memory(mesh, attributes, format, options);
    } catch (const IoError& e) {
        throw IoError(std::string(e.what()) + " (writing " + path.string() + ")");
    }
    io_detail::write_file_atomically(path, bytes);
}

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
    io_detail::write_file_atomically(path, bytes);
}

std::string read_file_bytes(const std::filesystem::path& path) {
    std::string bytes = io_detail::read_file(path);
    if (io_detail::is_gzip(bytes)) bytes = io_detail::gunzip(bytes, path.string());
    return bytes;
}

}  // namespace cald
