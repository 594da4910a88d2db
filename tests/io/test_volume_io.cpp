// read_label_map / write_label_map: round trips through libnifti2, files built byte by byte here
// (NIfTI-1 and NIfTI-2, both byte orders, every affine method), every rejection path, mutated
// headers that must never crash, and the real label maps of ../shared/data/volumes.

#include <dlfcn.h>
#include <gtest/gtest.h>
#include <nifti/nifti1.h>
#include <nifti/nifti2.h>
#include <zlib.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <source_location>
#include <string>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "cald/io/volume_io.h"
#include "cald/volume/select.h"
#include "support/test_data.h"

namespace cald {
namespace {

// ---- files built by hand -----------------------------------------------------------------------

/// A NIfTI image as fields; encode() lays it out by the header structs of nifti1.h / nifti2.h,
/// independently of libnifti's writer.
struct Nifti {
    int version = 1;
    std::array<std::int64_t, 8> dim{3, 3, 4, 5, 1, 1, 1, 1};
    std::array<double, 8> pixdim{1, 1, 1, 1, 1, 1, 1, 1};
    int datatype = DT_UINT8;
    std::string data;  // voxel bytes in native order
    int sform_code = 0;
    int qform_code = 0;
    std::array<double, 12> srow{};  // srow_x, srow_y, srow_z
    std::array<double, 3> quatern{};
    std::array<double, 3> qoffset{};
    double scl_slope = 0.0;
    double scl_inter = 0.0;
    int xyz_units = NIFTI_UNITS_MM;
    std::optional<double> vox_offset;  // unset: right after the header and 4 extension bytes
    std::string magic;                 // "" : "n+1" / "n+2\0\r\n\032\n"
    bool big_endian = false;
};

int element_size(int datatype) {
    switch (datatype) {
        case DT_INT8:
        case DT_UINT8:
            return 1;
        case DT_INT16:
        case DT_UINT16:
            return 2;
        case DT_INT32:
        case DT_UINT32:
        case DT_FLOAT32:
            return 4;
        case DT_COMPLEX64:
        case DT_INT64:
        case DT_UINT64:
        case DT_FLOAT64:
            return 8;
        default:
            return 1;
    }
}

class Bytes {
  public:
    Bytes(std::size_t size, bool swap) : bytes_(size, '\0'), swap_(swap) {}
    template <class T>
    void put(std::size_t offset, T value) {
        char b[sizeof(T)];
        std::memcpy(b, &value, sizeof(T));
        if (swap_) std::reverse(b, b + sizeof(T));
        std::memcpy(bytes_.data() + offset, b, sizeof(T));
    }
    void put_text(std::size_t offset, const std::string& text) {
        std::memcpy(bytes_.data() + offset, text.data(), text.size());
    }
    std::string bytes_;

  private:
    bool swap_;
};

std::string encode(const Nifti& n) {
    const bool swap = n.big_endian != (std::endian::native == std::endian::big);
    std::string data = n.data;
    if (swap) {
        const auto size = static_cast<std::size_t>(element_size(n.datatype));
        for (std::size_t i = 0; i + size <= data.size(); i += size) {
            std::reverse(data.begin() + static_cast<std::ptrdiff_t>(i),
                         data.begin() + static_cast<std::ptrdiff_t>(i + size));
        }
    }
    const std::int16_t bitpix = static_cast<std::int16_t>(8 * element_size(n.datatype));
    if (n.version == 1) {
        using H = nifti_1_header;
        Bytes h(sizeof(H) + 4, swap);
        h.put<std::int32_t>(offsetof(H, sizeof_hdr), 348);
        for (std::size_t d = 0; d < 8; ++d) {
            h.put(offsetof(H, dim) + 2 * d, static_cast<std::int16_t>(n.dim[d]));
            h.put(offsetof(H, pixdim) + 4 * d, static_cast<float>(n.pixdim[d]));
        }
        h.put(offsetof(H, datatype), static_cast<std::int16_t>(n.datatype));
        h.put(offsetof(H, bitpix), bitpix);
        h.put(offsetof(H, vox_offset), static_cast<float>(n.vox_offset.value_or(352)));
        h.put(offsetof(H, scl_slope), static_cast<float>(n.scl_slope));
        h.put(offsetof(H, scl_inter), static_cast<float>(n.scl_inter));
        h.put(offsetof(H, xyzt_units), static_cast<char>(n.xyz_units));
        h.put(offsetof(H, qform_code), static_cast<std::int16_t>(n.qform_code));
        h.put(offsetof(H, sform_code), static_cast<std::int16_t>(n.sform_code));
        for (std::size_t k = 0; k < 3; ++k) {
            h.put(offsetof(H, quatern_b) + 4 * k, static_cast<float>(n.quatern[k]));
            h.put(offsetof(H, qoffset_x) + 4 * k, static_cast<float>(n.qoffset[k]));
        }
        for (std::size_t k = 0; k < 4; ++k) {
            h.put(offsetof(H, srow_x) + 4 * k, static_cast<float>(n.srow[k]));
            h.put(offsetof(H, srow_y) + 4 * k, static_cast<float>(n.srow[4 + k]));
            h.put(offsetof(H, srow_z) + 4 * k, static_cast<float>(n.srow[8 + k]));
        }
        h.put_text(offsetof(H, magic), n.magic.empty() ? std::string("n+1\0", 4) : n.magic);
        return h.bytes_ + data;
    }
    using H = nifti_2_header;
    Bytes h(sizeof(H) + 4, swap);
    h.put<std::int32_t>(offsetof(H, sizeof_hdr), 540);
    h.put_text(offsetof(H, magic), n.magic.empty() ? std::string("n+2\0\r\n\032\n", 8) : n.magic);
    for (std::size_t d = 0; d < 8; ++d) {
        h.put(offsetof(H, dim) + 8 * d, n.dim[d]);
        h.put(offsetof(H, pixdim) + 8 * d, n.pixdim[d]);
    }
    h.put(offsetof(H, datatype), static_cast<std::int16_t>(n.datatype));
    h.put(offsetof(H, bitpix), bitpix);
    h.put(offsetof(H, vox_offset), static_cast<std::int64_t>(n.vox_offset.value_or(544)));
    h.put(offsetof(H, scl_slope), n.scl_slope);
    h.put(offsetof(H, scl_inter), n.scl_inter);
    h.put(offsetof(H, xyzt_units), static_cast<std::int32_t>(n.xyz_units));
    h.put(offsetof(H, qform_code), static_cast<std::int32_t>(n.qform_code));
    h.put(offsetof(H, sform_code), static_cast<std::int32_t>(n.sform_code));
    for (std::size_t k = 0; k < 3; ++k) {
        h.put(offsetof(H, quatern_b) + 8 * k, n.quatern[k]);
        h.put(offsetof(H, qoffset_x) + 8 * k, n.qoffset[k]);
    }
    for (std::size_t k = 0; k < 4; ++k) {
        h.put(offsetof(H, srow_x) + 8 * k, n.srow[k]);
        h.put(offsetof(H, srow_y) + 8 * k, n.srow[4 + k]);
        h.put(offsetof(H, srow_z) + 8 * k, n.srow[8 + k]);
    }
    return h.bytes_ + data;
}

template <class T>
std::string voxels(const std::vector<T>& values) {
    std::string out(values.size() * sizeof(T), '\0');
    std::memcpy(out.data(), values.data(), out.size());
    return out;
}

void save_raw(const std::filesystem::path& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    ASSERT_TRUE(out.good());
}

/// Writes the bytes, gzipped if the name ends in ".gz".
void save(const std::filesystem::path& path, const std::string& bytes) {
    if (path.extension() == ".gz") {
        gzFile gz = gzopen(path.c_str(), "wb");
        ASSERT_NE(gz, nullptr);
        ASSERT_EQ(gzwrite(gz, bytes.data(), static_cast<unsigned>(bytes.size())),
                  static_cast<int>(bytes.size()));
        ASSERT_EQ(gzclose(gz), Z_OK);
        return;
    }
    save_raw(path, bytes);
}

std::string load(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// 3 x 4 x 5 labels 0..59 (a different label at every voxel, so any transposition shows).
std::vector<std::uint8_t> ramp() {
    std::vector<std::uint8_t> v(60);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<std::uint8_t>(i);
    return v;
}

/// The IoError message read_label_map throws for the file; checks that it starts with the
/// function and the path, that libnifti printed nothing, and that it names `fragment`.
std::string read_error(const std::filesystem::path& path, const std::string& fragment,
                       const VolumeReadOptions& options = {},
                       std::source_location caller = std::source_location::current()) {
    const testing::ScopedTrace trace(caller.file_name(), static_cast<int>(caller.line()),
                                     "read_error called here");
    std::string what;
    testing::internal::CaptureStderr();
    try {
        (void)read_label_map(path, options);
        ADD_FAILURE() << "no error reading " << path;
    } catch (const IoError& e) {
        what = e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "not an IoError: " << e.what();
    }
    const std::string printed = testing::internal::GetCapturedStderr();
    EXPECT_EQ(printed, "") << "the library printed";
    EXPECT_EQ(what.rfind("read_label_map: " + path.string() + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
    return what;
}

Eigen::Matrix4d test_affine(bool left_handed) {
    const Eigen::Matrix3d rotation =
        Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
    Eigen::Matrix4d A = Eigen::Matrix4d::Identity();
    A.topLeftCorner<3, 3>() = rotation * Eigen::Vector3d(0.5, 1.0, 2.5).asDiagonal();
    if (left_handed) A.col(0).head<3>() *= -1.0;  // radiological: x flipped
    A.topRightCorner<3, 1>() = Eigen::Vector3d(-91.25, 17.5, 40.125);
    return A;
}

LabelMap test_map(bool left_handed, bool big_labels) {
    LabelMap map;
    map.grid.size = {7, 5, 4};
    map.grid.index_to_world = test_affine(left_handed);
    map.labels.resize(static_cast<std::size_t>(map.grid.num_voxels()));
    for (std::size_t v = 0; v < map.labels.size(); ++v) {
        map.labels[v] = static_cast<std::int32_t>((v * 37) % 11);
        if (big_labels && v % 5 == 0) map.labels[v] = -7 - static_cast<std::int32_t>(v) * 100003;
    }
    return map;
}

void expect_affine_near(const Eigen::Matrix4d& got, const Eigen::Matrix4d& want, double rel) {
    const double scale = want.cwiseAbs().maxCoeff();
    EXPECT_LE((got - want).cwiseAbs().maxCoeff(), rel * scale) << got << "\n---\n" << want;
    EXPECT_EQ(got.row(3), Eigen::RowVector4d(0, 0, 0, 1));
}

// ---- round trips
// ---------------------------------------------------------------------------------

TEST(VolumeIoTest, RoundTripKeepsEveryLabelAndTheAffine) {
    const test::TempDir dir;
    for (const bool left_handed : {false, true}) {
        for (const bool big_labels : {false, true}) {
            SCOPED_TRACE(std::string(left_handed ? "left-handed" : "right-handed") +
                         (big_labels ? ", int32 labels" : ", uint8 labels"));
            const LabelMap map = test_map(left_handed, big_labels);
            const auto path = dir / "map.nii";
            write_label_map(path, map);
            const LoadedLabelMap back = read_label_map(path);
            EXPECT_EQ(back.map.grid.size, map.grid.size);
            EXPECT_EQ(back.map.labels, map.labels);
            // NIfTI-1 stores the sform as float32.
            expect_affine_near(back.map.grid.index_to_world, map.grid.index_to_world, 1e-6);
            EXPECT_EQ(back.info.format, "NIfTI-1");
            EXPECT_FALSE(back.info.gzipped);
            EXPECT_EQ(back.info.datatype, big_labels ? "int32" : "uint8");
            EXPECT_EQ(back.info.affine_source, "sform");
            EXPECT_EQ(back.info.sform_code, NIFTI_XFORM_SCANNER_ANAT);
            EXPECT_EQ(back.info.qform_code, NIFTI_XFORM_SCANNER_ANAT);
            EXPECT_NEAR(back.info.spacing[0], 0.5, 1e-6);
            EXPECT_NEAR(back.info.spacing[1], 1.0, 1e-6);
            EXPECT_NEAR(back.info.spacing[2], 2.5, 1e-6);
            EXPECT_TRUE(back.info.notes.empty()) << back.info.notes.front();
            const Eigen::Matrix3d linear = back.map.grid.index_to_world.topLeftCorner(3, 3);
            EXPECT_EQ(linear.determinant() < 0, left_handed);
            // No temporary file is left beside it.
            EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                                    std::filesystem::directory_iterator()),
                      1);
        }
    }
}

TEST(VolumeIoTest, WrittenQformAloneGivesTheSameAffineAndHandedness) {
    const test::TempDir dir;
    for (const bool left_handed : {false, true}) {
        const LabelMap map = test_map(left_handed, false);
        const auto path = dir / "map.nii";
        write_label_map(path, map);
        // Clear the sform_code: the reader must then fall back to the qform.
        std::string bytes = load(path);
        const std::int16_t zero = 0;
        std::memcpy(bytes.data() + offsetof(nifti_1_header, sform_code), &zero, 2);
        save(path, bytes);
        const LoadedLabelMap back = read_label_map(path);
        EXPECT_EQ(back.info.affine_source, "qform");
        EXPECT_EQ(back.info.sform_code, 0);
        expect_affine_near(back.map.grid.index_to_world, map.grid.index_to_world, 1e-6);
    }
}

TEST(VolumeIoTest, GzipRoundTripByExtension) {
    const test::TempDir dir;
    const LabelMap map = test_map(true, true);
    const auto path = dir / "map.nii.gz";
    write_label_map(path, map);
    const std::string bytes = load(path);
    ASSERT_GE(bytes.size(), 2u);
    EXPECT_EQ(static_cast<unsigned char>(bytes[0]), 0x1f);
    EXPECT_EQ(static_cast<unsigned char>(bytes[1]), 0x8b);
    const LoadedLabelMap back = read_label_map(path);
    EXPECT_TRUE(back.info.gzipped);
    EXPECT_EQ(back.map.labels, map.labels);
    expect_affine_near(back.map.grid.index_to_world, map.grid.index_to_world, 1e-6);
}

TEST(VolumeIoTest, Nifti2OptionWritesADoubleAffine) {
    const test::TempDir dir;
    const LabelMap map = test_map(true, false);
    VolumeWriteOptions options;
    options.nifti2 = true;  // the header from libnifti2 with nifti_type NIFTI_FTYPE_NIFTI2_1
    options.xform_code = NIFTI_XFORM_MNI_152;
    options.smallest_datatype = false;
    for (const char* name : {"map.nii", "map.nii.gz"}) {
        write_label_map(dir / name, map, options);
        const std::string bytes = load(dir / name);
        const LoadedLabelMap back = read_label_map(dir / name);
        EXPECT_EQ(back.info.format, "NIfTI-2");
        EXPECT_EQ(back.info.datatype, "int32");
        EXPECT_EQ(back.info.sform_code, NIFTI_XFORM_MNI_152);
        EXPECT_EQ(back.map.labels, map.labels);
        expect_affine_near(back.map.grid.index_to_world, map.grid.index_to_world, 1e-14);
    }
    std::int32_t sizeof_hdr = 0;
    const std::string raw = load(dir / "map.nii");
    std::memcpy(&sizeof_hdr, raw.data(), 4);
    EXPECT_EQ(sizeof_hdr, 540);
}

TEST(VolumeIoTest, WritingOverAnExistingFileReplacesIt) {
    const test::TempDir dir;
    const auto path = dir / "map.nii.gz";
    save(path, "old contents");
    write_label_map(path, test_map(false, false));
    EXPECT_EQ(read_label_map(path).map.labels, test_map(false, false).labels);
}

// ---- files built by hand: every header variant ------------------------------------------------

TEST(VolumeIoTest, HandMadeFilesInBothVersionsAndByteOrders) {
    const test::TempDir dir;
    std::vector<std::int16_t> values(60);
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<std::int16_t>(i * 100);
    for (const int version : {1, 2}) {
        for (const bool big_endian : {false, true}) {
            SCOPED_TRACE("NIfTI-" + std::to_string(version) + (big_endian ? " big" : " little"));
            Nifti n;
            n.version = version;
            n.big_endian = big_endian;
            n.datatype = DT_INT16;
            n.data = voxels(values);
            n.pixdim = {1, 0.5, 1.0, 2.5, 1, 1, 1, 1};
            n.sform_code = NIFTI_XFORM_ALIGNED_ANAT;
            n.srow = {0.5, 0, 0, -10, 0, 0, 2.5, 20, 0, -1.0, 0, 30};
            const auto path = dir / "hand.nii";
            save(path, encode(n));
            const LoadedLabelMap m = read_label_map(path);
            EXPECT_EQ(m.info.format, version == 1 ? "NIfTI-1" : "NIfTI-2");
            EXPECT_EQ(m.info.datatype, "int16");
            EXPECT_EQ(m.info.sform_code, NIFTI_XFORM_ALIGNED_ANAT);
            EXPECT_EQ(m.map.grid.size, (std::array<int, 3>{3, 4, 5}));
            ASSERT_EQ(m.map.labels.size(), 60u);
            for (std::size_t i = 0; i < 60; ++i) EXPECT_EQ(m.map.labels[i], values[i]);
            Eigen::Matrix4d want;
            want << 0.5, 0, 0, -10, 0, 0, 2.5, 20, 0, -1.0, 0, 30, 0, 0, 0, 1;
            EXPECT_EQ(m.map.grid.index_to_world, want);
            EXPECT_EQ(m.info.spacing, (std::array<double, 3>{0.5, 1.0, 2.5}));
            // Voxel (i, j, k) is at i + 3 (j + 4 k), as NIfTI stores it.
            EXPECT_EQ(m.map.labels[static_cast<std::size_t>(m.map.grid.index(2, 3, 4))], 5900);
        }
    }
}

TEST(VolumeIoTest, QformOnlyFileUsesTheQuaternion) {
    const test::TempDir dir;
    for (const int version : {1, 2}) {
        Nifti n;
        n.version = version;
        n.data = voxels(ramp());
        n.pixdim = {-1, 0.5, 1.0, 2.5, 1, 1, 1, 1};  // pixdim[0] = qfac = -1: left-handed
        n.qform_code = NIFTI_XFORM_SCANNER_ANAT;
        n.quatern = {0.0, 0.0, std::sqrt(0.5)};  // 90 degrees about z
        n.qoffset = {1.0, 2.0, 3.0};
        const auto path = dir / "q.nii.gz";
        save(path, encode(n));
        const LoadedLabelMap m = read_label_map(path);
        EXPECT_EQ(m.info.affine_source, "qform");
        EXPECT_EQ(m.info.qform_code, NIFTI_XFORM_SCANNER_ANAT);
        EXPECT_EQ(m.info.sform_code, 0);
        EXPECT_TRUE(m.info.gzipped);
        Eigen::Matrix4d want;
        want << 0, -1.0, 0, 1, 0.5, 0, 0, 2, 0, 0, -2.5, 3, 0, 0, 0, 1;
        expect_affine_near(m.map.grid.index_to_world, want, 1e-6);
        EXPECT_NEAR(m.info.spacing[2], 2.5, 1e-6);
    }
}

TEST(VolumeIoTest, NoTransformFileUsesPixdimWithANote) {
    const test::TempDir dir;
    Nifti n;
    n.data = voxels(ramp());
    n.pixdim = {0, 0.5, 1.0, 2.5, 1, 1, 1, 1};
    n.xyz_units = NIFTI_UNITS_UNKNOWN;
    const auto path = dir / "plain.nii";
    save(path, encode(n));
    const LoadedLabelMap m = read_label_map(path);
    EXPECT_EQ(m.info.affine_source, "pixdim (no sform or qform)");
    const Eigen::Matrix4d want = Eigen::Vector4d(0.5, 1.0, 2.5, 1.0).asDiagonal();
    EXPECT_EQ(m.map.grid.index_to_world, want);
    ASSERT_EQ(m.info.notes.size(), 2u);
    EXPECT_NE(m.info.notes[0].find("no sform or qform"), std::string::npos);
    EXPECT_NE(m.info.notes[1].find("taken as mm"), std::string::npos);
}

TEST(VolumeIoTest, MetresAreConvertedToMillimetres) {
    const test::TempDir dir;
    Nifti n;
    n.data = voxels(ramp());
    n.pixdim = {1, 0.001, 0.001, 0.002, 1, 1, 1, 1};
    n.xyz_units = NIFTI_UNITS_METER;
    const auto path = dir / "metres.nii";
    save(path, encode(n));
    const LoadedLabelMap m = read_label_map(path);
    EXPECT_NEAR(m.info.spacing[0], 1.0, 1e-6);
    EXPECT_NEAR(m.info.spacing[2], 2.0, 1e-6);
    EXPECT_NE(m.info.notes.back().find("metres"), std::string::npos);
}

TEST(VolumeIoTest, EveryIntegerDatatypeAndScaling) {
    const test::TempDir dir;
    const auto path = dir / "types.nii";
    const std::vector<int> want = {0, 1, 2, 3, 120, 7};
    const auto check = [&](int datatype, const std::string& data, const std::string& name) {
        SCOPED_TRACE(name);
        Nifti n;
        n.dim = {3, 3, 2, 1, 1, 1, 1, 1};
        n.datatype = datatype;
        n.data = data;
        n.big_endian = true;
        save(path, encode(n));
        const LoadedLabelMap m = read_label_map(path);
        EXPECT_EQ(m.info.datatype, name);
        EXPECT_EQ(m.map.labels, std::vector<std::int32_t>(want.begin(), want.end()));
    };
    const auto as = [&]<class T>(T) {
        std::vector<T> v;
        for (int x : want) v.push_back(static_cast<T>(x));
        return voxels(v);
    };
    check(DT_INT8, as(std::int8_t{}), "int8");
    check(DT_UINT8, as(std::uint8_t{}), "uint8");
    check(DT_INT16, as(std::int16_t{}), "int16");
    check(DT_UINT16, as(std::uint16_t{}), "uint16");
    check(DT_INT32, as(std::int32_t{}), "int32");
    check(DT_UINT32, as(std::uint32_t{}), "uint32");
    check(DT_INT64, as(std::int64_t{}), "int64");
    check(DT_UINT64, as(std::uint64_t{}), "uint64");
    check(DT_FLOAT32, as(float{}), "float32");
    check(DT_FLOAT64, as(double{}), "float64");

    // scl_slope and scl_inter apply: stored 0..5 with slope 2 and intercept 1 are 1, 3, ... 11.
    Nifti n;
    n.dim = {3, 3, 2, 1, 1, 1, 1, 1};
    n.datatype = DT_INT16;
    n.data = voxels(std::vector<std::int16_t>{0, 1, 2, 3, 4, 5});
    n.scl_slope = 2.0;
    n.scl_inter = 1.0;
    save(path, encode(n));
    const LoadedLabelMap m = read_label_map(path);
    EXPECT_EQ(m.map.labels, (std::vector<std::int32_t>{1, 3, 5, 7, 9, 11}));
    EXPECT_NE(m.info.notes.back().find("scl_slope 2"), std::string::npos);
}

TEST(VolumeIoTest, FloatMaskWithThresholdAndNonIntegerValuesRefused) {
    const test::TempDir dir;
    Nifti n;
    n.dim = {3, 2, 2, 2, 1, 1, 1, 1};
    n.datatype = DT_FLOAT32;
    n.data = voxels(std::vector<float>{0.0f, 0.2f, 0.5f, 0.9f, 1.0f, 0.49f, -3.0f, 0.75f});
    const auto path = dir / "prob.nii.gz";
    save(path, encode(n));

    VolumeReadOptions options;
    options.threshold = 0.5;
    const LoadedLabelMap m = read_label_map(path, options);
    EXPECT_EQ(m.map.labels, (std::vector<std::int32_t>{0, 0, 1, 1, 1, 0, 0, 1}));
    EXPECT_NE(m.info.notes.back().find("4 of 8"), std::string::npos) << m.info.notes.back();

    // Without a threshold, the first non-integer voxel is named: 0.2 at index 1 = (1, 0, 0).
    const std::string what = read_error(path, "voxel (1, 0, 0) has value 0.200000003");
    EXPECT_NE(what.find("--threshold"), std::string::npos) << what;

    // libnifti2 reads NaN and infinite floats as 0 (nifti_read_buffer), so they are background.
    n.data = voxels(std::vector<float>{0, 1, 1, 0, 1, 0, NAN, INFINITY});
    save(path, encode(n));
    EXPECT_EQ(read_label_map(path).map.labels, (std::vector<std::int32_t>{0, 1, 1, 0, 1, 0, 0, 0}));

    // Within 1e-6 of an integer is that integer (float rounding in converted files).
    n.data = voxels(std::vector<double>{0, 1.0000004, 2, 0, 26.9999996, 0, 0, 0});
    n.datatype = DT_FLOAT64;
    save(path, encode(n));
    EXPECT_EQ(read_label_map(path).map.labels,
              (std::vector<std::int32_t>{0, 1, 2, 0, 27, 0, 0, 0}));

    options.threshold = NAN;
    EXPECT_THROW((void)read_label_map(path, options), InvalidArgumentError);
}

TEST(VolumeIoTest, ValuesOutsideInt32AreRefused) {
    const test::TempDir dir;
    const auto path = dir / "big.nii";
    Nifti n;
    n.dim = {3, 2, 1, 1, 1, 1, 1, 1};
    n.datatype = DT_UINT32;
    n.data = voxels(std::vector<std::uint32_t>{1, 3000000000u});
    save(path, encode(n));
    (void)read_error(path, "voxel (1, 0, 0) has value 3000000000, outside the int32 range");
    n.datatype = DT_FLOAT64;
    n.data = voxels(std::vector<double>{-1e10, 0});
    save(path, encode(n));
    (void)read_error(path, "voxel (0, 0, 0) has value -1e+10, outside the int32 range");
}

// ---- rejections
// ----------------------------------------------------------------------------------

TEST(VolumeIoTest, MissingFolderAndWrongNamesAreRefused) {
    const test::TempDir dir;
    (void)read_error(dir / "absent.nii.gz", "no such file");
    std::filesystem::create_directory(dir / "folder.nii");
    (void)read_error(dir / "folder.nii", "is a folder");
    save(dir / "mask.mnc", "whatever");
    (void)read_error(dir / "mask.mnc", ".nii and .nii.gz");
    Nifti n;
    n.data = voxels(ramp());
    save(dir / "zipped.nii.gz", encode(n));
    std::filesystem::rename(dir / "zipped.nii.gz", dir / "zipped.nii");
    save_raw(dir / "plain.nii.gz", encode(n));  // not compressed after all: read as it is
    EXPECT_FALSE(read_label_map(dir / "plain.nii.gz").info.gzipped);
    (void)read_error(dir / "zipped.nii", "rename it to .nii.gz");
}

TEST(VolumeIoTest, GarbageAndTruncatedFilesAreRefused) {
    const test::TempDir dir;
    std::mt19937 random(7);
    std::string garbage(1000, '\0');
    for (char& c : garbage) c = static_cast<char>(random());
    save(dir / "garbage.nii", garbage);
    (void)read_error(dir / "garbage.nii", "not a NIfTI file: its first 4 bytes (sizeof_hdr)");
    save(dir / "empty.nii", "");
    (void)read_error(dir / "empty.nii", "too short for a NIfTI header");

    Nifti n;
    n.data = voxels(ramp());
    const std::string bytes = encode(n);
    save(dir / "head.nii", bytes.substr(0, 200));
    (void)read_error(dir / "head.nii", "ends inside its 348-byte NIfTI-1 header");
    save(dir / "cut.nii", bytes.substr(0, bytes.size() - 1));
    (void)read_error(dir / "cut.nii", "but the file has 411 bytes (truncated)");

    // A gzip stream cut short: only reading the voxels finds it.
    std::vector<std::uint8_t> noise(200000);
    for (auto& v : noise) v = static_cast<std::uint8_t>(random() % 3);
    n.dim = {3, 100, 100, 20, 1, 1, 1, 1};
    n.data = voxels(noise);
    save(dir / "full.nii.gz", encode(n));
    const std::string zipped = load(dir / "full.nii.gz");
    save_raw(dir / "cut.nii.gz", zipped.substr(0, zipped.size() / 2));
    (void)read_error(dir / "cut.nii.gz", "the file ends early (truncated)");
    EXPECT_EQ(read_label_map(dir / "full.nii.gz").map.labels.size(), 200000u);

    // NIfTI-2 cut inside its 540-byte header.
    n.version = 2;
    save(dir / "head2.nii", encode(n).substr(0, 400));
    (void)read_error(dir / "head2.nii", "540-byte NIfTI-2 header");
}

TEST(VolumeIoTest, FourDimensionalAndForeignDatatypesAreRefused) {
    const test::TempDir dir;
    Nifti n;
    n.dim = {4, 3, 4, 5, 3, 1, 1, 1};
    n.data = voxels(std::vector<std::uint8_t>(180, 1));
    save(dir / "4d.nii", encode(n));
    const std::string what = read_error(dir / "4d.nii", "has 3 volumes");
    EXPECT_NE(what.find("extract the volume first (fslroi / 3dcalc)"), std::string::npos);

    n.dim = {3, 3, 4, 5, 1, 1, 1, 1};
    n.datatype = DT_COMPLEX64;
    n.data = std::string(60 * 8, '\0');
    save(dir / "complex.nii", encode(n));
    (void)read_error(dir / "complex.nii", "datatype complex64 (code 32)");
    n.datatype = DT_RGB24;
    n.data = std::string(60 * 3, '\0');
    save(dir / "rgb.nii", encode(n));
    (void)read_error(dir / "rgb.nii", "datatype rgb24");
    n.datatype = 999;
    save(dir / "bogus.nii", encode(n));
    (void)read_error(dir / "bogus.nii", "datatype 999 is not a NIfTI datatype code");
}

TEST(VolumeIoTest, BadGeometryIsRefusedNamingTheField) {
    const test::TempDir dir;
    const auto path = dir / "bad.nii";
    const auto base = [] {
        Nifti n;
        n.data = voxels(ramp());
        return n;
    };
    Nifti n = base();
    n.dim[2] = 0;
    save(path, encode(n));
    (void)read_error(path, "dim[2] is 0");
    n = base();
    n.dim[0] = 9;
    save(path, encode(n));
    (void)read_error(path, "dim[0] is 9");
    n = base();
    n.pixdim[3] = 0.0;
    save(path, encode(n));
    (void)read_error(path, "pixdim[3] (the voxel size along axis 3) is 0");
    n = base();
    n.pixdim[1] = -0.5;
    n.qform_code = 1;
    save(path, encode(n));
    (void)read_error(path, "pixdim[1] (the voxel size along axis 1) is -0.5");
    n = base();
    n.sform_code = 1;
    n.srow = {1, 0, 0, NAN, 0, 1, 0, 0, 0, 0, 1, 0};
    save(path, encode(n));
    (void)read_error(path, "the affine (from the sform) is not finite");
    n.srow = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0};
    save(path, encode(n));
    (void)read_error(path, "the affine (from the sform) is singular");
    // Found by fuzz_volume: an offset of 3e231 mm (3e30 here, as float32 holds it), where
    // neighbouring voxels coincide in double precision and every voxel face had zero area; and
    // voxels too small to have an area.
    n.srow = {0.5, 0, 0, -3.0e30, 0, 1, 0, 0, 0, 0, 2, 0};
    save(path, encode(n));
    (void)read_error(path, "mm from the origin");
    n.srow = {1e-9, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    save(path, encode(n));
    (void)read_error(path, "cald reads voxels between 1e-6 and 1e6 mm");
    // With an sform, a bad pixdim is only a note.
    n.srow = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    n.pixdim[2] = 0.0;
    save(path, encode(n));
    const LoadedLabelMap m = read_label_map(path);
    EXPECT_NE(m.info.notes.back().find("pixdim[2]"), std::string::npos);
    n = base();
    n.magic = std::string("ni1\0", 4);
    save(path, encode(n));
    (void)read_error(path, "separate .img file");
    n.magic = std::string(4, '\0');
    save(path, encode(n));
    (void)read_error(path, "ANALYZE 7.5");
}

TEST(VolumeIoTest, MutatedHeadersNeverCrash) {
    const test::TempDir dir;
    const auto path = dir / "mutant.nii";
    Nifti n;
    n.data = voxels(ramp());

    // Targeted: sizes that promise far more than the file holds, bogus offsets.
    Nifti huge = n;
    huge.dim = {3, 32767, 32767, 32767, 1, 1, 1, 1};
    save(path, encode(huge));
    (void)read_error(path, "(truncated)");
    huge.version = 2;
    huge.dim = {3, 1LL << 40, 1LL << 40, 1LL << 40, 1, 1, 1, 1};
    save(path, encode(huge));
    (void)read_error(path, "more voxels along one axis than cald holds");
    huge.dim = {3, 1LL << 30, 1LL << 30, 1LL << 30, 1, 1, 1, 1};
    save(path, encode(huge));
    (void)read_error(path, "multiply past 2^62 voxels");
    huge.dim = {3, 1 << 20, 1 << 20, 1 << 10, 1, 1, 1, 1};
    save(dir / "mutant.nii.gz", encode(huge));
    (void)read_error(dir / "mutant.nii.gz", "gzipped bytes can hold");
    Nifti offset = n;
    offset.vox_offset = 1e6;
    save(path, encode(offset));
    (void)read_error(path, "from byte 1000000, but the file has 412 bytes (truncated)");
    offset.vox_offset = NAN;
    save(path, encode(offset));
    (void)read_error(path, "vox_offset is nan");
    offset.vox_offset = -5;
    offset.version = 2;
    save(path, encode(offset));
    (void)read_error(path, "vox_offset is -5");

    // Random: one to four bytes of the header changed; each read succeeds or throws IoError.
    std::mt19937 random(2024);
    for (const int version : {1, 2}) {
        n.version = version;
        const std::string good = encode(n);
        const std::size_t header = version == 1 ? 352 : 544;
        int refused = 0;
        for (int trial = 0; trial < 400; ++trial) {
            std::string bytes = good;
            const int changes = 1 + static_cast<int>(random() % 4);
            for (int c = 0; c < changes; ++c) {
                bytes[random() % header] = static_cast<char>(random());
            }
            save(path, bytes);
            testing::internal::CaptureStderr();
            try {
                const LoadedLabelMap m = read_label_map(path);
                EXPECT_EQ(static_cast<std::int64_t>(m.map.labels.size()), m.map.grid.num_voxels());
            } catch (const IoError&) {
                ++refused;
            }
            EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
        }
        EXPECT_GT(refused, 0);
    }
}

TEST(VolumeIoTest, WriterRefusesBadMapsAndNames) {
    const test::TempDir dir;
    LabelMap map = test_map(false, false);
    EXPECT_THROW(write_label_map(dir / "x.vtk", map), IoError);
    LabelMap bad = map;
    bad.labels.pop_back();
    EXPECT_THROW(write_label_map(dir / "x.nii", bad), InvalidArgumentError);
    bad = map;
    bad.grid.size[1] = 0;
    EXPECT_THROW(write_label_map(dir / "x.nii", bad), InvalidArgumentError);
    bad = map;
    bad.grid.index_to_world(0, 3) = NAN;
    EXPECT_THROW(write_label_map(dir / "x.nii", bad), InvalidArgumentError);
    bad = map;
    bad.grid.index_to_world.col(2).setZero();
    EXPECT_THROW(write_label_map(dir / "x.nii", bad), InvalidArgumentError);
    VolumeWriteOptions options;
    options.xform_code = 0;
    EXPECT_THROW(write_label_map(dir / "x.nii", map, options), InvalidArgumentError);
    try {
        write_label_map(dir / "no" / "such" / "folder.nii.gz", map);
        ADD_FAILURE() << "wrote into a missing folder";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("folder.nii.gz"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "x.nii"));
}

// ---- libnifti2 and libniftiio in one process
// -----------------------------------------------------

// libgiftiio loads libniftiio, which exports nifti_image_read and the rest under the same names
// as libnifti2 with other structs (cmake/FindNIFTI2.cmake). In this binary, which reads GIfTI
// too, our calls must reach libnifti2: with the wrong library, NIfTI-2 files would fail and
// NIfTI-1 affines would be garbage.
TEST(NiftiSymbolsTest, Nifti2AndGiftiReadCorrectlyInOneProcess) {
    // With libnifti2 shared, what the global lookup finds first is what read_label_map and
    // write_label_map call: it must be libnifti2's copy, never libniftiio's. (With
    // CALD_NIFTI2_STATIC, libnifti2.so is not loaded and our calls were bound at link time to
    // the copies inside this executable; then only the reads below can tell.)
    if (void* nifti2 = dlopen("libnifti2.so.2", RTLD_NOW | RTLD_NOLOAD)) {
        for (const char* symbol :
             {"nifti_image_read", "nifti_image_load", "nifti_image_free", "nifti_make_new_nim",
              "nifti_convert_nim2n1hdr", "nifti_convert_nim2n2hdr", "nifti_dmat44_to_quatern",
              "nifti_quatern_to_dmat44", "swap_nifti_header", "nifti_set_debug_level",
              "nifti_datatype_to_string"}) {
            void* found = dlsym(RTLD_DEFAULT, symbol);
            Dl_info where{};
            const std::string library =
                found && dladdr(found, &where) && where.dli_fname ? where.dli_fname : "?";
            EXPECT_EQ(found, dlsym(nifti2, symbol)) << symbol << " resolves to " << library;
        }
        dlclose(nifti2);
    }

    const test::TempDir dir;
    const TriMesh sphere = icosphere(2);
    write_mesh(dir / "sphere.gii", sphere);
    const LoadedMesh before = read_mesh(dir / "sphere.gii");
    EXPECT_EQ(before.mesh.V, sphere.V);

    for (const int version : {1, 2}) {
        Nifti n;
        n.version = version;
        n.data = voxels(ramp());
        n.sform_code = 1;
        n.srow = {0.5, 0, 0, 1, 0, 1, 0, 2, 0, 0, 2.5, 3};
        save(dir / "v.nii.gz", encode(n));
        const LoadedLabelMap m = read_label_map(dir / "v.nii.gz");
        EXPECT_EQ(m.info.format, version == 1 ? "NIfTI-1" : "NIfTI-2");
        EXPECT_EQ(m.map.labels[59], 59);
        EXPECT_EQ(m.map.grid.to_world(Eigen::Vector3d(2, 3, 4)), Eigen::Vector3d(2, 5, 13));
    }
    write_label_map(dir / "w.nii", test_map(true, true));
    EXPECT_EQ(read_label_map(dir / "w.nii").map.labels, test_map(true, true).labels);

    // libgiftiio's one call into the NIfTI library (nifti_datatype_to_string) means the same in
    // libnifti2; its writer still names the datatype as GIfTI wants.
    EXPECT_NE(load(dir / "sphere.gii").find("NIFTI_TYPE_FLOAT64"), std::string::npos);
    const LoadedMesh after = read_mesh(dir / "sphere.gii");
    EXPECT_EQ(after.mesh.V, sphere.V);
    EXPECT_EQ(after.mesh.F, sphere.F);
    if (const auto data = test::shared_data()) {
        const auto real = *data / "formats" / "fsaverage5_sphere_left.gii.gz";
        if (std::filesystem::exists(real)) {
            EXPECT_EQ(read_mesh(real).mesh.num_vertices(), 10242);
        }
    }
}

// ---- real label maps
// -----------------------------------------------------------------------------

struct RealVolume {
    std::array<int, 3> size;
    std::array<double, 3> spacing;
    std::int64_t foreground;        // voxels with a label other than 0 (README)
    std::set<std::int32_t> labels;  // empty: only the count is checked
    std::size_t label_count;        // the README's "distinct labels" count 0 too; this does not
};

const std::map<std::string, RealVolume>& real_volumes() {
    static const std::map<std::string, RealVolume> v = {
        {"hippocampus_left_mask_cobralab_brain1_0.3mm.nii.gz",
         {{92, 115, 113}, {0.3, 0.3, 0.3}, 95926, {1}, 1}},
        {"hippocampus_right_mask_cobralab_brain1_0.3mm.nii.gz",
         {{95, 117, 117}, {0.3, 0.3, 0.3}, 95104, {1}, 1}},
        {"hippocampus_left_subfield_labels_cobralab_brain1.nii.gz",
         {{92, 115, 113}, {0.3, 0.3, 0.3}, 95926, {101, 102, 104, 105, 106}, 5}},
        {"amygdala_left_mask_cobralab_brain1_0.3mm.nii.gz",
         {{68, 48, 68}, {0.3, 0.3, 0.3}, 47922, {1}, 1}},
        {"striatum_left_mask_cobralab_brain1_0.3mm.nii.gz",
         {{114, 180, 128}, {0.3, 0.3, 0.3}, 336277, {1}, 1}},
        {"thalamus_left_mask_cobralab_brain1_0.3mm.nii.gz",
         {{79, 104, 90}, {0.3, 0.3, 0.3}, 210475, {1}, 1}},
        {"globus_pallidus_left_mask_cobralab_brain1_0.3mm.nii.gz",
         {{71, 91, 59}, {0.3, 0.3, 0.3}, 53900, {1}, 1}},
        {"liver_labels_cgal.nii.gz",
         {{438, 353, 165}, {0.617, 0.617, 1.33}, 3492286, {84, 85, 127, 255}, 4}},
        {"liver_label255_mask_cgal.nii.gz",
         {{338, 283, 118}, {0.617, 0.617, 1.33}, 3160496, {1}, 1}},
        {"D99_macaque_atlas_v2_right_labels.nii.gz",
         {{275, 347, 245}, {0.25, 0.25, 0.25}, 2183906, {}, 365}},
        {"colin27_histthal_labels_1mm.nii.gz", {{182, 218, 182}, {1.0, 1.0, 1.0}, 284652, {}, 120}},
    };
    return v;
}

TEST(VolumeIoRealFilesTest, EveryVolumeHasTheReadmeSizeSpacingAndCounts) {
    CALD_REQUIRE_SHARED_DATA();
    const auto files = test::shared_files("volumes");
    if (files.empty()) GTEST_SKIP() << "../shared/data/volumes absent";
    int read = 0;
    for (const auto& path : files) {
        const std::string name = path.filename().string();
        if (!name.ends_with(".nii") && !name.ends_with(".nii.gz")) continue;  // label tables
        SCOPED_TRACE(name);
        const auto expected = real_volumes().find(name);
        ASSERT_NE(expected, real_volumes().end()) << "new file in volumes/: add it to this test";
        const RealVolume& want = expected->second;
        const LoadedLabelMap m = read_label_map(path);
        ++read;
        EXPECT_EQ(m.map.grid.size, want.size);
        for (std::size_t d = 0; d < 3; ++d) {
            // The README rounds to 3 digits (0.617188 -> 0.617, 1.33333 -> 1.33).
            EXPECT_NEAR(m.info.spacing[d], want.spacing[d], 0.005 * want.spacing[d]);
        }
        EXPECT_EQ(m.info.format, "NIfTI-1");
        EXPECT_TRUE(m.info.gzipped);
        EXPECT_EQ(m.info.affine_source, "sform");
        const auto counts = label_counts(m.map);
        std::int64_t foreground = 0;
        std::set<std::int32_t> labels;
        for (const LabelCount& c : counts) {
            foreground += c.voxels;
            labels.insert(c.label);
        }
        EXPECT_EQ(foreground, want.foreground);
        EXPECT_EQ(labels.size(), want.label_count);
        if (!want.labels.empty()) {
            EXPECT_EQ(labels, want.labels);
        }
    }
    EXPECT_EQ(read, static_cast<int>(real_volumes().size()));
}

}  // namespace
}  // namespace cald
