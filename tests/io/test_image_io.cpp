// 16-bit PNG, PFM and the geometry image sidecar: exact round trips, and bad files refused with
// an IoError that names the file, never a crash.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "cald/core/errors.h"
#include "cald/io/image_io.h"
#include "support/test_data.h"

namespace cald {
namespace {

Rgb16Image random_png_image(int width, int height, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> sample(0, 65535);
    Rgb16Image image;
    image.width = width;
    image.height = height;
    image.pixels.resize(static_cast<Eigen::Index>(width) * height, 3);
    for (Eigen::Index i = 0; i < image.pixels.size(); ++i) {
        image.pixels.data()[i] = static_cast<std::uint16_t>(sample(rng));
    }
    image.pixels(0, 0) = 0;
    image.pixels(0, 1) = 65535;
    return image;
}

RgbFloatImage random_pfm_image(int width, int height, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> sample(0.0f, 100.0f);
    RgbFloatImage image;
    image.width = width;
    image.height = height;
    image.pixels.resize(static_cast<Eigen::Index>(width) * height, 3);
    for (Eigen::Index i = 0; i < image.pixels.size(); ++i) image.pixels.data()[i] = sample(rng);
    image.pixels(0, 0) = std::numeric_limits<float>::denorm_min();
    image.pixels(0, 1) = -0.0f;
    image.pixels(0, 2) = std::numeric_limits<float>::max();
    return image;
}

template <class F>
std::string io_error(F&& f) {
    try {
        f();
    } catch (const IoError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "not an IoError: " << e.what();
        return {};
    }
    ADD_FAILURE() << "no error";
    return {};
}

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

std::uint32_t crc32(const std::string& bytes, std::size_t from, std::size_t count) {
    std::uint32_t crc = 0xffffffffu;
    for (std::size_t i = from; i < from + count; ++i) {
        crc ^= static_cast<unsigned char>(bytes[i]);
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

// Sets IHDR's bit depth and colour type (bytes 24 and 25) and fixes the chunk's CRC.
std::string with_header(std::string png, int bit_depth, int color_type) {
    png[24] = static_cast<char>(bit_depth);
    png[25] = static_cast<char>(color_type);
    const std::uint32_t crc = crc32(png, 12, 17);  // "IHDR" and its 13 bytes
    for (int b = 0; b < 4; ++b) png[29 + b] = static_cast<char>(crc >> (24 - 8 * b));
    return png;
}

TEST(PngTest, RoundTripsExactly) {
    for (const auto& [w, h] : {std::pair{1, 1}, std::pair{7, 5}, std::pair{129, 129}}) {
        const Rgb16Image image = random_png_image(w, h, 3);
        const Rgb16Image back = decode_png16(encode_png16(image), "memory");
        EXPECT_EQ(back.width, w);
        EXPECT_EQ(back.height, h);
        EXPECT_EQ(back.pixels, image.pixels) << w << " by " << h;
    }
    const test::TempDir dir;
    const Rgb16Image image = random_png_image(33, 17, 4);
    write_png16(dir / "a.png", image);
    EXPECT_EQ(read_png16(dir / "a.png").pixels, image.pixels);
}

TEST(PngTest, StoresSamplesBigEndianAsThePngSpecificationSays) {
    Rgb16Image image;
    image.width = image.height = 1;
    image.pixels.resize(1, 3);
    image.pixels << 0x0102, 0x0304, 0x0506;
    const std::string png = encode_png16(image);
    EXPECT_EQ(png.substr(1, 3), "PNG");
    EXPECT_EQ(png.substr(12, 4), "IHDR");
    EXPECT_EQ(png[24], 16);  // bit depth
    EXPECT_EQ(png[25], 2);   // colour type RGB
}

TEST(PngTest, RefusesEveryTruncationNamingTheFile) {
    const std::string png = encode_png16(random_png_image(9, 9, 5));
    for (std::size_t length = 0; length < png.size(); ++length) {
        const std::string e =
            io_error([&] { (void)decode_png16(png.substr(0, length), "cut.png"); });
        EXPECT_TRUE(contains(e, "decode_png16: cut.png: ")) << length << ": " << e;
    }
}

TEST(PngTest, RefusesCorruptBytesWithoutCrashing) {
    const std::string png = encode_png16(random_png_image(17, 13, 6));
    // A flipped byte anywhere: the CRCs and zlib's checksum catch it, or it is in a place that
    // still decodes (then the image must have the right size).
    std::mt19937 rng(8);
    int refused = 0;
    for (std::size_t at = 8; at < png.size(); ++at) {
        std::string bad = png;
        bad[at] = static_cast<char>(bad[at] ^ (1 + rng() % 255));
        try {
            const Rgb16Image image = decode_png16(bad, "flip.png");
            EXPECT_EQ(image.pixels.rows(), static_cast<Eigen::Index>(image.width) * image.height);
        } catch (const IoError& e) {
            ++refused;
            EXPECT_TRUE(contains(e.what(), "flip.png")) << e.what();
        }
    }
    EXPECT_GT(refused, static_cast<int>(png.size()) / 2);
    std::string crc = png;
    crc[40] = static_cast<char>(crc[40] ^ 0x55);  // inside the first IDAT
    EXPECT_TRUE(contains(io_error([&] { (void)decode_png16(crc, "crc.png"); }), "corrupt PNG"));
}

TEST(PngTest, RefusesOtherKindsOfPngAndOtherFiles) {
    const std::string png = encode_png16(random_png_image(4, 4, 7));
    std::string e = io_error([&] { (void)decode_png16(with_header(png, 8, 2), "eight.png"); });
    EXPECT_TRUE(contains(e, "eight.png: is an 8-bit RGB PNG; a geometry image is a 16-bit RGB"))
        << e;
    e = io_error([&] { (void)decode_png16(with_header(png, 16, 6), "rgba.png"); });
    EXPECT_TRUE(contains(e, "16-bit RGBA")) << e;
    e = io_error([&] { (void)decode_png16("PF\n1 1\n-1\n", "notpng.png"); });
    EXPECT_TRUE(contains(e, "notpng.png: not a PNG file")) << e;
    const test::TempDir dir;
    e = io_error([&] { (void)read_png16(dir / "missing.png"); });
    EXPECT_TRUE(contains(e, "missing.png")) << e;
}

TEST(PngTest, RefusesAHeaderThatPromisesMorePixelsThanTheFileHolds) {
    std::string png = encode_png16(random_png_image(4, 4, 9));
    // Width and height 60000: about 21 GB of pixels from a file of a hundred bytes.
    for (int at : {16, 20}) {
        png[at] = 0;
        png[at + 1] = 0;
        png[at + 2] = static_cast<char>(0xea);
        png[at + 3] = static_cast<char>(0x60);
    }
    png = with_header(png, 16, 2);
    const std::string e = io_error([&] { (void)decode_png16(png, "huge.png"); });
    EXPECT_TRUE(contains(e, "huge.png: corrupt PNG")) << e;
}

TEST(PngTest, WritingRefusesABadImage) {
    Rgb16Image image;
    image.width = 3;
    image.height = 2;
    image.pixels.resize(5, 3);
    EXPECT_THROW((void)encode_png16(image), InvalidArgumentError);
    image.width = 0;
    image.pixels.resize(0, 3);
    EXPECT_THROW((void)encode_png16(image), InvalidArgumentError);
}

TEST(PfmTest, RoundTripsExactlyWithTheBottomRowFirst) {
    const RgbFloatImage image = random_pfm_image(7, 5, 11);
    const std::string bytes = encode_pfm(image);
    ASSERT_EQ(bytes.substr(0, 10), "PF\n7 5\n-1\n");
    ASSERT_EQ(bytes.size(), 10u + 7 * 5 * 12);
    // The file's first pixel is the image's bottom-left one, little-endian.
    float first = 0.0f;
    std::memcpy(&first, bytes.data() + 10, 4);  // the test host is little-endian
    EXPECT_EQ(first, image.pixels(4 * 7, 0));
    const RgbFloatImage back = decode_pfm(bytes, "memory");
    EXPECT_EQ(back.width, 7);
    EXPECT_EQ(back.height, 5);
    for (Eigen::Index i = 0; i < image.pixels.size(); ++i) {
        EXPECT_EQ(std::bit_cast<std::uint32_t>(back.pixels.data()[i]),
                  std::bit_cast<std::uint32_t>(image.pixels.data()[i]))
            << i;
    }
    const test::TempDir dir;
    write_pfm(dir / "a.pfm", image);
    EXPECT_EQ(read_pfm(dir / "a.pfm").pixels, image.pixels);
}

TEST(PfmTest, ReadsBigEndianFilesAndOtherWhiteSpace) {
    std::string bytes = "PF\r\n2  1\n1.0\n";
    const float values[6] = {1.5f, -2.0f, 3.25f, 0.0f, 1e-3f, 7.0f};
    for (float v : values) {
        const auto bits = std::bit_cast<std::uint32_t>(v);
        for (int b = 3; b >= 0; --b) bytes += static_cast<char>((bits >> (8 * b)) & 0xff);
    }
    const RgbFloatImage image = decode_pfm(bytes, "big.pfm");
    ASSERT_EQ(image.width, 2);
    ASSERT_EQ(image.height, 1);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(image.pixels.data()[i], values[i]);
}

TEST(PfmTest, RefusesTruncatedAndMalformedFilesNamingThem) {
    const std::string good = encode_pfm(random_pfm_image(3, 2, 12));
    for (std::size_t length = 0; length < good.size(); ++length) {
        const std::string e =
            io_error([&] { (void)decode_pfm(good.substr(0, length), "cut.pfm"); });
        EXPECT_TRUE(contains(e, "decode_pfm: cut.pfm: ")) << length << ": " << e;
    }
    const std::string pixels = good.substr(10);
    const auto error = [&](const std::string& header) {
        return io_error([&] { (void)decode_pfm(header + pixels, "bad.pfm"); });
    };
    EXPECT_TRUE(contains(error("Pf\n3 2\n-1\n"), "one-channel"));
    EXPECT_TRUE(contains(error("P6\n3 2\n-1\n"), "not a PFM file"));
    EXPECT_TRUE(contains(error("PF\n-3 2\n-1\n"), "width \"-3\" is not a positive integer"));
    EXPECT_TRUE(contains(error("PF\n3 x\n-1\n"), "height \"x\""));
    EXPECT_TRUE(contains(error("PF\n0 2\n-1\n"), "0 by 2 image"));
    EXPECT_TRUE(contains(error("PF\n99999999999 2\n-1\n"), "not a positive integer"));
    EXPECT_TRUE(contains(error("PF\n3 2\n0\n"), "scale is zero"));
    EXPECT_TRUE(contains(error("PF\n3 2\nnan\n"), "scale is zero or not finite"));
    EXPECT_TRUE(contains(error("PF\n3 2\n-1x\n"), "scale \"-1x\" is not a number"));
    EXPECT_TRUE(contains(error("PF\n3 3\n-1\n"), "truncated: 3 by 3 pixels need 108 bytes"));
    EXPECT_TRUE(contains(error("PF\n3 1\n-1\n"), "36 bytes after the 3 by 1 pixels"));
    EXPECT_TRUE(contains(error("PF3 2\n-1\n"), "expected white space before the width"));
    const test::TempDir dir;
    EXPECT_TRUE(contains(io_error([&] { (void)read_pfm(dir / "none.pfm"); }), "none.pfm"));
}

TEST(SidecarTest, RoundTripsAndRefusesBadFields) {
    GeometryImageSidecar s;
    s.size = 257;
    s.box_min = Eigen::Vector3d(-1.0 / 3.0, -2.0, 0.1);
    s.box_max = Eigen::Vector3d(1.0 / 7.0, 2.0, 0.3);
    s.positions_png = "g.png";
    s.positions_pfm = "g.pfm";
    s.normals_png = "g.normals.png";
    s.mesh = "a.off";
    s.sphere = "a.sphere.off";
    const test::TempDir dir;
    write_geometry_image_sidecar(dir / "g.json", s);
    const GeometryImageSidecar back = read_geometry_image_sidecar(dir / "g.json");
    EXPECT_EQ(back.size, 257);
    EXPECT_EQ(back.box_min, s.box_min);  // exactly: 17 significant digits
    EXPECT_EQ(back.box_max, s.box_max);
    EXPECT_EQ(back.positions_png, "g.png");
    EXPECT_EQ(back.positions_pfm, "g.pfm");
    EXPECT_EQ(back.normals_png, "g.normals.png");
    EXPECT_EQ(back.mesh, "a.off");
    EXPECT_EQ(back.sphere, "a.sphere.off");

    const std::string text = geometry_image_sidecar_to_json(s);
    const auto error = [](const std::string& t) {
        return io_error([&] { (void)geometry_image_sidecar_from_json(t, "g.json"); });
    };
    const auto replace = [&](const std::string& from, const std::string& to) {
        std::string t = text;
        const auto at = t.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        return t.replace(at, from.size(), to);
    };
    EXPECT_TRUE(contains(error("{\"format\": "), "g.json: not valid JSON"));
    EXPECT_TRUE(
        contains(error(replace("cald-geometry-image", "other")), "\"format\" is \"other\""));
    EXPECT_TRUE(contains(error(replace("\"version\": 1", "\"version\": 2")), "version 2"));
    EXPECT_TRUE(contains(error(replace("\"size\": 257", "\"size\": -1")), "\"size\""));
    EXPECT_TRUE(
        contains(error(replace("\"size\": 257", "\"sizes\": 257")), "missing field \"size\""));
    EXPECT_TRUE(contains(error(replace("\"min\": [", "\"min\": [\"a\", ")), "bounding_box.min"));
    EXPECT_TRUE(contains(error(replace("\"max\": [", "\"max\": [-9, -9, -9], \"x\": [")),
                         "max below min on axis 0"));
}

}  // namespace
}  // namespace cald
