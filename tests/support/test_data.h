#pragma once
// Where the shared test data is, and helpers for tests that need it or temporary files.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cald::test {

/// ../shared/data (or $CALD_TEST_DATA_DIR), if it exists.
inline std::optional<std::filesystem::path> shared_data() {
    if (const char* env = std::getenv("CALD_TEST_DATA_DIR"); env && *env) {
        if (std::filesystem::is_directory(env)) return std::filesystem::path(env);
        return std::nullopt;
    }
    const std::filesystem::path dir = CALD_TEST_DATA_DIR;
    if (std::filesystem::is_directory(dir)) return dir;
    return std::nullopt;
}

/// Files directly in shared_data()/sub, sorted; empty if the folder is absent.
inline std::vector<std::filesystem::path> shared_files(const std::string& sub) {
    std::vector<std::filesystem::path> files;
    const auto root = shared_data();
    if (!root || !std::filesystem::is_directory(*root / sub)) return files;
    for (const auto& entry : std::filesystem::directory_iterator(*root / sub)) {
        if (entry.is_regular_file()) files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

/// A fresh folder under the system temporary folder, removed when the object goes.
class TempDir {
  public:
    TempDir() {
        std::string pattern =
            (std::filesystem::temp_directory_path() / "cald-test-XXXXXX").string();
        if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
        path_ = pattern;
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    [[nodiscard]] std::filesystem::path operator/(const std::string& name) const {
        return path_ / name;
    }

  private:
    std::filesystem::path path_;
};

}  // namespace cald::test

/// Skips the test when ../shared/data is absent.
#define CALD_REQUIRE_SHARED_DATA()                                                 \
    do {                                                                           \
        if (!::cald::test::shared_data()) GTEST_SKIP() << "../shared/data absent"; \
    } while (0)
