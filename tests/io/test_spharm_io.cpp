#include <gtest/gtest.h>

#include <random>

#include "cald/core/errors.h"
#include "cald/io/spharm_io.h"
#include "cald/sh/basis.h"
#include "support/test_data.h"

namespace cald {
namespace {

SpharmDocument sample_document(bool normalized) {
    SpharmDocument d;
    d.model.degree = 4;
    d.model.coefficients.resize(sh_count(4), 3);
    std::mt19937 rng(3);
    std::normal_distribution<double> normal;
    for (Eigen::Index i = 0; i < d.model.coefficients.size(); ++i) {
        d.model.coefficients.data()[i] = normal(rng) * 1e-3 + static_cast<double>(i % 7) / 3.0;
    }
    if (normalized) {
        FoeNormalization n;
        n.translation_applied = n.rotation_applied = true;
        n.scale_mode = ScaleNormalization::surface_area;
        n.translation = {1.0 / 3.0, -2.0, 1e-17};
        n.scale = 0.125;
        n.surface_area = 64.0;
        n.parameter_rotation << 0, 1, 0, -1, 0, 0, 0, 0, 1;
        n.semi_axes = {3, 2, 1};
        n.sign_choice = 2;
        n.third_moments = {0.1, 0.2, 0.3};
        n.warnings = {"a \"quoted\" warning"};
        d.model.normalization = n;
    }
    d.provenance.mesh = "subject 01/hippocampus.off";
    d.provenance.vertices = 1002;
    d.provenance.errors = {{0, 1.5, 2.0, 3.0, 17}, {1, 0.5, 0.6, 0.9, 3}};
    d.provenance.map_report_json = R"({"method":"cald","final":{"area_distortion":1.03}})";
    return d;
}

TEST(SpharmIoTest, JsonRoundTripsEveryDoubleExactly) {
    for (bool normalized : {false, true}) {
        const SpharmDocument d = sample_document(normalized);
        const std::string text = spharm_to_json(d);
        const SpharmDocument back = spharm_from_json(text, "test");
        EXPECT_EQ(back.model.degree, 4);
        EXPECT_EQ(back.model.coefficients, d.model.coefficients);
        ASSERT_EQ(back.model.normalization.has_value(), normalized);
        if (normalized) {
            const FoeNormalization &a = *d.model.normalization, &b = *back.model.normalization;
            EXPECT_EQ(a.translation, b.translation);
            EXPECT_EQ(a.parameter_rotation, b.parameter_rotation);
            EXPECT_EQ(a.sign_choice, b.sign_choice);
            EXPECT_EQ(a.warnings, b.warnings);
            EXPECT_EQ(a.scale_mode, b.scale_mode);
        }
        EXPECT_EQ(back.provenance.mesh, d.provenance.mesh);
        ASSERT_EQ(back.provenance.errors.size(), 2u);
        EXPECT_EQ(back.provenance.errors[0].max_vertex, 17);
        EXPECT_NE(back.provenance.map_report_json.find("\"method\":\"cald\""), std::string::npos);
        // Writing what was read gives the same bytes.
        EXPECT_EQ(spharm_to_json(back), text);
    }
}

TEST(SpharmIoTest, FileRoundTripAndCsvExport) {
    const test::TempDir dir;
    const SpharmDocument d = sample_document(true);
    write_spharm(dir / "m.json", d);
    EXPECT_EQ(read_spharm(dir / "m.json").model.coefficients, d.model.coefficients);
    write_spharm(dir / "m.csv", d);
    const std::string csv = spharm_to_csv(d.model);
    EXPECT_EQ(csv.substr(0, 10), "l,m,x,y,z\n");
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + sh_count(4));
    EXPECT_NE(csv.find("\n1,-1,"), std::string::npos);
    EXPECT_NE(csv.find("\n4,4,"), std::string::npos);
}

void expect_refused(const std::string& text, const std::string& needle) {
    try {
        (void)spharm_from_json(text, "bad.json");
        FAIL() << "accepted: " << text;
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
}

TEST(SpharmIoTest, RefusesBadFilesAndSaysWhy) {
    expect_refused("", "not valid JSON at byte");
    expect_refused("[1, 2]", "not a JSON object");
    expect_refused(R"({"format": "cald-spharm", "version": 1, "degree": 0.0319E0420226})",
                   "not readable JSON");  // overflows a double: found by fuzz_spharm
    expect_refused(R"({"format": "other", "version": 1})", "not \"cald-spharm\"");
    expect_refused(R"({"format": "cald-spharm", "version": 2})", "version 2 is not supported");
    expect_refused(R"({"format": "cald-spharm", "version": 1})", "missing field \"degree\"");
    expect_refused(R"({"format": "cald-spharm", "version": 1, "degree": -1})", "outside [0, 200]");
    expect_refused(R"({"format": "cald-spharm", "version": 1, "degree": 1.5})",
                   "\"degree\" is not an integer");
    expect_refused(
        R"({"format": "cald-spharm", "version": 1, "degree": 1, "coefficients": [[0,0,0]]})",
        "needs 4 coefficient rows, found 1");
    expect_refused(R"({"format": "cald-spharm", "version": 1, "degree": 1,
        "coefficients": [[0,0,0],[0,0,0],[0,"x",0],[0,0,0]]})",
                   "coefficients[2][1]");
    expect_refused(R"({"format": "cald-spharm", "version": 1, "degree": 1,
        "coefficients": [[0,0,0],[0,0,0],[0,0],[0,0,0]]})",
                   "\"coefficients[2]\" is not 3 numbers");
    expect_refused(R"({"format": "cald-spharm", "version": 1, "degree": 0,
        "coefficients": [[0,0,0]], "normalization": {"translation_applied": true}})",
                   "normalization.rotation_applied");
}

TEST(SpharmIoTest, EveryTruncationIsRefusedCleanly) {
    const std::string text = spharm_to_json(sample_document(true));
    for (std::size_t n = 0; n + 1 < text.size(); n += 7) {
        EXPECT_THROW((void)spharm_from_json(text.substr(0, n), "cut.json"), IoError) << n;
    }
}

}  // namespace
}  // namespace cald
