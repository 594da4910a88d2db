#pragma once
// Images for geometry images (cald/remesh/geometry_image.h): 16-bit RGB PNG through libpng, PFM
// (Portable Float Map) and the JSON sidecar that says how to turn the pixels back into points.
//
// PNG: 16-bit RGB only (bit depth 16, colour type 2), the precision a geometry image needs; an
//   8-bit or grey or alpha PNG is refused rather than silently widened. Any interlacing is read.
// PFM: "PF" (three channels), width and height, then the scale, whose sign gives the byte order
//   (negative: little-endian, which is what cald writes, as "-1"); then 32-bit floats, rows from
//   the BOTTOM of the image up, as the format says. In memory rows run from the top in both.
//
// Sidecar, format "cald-geometry-image", version 1 (a JSON object; unknown fields are ignored):
//   "size": N, "parametrization" and "sampling": the conventions of geometry_image.h spelled out,
//   "bounding_box": {"min": [x, y, z], "max": [x, y, z]}: the box of the positions that the PNG
//       is normalised to, x = min + value / 65535 * (max - min) per axis,
//   "positions_png", "positions_pfm", "normals_png": file names beside the sidecar ("" if not
//       written), "normals_encoding": n = 2 value / 65535 - 1,
//   "source": {"mesh", "sphere"} as the user named them.
// Numbers are written with 17 significant digits, so the box read back is the same doubles.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace cald {

/// A 16-bit RGB image: pixel (row, column) is row row * width + column, rows from the top.
struct Rgb16Image {
    int width = 0;
    int height = 0;
    Eigen::Matrix<std::uint16_t, Eigen::Dynamic, 3, Eigen::RowMajor> pixels;
};

/// A 32-bit float RGB image, laid out as Rgb16Image.
struct RgbFloatImage {
    int width = 0;
    int height = 0;
    Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor> pixels;
};

/// Largest width or height the readers accept (and the writers write).
inline constexpr int max_image_side = 65535;

/// The PNG bytes of an image.
/// \throw InvalidArgumentError if a side is outside [1, max_image_side] or the pixel count is not
///        width * height; IoError if libpng fails
[[nodiscard]] std::string encode_png16(const Rgb16Image& image);
/// Decodes PNG bytes; `source` names them in messages.
/// \throw IoError naming the source and what is wrong: not a PNG, truncated, a corrupt chunk
///        (libpng's message), not 16-bit RGB, too large for its compressed size
[[nodiscard]] Rgb16Image decode_png16(std::string_view bytes, std::string_view source);
/// encode_png16, written atomically.
/// \throw as encode_png16; IoError naming the path if it cannot be written
void write_png16(const std::filesystem::path& path, const Rgb16Image& image);
/// decode_png16 of a file.
/// \throw IoError naming the file
[[nodiscard]] Rgb16Image read_png16(const std::filesystem::path& path);

/// The PFM bytes of an image (little-endian, scale -1, bottom row first).
/// \throw InvalidArgumentError as encode_png16
[[nodiscard]] std::string encode_pfm(const RgbFloatImage& image);
/// Decodes PFM bytes of either byte order; `source` names them in messages.
/// \throw IoError naming the source and what is wrong: not "PF", a header field missing or out of
///        range, a zero or non-finite scale, too few or too many pixel bytes
[[nodiscard]] RgbFloatImage decode_pfm(std::string_view bytes, std::string_view source);
/// encode_pfm, written atomically.
void write_pfm(const std::filesystem::path& path, const RgbFloatImage& image);
/// decode_pfm of a file.
/// \throw IoError naming the file
[[nodiscard]] RgbFloatImage read_pfm(const std::filesystem::path& path);

/// What the sidecar of a geometry image holds.
struct GeometryImageSidecar {
    int size = 0;
    Eigen::Vector3d box_min = Eigen::Vector3d::Zero();
    Eigen::Vector3d box_max = Eigen::Vector3d::Zero();
    std::string positions_png;  ///< file names beside the sidecar, "" if not written
    std::string positions_pfm;
    std::string normals_png;
    std::string mesh;    ///< the source mesh as the user named it
    std::string sphere;  ///< its spherical map
};

/// The sidecar's JSON text (two-space indentation, final newline).
[[nodiscard]] std::string geometry_image_sidecar_to_json(const GeometryImageSidecar& sidecar);
/// Parses a sidecar; `where` names it in messages.
/// \throw IoError naming `where` and what is wrong: not JSON, another format or a newer version,
///        a missing or mistyped field, a size outside [1, max_image_side], a box that is not
///        finite or has max < min
[[nodiscard]] GeometryImageSidecar geometry_image_sidecar_from_json(std::string_view text,
                                                                    std::string_view where);
/// The sidecar written atomically.
void write_geometry_image_sidecar(const std::filesystem::path& path,
                                  const GeometryImageSidecar& sidecar);
/// geometry_image_sidecar_from_json of a file.
[[nodiscard]] GeometryImageSidecar read_geometry_image_sidecar(const std::filesystem::path& path);

}  // namespace cald
