// cald geometry-image MESH SPHERE -o IMG.png: the object sampled through its spherical map on the
// octahedral N by N grid (Praun & Hoppe 2003, Section 5), written as images; and
// cald geometry-image-mesh IMG.png|IMG.pfm -o MESH: the way back, a closed genus-zero mesh.

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "cald/core/errors.h"
#include "cald/io/files.h"
#include "cald/io/image_io.h"
#include "cald/io/mesh_io.h"
#include "cald/remesh/geometry_image.h"
#include "commands.h"
#include "json_report.h"
#include "map_inputs.h"

namespace cald::app {
namespace {

namespace fs = std::filesystem;

struct GeometryImageCommand {
    std::string mesh, sphere, output, report;
    int size = 257;
    bool quiet = false;
};

struct GeometryImageMeshCommand {
    std::string image, sidecar, output, report;
    bool quiet = false;
};

// IMG.png -> IMG.png, IMG.json, IMG.pfm, IMG.normals.png beside it.
struct OutputNames {
    fs::path png, json, pfm, normals;
};

OutputNames output_names(const std::string& output) {
    const fs::path p(output);
    if (p.extension() != ".png" || p.stem().empty()) {
        throw InvalidArgumentError(
            fmt::format("geometry-image: -o {} must name a .png file (IMG.png); IMG.json, IMG.pfm "
                        "and IMG.normals.png are written beside it",
                        output));
    }
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    if (!fs::is_directory(dir)) {
        throw IoError(
            fmt::format("cannot write {}: folder {} does not exist", output, dir.string()));
    }
    fs::path stem = p;
    stem.replace_extension();
    OutputNames names;
    names.png = p;
    names.json = fs::path(stem.string() + ".json");
    names.pfm = fs::path(stem.string() + ".pfm");
    names.normals = fs::path(stem.string() + ".normals.png");
    return names;
}

int run_geometry_image(const GeometryImageCommand& c) {
    const auto start = std::chrono::steady_clock::now();
    const auto since = [](auto from) {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - from).count();
    };
    const OutputNames names = output_names(c.output);
    if (!c.report.empty()) {
        const fs::path r(c.report);
        const fs::path dir = r.has_parent_path() ? r.parent_path() : fs::path(".");
        if (!fs::is_directory(dir)) {
            throw IoError(
                fmt::format("cannot write {}: folder {} does not exist", c.report, dir.string()));
        }
    }
    Vertices sphere;
    const TriMesh object = read_object_and_map(c.mesh, c.sphere, sphere);

    const auto t0 = std::chrono::steady_clock::now();
    const GeometryImage image = geometry_image(object, sphere, c.size);
    const double seconds_sample = since(t0);

    const Eigen::Vector3d lo = image.positions.colwise().minCoeff().transpose();
    const Eigen::Vector3d hi = image.positions.colwise().maxCoeff().transpose();
    Rgb16Image png;
    png.width = png.height = image.size;
    png.pixels = encode_unorm16(image.positions, lo, hi);
    Rgb16Image normals;
    normals.width = normals.height = image.size;
    normals.pixels = encode_unorm16(image.normals, Eigen::Vector3d::Constant(-1.0),
                                    Eigen::Vector3d::Constant(1.0));
    RgbFloatImage pfm;
    pfm.width = pfm.height = image.size;
    pfm.pixels = image.positions.cast<float>();

    GeometryImageSidecar sidecar;
    sidecar.size = image.size;
    sidecar.box_min = lo;
    sidecar.box_max = hi;
    sidecar.positions_png = names.png.filename().string();
    sidecar.positions_pfm = names.pfm.filename().string();
    sidecar.normals_png = names.normals.filename().string();
    sidecar.mesh = c.mesh;
    sidecar.sphere = c.sphere;

    // The sidecar last: once it is there, the images it names are complete.
    write_pfm(names.pfm, pfm);
    write_png16(names.normals, normals);
    write_png16(names.png, png);
    write_geometry_image_sidecar(names.json, sidecar);

    if (!c.report.empty()) {
        nlohmann::ordered_json j;
        j["input"] = c.mesh;
        j["sphere"] = c.sphere;
        j["size"] = image.size;
        j["files"] = {{"positions_png", names.png.string()},
                      {"sidecar", names.json.string()},
                      {"positions_pfm", names.pfm.string()},
                      {"normals_png", names.normals.string()}};
        j["bounding_box"] = {{"min", {lo(0), lo(1), lo(2)}}, {"max", {hi(0), hi(1), hi(2)}}};
        j["mesh_vertices"] = object.num_vertices();
        j["mesh_faces"] = object.num_faces();
        j["seconds"] = {{"sample", seconds_sample}, {"total", since(start)}};
        write_file_atomically(c.report, dump(j));
    }
    if (!c.quiet) {
        std::cout << fmt::format(
            "{}: {} by {} geometry image of {} ({} vertices), sampled in {:.3f} s\n"
            "  wrote {}, {}, {}, {}\n",
            c.output, image.size, image.size, c.mesh, object.num_vertices(), seconds_sample,
            names.png.string(), names.json.string(), names.pfm.string(), names.normals.string());
    }
    return exit_ok;
}

Vertices positions_of(const GeometryImageMeshCommand& c, int& size) {
    const fs::path image(c.image);
    if (image.extension() == ".pfm") {
        const RgbFloatImage pfm = read_pfm(image);
        if (pfm.width != pfm.height) {
            throw IoError(
                fmt::format("geometry-image-mesh: {} is {} by {}; a geometry image is "
                            "square",
                            c.image, pfm.width, pfm.height));
        }
        size = pfm.width;
        return pfm.pixels.cast<double>();
    }
    if (image.extension() != ".png") {
        throw InvalidArgumentError(fmt::format(
            "geometry-image-mesh: {} is neither a .png nor a .pfm geometry image", c.image));
    }
    fs::path sidecar_path = c.sidecar;
    if (sidecar_path.empty()) {
        sidecar_path = image;
        sidecar_path.replace_extension(".json");
    }
    const GeometryImageSidecar sidecar = read_geometry_image_sidecar(sidecar_path);
    if (!sidecar.normals_png.empty() && image.filename() == sidecar.normals_png) {
        throw InvalidArgumentError(
            fmt::format("geometry-image-mesh: {} is the normal image of {}; give the positions, {}",
                        c.image, sidecar_path.string(), sidecar.positions_png));
    }
    const Rgb16Image png = read_png16(image);
    if (png.width != sidecar.size || png.height != sidecar.size) {
        throw IoError(
            fmt::format("geometry-image-mesh: {} is {} by {} but its sidecar {} says "
                        "size {}",
                        c.image, png.width, png.height, sidecar_path.string(), sidecar.size));
    }
    size = sidecar.size;
    return decode_unorm16(png.pixels, sidecar.box_min, sidecar.box_max);
}

int run_geometry_image_mesh(const GeometryImageMeshCommand& c) {
    (void)format_from_path(c.output);
    int size = 0;
    const Vertices positions = positions_of(c, size);
    const TriMesh mesh = geometry_image_to_mesh(positions, size);
    write_mesh(c.output, mesh);
    if (!c.report.empty()) {
        nlohmann::ordered_json j;
        j["image"] = c.image;
        j["size"] = size;
        j["output"] = c.output;
        j["vertices"] = mesh.num_vertices();
        j["faces"] = mesh.num_faces();
        write_file_atomically(c.report, dump(j));
    }
    if (!c.quiet) {
        std::cout << fmt::format("{}: {} vertices, {} faces from the {} by {} image {}\n", c.output,
                                 mesh.num_vertices(), mesh.num_faces(), size, size, c.image);
    }
    return exit_ok;
}

}  // namespace

void add_geometry_image_command(CLI::App& app, Action& action) {
    auto c = std::make_shared<GeometryImageCommand>();
    CLI::App* cmd = app.add_subcommand(
        "geometry-image",
        "Sample a mesh through its spherical map on an octahedral geometry image");
    cmd->footer(
        "Writes, for -o IMG.png:\n"
        "  IMG.png          positions, 16-bit RGB, normalised to the bounding box in IMG.json\n"
        "  IMG.json         sidecar: size, bounding box, sampling convention, file names\n"
        "  IMG.pfm          positions, 32-bit float RGB (Portable Float Map, little-endian)\n"
        "  IMG.normals.png  unit normals, 16-bit RGB, n = 2 value / 65535 - 1\n"
        "Pixel (row r, column c) is the square point (u, v) = (-1 + 2c/(N-1), 1 - 2r/(N-1)),\n"
        "unfolded from the octahedron (Praun & Hoppe 2003): +z at the centre, -z at the corners.\n"
        "Back to a mesh: cald geometry-image-mesh IMG.png -o MESH (or IMG.pfm).");
    cmd->add_option("mesh", c->mesh, "Object mesh")->required();
    cmd->add_option("sphere", c->sphere, "Its spherical map (same vertices, same order; cald map)")
        ->required();
    cmd->add_option("-o,--output", c->output, "Position image to write, IMG.png")->required();
    cmd->add_option("--size", c->size,
                    "Pixels per side N, odd (2^k + 1: 129, 257, 513, ...); N^2 - 2N + 3 mesh "
                    "vertices on the way back")
        ->check(CLI::Range(min_geometry_image_size, max_geometry_image_size))
        ->capture_default_str();
    cmd->add_option("--report", c->report, "Write a JSON report here");
    cmd->add_flag("-q,--quiet", c->quiet, "Print nothing but errors");
    cmd->callback([c, &action] { action = [c] { return run_geometry_image(*c); }; });

    auto m = std::make_shared<GeometryImageMeshCommand>();
    CLI::App* back = app.add_subcommand(
        "geometry-image-mesh", "Closed genus-zero mesh of a geometry image (cald geometry-image)");
    back->footer(
        "IMAGE.png needs its sidecar (IMAGE.json, or --sidecar) for the bounding box; IMAGE.pfm\n"
        "holds the positions themselves. Glued boundary pixels become one vertex each; every\n"
        "grid cell becomes two triangles, split along the octahedron's edges.");
    back->add_option("image", m->image, "Position image: IMG.png (with IMG.json) or IMG.pfm")
        ->required();
    back->add_option("-o,--output", m->output, "Mesh to write (any format cald writes)")
        ->required();
    back->add_option("--sidecar", m->sidecar, "Sidecar of a .png (default: IMAGE with .json)");
    back->add_option("--report", m->report, "Write a JSON report here");
    back->add_flag("-q,--quiet", m->quiet, "Print nothing but errors");
    back->callback([m, &action] { action = [m] { return run_geometry_image_mesh(*m); }; });
}

}  // namespace cald::app
