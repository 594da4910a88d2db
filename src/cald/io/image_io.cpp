// 16-bit RGB PNG through libpng, PFM, and the geometry image sidecar.
//
// Based on: the PNG specification (ISO/IEC 15948, W3C 2003) and the libpng 1.6 manual for
// custom I/O and error handling; the PFM description by Paul Debevec
// (https://www.pauldebevec.com/Research/HDR/PFM/).
//
// libpng reports errors by longjmp to the setjmp of the caller. A longjmp that crosses a frame
// with live C++ objects skips their destructors, so every setjmp here sits in a small function
// that holds only plain pointers and integers; the buffers it fills are owned by the caller,
// and the png structures are freed by a guard in the caller's frame. Errors and warnings go to
// callbacks that never print.

#include "cald/io/image_io.h"

#include <png.h>

#include <array>
#include <bit>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

#include "cald/core/errors.h"
#include "cald/io/files.h"

namespace cald {
namespace {

using json = nlohmann::ordered_json;

void check_image(const char* function, int width, int height, Eigen::Index pixel_rows) {
    if (width < 1 || width > max_image_side || height < 1 || height > max_image_side) {
        throw InvalidArgumentError(std::string(function) + ": a " + std::to_string(width) + " by " +
                                   std::to_string(height) + " image; each side must be in [1, " +
                                   std::to_string(max_image_side) + "]");
    }
    if (pixel_rows != static_cast<Eigen::Index>(width) * height) {
        throw InvalidArgumentError(std::string(function) + ": " + std::to_string(pixel_rows) +
                                   " pixels for a " + std::to_string(width) + " by " +
                                   std::to_string(height) + " image");
    }
}

// ---- PNG -------------------------------------------------------------------------------------

// What libpng's callbacks share with us: plain data only, as it is used across longjmp.
struct PngContext {
    char message[256] = {};
    // Reading: the bytes and how far we are.
    const unsigned char* data = nullptr;
    std::size_t size = 0;
    std::size_t offset = 0;
    // Writing: where the bytes go, and whether appending to it failed.
    std::string* out = nullptr;
};

void on_png_error(png_structp png, png_const_charp message) {
    auto* context = static_cast<PngContext*>(png_get_error_ptr(png));
    std::snprintf(context->message, sizeof context->message, "%s", message ? message : "");
    png_longjmp(png, 1);
}

void on_png_warning(png_structp, png_const_charp) {}  // the library never prints

void on_png_read(png_structp png, png_bytep data, std::size_t length) {
    auto* context = static_cast<PngContext*>(png_get_io_ptr(png));
    if (length > context->size - context->offset) {
        png_error(png, "the file ends early (truncated)");
    }
    std::memcpy(data, context->data + context->offset, length);
    context->offset += length;
}

void on_png_write(png_structp png, png_bytep data, std::size_t length) {
    auto* context = static_cast<PngContext*>(png_get_io_ptr(png));
    bool failed = false;
    try {
        context->out->append(reinterpret_cast<const char*>(data), length);
    } catch (...) {
        failed = true;
    }
    // Outside the catch block: png_error longjmps, and must not leave a handler half-done.
    if (failed) png_error(png, "out of memory");
}

void on_png_flush(png_structp) {}

// Frees the libpng structures however the functions below end.
struct PngReadGuard {
    png_structp png = nullptr;
    png_infop info = nullptr;
    ~PngReadGuard() { png_destroy_read_struct(&png, info ? &info : nullptr, nullptr); }
};
struct PngWriteGuard {
    png_structp png = nullptr;
    png_infop info = nullptr;
    ~PngWriteGuard() { png_destroy_write_struct(&png, info ? &info : nullptr); }
};

// setjmp frames: no object with a destructor lives here.
bool png_write_all(png_structp png, png_infop info, png_uint_32 width, png_uint_32 height,
                   png_bytepp rows) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_set_IHDR(png, info, width, height, 16, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    png_write_image(png, rows);
    png_write_end(png, nullptr);
    return true;
}

struct PngHeader {
    png_uint_32 width = 0;
    png_uint_32 height = 0;
    int bit_depth = 0;
    int color_type = 0;
    int interlace = 0;
};

bool png_read_header(png_structp png, png_infop info, PngHeader* header) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_read_info(png, info);
    png_get_IHDR(png, info, &header->width, &header->height, &header->bit_depth,
                 &header->color_type, &header->interlace, nullptr, nullptr);
    return true;
}

bool png_read_pixels(png_structp png, png_infop info, png_bytepp rows, std::size_t row_bytes) {
    if (setjmp(png_jmpbuf(png))) return false;
    (void)png_set_interlace_handling(png);
    png_read_update_info(png, info);
    if (png_get_rowbytes(png, info) != row_bytes) png_error(png, "unexpected row size");
    png_read_image(png, rows);
    // Reads through IEND, so a file cut after its pixels is still refused.
    png_read_end(png, nullptr);
    return true;
}

std::string png_kind(int bit_depth, int color_type) {
    std::string kind = std::to_string(bit_depth) + "-bit ";
    switch (color_type) {
        case PNG_COLOR_TYPE_GRAY:
            return kind + "grey";
        case PNG_COLOR_TYPE_GRAY_ALPHA:
            return kind + "grey + alpha";
        case PNG_COLOR_TYPE_PALETTE:
            return kind + "palette";
        case PNG_COLOR_TYPE_RGB:
            return kind + "RGB";
        case PNG_COLOR_TYPE_RGB_ALPHA:
            return kind + "RGBA";
        default:
            return kind + "colour type " + std::to_string(color_type);
    }
}

// ---- PFM -------------------------------------------------------------------------------------

class PfmHeaderReader {
  public:
    PfmHeaderReader(std::string_view bytes, std::string_view source)
        : bytes_(bytes), source_(source) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw IoError("decode_pfm: " + std::string(source_) + ": " + what);
    }
    static bool space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
    void skip_space(const char* before) {
        if (at_ >= bytes_.size() || !space(bytes_[at_])) {
            fail(std::string("expected white space before ") + before + " at byte " +
                 std::to_string(at_));
        }
        while (at_ < bytes_.size() && space(bytes_[at_])) ++at_;
    }
    std::string token(const char* what) {
        const std::size_t start = at_;
        // Header tokens are short; a long run of non-space bytes is not a PFM header.
        while (at_ < bytes_.size() && !space(bytes_[at_]) && at_ - start < 32) ++at_;
        if (at_ == start) fail(std::string("the header ends before the ") + what + " (truncated)");
        return std::string(bytes_.substr(start, at_ - start));
    }
    long long integer(const char* what) {
        const std::string t = token(what);
        long long value = 0;
        for (char c : t) {
            if (c < '0' || c > '9' || value > 1'000'000'000) {
                fail(std::string("the ") + what + " \"" + t + "\" is not a positive integer");
            }
            value = value * 10 + (c - '0');
        }
        return value;
    }
    double number(const char* what) {
        const std::string t = token(what);
        char* end = nullptr;
        const double value = std::strtod(t.c_str(), &end);
        if (end != t.c_str() + t.size())
            fail(std::string("the ") + what + " \"" + t + "\" is not a number");
        return value;
    }
    // After the scale comes exactly one white-space byte, then the pixels.
    std::size_t pixels_start() {
        if (at_ >= bytes_.size() || !space(bytes_[at_])) {
            fail("the header ends without the white space before the pixels (truncated)");
        }
        return at_ + 1;
    }
    std::size_t at_ = 0;

  private:
    std::string_view bytes_;
    std::string_view source_;
};

// ---- sidecar ---------------------------------------------------------------------------------

constexpr const char* sidecar_format = "cald-geometry-image";
constexpr int sidecar_version = 1;

class SidecarReader {
  public:
    explicit SidecarReader(std::string where) : where_(std::move(where)) {}
    [[noreturn]] void fail(const std::string& what) const {
        throw IoError("read_geometry_image_sidecar: " + where_ + ": " + what);
    }
    const json& field(const json& object, const char* name, const std::string& path) const {
        if (!object.is_object()) fail("\"" + path + "\" is not a JSON object");
        const auto it = object.find(name);
        if (it == object.end()) {
            fail("missing field \"" + (path.empty() ? std::string() : path + ".") + name + "\"");
        }
        return *it;
    }
    std::string string(const json& value, const std::string& path) const {
        if (!value.is_string()) fail("\"" + path + "\" is not a string");
        return value.get<std::string>();
    }
    Eigen::Vector3d vector(const json& value, const std::string& path) const {
        if (!value.is_array() || value.size() != 3) fail("\"" + path + "\" is not 3 numbers");
        Eigen::Vector3d v;
        for (int k = 0; k < 3; ++k) {
            const json& x = value[static_cast<std::size_t>(k)];
            if (!x.is_number()) fail("\"" + path + "[" + std::to_string(k) + "]\" is not a number");
            v(k) = x.get<double>();
            if (!std::isfinite(v(k))) {
                fail("\"" + path + "[" + std::to_string(k) + "]\" is not finite");
            }
        }
        return v;
    }

  private:
    std::string where_;
};

json vector3(const Eigen::Vector3d& v) { return {v(0), v(1), v(2)}; }

}  // namespace

std::string encode_png16(const Rgb16Image& image) {
    check_image("encode_png16", image.width, image.height, image.pixels.rows());
    const auto width = static_cast<std::size_t>(image.width);
    const auto height = static_cast<std::size_t>(image.height);
    const std::size_t row_bytes = width * 6;
    // PNG stores 16-bit samples big-endian whatever the host.
    std::vector<unsigned char> bytes(row_bytes * height);
    const std::uint16_t* samples = image.pixels.data();
    for (std::size_t i = 0; i < width * height * 3; ++i) {
        bytes[2 * i] = static_cast<unsigned char>(samples[i] >> 8);
        bytes[2 * i + 1] = static_cast<unsigned char>(samples[i] & 0xff);
    }
    std::vector<png_bytep> rows(height);
    for (std::size_t r = 0; r < height; ++r) rows[r] = bytes.data() + r * row_bytes;

    std::string out;
    PngContext context;
    context.out = &out;
    PngWriteGuard guard;
    guard.png =
        png_create_write_struct(PNG_LIBPNG_VER_STRING, &context, on_png_error, on_png_warning);
    if (guard.png) guard.info = png_create_info_struct(guard.png);
    if (!guard.png || !guard.info) throw IoError("encode_png16: libpng could not start (memory)");
    png_set_write_fn(guard.png, &context, on_png_write, on_png_flush);
    if (!png_write_all(guard.png, guard.info, static_cast<png_uint_32>(width),
                       static_cast<png_uint_32>(height), rows.data())) {
        throw IoError(std::string("encode_png16: libpng failed: ") + context.message);
    }
    return out;
}

Rgb16Image decode_png16(std::string_view bytes, std::string_view source) {
    const auto fail = [&](const std::string& what) {
        return IoError("decode_png16: " + std::string(source) + ": " + what);
    };
    const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
    if (bytes.size() < 8 || png_sig_cmp(data, 0, 8) != 0) {
        throw fail("not a PNG file (the first 8 bytes are not the PNG signature)");
    }
    PngContext context;
    context.data = data;
    context.size = bytes.size();
    PngReadGuard guard;
    guard.png =
        png_create_read_struct(PNG_LIBPNG_VER_STRING, &context, on_png_error, on_png_warning);
    if (guard.png) guard.info = png_create_info_struct(guard.png);
    if (!guard.png || !guard.info) throw fail("libpng could not start (memory)");
    png_set_read_fn(guard.png, &context, on_png_read);
    png_set_user_limits(guard.png, max_image_side, max_image_side);

    PngHeader header;
    if (!png_read_header(guard.png, guard.info, &header)) {
        throw fail(std::string("corrupt PNG: ") + context.message);
    }
    if (header.bit_depth != 16 || header.color_type != PNG_COLOR_TYPE_RGB) {
        throw fail((header.bit_depth == 8 ? "is an " : "is a ") +
                   png_kind(header.bit_depth, header.color_type) +
                   " PNG; a geometry image is a 16-bit RGB PNG");
    }
    const std::size_t width = header.width, height = header.height;
    const std::size_t row_bytes = width * 6;
    // Deflate expands by at most 1032:1, so a header that promises more pixels than the file can
    // hold is corrupt; refusing it here keeps a small bad file from allocating gigabytes.
    if ((row_bytes + 1) * height / 1032 > bytes.size()) {
        throw fail("corrupt PNG: " + std::to_string(width) + " by " + std::to_string(height) +
                   " pixels cannot fit in " + std::to_string(bytes.size()) + " bytes");
    }
    std::vector<unsigned char> pixels(row_bytes * height);
    std::vector<png_bytep> rows(height);
    for (std::size_t r = 0; r < height; ++r) rows[r] = pixels.data() + r * row_bytes;
    if (!png_read_pixels(guard.png, guard.info, rows.data(), row_bytes)) {
        throw fail(std::string("corrupt PNG: ") + context.message);
    }

    Rgb16Image image;
    image.width = static_cast<int>(width);
    image.height = static_cast<int>(height);
    image.pixels.resize(static_cast<Eigen::Index>(width * height), 3);
    std::uint16_t* samples = image.pixels.data();
    for (std::size_t i = 0; i < width * height * 3; ++i) {
        samples[i] = static_cast<std::uint16_t>((pixels[2 * i] << 8) | pixels[2 * i + 1]);
    }
    return image;
}

void write_png16(const std::filesystem::path& path, const Rgb16Image& image) {
    write_file_atomically(path, encode_png16(image));
}

Rgb16Image read_png16(const std::filesystem::path& path) {
    return decode_png16(read_file_bytes(path), path.string());
}

std::string encode_pfm(const RgbFloatImage& image) {
    check_image("encode_pfm", image.width, image.height, image.pixels.rows());
    std::string out =
        "PF\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n-1\n";
    const std::size_t header = out.size();
    const auto width = static_cast<std::size_t>(image.width);
    const auto height = static_cast<std::size_t>(image.height);
    out.resize(header + width * height * 12);
    char* at = out.data() + header;
    // Bottom row first, as the format says; little-endian, as the scale -1 says.
    for (std::size_t r = height; r-- > 0;) {
        for (std::size_t i = r * width * 3; i < (r + 1) * width * 3; ++i) {
            const auto bits = std::bit_cast<std::uint32_t>(image.pixels.data()[i]);
            for (int b = 0; b < 4; ++b) *at++ = static_cast<char>((bits >> (8 * b)) & 0xff);
        }
    }
    return out;
}

RgbFloatImage decode_pfm(std::string_view bytes, std::string_view source) {
    PfmHeaderReader h(bytes, source);
    if (bytes.starts_with("Pf")) h.fail("is a one-channel (grey) PFM; a geometry image has three");
    if (!bytes.starts_with("PF")) {
        h.fail("not a PFM file (it does not start with \"PF\")");
    }
    h.at_ = 2;
    h.skip_space("the width");
    const long long width = h.integer("width");
    h.skip_space("the height");
    const long long height = h.integer("height");
    if (width < 1 || width > max_image_side || height < 1 || height > max_image_side) {
        h.fail("a " + std::to_string(width) + " by " + std::to_string(height) +
               " image; each side must be in [1, " + std::to_string(max_image_side) + "]");
    }
    h.skip_space("the scale");
    const double scale = h.number("scale");
    if (!(scale != 0.0) || !std::isfinite(scale)) {
        h.fail("the scale is zero or not finite; its sign gives the byte order");
    }
    const bool little_endian = scale < 0.0;
    const std::size_t start = h.pixels_start();
    const auto w = static_cast<std::size_t>(width), ht = static_cast<std::size_t>(height);
    const std::size_t expected = w * ht * 12;
    const std::size_t found = bytes.size() - start;
    if (found < expected) {
        h.fail("truncated: " + std::to_string(width) + " by " + std::to_string(height) +
               " pixels need " + std::to_string(expected) + " bytes after the header, found " +
               std::to_string(found));
    }
    if (found > expected) {
        h.fail(std::to_string(found - expected) + " bytes after the " + std::to_string(width) +
               " by " + std::to_string(height) + " pixels; the header does not match the data");
    }
    RgbFloatImage image;
    image.width = static_cast<int>(width);
    image.height = static_cast<int>(height);
    image.pixels.resize(static_cast<Eigen::Index>(w * ht), 3);
    const auto* in = reinterpret_cast<const unsigned char*>(bytes.data() + start);
    for (std::size_t file_row = 0; file_row < ht; ++file_row) {
        const std::size_t r = ht - 1 - file_row;  // the file starts at the bottom row
        for (std::size_t i = r * w * 3; i < (r + 1) * w * 3; ++i, in += 4) {
            std::uint32_t bits = 0;
            for (int b = 0; b < 4; ++b) {
                const int shift = little_endian ? 8 * b : 8 * (3 - b);
                bits |= static_cast<std::uint32_t>(in[b]) << shift;
            }
            image.pixels.data()[i] = std::bit_cast<float>(bits);
        }
    }
    return image;
}

void write_pfm(const std::filesystem::path& path, const RgbFloatImage& image) {
    write_file_atomically(path, encode_pfm(image));
}

RgbFloatImage read_pfm(const std::filesystem::path& path) {
    return decode_pfm(read_file_bytes(path), path.string());
}

std::string geometry_image_sidecar_to_json(const GeometryImageSidecar& s) {
    json j;
    j["format"] = sidecar_format;
    j["version"] = sidecar_version;
    j["size"] = s.size;
    j["parametrization"] =
        "octahedral (Praun & Hoppe 2003): the unit octahedron unfolded onto the square [-1, 1]^2, "
        "its upper faces in the diamond |u| + |v| <= 1, its lower faces in the corners; central "
        "projection between the octahedron and the unit sphere";
    j["sampling"] = {
        {"grid", "corner: size by size samples including the square's corners and edges"},
        {"pixel", "row r, column c at (u, v) = (-1 + 2 c / (size - 1), 1 - 2 r / (size - 1))"},
        {"sphere",
         "(u, v, 1 - |u| - |v|) if |u| + |v| <= 1, else (sign(u) (1 - |v|), sign(v) (1 - |u|), "
         "1 - |u| - |v|), normalised"},
        {"glued",
         "(u, 1) ~ (-u, 1), (u, -1) ~ (-u, -1), (1, v) ~ (1, -v), (-1, v) ~ (-1, -v); "
         "the four corners are one point (-z)"},
        {"mesh",
         "each cell split along the diagonal that follows |u| + |v| = 1 in its quadrant, "
         "counter-clockwise in (u, v), outward"}};
    j["bounding_box"] = {{"min", vector3(s.box_min)}, {"max", vector3(s.box_max)}};
    j["positions_png"] = s.positions_png;
    j["positions_encoding"] = "16-bit RGB: x = min + value / 65535 * (max - min) per axis";
    j["positions_pfm"] = s.positions_pfm;
    j["normals_png"] = s.normals_png;
    j["normals_encoding"] = "16-bit RGB: n = 2 value / 65535 - 1 per axis";
    j["source"] = {{"mesh", s.mesh}, {"sphere", s.sphere}};
    return j.dump(2) + "\n";
}

GeometryImageSidecar geometry_image_sidecar_from_json(std::string_view text,
                                                      std::string_view where) {
    const SidecarReader r{std::string(where)};
    json j;
    try {
        j = json::parse(text);
    } catch (const json::parse_error& e) {
        r.fail("not valid JSON at byte " + std::to_string(e.byte) +
               "; a geometry image sidecar is one JSON object");
    }
    if (!j.is_object()) r.fail("not a JSON object");
    const std::string format = r.string(r.field(j, "format", ""), "format");
    if (format != sidecar_format) {
        r.fail("\"format\" is \"" + format + "\", not \"" + sidecar_format + "\"");
    }
    const json& version = r.field(j, "version", "");
    if (!version.is_number_integer()) r.fail("\"version\" is not an integer");
    if (version.get<long long>() != sidecar_version) {
        r.fail("format version " + std::to_string(version.get<long long>()) +
               " is not supported (this cald reads " + std::to_string(sidecar_version) +
               "); use a newer cald");
    }
    GeometryImageSidecar s;
    const json& size = r.field(j, "size", "");
    if (!size.is_number_integer() || size.get<long long>() < 1 ||
        size.get<long long>() > max_image_side) {
        r.fail("\"size\" is not an integer in [1, " + std::to_string(max_image_side) + "]");
    }
    s.size = static_cast<int>(size.get<long long>());
    const json& box = r.field(j, "bounding_box", "");
    s.box_min = r.vector(r.field(box, "min", "bounding_box"), "bounding_box.min");
    s.box_max = r.vector(r.field(box, "max", "bounding_box"), "bounding_box.max");
    for (int k = 0; k < 3; ++k) {
        if (s.box_max(k) < s.box_min(k)) {
            r.fail("\"bounding_box\" has max below min on axis " + std::to_string(k));
        }
    }
    s.positions_png = r.string(r.field(j, "positions_png", ""), "positions_png");
    s.positions_pfm = r.string(r.field(j, "positions_pfm", ""), "positions_pfm");
    s.normals_png = r.string(r.field(j, "normals_png", ""), "normals_png");
    if (const auto it = j.find("source"); it != j.end() && it->is_object()) {
        if (const auto m = it->find("mesh"); m != it->end() && m->is_string()) s.mesh = *m;
        if (const auto m = it->find("sphere"); m != it->end() && m->is_string()) s.sphere = *m;
    }
    return s;
}

void write_geometry_image_sidecar(const std::filesystem::path& path,
                                  const GeometryImageSidecar& sidecar) {
    write_file_atomically(path, geometry_image_sidecar_to_json(sidecar));
}

GeometryImageSidecar read_geometry_image_sidecar(const std::filesystem::path& path) {
    return geometry_image_sidecar_from_json(read_file_bytes(path), path.string());
}

}  // namespace cald
