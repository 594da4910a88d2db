// Two unrelated formats share the extension .obj:
//
// Wavefront OBJ (Wavefront Technologies, "Advanced Visualizer" manual, appendix B1): one
// statement per line, "v x y z [w] [r g b]" for vertices and "f v1 v2 v3 ..." for faces, whose
// corners are "v", "v/vt", "v//vn" or "v/vt/vn" with 1-based indices, or negative ones counting
// back from the last vertex read. '#' starts a comment and '\' at the end of a line continues it.
// Texture coordinates, normals, groups, materials and free-form geometry are skipped; line and
// point elements ("l", "p") are skipped with a note.
//
// MNI BIC OBJ (McConnell Brain Imaging Centre, bicpl "io/object_io", used by CIVET and minc):
// free-format ASCII, "P ambient diffuse specular shininess transparency npoints", the points,
// one normal per point, "nitems", a colour flag (0: one RGBA; 1: one per item; 2: one per point)
// with its colours, the cumulative end index of each polygon, then the 0-based point indices.

#include <algorithm>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/geometry.h"
#include "cald/io/detail/mesh_builder.h"
#include "cald/io/formats/formats.h"

namespace cald::io_detail {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
bool is_space(char c) { return is_blank(c) || c == '\n'; }
bool is_letter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool is_word_char(char c) { return is_letter(c) || (c >= '0' && c <= '9') || c == '_'; }

/// Whitespace-separated words of one line.
class Words {
  public:
    explicit Words(std::string_view text) : text_(text) {}
    std::string_view next() {
        while (pos_ < text_.size() && is_blank(text_[pos_])) ++pos_;
        const std::size_t start = pos_;
        while (pos_ < text_.size() && !is_blank(text_[pos_])) ++pos_;
        return text_.substr(start, pos_ - start);
    }

  private:
    std::string_view text_;
    std::size_t pos_ = 0;
};

/// Logical lines of a Wavefront file: comments removed, '\' continuations joined, line
/// numbers counted from 1 (the number of a joined line is that of its first part).
class ObjLines {
  public:
    explicit ObjLines(std::string_view text) : text_(text) {}

    bool next(std::string_view& line) {
        if (pos_ >= text_.size()) return false;
        first_line_ = line_ + 1;
        std::string_view part = physical();
        if (!continues(part)) {
            line = part;
            return true;
        }
        // Appending each part once keeps a file made of continuations linear to read.
        joined_.assign(part.substr(0, part.size() - 1));
        for (;;) {
            joined_ += ' ';
            if (pos_ >= text_.size()) break;
            part = physical();
            if (!continues(part)) {
                joined_ += part;
                break;
            }
            joined_ += part.substr(0, part.size() - 1);
        }
        line = joined_;
        return true;
    }
    /// Number of the line last returned.
    [[nodiscard]] std::size_t line() const { return first_line_; }
    /// Number of the last physical line read.
    [[nodiscard]] std::size_t last_line() const { return line_; }

  private:
    static bool continues(std::string_view part) { return !part.empty() && part.back() == '\\'; }
    std::string_view physical() {
        std::size_t end = text_.find('\n', pos_);
        if (end == std::string_view::npos) end = text_.size();
        std::string_view part = text_.substr(pos_, end - pos_);
        pos_ = end + 1;
        ++line_;
        if (const std::size_t hash = part.find('#'); hash != std::string_view::npos) {
            part = part.substr(0, hash);  // a '\' inside a comment continues nothing
        }
        while (!part.empty() && part.back() == '\r') part.remove_suffix(1);
        return part;
    }

    std::string_view text_;
    std::size_t pos_ = 0;
    std::size_t line_ = 0;
    std::size_t first_line_ = 0;
    std::string joined_;
};

/// Wavefront statements that carry nothing a triangle mesh needs.
bool skipped_statement(std::string_view keyword) {
    static constexpr std::string_view skipped[] = {
        "vt",     "vn",       "vp",       "g",      "o",      "s",          "usemtl",
        "mtllib", "mg",       "lod",      "maplib", "usemap", "shadow_obj", "trace_obj",
        "bevel",  "c_interp", "d_interp", "ctech",  "stech",  "call",       "csh"};
    for (const std::string_view s : skipped) {
        if (keyword == s) return true;
    }
    return false;
}

/// Free-form curve and surface statements: geometry this reader cannot use.
bool free_form_statement(std::string_view keyword) {
    static constexpr std::string_view free_form[] = {"cstype", "deg",  "bmat", "step", "curv",
                                                     "curv2",  "surf", "parm", "trim", "hole",
                                                     "scrv",   "sp",   "end",  "con"};
    for (const std::string_view s : free_form) {
        if (keyword == s) return true;
    }
    return false;
}

/// The vertex index of one face corner "v", "v/vt", "v//vn" or "v/vt/vn", made zero-based.
long long face_corner(std::string_view token, std::size_t vertices_so_far, const Place& place,
                      std::size_t line) {
    const auto bad = [&] {
        fail_at_line(place, line,
                     "expected a face corner (v, v/vt, v//vn or v/vt/vn with integer indices), "
                     "found '" +
                         shown_token(token) + "'");
    };
    std::string_view parts[3];
    std::size_t n = 0;
    std::size_t start = 0;
    for (;;) {
        const std::size_t slash = token.find('/', start);
        if (n == 3) bad();
        parts[n++] = token.substr(start, slash == std::string_view::npos ? slash : slash - start);
        if (slash == std::string_view::npos) break;
        start = slash + 1;
    }
    long long index = 0;
    if (!parse_integer(parts[0], index)) bad();
    for (std::size_t k = 1; k < n; ++k) {
        long long other = 0;
        if (!parts[k].empty() && !parse_integer(parts[k], other)) bad();
    }
    if (index > 0) return index - 1;
    if (index == 0) {
        fail_at_line(place, line,
                     "face corner '" + shown_token(token) +
                         "' uses vertex index 0; OBJ indices start at 1 (or count back from -1)");
    }
    // index < 0 and vertices_so_far < 2^62, so the sum cannot overflow.
    const long long resolved = static_cast<long long>(vertices_so_far) + index;
    if (resolved < 0) {
        fail_at_line(
            place, line,
            "face corner '" + shown_token(token) + "' counts back past the first vertex: only " +
                std::to_string(vertices_so_far) + " vertices are defined before this line");
    }
    return resolved;
}

}  // namespace

bool looks_like_mni_obj(std::string_view bytes) {
    std::size_t i = 0;
    while (i < bytes.size() && is_space(bytes[i])) ++i;
    return i < bytes.size() && bytes[i] == 'P' && (i + 1 == bytes.size() || is_space(bytes[i + 1]));
}

LoadedMesh read_obj(std::string_view bytes, std::string_view source) {
    if (looks_like_mni_obj(bytes)) return read_mni_obj(bytes, source);
    const Place place{"read_obj", source};
    {
        // "L" (an MNI line object) is no Wavefront statement: say what the file is.
        TokenStream peek(bytes, place);
        if (peek.next() == "L") return read_mni_obj(bytes, source);
    }

    MeshBuilder builder(place, MeshFormat::obj);
    ObjLines lines(bytes);
    std::vector<long long> corners;
    std::size_t lines_and_points = 0;
    std::size_t free_form = 0;
    std::size_t unknown = 0;
    std::string first_unknown;
    std::size_t first_unknown_line = 0;

    std::string_view text;
    while (lines.next(text)) {
        Words words(text);
        const std::string_view keyword = words.next();
        if (keyword.empty()) continue;
        const std::size_t line = lines.line();
        if (keyword == "v") {
            double xyz[3] = {0.0, 0.0, 0.0};
            std::size_t n = 0;
            for (std::string_view token = words.next(); !token.empty(); token = words.next()) {
                double value = 0.0;
                if (!parse_double(token, value)) {
                    fail_at_line(place, line,
                                 "expected a vertex coordinate (a number), found '" +
                                     shown_token(token) + "'");
                }
                if (n < 3) xyz[n] = value;
                ++n;
            }
            if (n < 3) {
                fail_at_line(place, line,
                             "a vertex needs 3 coordinates (v x y z), found " + std::to_string(n));
            }
            builder.add_vertex(xyz[0], xyz[1], xyz[2]);
        } else if (keyword == "f" || keyword == "fo") {
            corners.clear();
            for (std::string_view token = words.next(); !token.empty(); token = words.next()) {
                corners.push_back(face_corner(token, builder.num_vertices(), place, line));
            }
            builder.add_polygon(corners, line);
        } else if (keyword == "l" || keyword == "p") {
            ++lines_and_points;
        } else if (skipped_statement(keyword)) {
            continue;
        } else if (free_form_statement(keyword)) {
            ++free_form;
        } else {
            bool word = is_letter(keyword.front()) && keyword.size() <= 32;
            for (const char c : keyword) word = word && is_word_char(c);
            if (!word) {
                fail_at_line(place, line,
                             "expected an OBJ statement (v, f, vt, vn, g, o, ...), found '" +
                                 shown_token(keyword) + "'");
            }
            // A statement of some extension: skipping it loses nothing a mesh needs.
            if (unknown++ == 0) {
                first_unknown = keyword;
                first_unknown_line = line;
            }
        }
    }

    if (builder.num_polygons() == 0) {
        const std::size_t end_line = std::max<std::size_t>(lines.last_line(), 1);
        if (builder.num_vertices() == 0) {
            fail_at_line(place, end_line,
                         "end of file, and no vertex ('v') or face ('f') was found: this is not "
                         "a Wavefront OBJ mesh");
        }
        fail_at_line(place, end_line,
                     "end of file after " + std::to_string(builder.num_vertices()) +
                         " vertices, but no face ('f') was found");
    }
    ReadInfo& info = builder.info();
    if (lines_and_points > 0) {
        info.notes.push_back(std::to_string(lines_and_points) +
                             " line and point elements ('l', 'p') were ignored");
    }
    if (free_form > 0) {
        info.notes.push_back(std::to_string(free_form) +
                             " free-form geometry statements (curv, surf, ...) were ignored");
    }
    if (unknown > 0) {
        info.notes.push_back(std::to_string(unknown) + " statements of unknown kind were ignored " +
                             "(the first: '" + first_unknown + "' on line " +
                             std::to_string(first_unknown_line) + ")");
    }
    return std::move(builder).finish();
}

std::string write_obj(const TriMesh& mesh, const WriteOptions&) {
    std::string out;
    append_vertex_lines(out, mesh.V, "v ");
    append_triangle_lines(out, mesh.F, "f ", 1);
    return out;
}

LoadedMesh read_mni_obj(std::string_view bytes, std::string_view source) {
    const Place place{"read_mni_obj", source};
    TokenStream in(bytes, place);
    const std::string_view marker = in.expect("the MNI object marker 'P'");
    if (marker == "L") {
        in.fail(
            "this is an MNI line object ('L'), not a surface; only polygon objects ('P') "
            "can be read");
    }
    if (marker == "p") {
        in.fail("binary MNI objects ('p') are not supported; convert the file to ASCII first");
    }
    if (marker != "P") {
        in.fail("expected the MNI polygon object marker 'P', found '" + shown_token(marker) + "'");
    }
    for (const char* what : {"the ambient coefficient", "the diffuse coefficient",
                             "the specular coefficient", "the shininess", "the transparency"}) {
        in.read_double(what);
    }
    const std::size_t np = in.read_count("the point count", bytes.size());

    MeshBuilder builder(place, MeshFormat::mni_obj);
    builder.reserve(np, np, bytes.size() - in.offset(), 12);
    for (std::size_t v = 0; v < np; ++v) {
        if (in.at_end()) {
            in.fail("file ends early: the header says " + std::to_string(np) + " points, found " +
                    std::to_string(v));
        }
        const double x = in.read_double("a point coordinate");
        const double y = in.read_double("a point coordinate");
        const double z = in.read_double("a point coordinate");
        builder.add_vertex(x, y, z);
    }
    for (std::size_t v = 0; v < np; ++v) {
        if (in.at_end()) {
            in.fail("file ends early: expected " + std::to_string(np) + " normals, found " +
                    std::to_string(v));
        }
        for (int k = 0; k < 3; ++k) in.read_double("a normal coordinate");
    }

    const std::size_t nitems = in.read_count("the polygon count", bytes.size());
    const long long colour_flag = in.read_integer("the colour flag");
    std::size_t colours = 0;
    switch (colour_flag) {
        case 0:
            colours = 1;
            break;
        case 1:
            colours = nitems;
            break;
        case 2:
            colours = np;
            break;
        default:
            in.fail("the colour flag is " + std::to_string(colour_flag) +
                    "; expected 0 (one colour), 1 (one per polygon) or 2 (one per point)");
    }
    for (std::size_t c = 0; c < colours; ++c) {
        if (in.at_end()) {
            in.fail("file ends early: expected " + std::to_string(colours) +
                    " RGBA colours, found " + std::to_string(c));
        }
        for (int k = 0; k < 4; ++k) in.read_double("a colour component");
    }

    // Pushed one by one: nitems is only a claim, each end index a token actually read.
    std::vector<std::size_t> ends;
    ends.reserve(std::min(nitems, (bytes.size() - in.offset()) / 2));
    for (std::size_t i = 0; i < nitems; ++i) {
        if (in.at_end()) {
            in.fail("file ends early: expected " + std::to_string(nitems) +
                    " polygon end indices, found " + std::to_string(i));
        }
        const std::size_t end = in.read_count("a polygon end index", bytes.size());
        if (!ends.empty() && end < ends.back()) {
            in.fail("the end index of polygon " + std::to_string(i) + " is " + std::to_string(end) +
                    ", less than that of the polygon before (" + std::to_string(ends.back()) +
                    "); end indices are cumulative");
        }
        ends.push_back(end);
    }
    std::vector<long long> corners;
    std::size_t start = 0;
    for (std::size_t i = 0; i < ends.size(); ++i) {
        if (in.at_end()) {
            in.fail("file ends early: expected the indices of " + std::to_string(nitems) +
                    " polygons (" + std::to_string(ends.back()) + " indices), found " +
                    std::to_string(start));
        }
        const std::size_t line = in.line();
        corners.clear();
        for (std::size_t k = start; k < ends[i]; ++k) {
            corners.push_back(in.read_integer("a point index"));
        }
        builder.add_polygon(corners, line);
        start = ends[i];
    }
    if (!in.at_end()) {
        in.fail("expected the end of the file after the last polygon, found '" +
                shown_token(in.next()) + "'; files with more than one object are not supported");
    }
    if (builder.num_polygons() == 0) in.fail("the object has no polygons");
    return std::move(builder).finish();
}

std::string write_mni_obj(const TriMesh& mesh, const WriteOptions&) {
    const Eigen::Matrix<double, Eigen::Dynamic, 3> normals = vertex_normals(mesh);
    const auto nv = static_cast<std::size_t>(mesh.num_vertices());
    const auto nf = static_cast<std::size_t>(mesh.num_faces());
    std::string out;
    out.reserve(nv * 120 + nf * 40 + 64);
    // Surface properties as bicpl writes them by default: ambient, diffuse, specular, shininess,
    // transparency (1 is opaque).
    out += "P 0.3 0.3 0.4 10 1 " + std::to_string(nv) + "\n";
    for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
        out += " " + format_double(mesh.V(v, 0)) + " " + format_double(mesh.V(v, 1)) + " " +
               format_double(mesh.V(v, 2)) + "\n";
    }
    out += "\n";
    for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
        out += " " + format_double(normals(v, 0)) + " " + format_double(normals(v, 1)) + " " +
               format_double(normals(v, 2)) + "\n";
    }
    out += "\n " + std::to_string(nf) + "\n 0 1 1 1 1\n\n";
    for (std::size_t f = 0; f < nf; ++f) {
        out += " " + std::to_string(3 * (f + 1));
        if (f % 8 == 7 || f + 1 == nf) out += "\n";
    }
    out += "\n";
    for (std::size_t i = 0; i < 3 * nf; ++i) {
        out +=
            " " + std::to_string(mesh.F(static_cast<Eigen::Index>(i / 3), static_cast<int>(i % 3)));
        if (i % 8 == 7 || i + 1 == 3 * nf) out += "\n";
    }
    return out;
}

}  // namespace cald::io_detail
