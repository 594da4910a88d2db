// Stanford PLY (Turk 1994, "The PLY Polygon File Format"): an ASCII header of elements and
// their properties, ended by "end_header", then the elements in order as ASCII text or as
// binary values in either byte order. The vertex element gives x, y, z (any numeric type) and,
// in its other scalar properties, the vertex attributes (grouped as mesh_io.h says: the names
// red/green/blue, nx/ny/nz and s/t are the conventions of the Stanford, VCG/MeshLab and Blender
// writers); the face element gives a list "vertex_indices" (or "vertex_index"); a "tristrips"
// element (lists with -1 restarts, orientation alternating along a strip) is turned into
// triangles; every other element is skipped.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <type_traits>
#include <vector>

#include "cald/core/errors.h"
#include "cald/io/detail/mesh_builder.h"
#include "cald/io/formats/formats.h"

namespace cald::io_detail {
namespace {

enum class PlyType { int8, uint8, int16, uint16, int32, uint32, float32, float64 };
enum class PlyEncoding { ascii, binary_little_endian, binary_big_endian };

struct PlyTypeName {
    std::string_view name;
    PlyType type;
};
constexpr PlyTypeName ply_type_names[] = {
    {"char", PlyType::int8},      {"int8", PlyType::int8},       {"uchar", PlyType::uint8},
    {"uint8", PlyType::uint8},    {"short", PlyType::int16},     {"int16", PlyType::int16},
    {"ushort", PlyType::uint16},  {"uint16", PlyType::uint16},   {"int", PlyType::int32},
    {"int32", PlyType::int32},    {"uint", PlyType::uint32},     {"uint32", PlyType::uint32},
    {"float", PlyType::float32},  {"float32", PlyType::float32}, {"double", PlyType::float64},
    {"float64", PlyType::float64}};

std::optional<PlyType> parse_type(std::string_view name) {
    for (const auto& entry : ply_type_names) {
        if (entry.name == name) return entry.type;
    }
    return std::nullopt;
}

std::size_t type_size(PlyType type) {
    switch (type) {
        case PlyType::int8:
        case PlyType::uint8:
            return 1;
        case PlyType::int16:
        case PlyType::uint16:
            return 2;
        case PlyType::int32:
        case PlyType::uint32:
        case PlyType::float32:
            return 4;
        case PlyType::float64:
            return 8;
    }
    return 1;
}

bool is_integer(PlyType type) { return type != PlyType::float32 && type != PlyType::float64; }

std::string_view type_name(PlyType type) {
    for (const auto& entry : ply_type_names) {
        if (entry.type == type) return entry.name;
    }
    return "?";
}

struct PlyProperty {
    std::string name;
    PlyType type = PlyType::float32;  ///< of the value, or of the items of a list
    bool list = false;
    PlyType count_type = PlyType::uint8;
};

struct PlyElement {
    std::string name;
    std::size_t count = 0;
    std::size_t line = 0;  ///< of its header line
    std::vector<PlyProperty> properties;

    /// Bytes of one item in binary if every list were empty.
    [[nodiscard]] std::size_t min_binary_size() const {
        std::size_t size = 0;
        for (const auto& p : properties) size += type_size(p.list ? p.count_type : p.type);
        return size;
    }
    [[nodiscard]] bool has_list() const {
        return std::any_of(properties.begin(), properties.end(),
                           [](const PlyProperty& p) { return p.list; });
    }
};

struct PlyHeader {
    PlyEncoding encoding = PlyEncoding::ascii;
    std::vector<PlyElement> elements;
    std::size_t body = 0;      ///< byte offset of the first byte after the header
    std::size_t end_line = 0;  ///< line of "end_header"
};

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

std::vector<std::string_view> split_words(std::string_view line) {
    std::vector<std::string_view> words;
    std::size_t pos = 0;
    for (;;) {
        while (pos < line.size() && is_blank(line[pos])) ++pos;
        if (pos == line.size()) return words;
        const std::size_t start = pos;
        while (pos < line.size() && !is_blank(line[pos])) ++pos;
        words.push_back(line.substr(start, pos - start));
    }
}

PlyHeader read_header(std::string_view bytes, const Place& place) {
    PlyHeader header;
    bool have_format = false;
    std::size_t pos = 0;
    std::size_t line = 0;
    for (;;) {
        if (pos >= bytes.size()) {
            const bool ends_line = bytes.empty() || bytes.back() == '\n';
            fail_at_line(place, ends_line ? line + 1 : line,
                         line == 0 ? "the file is empty; expected the PLY magic 'ply'"
                                   : "the header ends without an 'end_header' line");
        }
        std::size_t end = bytes.find('\n', pos);
        if (end == std::string_view::npos) end = bytes.size();
        const std::string_view text = bytes.substr(pos, end - pos);
        pos = end + 1;
        ++line;
        const std::vector<std::string_view> words = split_words(text);
        const auto expect_words = [&](std::size_t n, const char* form) {
            if (words.size() != n) {
                fail_at_line(
                    place, line,
                    std::string("expected '") + form + "', found '" + shown_token(text) + "'");
            }
        };
        if (line == 1) {
            if (words.size() != 1 || words[0] != "ply") {
                fail_at_line(place, line,
                             "expected the PLY magic 'ply' as the first line, found '" +
                                 shown_token(text) + "'");
            }
            continue;
        }
        if (words.empty()) continue;
        const std::string_view keyword = words[0];
        if (keyword == "comment" || keyword == "obj_info") continue;
        if (keyword == "end_header") {
            expect_words(1, "end_header");
            if (end == bytes.size()) {
                fail_at_line(place, line, "expected a line break after 'end_header'");
            }
            header.body = std::min(pos, bytes.size());
            header.end_line = line;
            break;
        }
        if (keyword == "format") {
            expect_words(3, "format ascii|binary_little_endian|binary_big_endian 1.0");
            if (have_format) fail_at_line(place, line, "a second 'format' line");
            have_format = true;
            if (words[1] == "ascii") {
                header.encoding = PlyEncoding::ascii;
            } else if (words[1] == "binary_little_endian") {
                header.encoding = PlyEncoding::binary_little_endian;
            } else if (words[1] == "binary_big_endian") {
                header.encoding = PlyEncoding::binary_big_endian;
            } else {
                fail_at_line(place, line,
                             "unknown format '" + shown_token(words[1]) +
                                 "'; expected ascii, binary_little_endian or binary_big_endian");
            }
            if (words[2] != "1.0" && words[2] != "1") {
                fail_at_line(
                    place, line,
                    "PLY version '" + shown_token(words[2]) + "' is not supported; expected 1.0");
            }
        } else if (keyword == "element") {
            expect_words(3, "element NAME COUNT");
            long long count = 0;
            if (!parse_integer(words[2], count) || count < 0) {
                fail_at_line(place, line,
                             "element '" + shown_token(words[1]) +
                                 "': expected a count (an integer >= 0), found '" +
                                 shown_token(words[2]) + "'");
            }
            PlyElement element;
            element.name = shown_token(words[1]);
            // Only the elements read must be unique; checking just them keeps a header of many
            // elements linear.
            if (element.name == "vertex" || element.name == "face" || element.name == "tristrips") {
                for (const auto& e : header.elements) {
                    if (e.name == element.name) {
                        fail_at_line(place, line,
                                     "element '" + element.name +
                                         "' is declared twice (first on line " +
                                         std::to_string(e.line) + ")");
                    }
                }
            }
            element.count = static_cast<std::size_t>(count);
            element.line = line;
            header.elements.push_back(std::move(element));
        } else if (keyword == "property") {
            if (header.elements.empty()) {
                fail_at_line(place, line, "a property before any 'element' line");
            }
            PlyProperty property;
            const auto type_of = [&](std::string_view name) {
                const std::optional<PlyType> type = parse_type(name);
                if (!type) {
                    fail_at_line(place, line,
                                 "unknown property type '" + shown_token(name) +
                                     "'; expected char, uchar, short, ushort, int, uint, float, "
                                     "double (or int8, uint8, int16, uint16, int32, uint32, "
                                     "float32, float64)");
                }
                return *type;
            };
            if (words.size() >= 2 && words[1] == "list") {
                expect_words(5, "property list COUNT_TYPE ITEM_TYPE NAME");
                property.list = true;
                property.count_type = type_of(words[2]);
                property.type = type_of(words[3]);
                property.name = words[4];
                if (!is_integer(property.count_type)) {
                    fail_at_line(place, line,
                                 "list '" + shown_token(property.name) + "' has count type " +
                                     std::string(words[2]) + "; expected an integer type");
                }
            } else {
                expect_words(3, "property TYPE NAME");
                property.type = type_of(words[1]);
                property.name = words[2];
            }
            // Names become attribute names, so a printable one is kept whole (shown_token would
            // shorten it); messages show it through shown_token.
            const bool printable =
                std::all_of(property.name.begin(), property.name.end(),
                            [](char c) { return c > ' ' && static_cast<unsigned char>(c) < 0x7F; });
            if (!printable) property.name = shown_token(property.name);
            header.elements.back().properties.push_back(std::move(property));
        } else {
            fail_at_line(place, line,
                         "expected a header line (format, element, property, comment, obj_info or "
                         "end_header), found '" +
                             shown_token(text) + "'");
        }
    }
    if (!have_format) fail_at_line(place, line, "the header has no 'format' line");
    return header;
}

/// Values of the body as text: one token each.
class AsciiValues {
  public:
    AsciiValues(std::string_view bytes, const Place& place, std::size_t body) : in_(bytes, place) {
        in_.seek(body);
    }
    double real(PlyType, const char* what) { return in_.read_double(what); }
    long long integer(PlyType, const char* what) { return in_.read_integer(what); }
    void skip(PlyType, const char* what) { in_.read_double(what); }
    void skip_items(std::size_t count, PlyType type, const char* what) {
        for (std::size_t i = 0; i < count; ++i) skip(type, what);
    }
    /// Fails unless element item `index` of `element` can start here.
    void start_item(const PlyElement& element, std::size_t index) {
        if (in_.at_end()) {
            in_.fail("file ends early: the header says " + std::to_string(element.count) + " '" +
                     element.name + "' items, found " + std::to_string(index));
        }
    }
    void start_list(std::size_t, PlyType, const PlyElement&, std::size_t) {}
    /// Line of the next value (for messages of the builder).
    std::size_t line() {
        (void)in_.at_end();
        return in_.line();
    }
    /// Where the next value stands, for fail_at once it has been read.
    std::size_t mark() { return line(); }
    [[noreturn]] void fail_at(std::size_t mark, const std::string& what) {
        fail_at_line(in_.place(), mark, what);
    }
    [[noreturn]] void fail(const std::string& what) { in_.fail(what); }

  private:
    TokenStream in_;
};

/// Values of the body as binary numbers in one byte order.
class BinaryValues {
  public:
    BinaryValues(std::string_view bytes, const Place& place, std::size_t body, std::endian order)
        : in_(bytes, place, body), place_(place), order_(order) {}

    double real(PlyType type, const char* what) {
        switch (type) {
            case PlyType::int8:
                return in_.read<std::int8_t>(order_, what);
            case PlyType::uint8:
                return in_.read<std::uint8_t>(order_, what);
            case PlyType::int16:
                return in_.read<std::int16_t>(order_, what);
            case PlyType::uint16:
                return in_.read<std::uint16_t>(order_, what);
            case PlyType::int32:
                return in_.read<std::int32_t>(order_, what);
            case PlyType::uint32:
                return in_.read<std::uint32_t>(order_, what);
            case PlyType::float32:
                return in_.read<float>(order_, what);
            case PlyType::float64:
                return in_.read<double>(order_, what);
        }
        return 0.0;
    }
    /// \pre is_integer(type), checked when the header was read
    long long integer(PlyType type, const char* what) {
        switch (type) {
            case PlyType::int8:
                return in_.read<std::int8_t>(order_, what);
            case PlyType::uint8:
                return in_.read<std::uint8_t>(order_, what);
            case PlyType::int16:
                return in_.read<std::int16_t>(order_, what);
            case PlyType::uint16:
                return in_.read<std::uint16_t>(order_, what);
            case PlyType::int32:
                return in_.read<std::int32_t>(order_, what);
            case PlyType::uint32:
                return in_.read<std::uint32_t>(order_, what);
            case PlyType::float32:
            case PlyType::float64:
                break;
        }
        in_.fail(std::string("expected ") + what + " of an integer type");
    }
    void skip(PlyType type, const char* what) { in_.skip(type_size(type), what); }
    /// \pre start_list(count, type, ...) passed, so the product cannot overflow
    void skip_items(std::size_t count, PlyType type, const char* what) {
        in_.skip(count * type_size(type), what);
    }
    void start_item(const PlyElement& element, std::size_t index) {
        const std::size_t need = element.min_binary_size();
        if (in_.remaining() < need) {
            in_.fail("file ends early: '" + element.name + "' item " + std::to_string(index) +
                     " of " + std::to_string(element.count) + " needs " + std::to_string(need) +
                     " bytes or more, " + std::to_string(in_.remaining()) + " left");
        }
    }
    /// Fails unless a list of `count` items of `type` fits in what is left, so a lying count
    /// costs neither memory nor time.
    void start_list(std::size_t count, PlyType type, const PlyElement& element, std::size_t index) {
        if (count > in_.remaining() / type_size(type)) {
            in_.fail("file ends early: the list of '" + element.name + "' item " +
                     std::to_string(index) + " has " + std::to_string(count) + " items of " +
                     std::string(type_name(type)) + ", more than the " +
                     std::to_string(in_.remaining()) + " bytes left hold");
        }
    }
    std::size_t line() { return 0; }
    std::size_t mark() { return in_.offset(); }
    [[noreturn]] void fail_at(std::size_t mark, const std::string& what) {
        fail_at_byte(place_, mark, what);
    }
    /// Skips `count` items of an element without lists at once.
    void skip_fixed(const PlyElement& element) {
        const std::size_t size = element.min_binary_size();
        if (size > 0 && element.count > in_.remaining() / size) {
            in_.fail("file ends early: " + std::to_string(element.count) + " '" + element.name +
                     "' items of " + std::to_string(size) + " bytes need more than the " +
                     std::to_string(in_.remaining()) + " bytes left");
        }
        in_.skip(element.count * size, "element data");
    }
    [[noreturn]] void fail(const std::string& what) { in_.fail(what); }

  private:
    ByteReader in_;
    Place place_;
    std::endian order_;
};

const PlyProperty* find_property(const PlyElement& element, std::string_view name) {
    for (const auto& p : element.properties) {
        if (p.name == name) return &p;
    }
    return nullptr;
}

/// An attribute as PLY properties: its name and the properties that hold its columns.
struct PropertyGroup {
    std::string name;
    std::vector<std::size_t> members;  ///< indices into the names grouped, in column order
};

/// The conventional multi-column vertex properties. A group of the same name counts once.
struct KnownGroup {
    std::string_view name;
    std::array<std::string_view, 3> required;  ///< empty entries unused
    std::string_view optional;
};
constexpr KnownGroup known_groups[] = {
    {"color", {"red", "green", "blue"}, "alpha"},
    {"normal", {"nx", "ny", "nz"}, ""},
    {"texcoord", {"s", "t", ""}, ""},
    {"texcoord", {"u", "v", ""}, ""},
    {"texcoord", {"texture_u", "texture_v", ""}, ""},
    {"texcoord", {"texture_s", "texture_t", ""}, ""},
};

/// How vertex properties (other than x, y, z, lists and repeats; names unique) become
/// attributes, ordered by their first property. The reader uses it to read, the writer to check
/// that what it writes reads back as the attributes it was given.
std::vector<PropertyGroup> group_properties(const std::vector<std::string>& names) {
    std::vector<bool> used(names.size(), false);
    std::vector<PropertyGroup> groups;
    const auto find = [&](std::string_view name) -> std::optional<std::size_t> {
        for (std::size_t i = 0; i < names.size(); ++i) {
            if (names[i] == name) return i;
        }
        return std::nullopt;
    };
    // A group may not take the name of a property, or two attributes would share it.
    const auto name_free = [&](std::string_view name) {
        return !find(name) && std::none_of(groups.begin(), groups.end(),
                                           [&](const PropertyGroup& g) { return g.name == name; });
    };
    for (const KnownGroup& known : known_groups) {
        if (!name_free(known.name)) continue;
        PropertyGroup group{std::string(known.name), {}};
        bool complete = true;
        for (const std::string_view member : known.required) {
            if (member.empty()) continue;
            const auto at = find(member);
            if (!at || used[*at]) {
                complete = false;
                break;
            }
            group.members.push_back(*at);
        }
        if (!complete) continue;
        if (const auto at = find(known.optional); !known.optional.empty() && at && !used[*at]) {
            group.members.push_back(*at);
        }
        for (const std::size_t m : group.members) used[m] = true;
        groups.push_back(std::move(group));
    }
    // NAME_0, NAME_1, ... in a row: how the writer stores a k-column attribute.
    for (std::size_t i = 0; i < names.size(); ++i) {
        const std::string& first = names[i];
        if (used[i] || first.size() < 3 || !first.ends_with("_0")) continue;
        const std::string stem = first.substr(0, first.size() - 2);
        std::size_t end = i + 1;
        while (end < names.size() && !used[end] &&
               names[end] == stem + "_" + std::to_string(end - i)) {
            ++end;
        }
        if (end - i < 2 || !name_free(stem)) continue;
        PropertyGroup group{stem, {}};
        for (std::size_t m = i; m < end; ++m) {
            group.members.push_back(m);
            used[m] = true;
        }
        groups.push_back(std::move(group));
    }
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (!used[i]) groups.push_back(PropertyGroup{names[i], {i}});
    }
    const auto first = [](const PropertyGroup& g) {
        return *std::min_element(g.members.begin(), g.members.end());
    };
    std::stable_sort(
        groups.begin(), groups.end(),
        [&](const PropertyGroup& a, const PropertyGroup& b) { return first(a) < first(b); });
    return groups;
}

/// The index list of a face or tristrips element, checked to be a list of integers.
std::size_t index_list(const PlyElement& element, const Place& place) {
    for (std::size_t i = 0; i < element.properties.size(); ++i) {
        const PlyProperty& p = element.properties[i];
        if (p.name != "vertex_indices" && p.name != "vertex_index") continue;
        if (!p.list) {
            fail_at_line(place, element.line,
                         "property '" + p.name + "' of element '" + element.name +
                             "' is a scalar " + std::string(type_name(p.type)) +
                             "; expected a list of vertex indices");
        }
        if (!is_integer(p.type)) {
            fail_at_line(place, element.line,
                         "list '" + p.name + "' of element '" + element.name + "' holds " +
                             std::string(type_name(p.type)) + "; vertex indices must be integers");
        }
        return i;
    }
    fail_at_line(
        place, element.line,
        "element '" + element.name + "' has no list property 'vertex_indices' (or 'vertex_index')");
}

class PlyReader {
  public:
    PlyReader(const PlyHeader& header, const Place& place, MeshBuilder& builder)
        : header_(header), place_(place), builder_(builder) {}

    template <class Values>
    void read(Values& in) {
        for (const PlyElement& element : header_.elements) {
            if (element.name == "vertex") {
                read_vertices(in, element);
            } else if (element.name == "face" || element.name == "tristrips") {
                read_faces(in, element, element.name == "tristrips");
            } else {
                skip_element(in, element);
            }
        }
    }

    /// The attributes read, each with one row per vertex.
    std::vector<VertexAttribute> take_attributes() {
        std::vector<VertexAttribute> out;
        for (std::size_t a = 0; a < attribute_names_.size(); ++a) {
            const std::size_t k = attribute_columns_[a];
            const std::size_t rows = attribute_values_[a].size() / k;
            VertexAttribute attribute{attribute_names_[a], Eigen::MatrixXd(rows, k)};
            for (std::size_t v = 0; v < rows; ++v) {
                for (std::size_t c = 0; c < k; ++c) {
                    attribute.values(static_cast<Eigen::Index>(v), static_cast<Eigen::Index>(c)) =
                        attribute_values_[a][v * k + c];
                }
            }
            attribute_values_[a] = {};
            out.push_back(std::move(attribute));
        }
        return out;
    }

    std::size_t strip_triangles = 0;
    std::size_t degenerate_strip_triangles = 0;
    std::vector<std::string> skipped;
    std::vector<std::string> notes;

  private:
    template <class Values>
    void read_vertices(Values& in, const PlyElement& element) {
        // What each property becomes: a coordinate, a column of an attribute, or nothing.
        struct Slot {
            int axis = -1;
            int attribute = -1;
            std::size_t column = 0;
        };
        std::vector<Slot> slots(element.properties.size());
        const char* axes[3] = {"x", "y", "z"};
        for (int k = 0; k < 3; ++k) {
            const PlyProperty* p = find_property(element, axes[k]);
            if (!p) {
                fail_at_line(place_, element.line,
                             std::string("element 'vertex' has no property '") + axes[k] + "'");
            }
            if (p->list) {
                fail_at_line(place_, element.line,
                             std::string("property '") + axes[k] +
                                 "' of element 'vertex' is a list; expected a number");
            }
            slots[static_cast<std::size_t>(p - element.properties.data())].axis = k;
        }
        std::vector<std::string> names;
        std::vector<std::size_t> property_of;  // of each name
        std::string lists;
        std::string repeats;
        for (std::size_t i = 0; i < element.properties.size(); ++i) {
            const PlyProperty& p = element.properties[i];
            if (slots[i].axis >= 0) continue;
            if (p.list) {
                lists += " " + quoted_token(p.name);
                continue;
            }
            const bool repeated = std::any_of(
                element.properties.begin(), element.properties.begin() + static_cast<long>(i),
                [&](const PlyProperty& q) { return q.name == p.name; });
            if (repeated) {
                repeats += " " + quoted_token(p.name);
                continue;
            }
            names.push_back(p.name);
            property_of.push_back(i);
        }
        if (!lists.empty()) {
            notes.push_back("vertex list properties skipped (a list is not a per-vertex value):" +
                            lists);
        }
        if (!repeats.empty()) {
            notes.push_back("vertex properties declared more than once; the repeats skipped:" +
                            repeats);
        }
        const std::vector<PropertyGroup> groups = group_properties(names);
        attribute_names_.clear();
        attribute_values_.assign(groups.size(), {});
        attribute_columns_.clear();
        for (std::size_t a = 0; a < groups.size(); ++a) {
            attribute_names_.push_back(groups[a].name);
            attribute_columns_.push_back(groups[a].members.size());
            for (std::size_t c = 0; c < groups[a].members.size(); ++c) {
                Slot& slot = slots[property_of[groups[a].members[c]]];
                slot.attribute = static_cast<int>(a);
                slot.column = c;
            }
        }
        for (std::size_t v = 0; v < element.count; ++v) {
            in.start_item(element, v);
            // Grown a row at a time, as the values arrive, so a lying count costs no memory.
            for (std::size_t a = 0; a < groups.size(); ++a) {
                attribute_values_[a].resize((v + 1) * attribute_columns_[a], 0.0);
            }
            double xyz[3] = {0.0, 0.0, 0.0};
            for (std::size_t i = 0; i < element.properties.size(); ++i) {
                const PlyProperty& p = element.properties[i];
                const Slot& slot = slots[i];
                if (p.list) {
                    skip_list(in, p, element, v);
                } else if (slot.axis >= 0) {
                    xyz[slot.axis] = in.real(p.type, "a vertex coordinate");
                } else if (slot.attribute >= 0) {
                    const auto a = static_cast<std::size_t>(slot.attribute);
                    attribute_values_[a][v * attribute_columns_[a] + slot.column] =
                        in.real(p.type, "a vertex attribute value");
                } else {
                    in.skip(p.type, "a vertex property");
                }
            }
            builder_.add_vertex(xyz[0], xyz[1], xyz[2]);
        }
        vertices_read_ = true;
    }

    template <class Values>
    void read_faces(Values& in, const PlyElement& element, bool strips) {
        const std::size_t indices = index_list(element, place_);
        std::vector<long long> corners;
        for (std::size_t f = 0; f < element.count; ++f) {
            in.start_item(element, f);
            const std::size_t line = in.line();
            corners.clear();
            for (std::size_t i = 0; i < element.properties.size(); ++i) {
                const PlyProperty& p = element.properties[i];
                if (i != indices) {
                    if (p.list) {
                        skip_list(in, p, element, f);
                    } else {
                        in.skip(p.type, "a face property");
                    }
                    continue;
                }
                const std::size_t n = list_count(in, p, element, f);
                in.start_list(n, p.type, element, f);
                for (std::size_t k = 0; k < n; ++k) {
                    const std::size_t at = in.mark();
                    const long long index = in.integer(p.type, "a vertex index");
                    if (!(strips && index == -1)) check_index(in, at, index, element, f);
                    corners.push_back(index);
                }
            }
            if (strips) {
                add_strip(corners, line);
            } else {
                builder_.add_polygon(corners, line);
            }
        }
    }

    /// Triangles of a strip "a b c d e ... -1 f g h ...": (a b c), (c b d), (c d e), ...,
    /// every second one flipped so all face the same way. The degenerate triangles that join
    /// strips (two equal corners) are dropped.
    void add_strip(const std::vector<long long>& strip, std::size_t line) {
        std::size_t start = 0;
        while (start < strip.size()) {
            std::size_t end = start;
            while (end < strip.size() && strip[end] != -1) ++end;
            for (std::size_t j = start; j + 2 < end; ++j) {
                long long a = strip[j];
                long long b = strip[j + 1];
                const long long c = strip[j + 2];
                if ((j - start) % 2 == 1) std::swap(a, b);
                if (a == b || b == c || a == c) {
                    ++degenerate_strip_triangles;
                    continue;
                }
                builder_.add_triangle(a, b, c, line);
                ++strip_triangles;
            }
            start = end + 1;
        }
    }

    template <class Values>
    void check_index(Values& in, std::size_t at, long long index, const PlyElement& element,
                     std::size_t item) {
        // Once the vertices are in, an index can be checked where it stands; otherwise the
        // builder checks it at the end.
        if (!vertices_read_) return;
        const std::size_t nv = builder_.num_vertices();
        if (index < 0 || static_cast<std::size_t>(index) >= nv) {
            in.fail_at(at, "'" + element.name + "' item " + std::to_string(item) + " uses vertex " +
                               std::to_string(index) + ", but the file has " + std::to_string(nv) +
                               " vertices (valid: 0 to " + std::to_string(nv == 0 ? 0 : nv - 1) +
                               ")");
        }
    }

    template <class Values>
    std::size_t list_count(Values& in, const PlyProperty& p, const PlyElement& element,
                           std::size_t item) {
        const std::size_t at = in.mark();
        const long long n = in.integer(p.count_type, "a list count");
        if (n < 0) {
            in.fail_at(at, "the list '" + shown_token(p.name) + "' of '" + element.name +
                               "' item " + std::to_string(item) + " has a negative length (" +
                               std::to_string(n) + ")");
        }
        return static_cast<std::size_t>(n);
    }

    template <class Values>
    void skip_list(Values& in, const PlyProperty& p, const PlyElement& element, std::size_t item) {
        const std::size_t n = list_count(in, p, element, item);
        in.start_list(n, p.type, element, item);
        in.skip_items(n, p.type, "a list item");
    }

    template <class Values>
    void skip_element(Values& in, const PlyElement& element) {
        if (skipped.size() < 8) {
            skipped.push_back("'" + element.name + "' (" + std::to_string(element.count) + ")");
        } else if (skipped.size() == 8) {
            skipped.push_back("...");
        }
        if (element.properties.empty()) return;
        if constexpr (std::is_same_v<Values, BinaryValues>) {
            if (!element.has_list()) {
                in.skip_fixed(element);
                return;
            }
        }
        for (std::size_t i = 0; i < element.count; ++i) {
            in.start_item(element, i);
            for (const PlyProperty& p : element.properties) {
                if (p.list) {
                    skip_list(in, p, element, i);
                } else {
                    in.skip(p.type, "a property value");
                }
            }
        }
    }

    const PlyHeader& header_;
    Place place_;
    MeshBuilder& builder_;
    bool vertices_read_ = false;
    std::vector<std::string> attribute_names_;
    std::vector<std::size_t> attribute_columns_;
    std::vector<std::vector<double>> attribute_values_;  ///< row-major, #V by columns
};

}  // namespace

LoadedMesh read_ply(std::string_view bytes, std::string_view source) {
    const Place place{"read_ply", source};
    const PlyHeader header = read_header(bytes, place);

    const PlyElement* vertex = nullptr;
    const PlyElement* face = nullptr;
    bool faces_declared = false;
    std::size_t face_count = 0;
    for (const auto& e : header.elements) {
        if (e.name == "vertex") vertex = &e;
        if (e.name == "face" || e.name == "tristrips") {
            faces_declared = true;
            face_count = std::max(face_count, e.count);
            if (e.name == "face") face = &e;
        }
    }
    if (!vertex) fail_at_line(place, header.end_line, "the header declares no 'vertex' element");
    if (!faces_declared) {
        fail_at_line(
            place, header.end_line,
            "the header declares no 'face' (or 'tristrips') element: a point cloud, not a mesh");
    }
    const std::size_t left = bytes.size() - header.body;
    const bool binary = header.encoding != PlyEncoding::ascii;
    // Fewest bytes a vertex or a face takes: "0 0 0\n" in ASCII; in binary x, y, z, or a count
    // and three indices.
    std::size_t min_item = 6;
    if (binary) {
        min_item = vertex->min_binary_size();
        if (face) {
            const PlyProperty& p = face->properties[index_list(*face, place)];
            min_item = std::min(min_item, type_size(p.count_type) + 3 * type_size(p.type));
        }
    }
    MeshBuilder builder(place, MeshFormat::ply);
    builder.reserve(vertex->count, face_count, left, std::max<std::size_t>(min_item, 1));

    PlyReader reader(header, place, builder);
    if (!binary) {
        AsciiValues in(bytes, place, header.body);
        reader.read(in);
        if (builder.num_polygons() == 0) in.fail("the file has no faces");
    } else {
        BinaryValues in(bytes, place, header.body,
                        header.encoding == PlyEncoding::binary_little_endian ? std::endian::little
                                                                             : std::endian::big);
        reader.read(in);
        if (builder.num_polygons() == 0) in.fail("the file has no faces");
    }

    ReadInfo& info = builder.info();
    info.notes.insert(info.notes.end(), reader.notes.begin(), reader.notes.end());
    if (reader.strip_triangles > 0 || reader.degenerate_strip_triangles > 0) {
        info.notes.push_back(std::to_string(reader.strip_triangles) +
                             " triangles were taken from triangle strips (" +
                             std::to_string(reader.degenerate_strip_triangles) +
                             " degenerate joining triangles dropped)");
    }
    if (!reader.skipped.empty()) {
        std::string note = "elements skipped:";
        for (const auto& s : reader.skipped) note += " " + s;
        info.notes.push_back(note);
    }
    LoadedMesh loaded = std::move(builder).finish();
    loaded.attributes = reader.take_attributes();
    return loaded;
}

namespace {

/// How one attribute is written: its properties, one a column, and their type.
struct PlyColumns {
    std::vector<std::string> names;
    PlyType type = PlyType::float64;
};

bool all_of_values(const Eigen::MatrixXd& values, bool (*test)(double)) {
    return std::all_of(values.data(), values.data() + values.size(), test);
}

PlyColumns columns_of(const VertexAttribute& attribute) {
    PlyColumns out;
    const auto k = static_cast<std::size_t>(attribute.values.cols());
    if (attribute.name == "color" && (k == 3 || k == 4)) {
        out.names = {"red", "green", "blue"};
        if (k == 4) out.names.push_back("alpha");
    } else if (attribute.name == "normal" && k == 3) {
        out.names = {"nx", "ny", "nz"};
    } else if (attribute.name == "texcoord" && k == 2) {
        out.names = {"s", "t"};
    } else if (k == 1) {
        out.names = {attribute.name};
    } else {
        for (std::size_t c = 0; c < k; ++c) {
            out.names.push_back(attribute.name + "_" + std::to_string(c));
        }
    }
    // The narrowest type that holds every value exactly, so that reading gives them back.
    const auto is_byte = [](double v) { return v >= 0.0 && v <= 255.0 && v == std::floor(v); };
    const auto is_float = [](double v) {
        return !std::isfinite(v) || (std::abs(v) <= std::numeric_limits<float>::max() &&
                                     static_cast<double>(static_cast<float>(v)) == v);
    };
    if (out.names[0] == "red" && all_of_values(attribute.values, is_byte)) {
        out.type = PlyType::uint8;
    } else if (all_of_values(attribute.values, is_float)) {
        out.type = PlyType::float32;
    } else {
        out.type = PlyType::float64;
    }
    return out;
}

/// Fails unless the reader groups the properties back into exactly these attributes.
void check_readable(const std::vector<VertexAttribute>& attributes,
                    const std::vector<PlyColumns>& columns) {
    std::vector<std::string> names;
    std::vector<std::size_t> first;  // property of each attribute's first column
    for (std::size_t a = 0; a < attributes.size(); ++a) {
        const std::string& attribute = attributes[a].name;
        first.push_back(names.size());
        for (const std::string& name : columns[a].names) {
            const bool token = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
                return c > ' ' && c < 0x7F;
            });
            if (!token) {
                throw IoError("write_ply: attribute '" + attribute +
                              "': a PLY property name is printable ASCII without white space");
            }
            if (name == "x" || name == "y" || name == "z" ||
                std::find(names.begin(), names.end(), name) != names.end()) {
                throw IoError("write_ply: attribute '" + attribute + "' needs the property '" +
                              name + "', which another attribute or the position already has");
            }
            names.push_back(name);
        }
    }
    const std::vector<PropertyGroup> groups = group_properties(names);
    for (std::size_t a = 0; a < attributes.size(); ++a) {
        std::vector<std::size_t> expected(columns[a].names.size());
        for (std::size_t c = 0; c < expected.size(); ++c) expected[c] = first[a] + c;
        const bool same = a < groups.size() && groups[a].name == attributes[a].name &&
                          groups[a].members == expected;
        if (same) continue;
        const auto columns_text = [](std::size_t n) {
            return std::to_string(n) + (n == 1 ? " column" : " columns");
        };
        std::string read_as = "another grouping";
        for (const PropertyGroup& g : groups) {
            if (std::find(g.members.begin(), g.members.end(), first[a]) != g.members.end()) {
                read_as = "attribute '" + g.name + "' (" + columns_text(g.members.size()) + ")";
            }
        }
        throw IoError("write_ply: attribute '" + attributes[a].name + "' (" +
                      columns_text(expected.size()) + ") would read back as " + read_as +
                      "; rename it");
    }
}

void append_ply_value(std::string& out, double value, PlyType type, bool binary) {
    if (!binary) {
        out +=
            type == PlyType::uint8 ? std::to_string(static_cast<int>(value)) : format_double(value);
        return;
    }
    switch (type) {
        case PlyType::uint8:
            append_binary(out, static_cast<std::uint8_t>(value), std::endian::little);
            return;
        case PlyType::float32:
            append_binary(out, static_cast<float>(value), std::endian::little);
            return;
        default:
            append_binary(out, value, std::endian::little);
            return;
    }
}

}  // namespace

std::string write_ply(const TriMesh& mesh, const std::vector<VertexAttribute>& attributes,
                      const WriteOptions& options) {
    std::vector<PlyColumns> columns;
    for (const VertexAttribute& attribute : attributes) columns.push_back(columns_of(attribute));
    check_readable(attributes, columns);

    const auto nv = static_cast<std::size_t>(mesh.num_vertices());
    const auto nf = static_cast<std::size_t>(mesh.num_faces());
    std::string out = std::string("ply\nformat ") +
                      (options.binary ? "binary_little_endian" : "ascii") +
                      " 1.0\ncomment written by cald\nelement vertex " + std::to_string(nv) +
                      "\nproperty double x\nproperty double y\nproperty double z\n";
    std::size_t row_bytes = 24;
    for (const PlyColumns& c : columns) {
        for (const std::string& name : c.names) {
            out += "property " + std::string(type_name(c.type)) + " " + name + "\n";
            row_bytes += type_size(c.type);
        }
    }
    out += "element face " + std::to_string(nf) +
           "\nproperty list uchar int vertex_indices\nend_header\n";
    const bool binary = options.binary;
    out.reserve(out.size() + nv * (binary ? row_bytes : 3 * row_bytes) + nf * 13);
    for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
        for (int k = 0; k < 3; ++k) {
            if (binary) {
                append_binary(out, mesh.V(v, k), std::endian::little);
            } else {
                if (k > 0) out += ' ';
                out += format_double(mesh.V(v, k));
            }
        }
        for (std::size_t a = 0; a < attributes.size(); ++a) {
            const Eigen::MatrixXd& values = attributes[a].values;
            for (Eigen::Index c = 0; c < values.cols(); ++c) {
                if (!binary) out += ' ';
                append_ply_value(out, values(v, c), columns[a].type, binary);
            }
        }
        if (!binary) out += '\n';
    }
    if (binary) {
        for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
            append_binary(out, std::uint8_t{3}, std::endian::little);
            for (int k = 0; k < 3; ++k) {
                append_binary(out, static_cast<std::int32_t>(mesh.F(f, k)), std::endian::little);
            }
        }
        return out;
    }
    append_triangle_lines(out, mesh.F, "3 ", 0);
    return out;
}

}  // namespace cald::io_detail
