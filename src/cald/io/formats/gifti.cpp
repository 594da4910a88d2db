// GIfTI surfaces (.gii, .surf.gii: FreeSurfer's mris_convert, nilearn, HCP), read and written
// through Debian's libgiftiio. A surface is two DataArrays: NIFTI_INTENT_POINTSET (#V by 3,
// float32 or float64) and NIFTI_INTENT_TRIANGLE (#F by 3, int32), each row- or column-major.
//
// libgiftiio reads and writes only named files, keeps its parser state in globals, prints its
// diagnostics to stderr whatever the verbosity, and trusts the file: it allocates what the Dim
// attributes say, fills short data with zeros without a word, and crashes on some misplaced
// elements. So the reader first checks the XML itself (structure, depth, every DataArray's
// attributes, the length of its encoded data) and hands libgiftiio only files it can read;
// libgiftiio then runs under a mutex, on a private temporary file, with stderr captured, and
// anything it says is an error.
//
// Based on: the GIfTI Surface Data Format 1.0 (Harwell et al., 2011) and libgiftiio's
// gifti_xml.c (R. Reynolds), whose element table and decoding rules the checks mirror.

extern "C" {
#include <gifti_io.h>
}
#include <nifti1.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "cald/core/errors.h"
#include "cald/io/detail/file_bytes.h"
#include "cald/io/detail/mesh_builder.h"
#include "cald/io/formats/formats.h"

namespace cald::io_detail {
namespace {

// ---------------------------------------------------------------------------------------------
// libgiftiio plumbing: one lock for its globals, a temporary file, stderr capture, image owner.

std::mutex& giftiio_mutex() {
    static std::mutex mutex;
    return mutex;
}

struct ImageFree {
    void operator()(gifti_image* image) const { gifti_free_image(image); }
};
using ImagePtr = std::unique_ptr<gifti_image, ImageFree>;

std::string errno_text() { return std::strerror(errno); }

/// A private file made by mkstemp in the system temporary folder, removed when the object goes.
class TempFile {
  public:
    /// `unlinked`: remove the name at once (the file lives on through the descriptor).
    TempFile(std::string_view who, std::string_view source, bool unlinked) {
        std::string pattern;
        try {
            pattern = (std::filesystem::temp_directory_path() / "cald-gifti-XXXXXX").string();
        } catch (const std::filesystem::filesystem_error& e) {
            throw IoError(std::string(who) + ": " + std::string(source) +
                          ": no temporary folder for libgiftiio: " + e.what());
        }
        fd_ = ::mkstemp(pattern.data());
        if (fd_ < 0) {
            throw IoError(std::string(who) + ": " + std::string(source) +
                          ": cannot create a temporary file " + pattern + " for libgiftiio (" +
                          errno_text() + ")");
        }
        if (unlinked) {
            ::unlink(pattern.c_str());
        } else {
            path_ = pattern;
        }
    }
    ~TempFile() {
        if (fd_ >= 0) ::close(fd_);
        if (!path_.empty()) ::unlink(path_.c_str());
    }
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;

    [[nodiscard]] int fd() const { return fd_; }
    [[nodiscard]] const std::string& path() const { return path_; }

    /// True if all bytes were written.
    bool write_all(std::string_view bytes) const {
        while (!bytes.empty()) {
            const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) return false;
            bytes.remove_prefix(static_cast<std::size_t>(n));
        }
        return true;
    }
    /// Up to `limit` bytes from the start of the file.
    [[nodiscard]] std::string read_start(std::size_t limit) const {
        std::string out(limit, '\0');
        std::size_t got = 0;
        while (got < limit) {
            const ssize_t n = ::pread(fd_, out.data() + got, limit - got, static_cast<off_t>(got));
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) break;
            got += static_cast<std::size_t>(n);
        }
        out.resize(got);
        return out;
    }

  private:
    int fd_ = -1;
    std::string path_;
};

/// Sends file descriptor 2 into a private temporary file while it lives, so that libgiftiio's
/// messages reach the caller as an exception rather than the terminal. Process-wide for that
/// moment: output another thread writes to stderr meanwhile lands here too.
class StderrCapture {
  public:
    StderrCapture(std::string_view who, std::string_view source) : sink_(who, source, true) {
        std::fflush(stderr);
        saved_ = ::dup(2);
        if (saved_ < 0 && errno != EBADF) return;  // could not restore it: leave stderr alone
        active_ = ::dup2(sink_.fd(), 2) >= 0;
    }
    ~StderrCapture() { restore(); }
    StderrCapture(const StderrCapture&) = delete;
    StderrCapture& operator=(const StderrCapture&) = delete;

    /// Restores stderr and returns what was written to it meanwhile (the first 4 KiB).
    std::string finish() {
        restore();
        return sink_.read_start(4096);
    }

  private:
    void restore() {
        if (!active_) return;
        std::fflush(stderr);
        if (saved_ >= 0) {
            ::dup2(saved_, 2);
            ::close(saved_);
            saved_ = -1;
        } else {
            ::close(2);  // stderr was closed before; leave it so
        }
        active_ = false;
    }
    TempFile sink_;
    int saved_ = -1;
    bool active_ = false;
};

/// The first line of libgiftiio's output, without its "** " prefix.
std::string first_message(const std::string& text) {
    std::string_view line(text);
    line = line.substr(0, line.find('\n'));
    while (!line.empty() && (line.front() == '*' || line.front() == ' ')) line.remove_prefix(1);
    std::string out(line.substr(0, 200));
    for (char& c : out) {
        if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7F) c = '?';
    }
    return out;
}

/// Sets libgiftiio's globals the way cald needs them (every call: they are process-wide).
void configure_giftiio() {
    gifti_set_verb(0);
    // Skip characters outside the base64 alphabet (line breaks) without complaint; the scan
    // below has already refused everything else.
    gifti_set_b64_check(GIFTI_B64_CHECK_SKIP);
}

// ---------------------------------------------------------------------------------------------
// The scan: a strict reading of the XML that libgiftiio will see.

constexpr std::size_t max_depth = 8;              // GIfTI needs 6 (with CDATA)
constexpr long long max_array_bytes = 1LL << 30;  // libgiftiio computes sizes in int
constexpr long long deflate_max_ratio = 1100;     // zlib inflates at most ~1032 : 1

enum class Element {
    gifti,
    metadata,
    md,
    name,
    value,
    labeltable,
    label,
    dataarray,
    cstm,
    data,
    dataspace,
    xformspace,
    matrixdata,
    unknown
};

Element element_of(std::string_view name) {
    struct Entry {
        std::string_view name;
        Element element;
    };
    static constexpr Entry entries[] = {
        {"GIFTI", Element::gifti},
        {"MetaData", Element::metadata},
        {"MD", Element::md},
        {"Name", Element::name},
        {"Value", Element::value},
        {"LabelTable", Element::labeltable},
        {"Label", Element::label},
        {"DataArray", Element::dataarray},
        {"CoordinateSystemTransformMatrix", Element::cstm},
        {"Data", Element::data},
        {"DataSpace", Element::dataspace},
        {"TransformedSpace", Element::xformspace},
        {"MatrixData", Element::matrixdata},
    };
    for (const Entry& e : entries) {
        if (e.name == name) return e.element;
    }
    return Element::unknown;
}

/// Where libgiftiio's element table puts an element: the one or two elements that may hold it.
struct Placement {
    Element first;
    Element second;
    const char* names;
};

std::optional<Placement> placement_of(Element child) {
    switch (child) {
        case Element::metadata:
            return Placement{Element::gifti, Element::dataarray, "GIFTI or DataArray"};
        case Element::md:
            return Placement{Element::metadata, Element::metadata, "MetaData"};
        case Element::name:
        case Element::value:
            return Placement{Element::md, Element::md, "MD"};
        case Element::labeltable:
        case Element::dataarray:
            return Placement{Element::gifti, Element::gifti, "GIFTI"};
        case Element::label:
            return Placement{Element::labeltable, Element::labeltable, "LabelTable"};
        case Element::cstm:
        case Element::data:
            return Placement{Element::dataarray, Element::dataarray, "DataArray"};
        case Element::dataspace:
        case Element::xformspace:
        case Element::matrixdata:
            return Placement{Element::cstm, Element::cstm, "CoordinateSystemTransformMatrix"};
        case Element::gifti:
        case Element::unknown:
            break;
    }
    return std::nullopt;
}

enum class Encoding { ascii, base64, gzip_base64 };
enum class Kind { signed_integer, unsigned_integer, real, other };

struct NiftiType {
    std::string_view name;
    int code;
    int bytes;
    Kind kind;
};

constexpr NiftiType nifti_types[] = {
    {"NIFTI_TYPE_UINT8", NIFTI_TYPE_UINT8, 1, Kind::unsigned_integer},
    {"NIFTI_TYPE_INT16", NIFTI_TYPE_INT16, 2, Kind::signed_integer},
    {"NIFTI_TYPE_INT32", NIFTI_TYPE_INT32, 4, Kind::signed_integer},
    {"NIFTI_TYPE_FLOAT32", NIFTI_TYPE_FLOAT32, 4, Kind::real},
    {"NIFTI_TYPE_COMPLEX64", NIFTI_TYPE_COMPLEX64, 8, Kind::other},
    {"NIFTI_TYPE_FLOAT64", NIFTI_TYPE_FLOAT64, 8, Kind::real},
    {"NIFTI_TYPE_RGB24", NIFTI_TYPE_RGB24, 3, Kind::other},
    {"NIFTI_TYPE_INT8", NIFTI_TYPE_INT8, 1, Kind::signed_integer},
    {"NIFTI_TYPE_UINT16", NIFTI_TYPE_UINT16, 2, Kind::unsigned_integer},
    {"NIFTI_TYPE_UINT32", NIFTI_TYPE_UINT32, 4, Kind::unsigned_integer},
    {"NIFTI_TYPE_INT64", NIFTI_TYPE_INT64, 8, Kind::signed_integer},
    {"NIFTI_TYPE_UINT64", NIFTI_TYPE_UINT64, 8, Kind::unsigned_integer},
    {"NIFTI_TYPE_FLOAT128", NIFTI_TYPE_FLOAT128, 16, Kind::other},
    {"NIFTI_TYPE_COMPLEX128", NIFTI_TYPE_COMPLEX128, 16, Kind::other},
    {"NIFTI_TYPE_COMPLEX256", NIFTI_TYPE_COMPLEX256, 32, Kind::other},
    {"NIFTI_TYPE_RGBA32", NIFTI_TYPE_RGBA32, 4, Kind::other},
};

const NiftiType* nifti_type(std::string_view name) {
    for (const NiftiType& t : nifti_types) {
        if (t.name == name) return &t;
    }
    return nullptr;
}

/// What the scan learned about one DataArray.
struct ArrayInfo {
    std::size_t line = 0;  ///< line of its start tag
    const NiftiType* type = nullptr;
    Encoding encoding = Encoding::ascii;
    long long values = 0;
    bool has_order = false;
};

struct ScanResult {
    std::size_t gifti_line = 0;
    std::vector<ArrayInfo> arrays;
};

struct Attribute {
    std::string_view name;
    std::string_view value;
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

bool is_name_char(char c) {
    return !is_space(c) && c != '/' && c != '>' && c != '=' && c != '<' && c != '"' && c != '\'';
}

/// Elements whose text libgiftiio stores as a string or decodes (and that may hold no elements).
bool holds_text(Element e) {
    return e == Element::name || e == Element::value || e == Element::label ||
           e == Element::dataspace || e == Element::xformspace || e == Element::data ||
           e == Element::matrixdata;
}

class Scanner {
  public:
    Scanner(std::string_view text, const Place& place) : s_(text), place_(place) {}

    ScanResult run() {
        if (s_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // UTF-8 byte order mark
        while (pos_ < s_.size()) {
            if (s_[pos_] != '<') {
                text();
            } else if (starts("<!--")) {
                not_in_data("a comment");
                skip_past(pos_ + 4, "-->", "a comment");
            } else if (starts("<![CDATA[")) {
                cdata();
            } else if (starts("<?")) {
                not_in_data("a processing instruction");
                skip_past(pos_ + 2, "?>", "a processing instruction");
            } else if (starts("<!DOCTYPE")) {
                doctype();
            } else if (starts("<!")) {
                fail_at(pos_, "unexpected markup " + quoted_token(s_.substr(pos_, 12)));
            } else if (starts("</")) {
                end_tag();
            } else {
                start_tag();
            }
        }
        if (!root_seen_) fail_at(s_.size(), "no <GIFTI> element; this is not a GIfTI file");
        if (!stack_.empty()) {
            fail_at(s_.size(),
                    "file ends early: <" + std::string(stack_.back().name) + "> is not closed");
        }
        return std::move(result_);
    }

  private:
    struct Open {
        std::string_view name;
        Element element;
        bool skipped;                ///< an element libgiftiio ignores (and everything in it)
        bool after_cdata = false;    ///< a CDATA section has ended in this element
        unsigned children_seen = 0;  ///< bit per Element kind
    };

    [[noreturn]] void fail_at(std::size_t pos, const std::string& what) const {
        fail_at_line(place_, line_of(pos), what);
    }
    [[nodiscard]] std::size_t line_of(std::size_t pos) const {
        pos = std::min(pos, s_.size());
        std::size_t line = 1;
        for (std::size_t i = 0; i < pos; ++i) line += s_[i] == '\n';
        return line;
    }
    /// line_of for positions that only grow, in linear time overall.
    std::size_t line_here(std::size_t pos) {
        for (; counted_ < pos; ++counted_) counted_line_ += s_[counted_] == '\n';
        return counted_line_;
    }
    [[nodiscard]] bool starts(std::string_view prefix) const {
        return s_.compare(pos_, prefix.size(), prefix) == 0;
    }
    void skip_past(std::size_t from, std::string_view end, const char* what) {
        const std::size_t at = s_.find(end, from);
        if (at == std::string_view::npos) {
            fail_at(pos_, std::string("file ends early: ") + what + " is not closed");
        }
        pos_ = at + end.size();
    }
    [[nodiscard]] std::string array_name() const {
        return "DataArray " + std::to_string(result_.arrays.size() - 1);
    }

    /// <Data> must be one run of text, as the checks of check_data see it.
    void not_in_data(const char* what) const {
        if (!stack_.empty() && stack_.back().element == Element::data && !stack_.back().skipped) {
            fail_at(pos_, std::string(what) + " inside <Data>; Data holds only the encoded values");
        }
    }

    void text() {
        const std::size_t start = pos_;
        std::size_t end = s_.find('<', pos_);
        if (end == std::string_view::npos) end = s_.size();
        pos_ = end;
        const std::string_view t = s_.substr(start, end - start);
        if (stack_.empty()) {
            for (std::size_t i = 0; i < t.size(); ++i) {
                if (!is_space(t[i])) {
                    fail_at(start + i, std::string(root_seen_ ? "text after" : "text before") +
                                           " the GIFTI element: " + quoted_token(t.substr(i)));
                }
            }
        } else if (stack_.back().skipped) {
            return;
        } else if (stack_.back().element == Element::data) {
            data_text_ = t;
            data_text_at_ = start;
        } else if (stack_.back().after_cdata) {
            // libgiftiio forgets where the text goes once a CDATA section ends, and crashes.
            fail_at(start, "text after the CDATA section in <" + std::string(stack_.back().name) +
                               ">; the CDATA section must end the element");
        }
    }

    void cdata() {
        if (stack_.empty()) fail_at(pos_, "CDATA outside the GIFTI element");
        Open& parent = stack_.back();
        if (!parent.skipped) {
            if (parent.after_cdata) {
                fail_at(pos_, "a second CDATA section in <" + std::string(parent.name) + ">");
            }
            parent.after_cdata = true;
            const Element e = parent.element;
            if (e != Element::name && e != Element::value && e != Element::label &&
                e != Element::dataspace && e != Element::xformspace && e != Element::matrixdata) {
                fail_at(pos_, "CDATA inside <" + std::string(parent.name) +
                                  ">; GIfTI puts CDATA only in Name, Value, Label, DataSpace, "
                                  "TransformedSpace and MatrixData");
            }
        }
        if (stack_.size() + 1 > max_depth) {
            fail_at(pos_, "elements nest deeper than " + std::to_string(max_depth));
        }
        skip_past(pos_ + 9, "]]>", "a CDATA section");
    }

    void doctype() {
        if (root_seen_ || !stack_.empty()) fail_at(pos_, "a DOCTYPE after the start of GIFTI");
        char quote = '\0';
        for (std::size_t i = pos_ + 9; i < s_.size(); ++i) {
            const char c = s_[i];
            if (quote != '\0') {
                if (c == quote) quote = '\0';
            } else if (c == '"' || c == '\'') {
                quote = c;
            } else if (c == '[') {
                fail_at(i,
                        "a DOCTYPE with an internal subset (entity declarations) is not "
                        "accepted in GIfTI files");
            } else if (c == '>') {
                pos_ = i + 1;
                return;
            }
        }
        fail_at(pos_, "file ends early: the DOCTYPE is not closed");
    }

    std::string_view read_name() {
        const std::size_t start = pos_;
        while (pos_ < s_.size() && is_name_char(s_[pos_])) ++pos_;
        return s_.substr(start, pos_ - start);
    }
    void skip_space() {
        while (pos_ < s_.size() && is_space(s_[pos_])) ++pos_;
    }

    void end_tag() {
        const std::size_t at = pos_;
        pos_ += 2;
        const std::string_view name = read_name();
        skip_space();
        if (pos_ >= s_.size() || s_[pos_] != '>') {
            fail_at(at, "expected '>' to end </" + std::string(name) + ">");
        }
        ++pos_;
        if (stack_.empty() || stack_.back().name != name) {
            fail_at(at, "</" + std::string(name) + "> does not close " +
                            (stack_.empty() ? std::string("any element")
                                            : "<" + std::string(stack_.back().name) + ">"));
        }
        const Open closed = stack_.back();
        stack_.pop_back();
        close(closed, at);
    }

    void start_tag() {
        const std::size_t at = pos_;
        ++pos_;
        const std::string_view name = read_name();
        if (name.empty()) fail_at(at, "expected an element name after '<'");
        attributes_.clear();
        bool empty = false;
        for (;;) {
            skip_space();
            if (pos_ >= s_.size()) {
                fail_at(at, "file ends early: the tag <" + std::string(name) + " is not closed");
            }
            if (s_[pos_] == '>') {
                ++pos_;
                break;
            }
            if (s_[pos_] == '/') {
                if (pos_ + 1 >= s_.size() || s_[pos_ + 1] != '>') {
                    fail_at(pos_, "expected '/>' in <" + std::string(name) + ">");
                }
                pos_ += 2;
                empty = true;
                break;
            }
            const std::string_view attribute = read_name();
            skip_space();
            if (attribute.empty() || pos_ >= s_.size() || s_[pos_] != '=') {
                fail_at(pos_,
                        "expected an attribute name=\"value\" in <" + std::string(name) + ">");
            }
            ++pos_;
            skip_space();
            if (pos_ >= s_.size() || (s_[pos_] != '"' && s_[pos_] != '\'')) {
                fail_at(pos_, "expected a quoted value for " + std::string(attribute));
            }
            const char quote = s_[pos_++];
            const std::size_t end = s_.find(quote, pos_);
            if (end == std::string_view::npos) {
                fail_at(pos_, "file ends early: the value of " + std::string(attribute) +
                                  " is not closed");
            }
            attributes_.push_back({attribute, s_.substr(pos_, end - pos_)});
            pos_ = end + 1;
        }
        open(name, at);
        if (empty) {
            const Open closed = stack_.back();
            stack_.pop_back();
            close(closed, pos_);
        }
    }

    [[nodiscard]] std::optional<std::string_view> attribute(std::string_view name) const {
        for (const Attribute& a : attributes_) {
            if (a.name == name) return a.value;
        }
        return std::nullopt;
    }

    /// A value libgiftiio will read as a number or a name: refused if an entity could make
    /// expat see something else than this scan does.
    std::optional<std::string_view> plain_attribute(std::string_view name, std::size_t at) const {
        const auto value = attribute(name);
        if (value && value->find('&') != std::string_view::npos) {
            fail_at(at, std::string(name) + "=" + quoted_token(*value) +
                            ": character references are not accepted here");
        }
        return value;
    }

    long long positive_integer(std::string_view name, std::string_view value,
                               std::size_t at) const {
        long long n = 0;
        const bool digits = !value.empty() && std::all_of(value.begin(), value.end(), [](char c) {
            return c >= '0' && c <= '9';
        });
        if (!digits || !parse_integer(value, n) || n < 1 || n > std::numeric_limits<int>::max()) {
            fail_at(at, array_name() + ": " + std::string(name) + " is " + quoted_token(value) +
                            "; expected a whole number from 1 to 2147483647");
        }
        return n;
    }

    void open(std::string_view name, std::size_t at) {
        const Element element = element_of(name);
        if (stack_.empty()) {
            if (root_seen_) fail_at(at, "a second root element <" + std::string(name) + ">");
            if (element != Element::gifti) {
                fail_at(at, "expected the root element <GIFTI>, found <" + std::string(name) + ">");
            }
        }
        if (stack_.size() + 1 > max_depth) {
            fail_at(at, "elements nest deeper than " + std::to_string(max_depth));
        }
        const bool parent_skipped = !stack_.empty() && stack_.back().skipped;
        if (parent_skipped && element != Element::unknown) {
            // libgiftiio runs the end-of-element actions of Data, DataArray and GIFTI even
            // inside an element it skips, on arrays that do not exist.
            fail_at(at, "<" + std::string(name) + "> inside the unknown element <" +
                            std::string(stack_.back().name) + ">");
        }
        if (!stack_.empty() && !parent_skipped) {
            Open& parent = stack_.back();
            if (holds_text(parent.element)) {
                fail_at(at, "<" + std::string(name) + "> inside <" + std::string(parent.name) +
                                ">, which holds only text");
            }
            if (element == Element::gifti) {
                fail_at(at, "<GIFTI> inside <" + std::string(parent.name) + ">");
            }
            if (const auto placement = placement_of(element); placement &&
                                                              parent.element != placement->first &&
                                                              parent.element != placement->second) {
                fail_at(at, "<" + std::string(name) + "> inside <" + std::string(parent.name) +
                                ">; it belongs in " + placement->names);
            }
            // libgiftiio leaks or overwrites the first of these.
            const unsigned bit = 1u << static_cast<unsigned>(element);
            if (element != Element::unknown && element != Element::md &&
                element != Element::label && element != Element::dataarray &&
                element != Element::cstm && (parent.children_seen & bit) != 0) {
                fail_at(at, "a second <" + std::string(name) + "> in <" + std::string(parent.name) +
                                ">");
            }
            parent.children_seen |= bit;
        }
        const bool skipped = parent_skipped || element == Element::unknown;
        stack_.push_back({name, element, skipped});
        if (skipped) return;

        switch (element) {
            case Element::gifti:
                open_gifti(at);
                break;
            case Element::dataarray:
                open_array(at);
                break;
            case Element::data:
                data_text_ = {};
                data_text_at_ = pos_;
                break;
            default:
                break;
        }
    }

    void open_gifti(std::size_t at) {
        root_seen_ = true;
        result_.gifti_line = line_here(at);
        const auto count = plain_attribute("NumberOfDataArrays", at);
        long long n = -1;
        if (!count || !parse_integer(*count, n) || n < 0) {
            fail_at(at, "<GIFTI> needs NumberOfDataArrays=\"n\" (a count), found " +
                            (count ? quoted_token(*count) : std::string("none")));
        }
        expected_arrays_ = n;
    }

    void open_array(std::size_t at) {
        ArrayInfo& array = result_.arrays.emplace_back();
        array.line = line_here(at);

        const auto type_name = plain_attribute("DataType", at);
        array.type = type_name ? nifti_type(*type_name) : nullptr;
        if (!array.type) {
            fail_at(at, array_name() + ": DataType is " +
                            (type_name ? quoted_token(*type_name) : std::string("missing")) +
                            "; expected a NIFTI type such as NIFTI_TYPE_FLOAT32");
        }

        if (const auto order = plain_attribute("ArrayIndexingOrder", at)) {
            if (*order != "RowMajorOrder" && *order != "ColumnMajorOrder") {
                fail_at(at, array_name() + ": ArrayIndexingOrder is " + quoted_token(*order) +
                                "; expected RowMajorOrder or ColumnMajorOrder");
            }
            array.has_order = true;
        }

        const auto dimensionality = plain_attribute("Dimensionality", at);
        long long dims = 0;
        if (!dimensionality || !parse_integer(*dimensionality, dims) || dims < 1 || dims > 6) {
            fail_at(at,
                    array_name() + ": Dimensionality is " +
                        (dimensionality ? quoted_token(*dimensionality) : std::string("missing")) +
                        "; expected 1 to 6");
        }
        long long values = 1;
        long long last_dim = 0;
        for (long long d = 0; d < dims; ++d) {
            const std::string dim = "Dim" + std::to_string(d);
            const auto text = plain_attribute(dim, at);
            if (!text) fail_at(at, array_name() + ": " + dim + " is missing");
            const long long n = positive_integer(dim, *text, at);
            last_dim = n;
            if (n > max_array_bytes / array.type->bytes / values) {
                fail_at(at, array_name() + ": the dimensions hold more than " +
                                std::to_string(max_array_bytes) + " bytes of data");
            }
            values *= n;
        }
        array.values = values;
        if (dims > 1 && last_dim < 2) {
            fail_at(at, array_name() + ": Dim" + std::to_string(dims - 1) + " is " +
                            std::to_string(last_dim) +
                            "; GIfTI does not allow a last dimension of 1 (use fewer dimensions)");
        }

        const auto encoding = plain_attribute("Encoding", at);
        if (encoding && *encoding == "ASCII") {
            array.encoding = Encoding::ascii;
        } else if (encoding && *encoding == "Base64Binary") {
            array.encoding = Encoding::base64;
        } else if (encoding && *encoding == "GZipBase64Binary") {
            array.encoding = Encoding::gzip_base64;
        } else if (encoding && *encoding == "ExternalFileBinary") {
            fail_at(at, array_name() +
                            ": Encoding ExternalFileBinary (data in another file) is not "
                            "supported; convert the file to GZipBase64Binary");
        } else {
            fail_at(at, array_name() + ": Encoding is " +
                            (encoding ? quoted_token(*encoding) : std::string("missing")) +
                            "; expected ASCII, Base64Binary or GZipBase64Binary");
        }
        if (const auto external = attribute("ExternalFileName"); external && !external->empty()) {
            fail_at(at, array_name() + ": ExternalFileName " + quoted_token(*external) +
                            ": data in another file is not supported");
        }
        if (array.encoding != Encoding::ascii) {
            const auto endian = plain_attribute("Endian", at);
            if (!endian || (*endian != "LittleEndian" && *endian != "BigEndian")) {
                fail_at(at, array_name() + ": Endian is " +
                                (endian ? quoted_token(*endian) : std::string("missing")) +
                                "; binary data needs LittleEndian or BigEndian");
            }
        }
    }

    void close(const Open& element, std::size_t at) {
        if (element.skipped) return;
        if (element.element == Element::data) check_data(at);
        if (element.element == Element::gifti &&
            static_cast<long long>(result_.arrays.size()) != expected_arrays_) {
            fail_at(at, "<GIFTI> says NumberOfDataArrays=\"" + std::to_string(expected_arrays_) +
                            "\", but the file has " + std::to_string(result_.arrays.size()));
        }
    }

    /// The encoded values must be exactly what the attributes say, since libgiftiio would
    /// silently leave zeros for missing ones.
    void check_data(std::size_t end_tag) {
        const ArrayInfo& array = result_.arrays.back();
        const std::string_view t = data_text_;
        const std::size_t base = data_text_at_;
        if (t.find('&') != std::string_view::npos) {
            fail_at(base + t.find('&'), array_name() + ": character references in <Data>");
        }
        const long long bytes = array.values * array.type->bytes;
        if (array.encoding == Encoding::ascii) {
            long long count = 0;
            std::size_t i = 0;
            while (i < t.size()) {
                if (is_space(t[i])) {
                    ++i;
                    continue;
                }
                const std::size_t start = i;
                while (i < t.size() && !is_space(t[i])) ++i;
                const std::string_view token = t.substr(start, i - start);
                if (!ascii_value_ok(token, *array.type)) {
                    fail_at(base + start, array_name() + ": " + quoted_token(token) + " is not a " +
                                              std::string(array.type->name.substr(11)) + " value");
                }
                if (++count > array.values) break;
            }
            if (count > array.values) {
                fail_at(base, array_name() + ": <Data> holds more than the " +
                                  std::to_string(array.values) + " values the dimensions say");
            }
            if (count < array.values) {
                fail_at(end_tag, array_name() + ": <Data> holds " + std::to_string(count) +
                                     " values, but the dimensions say " +
                                     std::to_string(array.values));
            }
            return;
        }
        long long chars = 0;
        int pads = 0;
        for (std::size_t i = 0; i < t.size(); ++i) {
            const char c = t[i];
            if (is_space(c)) continue;
            const bool alphabet = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ||
                                  (c >= '0' && c <= '9') || c == '+' || c == '/';
            if (c == '=' && pads < 2) {
                ++pads;
            } else if (!alphabet || pads > 0) {
                fail_at(base + i, array_name() + ": " + quoted_token(t.substr(i, 1)) +
                                      " in <Data> is not base64" +
                                      (pads > 0 ? " (after the '=' padding)" : ""));
            }
            ++chars;
        }
        if (chars % 4 != 0) {
            fail_at(end_tag, array_name() + ": the base64 text has " + std::to_string(chars) +
                                 " characters, not a multiple of 4 (truncated?)");
        }
        const long long decoded = chars / 4 * 3 - pads;
        if (array.encoding == Encoding::base64 && decoded != bytes) {
            fail_at(end_tag, array_name() + ": <Data> holds " + std::to_string(decoded) +
                                 " bytes, but the dimensions and DataType say " +
                                 std::to_string(bytes));
        }
        if (array.encoding == Encoding::gzip_base64 && bytes > deflate_max_ratio * decoded + 1024) {
            fail_at(end_tag, array_name() + ": " + std::to_string(decoded) +
                                 " compressed bytes cannot hold the " + std::to_string(bytes) +
                                 " bytes the dimensions and DataType say");
        }
    }

    static bool ascii_value_ok(std::string_view token, const NiftiType& type) {
        if (type.kind == Kind::real || type.kind == Kind::other) {
            double value = 0;
            return parse_double(token, value);
        }
        long long value = 0;
        if (!parse_integer(token, value)) return false;
        if (type.bytes >= 8) return type.kind == Kind::signed_integer || value >= 0;
        const int bits = 8 * type.bytes;
        if (type.kind == Kind::unsigned_integer) return value >= 0 && value < (1LL << bits);
        return value >= -(1LL << (bits - 1)) && value < (1LL << (bits - 1));
    }

    std::string_view s_;
    Place place_;
    std::size_t pos_ = 0;
    std::size_t counted_ = 0;
    std::size_t counted_line_ = 1;
    std::vector<Open> stack_;
    std::vector<Attribute> attributes_;
    bool root_seen_ = false;
    long long expected_arrays_ = 0;
    std::string_view data_text_;
    std::size_t data_text_at_ = 0;
    ScanResult result_;
};

// ---------------------------------------------------------------------------------------------
// From libgiftiio's image to the mesh.

std::string intent_name(int intent) {
    const char* name = gifti_intent_to_string(intent);
    return name ? std::string(name) : std::to_string(intent);
}

/// Index of the first DataArray with `intent`, naming what the file has instead if none.
int find_array(const gifti_image& image, int intent, const ScanResult& scan, const Place& place) {
    for (int k = 0; k < image.numDA; ++k) {
        if (image.darray[k] && image.darray[k]->intent == intent) return k;
    }
    std::string have;
    for (int k = 0; k < image.numDA; ++k) {
        if (!have.empty()) have += ", ";
        have += std::to_string(k) + " " +
                (image.darray[k] ? intent_name(image.darray[k]->intent) : "?");
    }
    fail_at_line(place, scan.gifti_line,
                 "no DataArray with Intent " + intent_name(intent) + "; a surface needs " +
                     (intent == NIFTI_INTENT_POINTSET ? "its vertex coordinates there"
                                                      : "its triangles there") +
                     " (the file has " + std::to_string(image.numDA) + " DataArrays" +
                     (have.empty() ? "" : ": " + have) + ")");
}

/// Checks a DataArray is #rows by 3 of one of the `types` and has its data.
std::size_t check_array(const gifti_image& image, int k, std::initializer_list<int> types,
                        const char* expected, const ScanResult& scan, const Place& place) {
    const giiDataArray& da = *image.darray[k];
    const std::size_t line =
        static_cast<std::size_t>(k) < scan.arrays.size() ? scan.arrays[k].line : scan.gifti_line;
    const std::string name = "DataArray " + std::to_string(k) + " (" + intent_name(da.intent) + ")";
    bool type_ok = false;
    for (const int t : types) type_ok = type_ok || da.datatype == t;
    if (!type_ok) {
        const char* type_name = gifti_datatype2str(da.datatype);
        fail_at_line(
            place, line,
            name + " has DataType " + (type_name ? type_name : "?") + "; expected " + expected);
    }
    if (da.num_dim != 2 || da.dims[1] != 3 || da.dims[0] < 1) {
        std::string dims;
        for (int d = 0; d < da.num_dim && d < 6; ++d) {
            dims += (d ? " x " : "") + std::to_string(da.dims[d]);
        }
        fail_at_line(place, line,
                     name + " has dimensions " + (dims.empty() ? "none" : dims) +
                         "; expected n x 3 (Dimensionality=\"2\", Dim1=\"3\")");
    }
    if (!da.data || da.nvals != 3LL * da.dims[0]) {
        fail_at_line(place, line, name + " has no data; expected <Data> with its values");
    }
    if (da.ind_ord != GIFTI_IND_ORD_ROW_MAJOR && da.ind_ord != GIFTI_IND_ORD_COL_MAJOR &&
        da.ind_ord != GIFTI_IND_ORD_UNDEF) {
        fail_at_line(place, line, name + " has an unknown ArrayIndexingOrder");
    }
    return static_cast<std::size_t>(da.dims[0]);
}

/// Element (row, column) of an n by 3 array in the file's order.
std::size_t element(const giiDataArray& da, std::size_t n, std::size_t row, std::size_t col) {
    return da.ind_ord == GIFTI_IND_ORD_COL_MAJOR ? col * n + row : 3 * row + col;
}

LoadedMesh mesh_from_image(const gifti_image& image, const ScanResult& scan, const Place& place) {
    if (image.numDA < 0 || static_cast<std::size_t>(image.numDA) != scan.arrays.size() ||
        (image.numDA > 0 && !image.darray)) {
        fail_at_line(place, scan.gifti_line,
                     "libgiftiio found " + std::to_string(image.numDA) + " DataArrays, " +
                         std::to_string(scan.arrays.size()) + " are in the file");
    }
    MeshBuilder builder(place, MeshFormat::gifti);
    const int p = find_array(image, NIFTI_INTENT_POINTSET, scan, place);
    const int t = find_array(image, NIFTI_INTENT_TRIANGLE, scan, place);
    const std::size_t nv = check_array(image, p, {NIFTI_TYPE_FLOAT32, NIFTI_TYPE_FLOAT64},
                                       "NIFTI_TYPE_FLOAT32 or NIFTI_TYPE_FLOAT64", scan, place);
    const std::size_t nf =
        check_array(image, t, {NIFTI_TYPE_INT32}, "NIFTI_TYPE_INT32", scan, place);

    const giiDataArray& points = *image.darray[p];
    const giiDataArray& triangles = *image.darray[t];
    builder.reserve(nv, nf, std::numeric_limits<std::size_t>::max(), 1);
    const bool doubles = points.datatype == NIFTI_TYPE_FLOAT64;
    for (std::size_t v = 0; v < nv; ++v) {
        double xyz[3];
        for (std::size_t k = 0; k < 3; ++k) {
            const std::size_t at = element(points, nv, v, k);
            xyz[k] = doubles ? static_cast<const double*>(points.data)[at]
                             : static_cast<const float*>(points.data)[at];
        }
        builder.add_vertex(xyz[0], xyz[1], xyz[2]);
    }
    const auto* index = static_cast<const std::int32_t*>(triangles.data);
    for (std::size_t f = 0; f < nf; ++f) {
        builder.add_triangle(
            index[element(triangles, nf, f, 0)], index[element(triangles, nf, f, 1)],
            index[element(triangles, nf, f, 2)], scan.arrays[static_cast<std::size_t>(t)].line);
    }

    auto& notes = builder.info().notes;
    for (const int k : {p, t}) {
        if (!scan.arrays[static_cast<std::size_t>(k)].has_order) {
            notes.push_back("DataArray " + std::to_string(k) +
                            " has no ArrayIndexingOrder; it was read as RowMajorOrder");
        }
    }
    int pointsets = 0;
    int triangle_sets = 0;
    for (int k = 0; k < image.numDA; ++k) {
        if (!image.darray[k]) continue;
        pointsets += image.darray[k]->intent == NIFTI_INTENT_POINTSET;
        triangle_sets += image.darray[k]->intent == NIFTI_INTENT_TRIANGLE;
    }
    if (pointsets > 1 || triangle_sets > 1) {
        notes.push_back("the file has " + std::to_string(pointsets) + " POINTSET and " +
                        std::to_string(triangle_sets) + " TRIANGLE DataArrays; DataArrays " +
                        std::to_string(p) + " and " + std::to_string(t) + " were read");
    }
    if (image.numDA > 2) {
        notes.push_back(std::to_string(image.numDA - 2) +
                        " other DataArrays (per-vertex data, labels, ...) were not read");
    }
    return std::move(builder).finish();
}

void set_array(giiDataArray& da, int intent, int datatype, Eigen::Index rows) {
    gifti_set_DA_defaults(&da);
    da.intent = intent;
    da.datatype = datatype;
    da.ind_ord = GIFTI_IND_ORD_ROW_MAJOR;
    da.num_dim = 2;
    da.dims[0] = static_cast<int>(rows);
    da.dims[1] = 3;
    da.encoding = GIFTI_ENCODING_B64GZ;
    da.endian = gifti_get_this_endian();
    da.nvals = gifti_darray_nvals(&da);
    gifti_datatype_sizes(datatype, &da.nbyper, nullptr);
}

}  // namespace

LoadedMesh read_gifti(std::string_view bytes, std::string_view source) {
    const Place place{"read_gifti", source};
    if (bytes.empty()) fail_at_line(place, 1, "the file is empty: expected GIfTI XML");
    const ScanResult scan = Scanner(bytes, place).run();

    TempFile file("read_gifti", source, false);
    if (!file.write_all(bytes)) {
        fail(place, "cannot write the temporary file " + file.path() + " for libgiftiio (" +
                        errno_text() + ")");
    }

    const std::lock_guard lock(giftiio_mutex());
    configure_giftiio();
    ImagePtr image;
    std::string said;
    {
        StderrCapture capture("read_gifti", source);
        image.reset(gifti_read_image(file.path().c_str(), 1));
        said = capture.finish();
    }
    if (!said.empty() || !image) {
        const std::string message = said.empty() ? "libgiftiio could not read the file"
                                                 : "libgiftiio: " + first_message(said);
        // Expat's complaints end "at line N": put the line where every reader puts it.
        const std::size_t at = message.rfind(" at line ");
        long long line = 0;
        if (at != std::string::npos && parse_integer(message.substr(at + 9), line) && line > 0) {
            fail_at_line(place, static_cast<std::size_t>(line),
                         "invalid XML (" + message.substr(0, at) + ")");
        }
        fail_at_line(place, scan.gifti_line, message);
    }
    return mesh_from_image(*image, scan, place);
}

std::string write_gifti(const TriMesh& mesh, const WriteOptions&) {
    // libgiftiio sizes its buffers in int: keep each array well below 2^31 bytes.
    constexpr Eigen::Index most = max_array_bytes / 24;
    if (mesh.num_vertices() < 1 || mesh.num_faces() < 1 || mesh.num_vertices() > most ||
        mesh.num_faces() > most) {
        throw IoError("write_gifti: the mesh has " + std::to_string(mesh.num_vertices()) +
                      " vertices and " + std::to_string(mesh.num_faces()) +
                      " faces; a GIfTI surface through libgiftiio needs 1 to " +
                      std::to_string(most) + " of each");
    }

    const std::lock_guard lock(giftiio_mutex());
    configure_giftiio();
    std::string said;
    std::string bytes;
    {
        TempFile file("write_gifti", "<memory>", false);
        ImagePtr image(gifti_create_image(0, NIFTI_INTENT_NONE, 0, 0, nullptr, 0));
        if (!image || gifti_add_empty_darray(image.get(), 2) != 0 || !image->darray ||
            !image->darray[0] || !image->darray[1]) {
            throw IoError("write_gifti: libgiftiio could not create the image");
        }
        // Float64 coordinates, so that a round trip gives back the same doubles.
        set_array(*image->darray[0], NIFTI_INTENT_POINTSET, NIFTI_TYPE_FLOAT64,
                  mesh.num_vertices());
        set_array(*image->darray[1], NIFTI_INTENT_TRIANGLE, NIFTI_TYPE_INT32, mesh.num_faces());
        if (gifti_alloc_DA_data(image.get(), nullptr, 0) != 0 || !image->darray[0]->data ||
            !image->darray[1]->data) {
            throw IoError("write_gifti: libgiftiio could not allocate " +
                          std::to_string(mesh.num_vertices()) + " vertices and " +
                          std::to_string(mesh.num_faces()) + " faces");
        }
        auto* xyz = static_cast<double*>(image->darray[0]->data);
        for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
            for (int k = 0; k < 3; ++k) xyz[3 * v + k] = mesh.V(v, k);
        }
        auto* index = static_cast<std::int32_t*>(image->darray[1]->data);
        for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
            for (int k = 0; k < 3; ++k) index[3 * f + k] = mesh.F(f, k);
        }
        int status = 0;
        {
            StderrCapture capture("write_gifti", "<memory>");
            status = gifti_write_image(image.get(), file.path().c_str(), 1);
            said = capture.finish();
        }
        if (status != 0 || !said.empty()) {
            throw IoError("write_gifti: libgiftiio could not write the surface" +
                          (said.empty() ? std::string() : ": " + first_message(said)));
        }
        bytes = read_file(file.path());
    }
    return bytes;
}

}  // namespace cald::io_detail
