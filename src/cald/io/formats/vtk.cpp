// Legacy VTK POLYDATA (what SPHARM-PDM, SlicerSALT and ParaView's "legacy" writer produce):
//   # vtk DataFile Version x.y
//   title line
//   ASCII | BINARY
//   DATASET POLYDATA
//   POINTS n type                     n*3 values (binary: big-endian, right after the newline)
//   POLYGONS | TRIANGLE_STRIPS | VERTICES | LINES
//     before 5.0:  "n size", then n cells "k i0 .. i(k-1)" (size values in all, int32)
//     5.0 and on:  "nOffsets nConn", then "OFFSETS type" nOffsets values and
//                  "CONNECTIVITY type" nConn values
//   POINT_DATA n                      per-point arrays, each "KEYWORD name ..." then its values:
//     SCALARS name type [k]  LOOKUP_TABLE table    k = 1..4 values a point
//     COLOR_SCALARS name k                         ASCII floats in [0, 1], binary uchar
//     VECTORS | NORMALS name type                  3 values a point
//     TEXTURE_COORDINATES name dim type            dim = 1..3
//     TENSORS | TENSORS6 name type                 9 or 6 values a point
//     FIELD name nArrays, per array "name k nTuples type" and its values
//     LOOKUP_TABLE name size                       size RGBA colours (skipped)
//     GLOBAL_IDS | PEDIGREE_IDS | EDGE_FLAGS name type   identifiers (skipped)
//   CELL_DATA n                       the same for cells, parsed and skipped
// Names are tokens with %XX escapes (vtkDataWriter::EncodeString). FIELD blocks outside
// POINT_DATA and METADATA blocks (VTK 9) are skipped wherever they appear.
//
// Based on: "VTK File Formats" (VTK User's Guide, legacy format section) and VTK's
// vtkDataReader / vtkPolyDataReader, whose strip decomposition (vtkTriangleStrip) is followed.

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "cald/core/errors.h"
#include "cald/io/detail/mesh_builder.h"
#include "cald/io/formats/formats.h"

namespace cald::io_detail {
namespace {

char lower_char(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

bool iequals(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (lower_char(a[i]) != lower_char(b[i])) return false;
    }
    return true;
}

bool is_blank(std::string_view s) {
    return std::all_of(s.begin(), s.end(), [](char c) {
        return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
    });
}

enum class Scalar { u8, i8, u16, i16, u32, i32, u64, i64, f32, f64, bit };

struct DataType {
    Scalar scalar;
    std::size_t size;  ///< bytes per value in binary files (0 for bit)
    [[nodiscard]] bool is_integer() const { return scalar != Scalar::f32 && scalar != Scalar::f64; }
};

std::optional<DataType> data_type(std::string_view name) {
    struct Entry {
        std::string_view name;
        DataType type;
    };
    // vtkidtype is written as 4-byte int by vtkDataWriter; long is taken as LP64.
    static constexpr Entry entries[] = {
        {"unsigned_char", {Scalar::u8, 1}},  {"char", {Scalar::i8, 1}},
        {"signed_char", {Scalar::i8, 1}},    {"unsigned_short", {Scalar::u16, 2}},
        {"short", {Scalar::i16, 2}},         {"unsigned_int", {Scalar::u32, 4}},
        {"int", {Scalar::i32, 4}},           {"vtkidtype", {Scalar::i32, 4}},
        {"unsigned_long", {Scalar::u64, 8}}, {"long", {Scalar::i64, 8}},
        {"vtktypeuint64", {Scalar::u64, 8}}, {"vtktypeint64", {Scalar::i64, 8}},
        {"vtktypeuint32", {Scalar::u32, 4}}, {"vtktypeint32", {Scalar::i32, 4}},
        {"float", {Scalar::f32, 4}},         {"double", {Scalar::f64, 8}},
        {"bit", {Scalar::bit, 0}},
    };
    for (const Entry& e : entries) {
        if (iequals(name, e.name)) return e.type;
    }
    return std::nullopt;
}

enum class CellKind { vertices, lines, polygons, strips };

std::optional<CellKind> cell_kind(std::string_view keyword) {
    if (iequals(keyword, "POLYGONS")) return CellKind::polygons;
    if (iequals(keyword, "TRIANGLE_STRIPS")) return CellKind::strips;
    if (iequals(keyword, "VERTICES")) return CellKind::vertices;
    if (iequals(keyword, "LINES")) return CellKind::lines;
    return std::nullopt;
}

int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/// A name as vtkDataReader::DecodeString reads it: "%XX" is the byte of hex XX.
std::string decode_name(std::string_view token) {
    std::string out;
    for (std::size_t i = 0; i < token.size(); ++i) {
        if (token[i] == '%' && i + 2 < token.size() && hex_digit(token[i + 1]) >= 0 &&
            hex_digit(token[i + 2]) >= 0) {
            out += static_cast<char>(hex_digit(token[i + 1]) * 16 + hex_digit(token[i + 2]));
            i += 2;
        } else {
            out += token[i];
        }
    }
    return out;
}

/// A name as one token, the way vtkDataWriter::EncodeString writes it: space, '%' and bytes
/// outside printable ASCII as "%XX". A FIELD array named like a keyword the reader acts on has
/// its first byte escaped too, so it reads back as a name.
std::string encode_name(std::string_view name, bool field_array) {
    static constexpr char hex[] = "0123456789ABCDEF";
    std::string out;
    for (std::size_t i = 0; i < name.size(); ++i) {
        const auto c = static_cast<unsigned char>(name[i]);
        const bool keyword =
            field_array && i == 0 && (iequals(name, "NULL_ARRAY") || iequals(name, "METADATA"));
        if (c <= ' ' || c >= 0x7F || c == '%' || keyword) {
            out += '%';
            out += hex[c >> 4];
            out += hex[c & 15];
        } else {
            out += static_cast<char>(c);
        }
    }
    return out;
}

class VtkReader {
  public:
    VtkReader(std::string_view bytes, std::string_view source)
        : bytes_(bytes),
          place_{"read_vtk", source},
          in_(bytes, place_),
          builder_(place_, MeshFormat::vtk) {}

    LoadedMesh read() && {
        read_header();
        std::string_view keyword = next_keyword();
        while (!keyword.empty()) {
            if (iequals(keyword, "POINT_DATA") || iequals(keyword, "CELL_DATA")) {
                keyword = read_data(keyword);  // the keyword after the section
                continue;
            }
            if (iequals(keyword, "POINTS")) {
                if (have_points_) fail("a second POINTS section; a POLYDATA has one");
                read_points();
            } else if (const auto kind = cell_kind(keyword)) {
                read_cells(*kind, keyword);
            } else if (iequals(keyword, "FIELD")) {
                read_field(nullptr);
            } else {
                fail(
                    "expected POINTS, POLYGONS, TRIANGLE_STRIPS, VERTICES, LINES, POINT_DATA, "
                    "CELL_DATA or FIELD, found " +
                    quoted_token(keyword));
            }
            keyword = next_keyword();
        }
        if (!have_points_) {
            fail("file ends without a POINTS section; expected 'POINTS n type' and the points");
        }
        if (have_point_data_ && point_data_count_ != points_) {
            fail_at(point_data_where_, "POINT_DATA says " + std::to_string(point_data_count_) +
                                           " values, but POINTS says " + std::to_string(points_) +
                                           " points");
        }
        if (!skipped_arrays_.empty()) {
            std::string note = "POINT_DATA entries skipped (not values to interpolate):";
            for (const std::string& s : skipped_arrays_) note += " " + s;
            builder_.info().notes.push_back(note);
        }
        if (have_cell_data_) {
            builder_.info().notes.push_back("CELL_DATA skipped (" + std::to_string(cell_arrays_) +
                                            (cell_arrays_ == 1 ? " array" : " arrays") +
                                            "): per-cell values are not vertex attributes");
        }
        if (skipped_vertex_cells_ > 0 || skipped_line_cells_ > 0) {
            builder_.info().notes.push_back(
                std::to_string(skipped_vertex_cells_) + " VERTICES cells and " +
                std::to_string(skipped_line_cells_) + " LINES cells were skipped (not faces)");
        }
        if (strips_ > 0) {
            builder_.info().notes.push_back(std::to_string(strips_) +
                                            " triangle strips were split into " +
                                            std::to_string(strip_triangles_) + " triangles");
        }
        LoadedMesh loaded = std::move(builder_).finish();
        loaded.attributes = std::move(attributes_);
        return loaded;
    }

  private:
    /// Values of one data block, ASCII tokens or big-endian binary, read in order.
    class Block {
      public:
        Block(VtkReader& reader, DataType type, std::size_t binary_start)
            : r_(reader), type_(type), bin_(reader.bytes_, reader.place_, binary_start) {}

        long long integer(const char* what) {
            if (!r_.binary_) return r_.in_.read_integer(what);
            switch (type_.scalar) {
                case Scalar::u8:
                    return get<std::uint8_t>(what);
                case Scalar::i8:
                    return get<std::int8_t>(what);
                case Scalar::u16:
                    return get<std::uint16_t>(what);
                case Scalar::i16:
                    return get<std::int16_t>(what);
                case Scalar::u32:
                    return get<std::uint32_t>(what);
                case Scalar::i32:
                    return get<std::int32_t>(what);
                case Scalar::i64:
                    return get<std::int64_t>(what);
                case Scalar::u64: {
                    const auto v = get<std::uint64_t>(what);
                    constexpr auto most = std::numeric_limits<long long>::max();
                    return v > static_cast<std::uint64_t>(most) ? most : static_cast<long long>(v);
                }
                default:
                    break;
            }
            assert(false && "begin_block callers check for integer types");
            return 0;
        }
        double real(const char* what) {
            if (!r_.binary_) return r_.in_.read_double(what);
            switch (type_.scalar) {
                case Scalar::f32:
                    return get<float>(what);
                case Scalar::f64:
                    return get<double>(what);
                case Scalar::u64:
                    return static_cast<double>(get<std::uint64_t>(what));
                default:
                    return static_cast<double>(integer(what));
            }
        }
        /// Skips `count` binary values (begin_block checked that they are there).
        void skip_binary(std::size_t count) { bin_.skip(count * type_.size, "values"); }
        /// Where the next value is: a line in ASCII files, a byte offset in binary ones.
        [[nodiscard]] std::size_t where() const {
            return r_.binary_ ? bin_.offset() : r_.in_.line();
        }
        /// Continues the keyword stream after the block.
        void end() {
            if (r_.binary_) r_.in_.seek(bin_.offset());
        }

      private:
        template <class T>
        T get(const char* what) {
            return bin_.read<T>(std::endian::big, what);
        }
        VtkReader& r_;
        DataType type_;
        ByteReader bin_;
    };

    [[noreturn]] void fail(const std::string& what) const {
        if (binary_) fail_at_byte(place_, in_.offset(), what);
        in_.fail(what);
    }
    [[noreturn]] void fail_at(std::size_t where, const std::string& what) const {
        if (binary_) fail_at_byte(place_, where, what);
        fail_at_line(place_, where, what);
    }

    void read_header() {
        if (bytes_.empty()) {
            fail_at_line(place_, 1, "the file is empty: expected '# vtk DataFile Version x.y'");
        }
        const std::size_t end1 = bytes_.find('\n');
        std::string_view first = bytes_.substr(0, end1);
        constexpr std::string_view magic = "# vtk DataFile Version";
        if (first.size() < magic.size() || !iequals(first.substr(0, magic.size()), magic)) {
            fail_at_line(place_, 1,
                         "expected '# vtk DataFile Version x.y' (a legacy VTK file), found " +
                             quoted_token(first));
        }
        std::string_view version = first.substr(magic.size());
        while (!version.empty() && (version.front() == ' ' || version.front() == '\t')) {
            version.remove_prefix(1);
        }
        while (!version.empty() && is_blank(version.substr(version.size() - 1))) {
            version.remove_suffix(1);
        }
        long long major = 0;
        if (!parse_integer(version.substr(0, version.find('.')), major)) {
            fail_at_line(place_, 1,
                         "expected a version number x.y, found " + quoted_token(version));
        }
        major_ = major;
        if (end1 == std::string_view::npos) {
            fail_at_line(place_, 1, "file ends early: expected the title line");
        }
        const std::size_t end2 = bytes_.find('\n', end1 + 1);
        if (end2 == std::string_view::npos) {
            fail_at_line(place_, 2, "file ends early: expected ASCII or BINARY after the title");
        }
        in_.seek(end2 + 1);

        const std::string_view mode = in_.expect("ASCII or BINARY");
        if (iequals(mode, "BINARY")) {
            binary_ = true;
        } else if (!iequals(mode, "ASCII")) {
            in_.fail("expected ASCII or BINARY, found " + quoted_token(mode));
        }
        const std::string_view dataset = in_.expect("DATASET POLYDATA");
        if (!iequals(dataset, "DATASET"))
            fail("expected DATASET POLYDATA, found " + quoted_token(dataset));
        const std::string_view kind = in_.expect("the dataset type (POLYDATA)");
        if (!iequals(kind, "POLYDATA")) {
            fail("DATASET " + std::string(kind.substr(0, 40)) +
                 " is not supported; only DATASET POLYDATA (a surface) can be read");
        }
    }

    /// The next keyword, skipping METADATA blocks; empty at the end of the file.
    std::string_view next_keyword() {
        for (;;) {
            const std::string_view token = in_.next();
            if (!iequals(token, "METADATA")) return token;
            skip_metadata();
        }
    }

    /// VTK 9 writes array information after "METADATA", ended by an empty line.
    void skip_metadata() {
        std::size_t pos = bytes_.find('\n', in_.offset());
        pos = pos == std::string_view::npos ? bytes_.size() : pos + 1;
        while (pos < bytes_.size()) {
            const std::size_t end = bytes_.find('\n', pos);
            const std::size_t next = end == std::string_view::npos ? bytes_.size() : end + 1;
            const bool blank = is_blank(bytes_.substr(pos, next - pos));
            pos = next;
            if (blank) break;
        }
        in_.seek(pos);
    }

    /// A count after a keyword, no more than the bytes left could hold.
    std::size_t read_count(std::string_view keyword, const char* what) {
        const std::string_view token = in_.expect(what);
        long long value = 0;
        if (!parse_integer(token, value)) {
            fail(std::string(keyword) + ": expected " + what + ", found " + quoted_token(token));
        }
        const std::size_t left = bytes_.size() - in_.offset();
        if (value < 0 || static_cast<unsigned long long>(value) > left) {
            fail(std::string(keyword) + " says " + what + " is " + std::to_string(value) +
                 ", but only " + std::to_string(left) + " bytes are left in the file");
        }
        return static_cast<std::size_t>(value);
    }

    DataType read_type(std::string_view keyword) {
        const std::string_view token = in_.expect("a data type");
        const auto type = data_type(token);
        if (!type) {
            fail(std::string(keyword) + ": unknown data type " + quoted_token(token) +
                 "; expected float, double, int, vtktypeint64, ...");
        }
        return *type;
    }

    /// Starts a block of `count` values right after the current line; in binary files checks
    /// that they are all there.
    Block begin_block(DataType type, std::size_t count, std::string_view keyword,
                      const char* items) {
        if (!binary_) return Block(*this, type, 0);
        if (type.scalar == Scalar::bit) fail(std::string(keyword) + ": bit arrays cannot be read");
        const std::string_view rest = in_.rest_of_line();
        if (!is_blank(rest)) {
            fail(std::string(keyword) + ": expected the binary data on the next line, found " +
                 quoted_token(rest));
        }
        std::size_t start = in_.offset();
        if (start < bytes_.size() && bytes_[start] == '\n') ++start;
        const std::size_t left = bytes_.size() - start;
        if (count > left / type.size) {
            fail_at_byte(place_, start,
                         "file ends early: " + std::string(keyword) + " says " +
                             std::to_string(count) + " " + items + " (" + std::to_string(count) +
                             " x " + std::to_string(type.size) + " bytes), " +
                             std::to_string(left) + " bytes left");
        }
        return Block(*this, type, start);
    }

    void read_points() {
        const std::size_t n = read_count("POINTS", "the point count");
        const DataType type = read_type("POINTS");
        if (type.scalar == Scalar::bit) fail("POINTS: bit coordinates are not supported");
        Block block = begin_block(type, 3 * n, "POINTS", "coordinates");
        builder_.reserve(n, 0, bytes_.size() - in_.offset(), binary_ ? 3 * type.size : 6);
        for (std::size_t v = 0; v < n; ++v) {
            if (!binary_ && in_.at_end()) {
                fail("file ends early: POINTS says " + std::to_string(n) + " points, found " +
                     std::to_string(v));
            }
            const double x = block.real("a point coordinate");
            const double y = block.real("a point coordinate");
            const double z = block.real("a point coordinate");
            builder_.add_vertex(x, y, z);
        }
        block.end();
        points_ = n;
        have_points_ = true;
    }

    void read_cells(CellKind kind, std::string_view keyword) {
        if (major_ >= 5) {
            read_cells_with_offsets(kind, keyword);
        } else {
            read_legacy_cells(kind, keyword);
        }
    }

    /// Before 5.0: "n size", then size int32 values, each cell its count then its points.
    void read_legacy_cells(CellKind kind, std::string_view keyword) {
        const std::size_t n = read_count(keyword, "the cell count");
        const std::size_t size = read_count(keyword, "the value count");
        if (n > size) {
            fail(std::string(keyword) + " says " + std::to_string(n) + " cells in " +
                 std::to_string(size) + " values; each cell needs at least one");
        }
        constexpr DataType int32{Scalar::i32, 4};
        Block block = begin_block(int32, size, keyword, "values");
        if (kind == CellKind::polygons || kind == CellKind::strips) {
            builder_.reserve(0, n, bytes_.size() - in_.offset(), binary_ ? 16 : 8);
        }
        std::size_t left = size;
        for (std::size_t c = 0; c < n; ++c) {
            if (!binary_ && in_.at_end()) {
                fail("file ends early: " + std::string(keyword) + " says " + std::to_string(n) +
                     " cells, found " + std::to_string(c));
            }
            const std::size_t where = block.where();
            if (left == 0) {
                fail_at(where, std::string(keyword) + ": the header says " + std::to_string(n) +
                                   " cells in " + std::to_string(size) +
                                   " values, but the values end after " + std::to_string(c) +
                                   " cells");
            }
            const long long k = block.integer("a cell's point count");
            --left;
            if (k < 0 || static_cast<unsigned long long>(k) > left) {
                fail_at(where, std::string(keyword) + ": cell " + std::to_string(c) + " says " +
                                   std::to_string(k) + " points, but only " + std::to_string(left) +
                                   " of the " + std::to_string(size) +
                                   " values the header gives are left");
            }
            corners_.resize(static_cast<std::size_t>(k));
            for (long long& corner : corners_) corner = block.integer("a point index");
            left -= static_cast<std::size_t>(k);
            add_cell(kind, keyword, c, where);
        }
        if (left != 0) {
            fail(std::string(keyword) + ": the " + std::to_string(n) + " cells use " +
                 std::to_string(size - left) + " values, but the header says " +
                 std::to_string(size));
        }
        block.end();
    }

    /// 5.0 and on: "nOffsets nConn", then OFFSETS and CONNECTIVITY arrays.
    void read_cells_with_offsets(CellKind kind, std::string_view keyword) {
        const std::size_t n_offsets = read_count(keyword, "the offset count");
        const std::size_t n_connectivity = read_count(keyword, "the connectivity size");
        const std::string k = std::string(keyword);

        expect_keyword("OFFSETS", keyword);
        const DataType offset_type = read_type("OFFSETS");
        if (!offset_type.is_integer() || offset_type.scalar == Scalar::bit) {
            fail(k + ": OFFSETS must have an integer type");
        }
        Block offsets_block = begin_block(offset_type, n_offsets, "OFFSETS", "offsets");
        offsets_.clear();
        offsets_.reserve(n_offsets);
        for (std::size_t i = 0; i < n_offsets; ++i) {
            if (!binary_ && in_.at_end()) {
                fail("file ends early: OFFSETS of " + k + " says " + std::to_string(n_offsets) +
                     " offsets, found " + std::to_string(i));
            }
            const std::size_t where = offsets_block.where();
            const long long value = offsets_block.integer("an offset");
            const long long previous = offsets_.empty() ? 0 : offsets_.back();
            if ((offsets_.empty() && value != 0) || value < previous ||
                static_cast<unsigned long long>(value) > n_connectivity) {
                fail_at(where, k + ": offset " + std::to_string(i) + " is " +
                                   std::to_string(value) +
                                   "; offsets start at 0 and rise to the connectivity size " +
                                   std::to_string(n_connectivity));
            }
            offsets_.push_back(value);
        }
        if (n_offsets > 0 && static_cast<std::size_t>(offsets_.back()) != n_connectivity) {
            fail(k + ": the last offset is " + std::to_string(offsets_.back()) +
                 ", but the connectivity size is " + std::to_string(n_connectivity));
        }
        if (n_offsets == 0 && n_connectivity != 0) {
            fail(k + ": no offsets, but the connectivity size is " +
                 std::to_string(n_connectivity));
        }
        offsets_block.end();

        expect_keyword("CONNECTIVITY", keyword);
        const DataType connectivity_type = read_type("CONNECTIVITY");
        if (!connectivity_type.is_integer() || connectivity_type.scalar == Scalar::bit) {
            fail(k + ": CONNECTIVITY must have an integer type");
        }
        Block block = begin_block(connectivity_type, n_connectivity, "CONNECTIVITY", "indices");
        const std::size_t cells = n_offsets == 0 ? 0 : n_offsets - 1;
        if (kind == CellKind::polygons || kind == CellKind::strips) {
            builder_.reserve(0, cells, bytes_.size() - in_.offset(), 1);
        }
        for (std::size_t c = 0; c < cells; ++c) {
            const auto count = static_cast<std::size_t>(offsets_[c + 1] - offsets_[c]);
            if (!binary_ && in_.at_end() && count > 0) {
                fail("file ends early: CONNECTIVITY of " + k + " says " +
                     std::to_string(n_connectivity) + " indices, found " +
                     std::to_string(offsets_[c]));
            }
            const std::size_t where = block.where();
            corners_.resize(count);
            for (long long& corner : corners_) corner = block.integer("a point index");
            add_cell(kind, keyword, c, where);
        }
        block.end();
    }

    void expect_keyword(const char* expected, std::string_view section) {
        const std::string_view token = next_keyword();
        if (!iequals(token, expected)) {
            fail(std::string(section) + ": expected " + expected + " (a version " +
                 std::to_string(major_) + " file), found " +
                 (token.empty() ? std::string("the end of the file") : quoted_token(token)));
        }
    }

    void check_indices(std::string_view keyword, std::size_t cell, std::size_t where) const {
        if (!have_points_) return;  // the builder checks them at the end
        for (const long long index : corners_) {
            if (index < 0 || static_cast<unsigned long long>(index) >= points_) {
                fail_at(where, std::string(keyword) + ": cell " + std::to_string(cell) +
                                   " uses point " + std::to_string(index) + ", but the file has " +
                                   std::to_string(points_) + " points (valid: 0 to " +
                                   std::to_string(points_ == 0 ? 0 : points_ - 1) + ")");
            }
        }
    }

    void add_cell(CellKind kind, std::string_view keyword, std::size_t cell, std::size_t where) {
        switch (kind) {
            case CellKind::vertices:
                ++skipped_vertex_cells_;
                return;
            case CellKind::lines:
                ++skipped_line_cells_;
                return;
            case CellKind::polygons:
                if (corners_.size() < 3) {
                    fail_at(where, std::string(keyword) + ": cell " + std::to_string(cell) +
                                       " has " + std::to_string(corners_.size()) +
                                       " points; a polygon needs at least 3");
                }
                check_indices(keyword, cell, where);
                builder_.add_polygon(corners_, binary_ ? 0 : where);
                return;
            case CellKind::strips:
                if (corners_.size() < 3) {
                    fail_at(where, std::string(keyword) + ": strip " + std::to_string(cell) +
                                       " has " + std::to_string(corners_.size()) +
                                       " points; a strip needs at least 3");
                }
                check_indices(keyword, cell, where);
                // vtkTriangleStrip::DecomposeStrip: every other triangle is flipped so that all
                // keep the strip's orientation.
                for (std::size_t j = 0; j + 2 < corners_.size(); ++j) {
                    if (j % 2 == 0) {
                        builder_.add_triangle(corners_[j], corners_[j + 1], corners_[j + 2],
                                              binary_ ? 0 : where);
                    } else {
                        builder_.add_triangle(corners_[j + 1], corners_[j], corners_[j + 2],
                                              binary_ ? 0 : where);
                    }
                    ++strip_triangles_;
                }
                ++strips_;
                return;
        }
    }

    /// What a POINT_DATA or CELL_DATA section is reading into.
    struct DataSection {
        std::string_view keyword;  ///< POINT_DATA or CELL_DATA
        std::size_t count = 0;     ///< values (tuples) each array has
        bool keep = false;         ///< point data are kept as attributes, cell data skipped
    };

    [[nodiscard]] std::size_t where() const { return binary_ ? in_.offset() : in_.line(); }

    /// Reads a POINT_DATA or CELL_DATA section up to the first keyword that is not one of its
    /// arrays, and returns that keyword (empty at the end of the file).
    std::string_view read_data(std::string_view keyword) {
        const bool points = iequals(keyword, "POINT_DATA");
        bool& seen = points ? have_point_data_ : have_cell_data_;
        if (seen) fail("a second " + std::string(keyword) + " section");
        seen = true;
        const std::size_t at = where();
        // Not bounded by the bytes left, as other counts are: a section may hold no arrays.
        // Each array checks that its values fit before anything is allocated.
        const std::string_view count_token = in_.expect("the value count");
        long long value = 0;
        if (!parse_integer(count_token, value) || value < 0) {
            fail(std::string(keyword) + ": expected the value count (an integer >= 0), found " +
                 quoted_token(count_token));
        }
        const auto count = static_cast<std::size_t>(value);
        if (points) {
            if (have_points_ && count != points_) {
                fail(std::string(keyword) + " says " + std::to_string(count) +
                     " values, but POINTS says " + std::to_string(points_) + " points");
            }
            point_data_count_ = count;
            point_data_where_ = at;
        }
        const DataSection section{keyword, count, points};
        for (;;) {
            const std::string_view token = next_keyword();
            if (token.empty() || iequals(token, "POINTS") || cell_kind(token) ||
                iequals(token, "POINT_DATA") || iequals(token, "CELL_DATA")) {
                return token;
            }
            if (iequals(token, "SCALARS")) {
                read_scalars(section);
            } else if (iequals(token, "COLOR_SCALARS")) {
                read_color_scalars(section);
            } else if (iequals(token, "VECTORS") || iequals(token, "NORMALS")) {
                read_array(section, token, 3);
            } else if (iequals(token, "TENSORS")) {
                read_array(section, token, 9);
            } else if (iequals(token, "TENSORS6")) {
                read_array(section, token, 6);
            } else if (iequals(token, "TEXTURE_COORDINATES")) {
                read_texture_coordinates(section);
            } else if (iequals(token, "FIELD")) {
                read_field(&section);
            } else if (iequals(token, "LOOKUP_TABLE")) {
                skip_lookup_table(section);
            } else if (iequals(token, "GLOBAL_IDS") || iequals(token, "PEDIGREE_IDS") ||
                       iequals(token, "EDGE_FLAGS")) {
                // Identifiers of the input's points: meaningless once points are resampled.
                const std::string what = std::string(token) + " " + quoted_token(read_name());
                read_values(read_type(what), section.count, what, nullptr);
                if (section.keep) skipped_arrays_.push_back(what);
            } else {
                fail(std::string(keyword) +
                     ": expected SCALARS, COLOR_SCALARS, VECTORS, NORMALS, TEXTURE_COORDINATES, "
                     "TENSORS, FIELD, LOOKUP_TABLE, GLOBAL_IDS, PEDIGREE_IDS or CELL_DATA, found " +
                     quoted_token(token));
            }
        }
    }

    std::string read_name() { return decode_name(in_.expect("the array name")); }

    /// A component count after a keyword, in [low, high].
    std::size_t read_components(const std::string& what, std::size_t low, std::size_t high) {
        const std::string_view token = in_.expect("a component count");
        long long value = 0;
        if (!parse_integer(token, value) || value < static_cast<long long>(low) ||
            value > static_cast<long long>(high)) {
            fail(what + ": expected a component count from " + std::to_string(low) + " to " +
                 std::to_string(high) + ", found " + quoted_token(token));
        }
        return static_cast<std::size_t>(value);
    }

    /// "SCALARS name type [k]", then "LOOKUP_TABLE table", then k values a point.
    void read_scalars(const DataSection& section) {
        const std::string name = read_name();
        const std::string what = "SCALARS " + quoted_token(name);
        const DataType type = read_type(what);
        std::size_t components = 1;
        std::string_view token = in_.expect("LOOKUP_TABLE");
        if (!iequals(token, "LOOKUP_TABLE")) {
            long long value = 0;
            if (!parse_integer(token, value) || value < 1 || value > 4) {
                fail(what + ": expected a component count from 1 to 4 or LOOKUP_TABLE, found " +
                     quoted_token(token));
            }
            components = static_cast<std::size_t>(value);
            token = in_.expect("LOOKUP_TABLE");
            if (!iequals(token, "LOOKUP_TABLE")) {
                fail(what + ": expected LOOKUP_TABLE (e.g. 'LOOKUP_TABLE default'), found " +
                     quoted_token(token));
            }
        }
        in_.expect("the lookup table name");
        read_attribute(section, name, what, type, components);
    }

    /// "COLOR_SCALARS name k": ASCII floats in [0, 1], binary bytes (read as byte / 255).
    void read_color_scalars(const DataSection& section) {
        const std::string name = read_name();
        const std::string what = "COLOR_SCALARS " + quoted_token(name);
        const std::size_t components = read_components(what, 1, 4);
        constexpr DataType bytes{Scalar::u8, 1};
        read_attribute(section, name, what, binary_ ? bytes : DataType{Scalar::f32, 4}, components,
                       binary_ ? 1.0 / 255.0 : 1.0);
    }

    /// "VECTORS name type", "NORMALS name type", "TENSORS name type", ...
    void read_array(const DataSection& section, std::string_view keyword, std::size_t components) {
        const std::string name = read_name();
        const std::string what = std::string(keyword) + " " + quoted_token(name);
        const DataType type = read_type(what);
        read_attribute(section, name, what, type, components);
    }

    /// "TEXTURE_COORDINATES name dim type".
    void read_texture_coordinates(const DataSection& section) {
        const std::string name = read_name();
        const std::string what = "TEXTURE_COORDINATES " + quoted_token(name);
        const std::size_t components = read_components(what, 1, 3);
        const DataType type = read_type(what);
        read_attribute(section, name, what, type, components);
    }

    /// "LOOKUP_TABLE name size", then size RGBA colours: ASCII floats, binary bytes.
    void skip_lookup_table(const DataSection& section) {
        const std::string name = read_name();
        const std::string what = "LOOKUP_TABLE " + quoted_token(name);
        const std::size_t size = read_count(what, "the colour count");
        constexpr DataType bytes{Scalar::u8, 1};
        read_values(binary_ ? bytes : DataType{Scalar::f32, 4}, 4 * size, what, nullptr);
        if (section.keep) skipped_arrays_.push_back(what);
    }

    /// Reads section.count tuples of `components` values and keeps them as an attribute.
    void read_attribute(const DataSection& section, const std::string& name,
                        const std::string& what, DataType type, std::size_t components,
                        double scale = 1.0) {
        if (section.count != 0 &&
            components > std::numeric_limits<std::size_t>::max() / section.count) {
            fail(what + ": " + std::to_string(section.count) + " x " + std::to_string(components) +
                 " values, more than the file holds");
        }
        const std::size_t count = section.count * components;
        if (!section.keep) {
            read_values(type, count, what, nullptr);
            ++cell_arrays_;
            return;
        }
        check_room(type, count, what);
        using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
        RowMajor values(static_cast<Eigen::Index>(section.count),
                        static_cast<Eigen::Index>(components));
        read_values(type, count, what, values.data());
        if (scale != 1.0) values *= scale;
        attributes_.push_back(VertexAttribute{name, values});
    }

    /// Fails unless `count` values of `type` could stand in the rest of the file, so that a
    /// lying count costs no memory.
    void check_room(DataType type, std::size_t count, const std::string& what) const {
        if (!binary_) {
            // An ASCII value takes a character and a separator at least.
            const std::size_t left = bytes_.size() - in_.offset();
            if (count > left / 2 + 1) {
                fail("file ends early: " + what + " says " + std::to_string(count) +
                     " values, but " + std::to_string(left) + " bytes are left");
            }
            return;
        }
        // Binary values start on the next line; a bit takes an eighth of a byte.
        const std::size_t end = bytes_.find('\n', in_.offset());
        const std::size_t start = end == std::string_view::npos ? bytes_.size() : end + 1;
        const std::size_t left = bytes_.size() - start;
        const bool bits = type.scalar == Scalar::bit;
        if (bits ? (count + 7) / 8 > left : count > left / type.size) {
            fail_at_byte(
                place_, start,
                "file ends early: " + what + " says " + std::to_string(count) + " values (" +
                    (bits ? "packed bits"
                          : std::to_string(count) + " x " + std::to_string(type.size) + " bytes") +
                    "), " + std::to_string(left) + " bytes left");
        }
    }

    /// Reads `count` values of `type` into `out` (or nowhere if it is null): ASCII numbers, or
    /// big-endian binary right after the current line (bits packed eight a byte, first in the
    /// highest bit, as vtkBitArray has them).
    void read_values(DataType type, std::size_t count, const std::string& what, double* out) {
        check_room(type, count, what);
        if (!binary_) {
            for (std::size_t i = 0; i < count; ++i) {
                const std::string_view token = in_.next();
                if (token.empty()) {
                    fail("file ends early: " + what + " says " + std::to_string(count) +
                         " values, found " + std::to_string(i));
                }
                double value = 0.0;
                if (!parse_double(token, value)) {
                    fail(what + ": expected a number (value " + std::to_string(i) + " of " +
                         std::to_string(count) + "), found " + quoted_token(token));
                }
                if (out) out[i] = value;
            }
            return;
        }
        if (type.scalar == Scalar::bit) {
            constexpr DataType bytes{Scalar::u8, 1};
            const std::size_t units = (count + 7) / 8;
            Block block = begin_block(bytes, units, what, "bytes of bits");
            for (std::size_t i = 0; i < units; ++i) {
                const long long byte = block.integer("a byte of bits");
                for (std::size_t b = 0; b < 8 && 8 * i + b < count; ++b) {
                    if (out) out[8 * i + b] = static_cast<double>((byte >> (7 - b)) & 1);
                }
            }
            block.end();
            return;
        }
        Block block = begin_block(type, count, what, "values");
        if (out) {
            for (std::size_t i = 0; i < count; ++i) out[i] = block.real("a value");
        } else {
            block.skip_binary(count);
        }
        block.end();
    }

    /// "FIELD name nArrays", then per array "name nComponents nTuples type" and its values.
    /// In POINT_DATA the arrays are attributes; elsewhere (`section` null) they are skipped.
    void read_field(const DataSection* section) {
        in_.expect("the FIELD name");
        const std::size_t arrays = read_count("FIELD", "the array count");
        for (std::size_t a = 0; a < arrays; ++a) {
            const std::string_view token = next_keyword();
            if (token.empty()) {
                fail("file ends early: FIELD says " + std::to_string(arrays) + " arrays, found " +
                     std::to_string(a));
            }
            if (iequals(token, "NULL_ARRAY")) continue;
            const std::string name = decode_name(token);
            const std::string what = "FIELD array " + quoted_token(name);
            const std::size_t at = where();
            const std::size_t components = read_count(what, "the component count");
            const std::size_t tuples = read_count(what, "the tuple count");
            const std::string_view type_name = in_.expect("the array's data type");
            const auto type = data_type(type_name);
            if (!type) {
                fail(what + " has type " + quoted_token(type_name) +
                     ", which cannot be read; expected float, double, int, vtktypeint64, ...");
            }
            if (tuples != 0 && components > (bytes_.size() - in_.offset()) / tuples) {
                fail(what + " says " + std::to_string(components) + " x " + std::to_string(tuples) +
                     " values, more than the file holds");
            }
            if (!section) {
                read_values(*type, components * tuples, what, nullptr);
                continue;
            }
            if (tuples != section->count) {
                fail_at(at, what + " has " + std::to_string(tuples) + " tuples, but " +
                                std::string(section->keyword) + " says " +
                                std::to_string(section->count));
            }
            if (components == 0) fail_at(at, what + " has no components");
            read_attribute(*section, name, what, *type, components);
        }
    }

    std::string_view bytes_;
    Place place_;
    TokenStream in_;
    MeshBuilder builder_;
    bool binary_ = false;
    long long major_ = 0;
    bool have_points_ = false;
    std::size_t points_ = 0;
    std::vector<long long> corners_;
    std::vector<long long> offsets_;
    std::size_t skipped_vertex_cells_ = 0;
    std::size_t skipped_line_cells_ = 0;
    std::size_t strips_ = 0;
    std::size_t strip_triangles_ = 0;
    std::vector<VertexAttribute> attributes_;
    bool have_point_data_ = false;
    bool have_cell_data_ = false;
    std::size_t point_data_count_ = 0;
    std::size_t point_data_where_ = 0;
    std::size_t cell_arrays_ = 0;
    std::vector<std::string> skipped_arrays_;
};

}  // namespace

LoadedMesh read_vtk(std::string_view bytes, std::string_view source) {
    return VtkReader(bytes, source).read();
}

namespace {

void append_vtk_values(std::string& out, const Eigen::MatrixXd& values, bool binary) {
    for (Eigen::Index v = 0; v < values.rows(); ++v) {
        for (Eigen::Index c = 0; c < values.cols(); ++c) {
            if (binary) {
                append_binary(out, values(v, c), std::endian::big);
            } else {
                if (c > 0) out += ' ';
                out += format_double(values(v, c));
            }
        }
        if (!binary) out += '\n';
    }
    if (binary) out += '\n';
}

/// POINT_DATA: SCALARS for a column, FIELD arrays for a run of wider attributes, in order.
void append_point_data(std::string& out, const std::vector<VertexAttribute>& attributes,
                       Eigen::Index points, bool binary) {
    out += "POINT_DATA " + std::to_string(points) + "\n";
    for (std::size_t a = 0; a < attributes.size();) {
        if (attributes[a].values.cols() == 1) {
            out += "SCALARS " + encode_name(attributes[a].name, false) +
                   " double 1\nLOOKUP_TABLE default\n";
            append_vtk_values(out, attributes[a].values, binary);
            ++a;
            continue;
        }
        std::size_t end = a;
        while (end < attributes.size() && attributes[end].values.cols() != 1) ++end;
        out += "FIELD FieldData " + std::to_string(end - a) + "\n";
        for (; a < end; ++a) {
            out += encode_name(attributes[a].name, true) + " " +
                   std::to_string(attributes[a].values.cols()) + " " + std::to_string(points) +
                   " double\n";
            append_vtk_values(out, attributes[a].values, binary);
        }
    }
}

}  // namespace

std::string write_vtk(const TriMesh& mesh, const std::vector<VertexAttribute>& attributes,
                      const WriteOptions& options) {
    // Legacy cells are int32 counts and indices: 4 values a triangle must fit.
    constexpr auto most = static_cast<Eigen::Index>(std::numeric_limits<std::int32_t>::max() / 4);
    if (mesh.num_faces() > most) {
        throw IoError("write_vtk: the mesh has " + std::to_string(mesh.num_faces()) +
                      " faces; legacy VTK holds at most " + std::to_string(most));
    }
    const auto nv = static_cast<std::size_t>(mesh.num_vertices());
    const auto nf = static_cast<std::size_t>(mesh.num_faces());
    std::string out = "# vtk DataFile Version 4.2\nwritten by cald\n";
    out += options.binary ? "BINARY\n" : "ASCII\n";
    out += "DATASET POLYDATA\nPOINTS " + std::to_string(nv) + " double\n";
    if (options.binary) {
        out.reserve(out.size() + 24 * nv + 16 * nf + 64);
        for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
            for (int k = 0; k < 3; ++k) append_binary(out, mesh.V(v, k), std::endian::big);
        }
        out += "\nPOLYGONS " + std::to_string(nf) + " " + std::to_string(4 * nf) + "\n";
        for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
            append_binary(out, std::int32_t{3}, std::endian::big);
            for (int k = 0; k < 3; ++k)
                append_binary(out, std::int32_t{mesh.F(f, k)}, std::endian::big);
        }
        out += "\n";
    } else {
        out.reserve(out.size() + 60 * nv + 24 * nf + 64);
        for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
            out += format_double(mesh.V(v, 0)) + " " + format_double(mesh.V(v, 1)) + " " +
                   format_double(mesh.V(v, 2)) + "\n";
        }
        out += "POLYGONS " + std::to_string(nf) + " " + std::to_string(4 * nf) + "\n";
        for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
            out += "3 " + std::to_string(mesh.F(f, 0)) + " " + std::to_string(mesh.F(f, 1)) + " " +
                   std::to_string(mesh.F(f, 2)) + "\n";
        }
    }
    if (!attributes.empty())
        append_point_data(out, attributes, mesh.num_vertices(), options.binary);
    return out;
}

}  // namespace cald::io_detail
