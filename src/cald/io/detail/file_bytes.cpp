#include "cald/io/detail/file_bytes.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "cald/core/errors.h"

namespace cald::io_detail {

bool is_gzip(std::string_view bytes) {
    return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
           static_cast<unsigned char>(bytes[1]) == 0x8b;
}

std::string gunzip(std::string_view bytes, std::string_view source, std::size_t limit) {
    const auto error = [&](const std::string& what) {
        return IoError("read_mesh: " + std::string(source) + ": gzip data " + what);
    };
    z_stream zs{};
    if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK) throw error("cannot be inflated (zlib init)");
    std::string out;
    char chunk[1 << 16];
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
    zs.avail_in = static_cast<uInt>(std::min<std::size_t>(bytes.size(), UINT32_MAX));
    for (;;) {
        zs.next_out = reinterpret_cast<Bytef*>(chunk);
        zs.avail_out = sizeof chunk;
        const int rc = inflate(&zs, Z_NO_FLUSH);
        out.append(chunk, sizeof chunk - zs.avail_out);
        if (out.size() > limit) {
            inflateEnd(&zs);
            throw error("inflates to more than " + std::to_string(limit >> 20) + " MiB");
        }
        if (rc == Z_STREAM_END) {
            // Another member may follow: concatenated gzip files are valid gzip.
            const std::string_view rest(reinterpret_cast<const char*>(zs.next_in), zs.avail_in);
            if (!is_gzip(rest)) break;
            inflateReset(&zs);
            continue;
        }
        const bool starved = zs.avail_in == 0 && (rc == Z_BUF_ERROR || zs.avail_out != 0);
        if (starved) {
            inflateEnd(&zs);
            throw error("is truncated (the compressed stream ends early)");
        }
        if (rc != Z_OK) {
            const std::string why = zs.msg ? zs.msg : "zlib error " + std::to_string(rc);
            inflateEnd(&zs);
            throw error("is corrupt (" + why + ")");
        }
    }
    inflateEnd(&zs);
    return out;
}

std::string read_file(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
        throw IoError("read_mesh: " + path.string() + ": no such file");
    }
    if (std::filesystem::is_directory(path, ec)) {
        throw IoError("read_mesh: " + path.string() + ": is a folder, not a file");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw IoError("read_mesh: " + path.string() + ": cannot open (" + std::strerror(errno) +
                      ")");
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw IoError("read_mesh: " + path.string() + ": read error");
    return bytes;
}

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
    const std::filesystem::path folder =
        path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
    // Hidden and unique in the target folder, so the rename stays on one file system.
    std::string temp_name = path.filename().string();
    temp_name.insert(0, 1, '.');
    temp_name.append(".tmp-XXXXXX");
    std::string pattern = (folder / temp_name).string();
    const int fd = ::mkstemp(pattern.data());
    if (fd < 0) {
        throw IoError("write_mesh: " + path.string() + ": cannot create a file in " +
                      folder.string() + " (" + std::strerror(errno) + ")");
    }
    const auto fail = [&](const std::string& what) {
        const int saved = errno;
        ::close(fd);
        ::unlink(pattern.c_str());
        throw IoError("write_mesh: " + path.string() + ": " + what + " (" + std::strerror(saved) +
                      ")");
    };
    std::size_t written = 0;
    while (written < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
        if (n < 0) {
            if (errno == EINTR) continue;
            fail("write failed");
        }
        written += static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0) fail("flush failed");
    // mkstemp makes the file private; give it the permissions an ordinary new file would get.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd, 0666 & ~mask);
    if (::close(fd) != 0) {
        ::unlink(pattern.c_str());
        throw IoError("write_mesh: " + path.string() + ": close failed");
    }
    if (std::rename(pattern.c_str(), path.c_str()) != 0) {
        const int saved = errno;
        ::unlink(pattern.c_str());
        throw IoError("write_mesh: " + path.string() + ": cannot rename into place (" +
                      std::strerror(saved) + ")");
    }
}

}  // namespace cald::io_detail
