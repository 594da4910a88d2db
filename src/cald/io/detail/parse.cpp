#include "cald/io/detail/parse.h"

#include <charconv>
#include <limits>

#include "cald/core/errors.h"

namespace cald::io_detail {

void fail(const Place& place, const std::string& what) {
    throw IoError(std::string(place.reader) + ": " + std::string(place.source) + ": " + what);
}

void fail_at_line(const Place& place, std::size_t line, const std::string& what) {
    fail(place, "line " + std::to_string(line) + ": " + what);
}

void fail_at_byte(const Place& place, std::size_t offset, const std::string& what) {
    fail(place, "byte " + std::to_string(offset) + ": " + what);
}

namespace {
bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}
}  // namespace

void TokenStream::skip_space() {
    while (pos_ < text_.size()) {
        const char c = text_[pos_];
        if (c == '\n') {
            ++line_;
            ++pos_;
        } else if (is_space(c)) {
            ++pos_;
        } else if (comment_ != '\0' && c == comment_) {
            while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
        } else {
            return;
        }
    }
}

std::string_view TokenStream::next() {
    skip_space();
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_]) &&
           !(comment_ != '\0' && text_[pos_] == comment_)) {
        ++pos_;
    }
    return text_.substr(start, pos_ - start);
}

std::string_view TokenStream::expect(const char* what) {
    const std::string_view token = next();
    if (token.empty()) fail(std::string("file ends early: expected ") + what);
    return token;
}

std::string_view TokenStream::rest_of_line() {
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    std::string_view rest = text_.substr(start, pos_ - start);
    if (!rest.empty() && rest.back() == '\r') rest.remove_suffix(1);
    return rest;
}

bool TokenStream::at_end() {
    skip_space();
    return pos_ >= text_.size();
}

void TokenStream::seek(std::size_t offset) {
    for (; pos_ < offset && pos_ < text_.size(); ++pos_) line_ += text_[pos_] == '\n';
}

double TokenStream::read_double(const char* what) {
    const std::string_view token = expect(what);
    double value = 0.0;
    if (!parse_double(token, value)) {
        fail(std::string("expected ") + what + ", found '" + shown_token(token) + "'");
    }
    return value;
}

long long TokenStream::read_integer(const char* what) {
    const std::string_view token = expect(what);
    long long value = 0;
    if (!parse_integer(token, value)) {
        fail(std::string("expected ") + what + " (an integer), found '" + shown_token(token) + "'");
    }
    return value;
}

std::size_t TokenStream::read_count(const char* what, std::size_t max) {
    const long long value = read_integer(what);
    if (value < 0 || static_cast<unsigned long long>(value) > max) {
        fail(std::string(what) + " is " + std::to_string(value) + ", outside [0, " +
             std::to_string(max) + "]");
    }
    return static_cast<std::size_t>(value);
}

bool parse_double(std::string_view token, double& value) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    const char* end = token.data() + token.size();
    const auto [ptr, ec] = std::from_chars(token.data(), end, value);
    if (ec == std::errc::result_out_of_range) {
        // Subnormal or huge: from_chars leaves value unset; strtod-like behaviour is wanted.
        value = std::strtod(std::string(token).c_str(), nullptr);
        return ptr == end;
    }
    return ec == std::errc() && ptr == end;
}

bool parse_integer(std::string_view token, long long& value) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    const char* end = token.data() + token.size();
    const auto [ptr, ec] = std::from_chars(token.data(), end, value);
    return ec == std::errc() && ptr == end;
}

std::string shown_token(std::string_view token) {
    static constexpr char hex[] = "0123456789ABCDEF";
    std::string out;
    for (const char c : token.substr(0, 40)) {
        const auto u = static_cast<unsigned char>(c);
        if (u >= 0x20 && u < 0x7F) {
            out += c;
        } else {
            out += "\\x";
            out += hex[u >> 4];
            out += hex[u & 15];
        }
    }
    if (token.size() > 40) out += "...";
    return out;
}

std::string quoted_token(std::string_view token) {
    std::string out = shown_token(token);
    out.insert(out.begin(), '\'');  // (not "'" + ..., which trips GCC 12's -Wrestrict)
    out.push_back('\'');
    return out;
}

void append_vertex_lines(std::string& out, const Vertices& positions, std::string_view prefix) {
    out.reserve(out.size() + static_cast<std::size_t>(positions.rows()) * 60);
    for (Eigen::Index v = 0; v < positions.rows(); ++v) {
        out += prefix;
        out += format_double(positions(v, 0)) + " " + format_double(positions(v, 1)) + " " +
               format_double(positions(v, 2)) + "\n";
    }
}

void append_triangle_lines(std::string& out, const Faces& faces, std::string_view prefix,
                           long long base) {
    out.reserve(out.size() + static_cast<std::size_t>(faces.rows()) * 24);
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
        out += prefix;
        out += std::to_string(faces(f, 0) + base) + " " + std::to_string(faces(f, 1) + base) + " " +
               std::to_string(faces(f, 2) + base) + "\n";
    }
}

std::string format_double(double value) {
    char buffer[64];
    const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
    return ec == std::errc() ? std::string(buffer, ptr) : std::string("nan");
}

}  // namespace cald::io_detail
