#pragma once
// Whole-file reading (with transparent gzip) and atomic whole-file writing. Internal to cald::io.

#include <filesystem>
#include <string>
#include <string_view>

namespace cald::io_detail {

/// True if the bytes start with the gzip magic number.
bool is_gzip(std::string_view bytes);

/// Inflates gzip data (one or more members).
/// \throw IoError naming `source` if the data is corrupt, truncated, or inflates past `limit`
std::string gunzip(std::string_view bytes, std::string_view source,
                   std::size_t limit = std::size_t{1} << 32);

/// The file's bytes.
/// \throw IoError naming the path if it does not exist, is a folder or cannot be read
std::string read_file(const std::filesystem::path& path);

/// Writes bytes to a temporary file beside `path`, flushes it, and renames it onto `path`.
/// \throw IoError naming the path if any step fails (the temporary file is removed)
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace cald::io_detail
