// NIfTI label maps through libnifti2.
//
// Based on: the NIfTI-1 header definition (nifti1.h, NIfTI DFWG 2004: the three methods for the
// voxel-to-world affine, scl_slope / scl_inter, the NIFTI_XFORM_* codes) and the NIfTI-2 header
// (nifti2.h, 2011); libnifti2 (nifti_clib) for parsing, byte order, gzip and the quaternion
// conversion.
//
// libnifti2 accepts a great deal silently: it replaces a zero or negative dim[2..7] by 1, a
// zero pixdim by 1, a negative pixdim by 1 when it builds the qform, and it prints its own
// complaints to stderr. So the raw header (byte-swapped to native order) is checked here first,
// with messages that name the field and the value, and libnifti's debug level is 0. The header's
// claims are also checked against the file's size before any voxel is read, so a bad header cannot
// make libnifti allocate gigabytes for a small file.
//
// cmake/FindNIFTI2.cmake explains why the nifti_* names below bind to libnifti2 and not to
// libniftiio, which libgiftiio loads and which exports the same names with other structs.

#include "cald/io/volume_io.h"

#include <fcntl.h>
#include <nifti2_io.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <type_traits>
#include <utility>

#include <Eigen/LU>

#include "cald/core/errors.h"

namespace cald {
namespace {

// Deflate expands by at most 1032:1, so a gzipped file claiming more voxel bytes than that is
// corrupt, and is refused before libnifti allocates for it.
constexpr double max_deflate_ratio = 1032.0;
constexpr int nifti1_max_side = 32767;  // dim[] is int16 in NIfTI-1

// libnifti's settings are process-wide; set once, before the first call, so concurrent readers
// do not race on them.
void configure_libnifti() {
    static std::once_flag once;
    std::call_once(once, [] {
        nifti_set_debug_level(0);       // never print: our messages say it all
        nifti_set_allow_upper_fext(1);  // "scan.NII.GZ" as well as "scan.nii.gz"
    });
}

struct NimDeleter {
    void operator()(nifti_image* nim) const { nifti_image_free(nim); }
};
using NimPtr = std::unique_ptr<nifti_image, NimDeleter>;

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool ends_with(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// ".nii.gz", ".nii" or "" as the file name ends (case ignored).
std::string nifti_extension(const std::filesystem::path& path) {
    const std::string name = lower(path.filename().string());
    if (ends_with(name, ".nii.gz") && name.size() > 7) return ".nii.gz";
    if (ends_with(name, ".nii") && name.size() > 4) return ".nii";
    return "";
}

std::string number(double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.9g", value);
    return buffer;
}

const char* datatype_name(int datatype) {
    switch (datatype) {
        case DT_INT8:
            return "int8";
        case DT_UINT8:
            return "uint8";
        case DT_INT16:
            return "int16";
        case DT_UINT16:
            return "uint16";
        case DT_INT32:
            return "int32";
        case DT_UINT32:
            return "uint32";
        case DT_INT64:
            return "int64";
        case DT_UINT64:
            return "uint64";
        case DT_FLOAT32:
            return "float32";
        case DT_FLOAT64:
            return "float64";
        case DT_FLOAT128:
            return "float128";
        case DT_COMPLEX64:
            return "complex64";
        case DT_COMPLEX128:
            return "complex128";
        case DT_COMPLEX256:
            return "complex256";
        case DT_RGB24:
            return "rgb24";
        case DT_RGBA32:
            return "rgba32";
        case DT_BINARY:
            return "binary (1 bit)";
        default:
            return nullptr;
    }
}

// The fields of either header version that we check ourselves, widened.
struct RawHeader {
    int version = 0;  // 1 or 2
    int sizeof_hdr = 0;
    std::int64_t dim[8] = {};
    double pixdim[8] = {};
    int datatype = 0;
    double vox_offset = 0.0;
    char magic[4] = {};
    int qform_code = 0;
    int sform_code = 0;
    int xyz_units = 0;
};

template <class Header>
void copy_fields(const Header& h, RawHeader* raw) {
    raw->sizeof_hdr = static_cast<int>(h.sizeof_hdr);
    for (int d = 0; d < 8; ++d) {
        raw->dim[d] = static_cast<std::int64_t>(h.dim[d]);
        raw->pixdim[d] = static_cast<double>(h.pixdim[d]);
    }
    raw->datatype = static_cast<int>(h.datatype);
    raw->vox_offset = static_cast<double>(h.vox_offset);
    std::memcpy(raw->magic, h.magic, 4);
    raw->qform_code = static_cast<int>(h.qform_code);
    raw->sform_code = static_cast<int>(h.sform_code);
    raw->xyz_units = XYZT_TO_SPACE(static_cast<int>(h.xyzt_units));
}

class Reader {
  public:
    Reader(const std::filesystem::path& path, const VolumeReadOptions& options)
        : path_(path), where_(path.string()), options_(options) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw IoError("read_label_map: " + where_ + ": " + what);
    }

    LoadedLabelMap read() {
        check_file();
        const RawHeader raw = read_raw_header();
        check_header(raw);
        NimPtr nim(nifti_image_read(where_.c_str(), 0));
        if (!nim) fail("libnifti2 could not read the NIfTI header (corrupt header)");
        if (nim->nvox != voxels_) {
            fail("libnifti2 reads " + std::to_string(nim->nvox) + " voxels where the header's " +
                 "dim[] says " + std::to_string(voxels_) + " (corrupt header)");
        }
        LoadedLabelMap out;
        out.info = info_;
        out.map.grid.size = size_;
        out.map.grid.index_to_world = affine(*nim, raw, &out.info);
        if (nifti_image_load(nim.get()) != 0 || !nim->data) {
            fail(std::string("the voxel data cannot be read: the file ends early (truncated)") +
                 (info_.gzipped ? " or its gzip stream is corrupt" : ""));
        }
        out.map.labels = labels(*nim, &out.info);
        return out;
    }

  private:
    void check_file() {
        std::error_code ec;
        const auto status = std::filesystem::status(path_, ec);
        if (!std::filesystem::exists(status)) fail("no such file");
        if (std::filesystem::is_directory(status)) fail("is a folder, not a file");
        const std::string extension = nifti_extension(path_);
        if (extension.empty()) {
            fail("not a NIfTI file name; label maps are read from .nii and .nii.gz files");
        }
        file_size_ = std::filesystem::file_size(path_, ec);
        if (ec) fail("cannot read its size (" + ec.message() + ")");
        unsigned char head[2] = {0, 0};
        if (FILE* f = std::fopen(where_.c_str(), "rb")) {
            const std::size_t n = std::fread(head, 1, 2, f);
            std::fclose(f);
            info_.gzipped = n == 2 && head[0] == 0x1f && head[1] == 0x8b;
        } else {
            fail(std::string("cannot open (") + std::strerror(errno) + ")");
        }
        // libnifti picks gzip by name; a gzipped ".nii" would be parsed as raw bytes.
        if (info_.gzipped && extension == ".nii") {
            fail("is gzip-compressed but named .nii; rename it to .nii.gz");
        }
    }

    RawHeader read_raw_header() {
        // The first bytes, through zlib (which reads uncompressed files as they are), to tell a
        // short or foreign file from a NIfTI one before libnifti parses it.
        unsigned char bytes[540] = {};
        int n = 0;
        if (gzFile gz = gzopen(where_.c_str(), "rb")) {
            n = gzread(gz, bytes, sizeof bytes);
            gzclose(gz);
        } else {
            fail(std::string("cannot open (") + std::strerror(errno) + ")");
        }
        if (n < 0) fail("its gzip data is corrupt");
        if (n < 4) fail("has " + std::to_string(n) + " bytes: too short for a NIfTI header");
        std::int32_t size = 0, swapped = 0;
        std::memcpy(&size, bytes, 4);
        for (int b = 0; b < 4; ++b) reinterpret_cast<unsigned char*>(&swapped)[b] = bytes[3 - b];
        const std::int32_t hdr = (size == 348 || size == 540) ? size : swapped;
        if (hdr != 348 && hdr != 540) {
            fail("not a NIfTI file: its first 4 bytes (sizeof_hdr) are " + std::to_string(size) +
                 ", not 348 (NIfTI-1) or 540 (NIfTI-2), in either byte order");
        }
        if (n < hdr) {
            fail("the file ends inside its " + std::to_string(hdr) + "-byte NIfTI-" +
                 (hdr == 348 ? "1" : "2") + " header, after " + std::to_string(n) +
                 " bytes (truncated)");
        }
        // The header as stored, swapped to native order by libnifti's own routine. (libnifti's
        // nifti_read_header neither swaps nor keeps every field raw, so it is not used.)
        const bool swap = size != hdr;
        RawHeader raw;
        const char* magic = reinterpret_cast<const char*>(bytes) + (hdr == 348 ? 344 : 4);
        const bool nifti1 = hdr == 348 && magic[0] == 'n' && (magic[1] == '+' || magic[1] == 'i') &&
                            magic[2] == '1' && magic[3] == '\0';
        const bool nifti2 = hdr == 540 && magic[0] == 'n' && (magic[1] == '+' || magic[1] == 'i') &&
                            magic[2] == '2' && magic[3] == '\0';
        if (hdr == 348 && !nifti1) {
            fail(
                "a 348-byte header without the NIfTI-1 magic \"n+1\" (an ANALYZE 7.5 header?); "
                "convert it to NIfTI first");
        }
        if (hdr == 540 && !nifti2) {
            fail("a 540-byte header without the NIfTI-2 magic \"n+2\" (corrupt header)");
        }
        if (nifti1) {
            nifti_1_header h;
            std::memcpy(&h, bytes, sizeof h);
            if (swap) swap_nifti_header(&h, 1);
            copy_fields(h, &raw);
            raw.version = 1;
        } else {
            nifti_2_header h;
            std::memcpy(&h, bytes, sizeof h);
            if (swap) swap_nifti_header(&h, 2);
            copy_fields(h, &raw);
            raw.version = 2;
        }
        return raw;
    }

    void check_header(const RawHeader& raw) {
        info_.format = raw.version == 1 ? "NIfTI-1" : "NIfTI-2";
        const std::string field = info_.format + " header: ";
        if (raw.magic[1] != '+') {
            fail(field + "magic \"" + std::string(raw.magic, strnlen(raw.magic, 4)) +
                 "\" says the voxels are in a separate .img file; cald reads one-file .nii "
                 "images");
        }
        const std::int64_t ndim = raw.dim[0];
        if (ndim < 1 || ndim > 7) {
            fail(field + "dim[0] is " + std::to_string(ndim) + ", not a dimension count 1 to 7");
        }
        std::int64_t dims[8] = {ndim, 1, 1, 1, 1, 1, 1, 1};
        for (int d = 1; d <= ndim; ++d) {
            if (raw.dim[d] < 1) {
                fail(field + "dim[" + std::to_string(d) + "] is " + std::to_string(raw.dim[d]) +
                     ": the image has no voxels along axis " + std::to_string(d));
            }
            dims[d] = raw.dim[d];
        }
        std::int64_t volumes = 1;
        for (int d = 4; d <= 7; ++d) {
            if (volumes > std::numeric_limits<std::int64_t>::max() / dims[d]) {
                fail(field + "dim[4..7] multiply past 2^63 (corrupt header)");
            }
            volumes *= dims[d];
        }
        if (volumes > 1) {
            fail("has " + std::to_string(volumes) +
                 " volumes; cald reads one 3-D label map; extract the volume first (fslroi / "
                 "3dcalc)");
        }
        for (int d = 1; d <= 3; ++d) {
            if (dims[d] > std::numeric_limits<int>::max()) {
                fail(field + "dim[" + std::to_string(d) + "] is " + std::to_string(dims[d]) +
                     ", more voxels along one axis than cald holds");
            }
            size_[static_cast<std::size_t>(d - 1)] = static_cast<int>(dims[d]);
        }
        if (ndim < 3) {
            info_.notes.push_back("a " + std::to_string(ndim) +
                                  "-D image: read as a 3-D map one voxel thick");
        }

        const char* name = datatype_name(raw.datatype);
        const bool supported = raw.datatype == DT_INT8 || raw.datatype == DT_UINT8 ||
                               raw.datatype == DT_INT16 || raw.datatype == DT_UINT16 ||
                               raw.datatype == DT_INT32 || raw.datatype == DT_UINT32 ||
                               raw.datatype == DT_INT64 || raw.datatype == DT_UINT64 ||
                               raw.datatype == DT_FLOAT32 || raw.datatype == DT_FLOAT64;
        if (!name) {
            fail(field + "datatype " + std::to_string(raw.datatype) +
                 " is not a NIfTI datatype code (corrupt header)");
        }
        if (!supported) {
            fail(std::string("voxels of datatype ") + name + " (code " +
                 std::to_string(raw.datatype) +
                 "); a label map is stored as integers (int8 to uint64) or float32 / float64");
        }
        info_.datatype = name;
        int bytes_per_voxel = 0, swap_size = 0;
        nifti_datatype_sizes(raw.datatype, &bytes_per_voxel, &swap_size);

        // Check the voxel bytes the header promises against the file before anything is read.
        if (static_cast<double>(size_[0]) * size_[1] * size_[2] > 0x1p62) {
            fail(field + "dim[1..3] multiply past 2^62 voxels (corrupt header)");
        }
        voxels_ = std::int64_t{size_[0]} * size_[1] * size_[2];
        if (!std::isfinite(raw.vox_offset) || raw.vox_offset < 0) {
            fail(field + "vox_offset is " + number(raw.vox_offset) +
                 ", not a byte offset (corrupt header)");
        }
        const double start = std::max(raw.vox_offset, static_cast<double>(raw.sizeof_hdr));
        const double data_bytes = static_cast<double>(voxels_) * bytes_per_voxel;
        const auto file_bytes = static_cast<double>(file_size_);
        const std::string claim = std::to_string(size_[0]) + " x " + std::to_string(size_[1]) +
                                  " x " + std::to_string(size_[2]) + " " + name + " voxels (" +
                                  number(data_bytes) + " bytes) from byte " + number(start);
        if (!info_.gzipped && start + data_bytes > file_bytes) {
            fail("the header says " + claim + ", but the file has " + number(file_bytes) +
                 " bytes (truncated)");
        }
        if (info_.gzipped && start + data_bytes > max_deflate_ratio * file_bytes + 1024.0) {
            fail("the header says " + claim + ", more than " + number(file_bytes) +
                 " gzipped bytes can hold (corrupt header or truncated file)");
        }

        info_.sform_code = raw.sform_code;
        info_.qform_code = raw.qform_code;
    }

    // The affine by the NIfTI rules, in millimetres, checked.
    Eigen::Matrix4d affine(const nifti_image& nim, const RawHeader& raw, VolumeInfo* info) const {
        const nifti_dmat44* source = nullptr;
        if (raw.sform_code > 0) {
            source = &nim.sto_xyz;
            info->affine_source = "sform";
        } else if (raw.qform_code > 0) {
            source = &nim.qto_xyz;
            info->affine_source = "qform";
        } else {
            // libnifti fills qto_xyz with diag(pixdim) when there is no qform ("method 1").
            source = &nim.qto_xyz;
            info->affine_source = "pixdim (no sform or qform)";
            info->notes.push_back(
                "no sform or qform (both codes 0): positions are voxel indices scaled by pixdim, "
                "not coordinates in a scanner or template space");
        }
        // libnifti replaces a bad pixdim by 1 silently; where the affine is built from pixdim,
        // that would be a wrong voxel size, so refuse it.
        const bool uses_pixdim = raw.sform_code <= 0;
        for (int d = 1; d <= 3; ++d) {
            const double p = raw.pixdim[d];
            if (std::isfinite(p) && p > 0) continue;
            const std::string what = "pixdim[" + std::to_string(d) +
                                     "] (the voxel size along axis " + std::to_string(d) + ") is " +
                                     number(p) + ", not a positive size";
            if (uses_pixdim) fail(info->format + " header: " + what);
            info->notes.push_back(what + " (unused: the sform gives the voxel size)");
        }

        double scale = 1.0;
        if (raw.xyz_units == NIFTI_UNITS_METER) {
            scale = 1000.0;
            info->notes.push_back("xyz_units are metres: converted to mm");
        } else if (raw.xyz_units == NIFTI_UNITS_MICRON) {
            scale = 0.001;
            info->notes.push_back("xyz_units are microns: converted to mm");
        } else if (raw.xyz_units != NIFTI_UNITS_MM) {
            info->notes.push_back("the file does not state its spatial unit (xyz_units " +
                                  std::to_string(raw.xyz_units) + "): taken as mm");
        }

        Eigen::Matrix4d A = to_eigen(*source);
        A.topRows<3>() *= scale;
        A.row(3) << 0.0, 0.0, 0.0, 1.0;
        if (!A.allFinite()) fail("the affine (from the " + info->affine_source + ") is not finite");
        const Eigen::Matrix3d L = A.topLeftCorner<3, 3>();
        const Eigen::Vector3d norms = L.colwise().norm();
        if (!(std::abs(L.determinant()) > 1e-12 * norms.prod())) {
            fail("the affine (from the " + info->affine_source +
                 ") is singular: its voxels have no volume");
        }
        for (int d = 0; d < 3; ++d) info->spacing[static_cast<std::size_t>(d)] = norms(d);
        // Beyond these, doubles cannot resolve one voxel from the next (a voxel of 0.5 mm at
        // 1e231 mm), or areas underflow: a corrupt header, not an image.
        if (norms.minCoeff() < 1e-6 || norms.maxCoeff() > 1e6) {
            fail("the affine (from the " + info->affine_source + ") gives voxels of " +
                 std::to_string(norms.minCoeff()) + " to " + std::to_string(norms.maxCoeff()) +
                 " mm; cald reads voxels between 1e-6 and 1e6 mm");
        }
        if (A.topRightCorner<3, 1>().cwiseAbs().maxCoeff() > 1e9) {
            fail("the affine (from the " + info->affine_source + ") puts the image " +
                 std::to_string(A.topRightCorner<3, 1>().cwiseAbs().maxCoeff()) +
                 " mm from the origin; cald reads images within 1e9 mm of it");
        }

        if (raw.sform_code > 0 && raw.qform_code > 0) {
            // Tools disagree on which to prefer (nibabel and FSL take the sform, ITK the qform),
            // so tell the user when the choice matters.
            Eigen::Matrix4d Q = to_eigen(nim.qto_xyz);
            Q.topRows<3>() *= scale;
            double worst = 0.0;
            for (int corner = 0; corner < 8; ++corner) {
                const Eigen::Vector4d p((corner & 1) ? size_[0] - 1 : 0,
                                        (corner & 2) ? size_[1] - 1 : 0,
                                        (corner & 4) ? size_[2] - 1 : 0, 1.0);
                worst = std::max(worst, ((A - Q) * p).head<3>().norm());
            }
            if (!(worst <= 1e-3)) {
                info->notes.push_back("the sform and the qform differ by up to " + number(worst) +
                                      " mm over the image; the sform is used");
            }
        }
        return A;
    }

    static Eigen::Matrix4d to_eigen(const nifti_dmat44& m) {
        Eigen::Matrix4d A;
        for (int r = 0; r < 4; ++r) {
            for (int c = 0; c < 4; ++c) A(r, c) = m.m[r][c];
        }
        return A;
    }

    std::vector<std::int32_t> labels(const nifti_image& nim, VolumeInfo* info) const {
        double slope = nim.scl_slope, inter = nim.scl_inter;
        // NIfTI: a slope of 0 means the values are stored unscaled.
        if (slope == 0.0 || !std::isfinite(slope)) {
            slope = 1.0;
            inter = 0.0;
        }
        if (!std::isfinite(inter)) inter = 0.0;
        if (slope != 1.0 || inter != 0.0) {
            info->notes.push_back("scl_slope " + number(slope) + " and scl_inter " + number(inter) +
                                  " applied to the stored values");
        }
        std::vector<std::int32_t> out(static_cast<std::size_t>(voxels_));
        switch (nim.datatype) {
            case DT_INT8:
                convert(static_cast<const std::int8_t*>(nim.data), slope, inter, &out);
                break;
            case DT_UINT8:
                convert(static_cast<const std::uint8_t*>(nim.data), slope, inter, &out);
                break;
            case DT_INT16:
                convert(static_cast<const std::int16_t*>(nim.data), slope, inter, &out);
                break;
            case DT_UINT16:
                convert(static_cast<const std::uint16_t*>(nim.data), slope, inter, &out);
                break;
            case DT_INT32:
                convert(static_cast<const std::int32_t*>(nim.data), slope, inter, &out);
                break;
            case DT_UINT32:
                convert(static_cast<const std::uint32_t*>(nim.data), slope, inter, &out);
                break;
            case DT_INT64:
                convert(static_cast<const std::int64_t*>(nim.data), slope, inter, &out);
                break;
            case DT_UINT64:
                convert(static_cast<const std::uint64_t*>(nim.data), slope, inter, &out);
                break;
            case DT_FLOAT32:
                convert(static_cast<const float*>(nim.data), slope, inter, &out);
                break;
            case DT_FLOAT64:
                convert(static_cast<const double*>(nim.data), slope, inter, &out);
                break;
            default:  // check_header refused every other type
                fail("datatype " + std::to_string(nim.datatype) + " changed while reading");
        }
        if (options_.threshold) {
            const auto inside = std::count(out.begin(), out.end(), 1);
            info->notes.push_back("threshold " + number(*options_.threshold) + ": " +
                                  std::to_string(inside) + " of " + std::to_string(voxels_) +
                                  " voxels at or above it are label 1");
        }
        return out;
    }

    template <class T>
    void convert(const T* data, double slope, double inter, std::vector<std::int32_t>* out) const {
        constexpr double lowest = std::numeric_limits<std::int32_t>::min();
        constexpr double highest = std::numeric_limits<std::int32_t>::max();
        const bool scaled = slope != 1.0 || inter != 0.0;
        std::int32_t* labels = out->data();
        if (options_.threshold) {
            const double t = *options_.threshold;
            for (std::int64_t v = 0; v < voxels_; ++v) {
                const double x = scaled ? slope * static_cast<double>(data[v]) + inter
                                        : static_cast<double>(data[v]);
                labels[v] = x >= t ? 1 : 0;  // NaN is outside
            }
            return;
        }
        for (std::int64_t v = 0; v < voxels_; ++v) {
            if constexpr (std::is_integral_v<T> && sizeof(T) < 4) {
                if (!scaled) {
                    labels[v] = data[v];
                    continue;
                }
            }
            if constexpr (std::is_integral_v<T> && sizeof(T) >= 4) {
                // Exact in integers: a double cannot hold every int64.
                if (!scaled) {
                    const T x = data[v];
                    const bool fits = std::is_signed_v<T>
                                          ? static_cast<std::int64_t>(x) >= INT32_MIN &&
                                                static_cast<std::int64_t>(x) <= INT32_MAX
                                          : static_cast<std::uint64_t>(x) <= INT32_MAX;
                    if (!fits) out_of_range(v, std::to_string(x));
                    labels[v] = static_cast<std::int32_t>(x);
                    continue;
                }
            }
            const double x = scaled ? slope * static_cast<double>(data[v]) + inter
                                    : static_cast<double>(data[v]);
            const double rounded = std::round(x);
            if (!(std::abs(x - rounded) <= 1e-6)) {
                fail("voxel " + voxel_name(v) + " has value " + number(x) +
                     ", not an integer label; for a probability map or a float mask, pass a "
                     "threshold (--threshold 0.5: voxels >= 0.5 become label 1)");
            }
            if (rounded < lowest || rounded > highest) out_of_range(v, number(x));
            labels[v] = static_cast<std::int32_t>(rounded);
        }
    }

    [[noreturn]] void out_of_range(std::int64_t v, const std::string& value) const {
        fail("voxel " + voxel_name(v) + " has value " + value +
             ", outside the int32 range of labels");
    }

    std::string voxel_name(std::int64_t v) const {
        const std::int64_t plane = std::int64_t{size_[0]} * size_[1];
        // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "(" + std::string.
        std::string name = "(";
        name += std::to_string(v % size_[0]);
        name += ", ";
        name += std::to_string(v % plane / size_[0]);
        name += ", ";
        name += std::to_string(v / plane);
        name += ")";
        return name;
    }

    const std::filesystem::path& path_;
    std::string where_;
    const VolumeReadOptions& options_;
    VolumeInfo info_;
    std::uintmax_t file_size_ = 0;
    std::array<int, 3> size_{0, 0, 0};
    std::int64_t voxels_ = 0;
};

nifti_dmat44 to_dmat44(const Eigen::Matrix4d& A) {
    nifti_dmat44 m;
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) m.m[r][c] = A(r, c);
    }
    return m;
}

}  // namespace

LoadedLabelMap read_label_map(const std::filesystem::path& path, const VolumeReadOptions& options) {
    if (options.threshold && !std::isfinite(*options.threshold)) {
        throw InvalidArgumentError("read_label_map: the threshold is " +
                                   number(*options.threshold) + "; it must be finite");
    }
    configure_libnifti();
    return Reader(path, options).read();
}

void write_label_map(const std::filesystem::path& path, const LabelMap& map,
                     const VolumeWriteOptions& options) {
    const std::string where = path.string();
    const auto invalid = [&](const std::string& what) {
        return InvalidArgumentError("write_label_map: " + where + ": " + what);
    };
    const auto io_error = [&](const std::string& what) {
        return IoError("write_label_map: " + where + ": " + what);
    };
    const VoxelGrid& grid = map.grid;
    for (int d = 0; d < 3; ++d) {
        if (grid.size[static_cast<std::size_t>(d)] < 1) {
            throw invalid("grid.size[" + std::to_string(d) + "] is " +
                          std::to_string(grid.size[static_cast<std::size_t>(d)]) +
                          "; every side must be at least 1");
        }
    }
    if (static_cast<std::int64_t>(map.labels.size()) != grid.num_voxels()) {
        throw invalid(std::to_string(map.labels.size()) + " labels for a grid of " +
                      std::to_string(grid.num_voxels()) + " voxels");
    }
    const Eigen::Matrix4d& A = grid.index_to_world;
    if (!A.allFinite()) throw invalid("grid.index_to_world is not finite");
    if (A.row(3) != Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)) {
        throw invalid("grid.index_to_world's last row is not (0, 0, 0, 1)");
    }
    const Eigen::Matrix3d L = A.topLeftCorner<3, 3>();
    if (!(std::abs(L.determinant()) > 1e-12 * L.colwise().norm().prod())) {
        throw invalid("grid.index_to_world is singular");
    }
    if (options.xform_code < NIFTI_XFORM_SCANNER_ANAT ||
        options.xform_code > NIFTI_XFORM_TEMPLATE_OTHER) {
        throw invalid("options.xform_code is " + std::to_string(options.xform_code) +
                      "; it must be 1 to 5 (NIFTI_XFORM_SCANNER_ANAT to _TEMPLATE_OTHER)");
    }
    const std::string extension = nifti_extension(path);
    if (extension.empty()) {
        throw io_error("not a NIfTI file name; label maps are written as .nii or .nii.gz");
    }
    if (!options.nifti2) {
        for (int d = 0; d < 3; ++d) {
            if (grid.size[static_cast<std::size_t>(d)] > nifti1_max_side) {
                throw io_error("grid.size[" + std::to_string(d) + "] is " +
                               std::to_string(grid.size[static_cast<std::size_t>(d)]) +
                               ", more than NIfTI-1 holds (32767); write NIfTI-2 (options.nifti2)");
            }
        }
    }
    configure_libnifti();

    const auto [low, high] = std::minmax_element(map.labels.begin(), map.labels.end());
    const bool as_uint8 = options.smallest_datatype && *low >= 0 && *high <= 255;
    const std::int64_t dims[8] = {3, grid.size[0], grid.size[1], grid.size[2], 1, 1, 1, 1};
    // libnifti2 fills the header from a nifti_image (field layout, quaternion), but the bytes
    // are written here: its own writer (nifti_image_write) in 3.0.1 cannot write a one-file
    // NIfTI-2 image (nifti_set_iname_offset puts the voxels at byte 0, over the header).
    NimPtr nim(nifti_make_new_nim(dims, as_uint8 ? DT_UINT8 : DT_INT32, 0));
    if (!nim) throw io_error("libnifti2 cannot make an image header (memory)");
    nim->nifti_type = options.nifti2 ? NIFTI_FTYPE_NIFTI2_1 : NIFTI_FTYPE_NIFTI1_1;
    nim->xyz_units = NIFTI_UNITS_MM;
    nim->intent_code = NIFTI_INTENT_LABEL;
    nim->scl_slope = 1.0;
    nim->scl_inter = 0.0;
    nim->cal_min = *low;
    nim->cal_max = *high;
    std::snprintf(nim->descrip, sizeof nim->descrip, "cald label map");

    nim->sform_code = options.xform_code;
    nim->sto_xyz = to_dmat44(A);
    nim->sto_ijk = nifti_dmat44_inverse(nim->sto_xyz);
    // The qform can only be a rotation with voxel sizes and a handedness flag; libnifti finds the
    // nearest one (polar decomposition), exact unless the affine shears.
    double qb = 0, qc = 0, qd = 0, qx = 0, qy = 0, qz = 0, dx = 0, dy = 0, dz = 0, qfac = 0;
    nifti_dmat44_to_quatern(nim->sto_xyz, &qb, &qc, &qd, &qx, &qy, &qz, &dx, &dy, &dz, &qfac);
    nim->qform_code = options.xform_code;
    nim->quatern_b = qb;
    nim->quatern_c = qc;
    nim->quatern_d = qd;
    nim->qoffset_x = qx;
    nim->qoffset_y = qy;
    nim->qoffset_z = qz;
    nim->qfac = qfac;
    nim->qto_xyz = nifti_quatern_to_dmat44(qb, qc, qd, qx, qy, qz, dx, dy, dz, qfac);
    nim->qto_ijk = nifti_dmat44_inverse(nim->qto_xyz);
    nim->dx = nim->pixdim[1] = dx;
    nim->dy = nim->pixdim[2] = dy;
    nim->dz = nim->pixdim[3] = dz;

    // The header, 4 zero bytes (no extensions), then the voxels, i fastest.
    std::string header;
    if (options.nifti2) {
        nim->iname_offset = sizeof(nifti_2_header) + 4;
        nifti_2_header h;
        if (nifti_convert_nim2n2hdr(nim.get(), &h) != 0) {
            throw io_error("libnifti2 cannot make a NIfTI-2 header for this map");
        }
        header.assign(reinterpret_cast<const char*>(&h), sizeof h);
    } else {
        nim->iname_offset = sizeof(nifti_1_header) + 4;
        nifti_1_header h;
        if (nifti_convert_nim2n1hdr(nim.get(), &h) != 0) {
            throw io_error("libnifti2 cannot make a NIfTI-1 header for this map");
        }
        header.assign(reinterpret_cast<const char*>(&h), sizeof h);
    }
    header.append(4, '\0');
    std::vector<std::uint8_t> narrow;
    if (as_uint8) {
        narrow.resize(map.labels.size());
        for (std::size_t v = 0; v < map.labels.size(); ++v) {
            narrow[v] = static_cast<std::uint8_t>(map.labels[v]);
        }
    }
    const char* voxel_bytes = as_uint8 ? reinterpret_cast<const char*>(narrow.data())
                                       : reinterpret_cast<const char*>(map.labels.data());
    const std::size_t voxel_count =
        as_uint8 ? narrow.size() : map.labels.size() * sizeof(std::int32_t);

    // Hidden and unique in the target folder, so that the rename stays on one file system.
    const std::filesystem::path folder =
        path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
    std::string stem = path.filename().string();
    stem.resize(stem.size() - extension.size());
    std::string temp = (folder / ("." + stem + ".tmpXXXXXX" + extension)).string();
    const int fd = ::mkstemps(temp.data(), static_cast<int>(extension.size()));
    if (fd < 0) {
        throw io_error("cannot create a file in " + folder.string() + " (" + std::strerror(errno) +
                       ")");
    }
    // zlib writes both: gzip at level 6 for .nii.gz, plain bytes ("T", transparent) for .nii.
    // It owns `fd` once opened; `keep` stays open for the fsync after gzclose has flushed.
    const int keep = ::dup(fd);
    gzFile gz = keep >= 0 ? gzdopen(fd, extension == ".nii.gz" ? "wb6" : "wbT") : nullptr;
    const auto fail = [&](const std::string& what) {
        if (keep >= 0) ::close(keep);
        ::unlink(temp.c_str());
        throw io_error(what);
    };
    if (!gz) {
        ::close(fd);
        fail("cannot write " + temp + " (" + std::strerror(errno) + ")");
    }
    bool written = true;
    using Piece = std::pair<const char*, std::size_t>;
    for (const auto& [data, size] :
         {Piece{header.data(), header.size()}, Piece{voxel_bytes, voxel_count}}) {
        for (std::size_t at = 0; written && at < size;) {
            const auto chunk = static_cast<unsigned>(std::min<std::size_t>(size - at, 1u << 30));
            written = gzwrite(gz, data + at, chunk) == static_cast<int>(chunk);
            at += chunk;
        }
    }
    const bool closed = gzclose(gz) == Z_OK;
    if (!written || !closed) fail("writing " + temp + " failed (disk full?)");
    if (::fsync(keep) != 0)
        fail("cannot flush " + temp + " to disk (" + std::strerror(errno) + ")");
    // mkstemps makes the file private; give it the permissions an ordinary new file would get.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(keep, 0666 & ~mask);
    ::close(keep);
    if (std::rename(temp.c_str(), path.c_str()) != 0) {
        const int saved = errno;
        ::unlink(temp.c_str());
        throw io_error(std::string("cannot rename into place (") + std::strerror(saved) + ")");
    }
}

}  // namespace cald
