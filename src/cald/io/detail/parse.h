#pragma once
// Shared parsing machinery of the readers: a token stream over text, a bounds-checked byte
// reader for binary data, and the error that names reader, source and place.
// Internal to cald::io; not installed.

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "cald/core/trimesh.h"

namespace cald::io_detail {

/// "read_off: mesh.off: line 12: " -- the prefix of every reader message.
struct Place {
    std::string_view reader;  ///< e.g. "read_off"
    std::string_view source;  ///< file name or "<memory>"
};

[[noreturn]] void fail(const Place& place, const std::string& what);
[[noreturn]] void fail_at_line(const Place& place, std::size_t line, const std::string& what);
[[noreturn]] void fail_at_byte(const Place& place, std::size_t offset, const std::string& what);

/// Whitespace-separated tokens over a text, with line numbers. A comment character (if set)
/// hides the rest of its line.
class TokenStream {
  public:
    TokenStream(std::string_view text, Place place, char comment = '\0')
        : text_(text), place_(place), comment_(comment) {}

    /// The next token, or an empty view at the end of the text.
    std::string_view next();
    /// The next token; fails with "expected <what>" at the end of the text.
    std::string_view expect(const char* what);
    /// The rest of the current line (after the last token read), without the newline.
    std::string_view rest_of_line();
    [[nodiscard]] bool at_end();
    [[nodiscard]] std::size_t line() const { return line_; }
    /// Byte offset of the next unread character.
    [[nodiscard]] std::size_t offset() const { return pos_; }
    void seek(std::size_t offset);

    double read_double(const char* what);
    long long read_integer(const char* what);
    /// An integer in [0, max]; fails naming `what` otherwise.
    std::size_t read_count(const char* what, std::size_t max);
    [[noreturn]] void fail(const std::string& what) const { fail_at_line(place_, line_, what); }
    [[nodiscard]] const Place& place() const { return place_; }

  private:
    void skip_space();
    std::string_view text_;
    Place place_;
    char comment_;
    std::size_t pos_ = 0;
    std::size_t line_ = 1;
};

/// Parses a whole token as a number; false if it is not one (or not all of it).
bool parse_double(std::string_view token, double& value);
bool parse_integer(std::string_view token, long long& value);

/// Reads fixed-size values from binary data, checking each read against the end.
class ByteReader {
  public:
    ByteReader(std::string_view data, Place place, std::size_t offset = 0)
        : data_(data), place_(place), pos_(offset) {}

    [[nodiscard]] std::size_t remaining() const { return data_.size() - pos_; }
    [[nodiscard]] std::size_t offset() const { return pos_; }
    void skip(std::size_t bytes, const char* what) {
        require(bytes, what);
        pos_ += bytes;
    }
    /// Fails naming `what` unless `bytes` more bytes are there.
    void require(std::size_t bytes, const char* what) const {
        if (bytes > remaining()) {
            fail_at_byte(place_, pos_,
                         std::string("file ends early: expected ") + what + " (" +
                             std::to_string(bytes) + " bytes), " + std::to_string(remaining()) +
                             " left");
        }
    }
    template <class T>
    T read(std::endian order, const char* what) {
        require(sizeof(T), what);
        T value;
        std::memcpy(&value, data_.data() + pos_, sizeof(T));
        pos_ += sizeof(T);
        if (order != std::endian::native) value = byteswap(value);
        return value;
    }
    [[noreturn]] void fail(const std::string& what) const { fail_at_byte(place_, pos_, what); }

    template <class T>
    static T byteswap(T value) {
        unsigned char bytes[sizeof(T)];
        std::memcpy(bytes, &value, sizeof(T));
        for (std::size_t i = 0; i < sizeof(T) / 2; ++i)
            std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
        std::memcpy(&value, bytes, sizeof(T));
        return value;
    }

  private:
    std::string_view data_;
    Place place_;
    std::size_t pos_;
};

/// Appends a value in the given byte order to a string.
template <class T>
void append_binary(std::string& out, T value, std::endian order) {
    if (order != std::endian::native) value = ByteReader::byteswap(value);
    const auto* p = reinterpret_cast<const char*>(&value);
    out.append(p, sizeof(T));
}

/// A token as a message may show it: at most 40 characters, bytes that are not printable ASCII
/// as \xNN, so binary garbage never ends up in the text and messages stay one line.
std::string shown_token(std::string_view token);
/// shown_token in single quotes.
std::string quoted_token(std::string_view token);

/// Appends one text line per vertex: `prefix` then the three coordinates (exact round trip).
void append_vertex_lines(std::string& out, const Vertices& positions, std::string_view prefix);
/// Appends one text line per triangle: `prefix` then the three indices plus `base`.
void append_triangle_lines(std::string& out, const Faces& faces, std::string_view prefix,
                           long long base);

/// Shortest text that reads back to the same double.
std::string format_double(double value);

}  // namespace cald::io_detail
