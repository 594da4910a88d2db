// SPHARM models of the real anatomical meshes of ../shared/data (skipped without it).

#include <gtest/gtest.h>

#include <cstdio>

#include "cald/core/genus_zero_mesh.h"
#include "cald/core/geometry.h"
#include "cald/io/mesh_io.h"
#include "cald/param/cald.h"
#include "cald/sh/normalize.h"
#include "cald/sh/spharm.h"
#include "support/test_data.h"

namespace cald {
namespace {

bool smooth_anatomical(const std::string& name) {
    if (!name.starts_with("med_")) return false;
    for (const char* organ : {"hippocampus", "caudate", "thalamus", "globus_pallidus"}) {
        if (name.find(organ) != std::string::npos) return true;
    }
    return false;
}

// Shen & Makedon 2006, Section 3.1: degree 15 describes these shapes closely. The bar is a mean
// error below 2% of the bounding-box diagonal at the mapped vertices.
TEST(SpharmRealDataTest, Degree15DescribesTheSmoothAnatomicalShapes) {
    CALD_REQUIRE_SHARED_DATA();
    int tested = 0;
    for (const auto& path : test::shared_files("meshes")) {
        const std::string name = path.filename().string();
        if (!smooth_anatomical(name)) continue;
        const GenusZeroMesh mesh(read_mesh(path).mesh);
        const CaldResult map = cald_map(mesh);
        const SpharmFit fit = spharm_fit(mesh.mesh(), map.points, {.degree = 15});
        const double diagonal = bounding_box_diagonal(mesh.mesh());
        std::string line = name + ": mean error % of diagonal by degree:";
        for (const DegreeError& e : fit.errors) {
            char buffer[32];
            std::snprintf(buffer, sizeof buffer, " %d:%.2f", e.degree, 100.0 * e.mean / diagonal);
            line += buffer;
        }
        std::printf("%s\n", line.c_str());
        EXPECT_LT(fit.errors.back().mean, 0.02 * diagonal) << line;
        // The normalised model describes the same surface: its error, in normalised units, is
        // the same relative to the normalised size.
        const SpharmModel normalised = foe_normalize(fit.model);
        Vertices object = mesh.mesh().V, sphere = map.points;
        apply_normalization(*normalised.normalization, object, sphere);
        const double scaled = spharm_errors(normalised, object, sphere).back().mean;
        EXPECT_NEAR(scaled, fit.errors.back().mean * normalised.normalization->scale,
                    1e-6 * diagonal * normalised.normalization->scale)
            << name;
        ++tested;
    }
    EXPECT_GE(tested, 8);
}

}  // namespace
}  // namespace cald
