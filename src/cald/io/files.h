#pragma once
// Whole-file output that never leaves a half-written file under the real name.

#include <filesystem>
#include <string>
#include <string_view>

namespace cald {

/// Writes bytes to a temporary file in the target's folder, flushes it to disk and renames it
/// onto `path`; a crash or a kill at any point leaves either the old file or the new one.
/// \throw IoError naming the path if any step fails (the temporary file is removed)
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

/// The whole file's bytes, inflated if it is gzipped.
/// \throw IoError naming the path if it does not exist, is a folder, cannot be read or is corrupt
[[nodiscard]] std::string read_file_bytes(const std::filesystem::path& path);

}  // namespace cald
