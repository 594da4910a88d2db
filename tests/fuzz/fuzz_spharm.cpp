// libFuzzer target for the SPHARM coefficient file reader: any bytes either parse into a valid
// model, which then writes back to the same model and survives evaluation and normalisation,
// or are refused with IoError. Nothing else may escape, and nothing may crash.

#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "cald/core/errors.h"
#include "cald/io/spharm_io.h"
#include "cald/sh/distance.h"
#include "cald/sh/normalize.h"
#include "cald/sh/spharm.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    cald::SpharmDocument doc;
    try {
        doc = cald::spharm_from_json(text, "fuzz.json");
    } catch (const cald::IoError&) {
        return 0;
    }
    const cald::SpharmDocument back =
        cald::spharm_from_json(cald::spharm_to_json(doc), "roundtrip.json");
    if (back.model.coefficients != doc.model.coefficients) std::abort();
    if (cald::spharm_distance(doc.model, back.model).msd != 0.0) std::abort();
    if (doc.model.degree <= 12) {
        (void)cald::spharm_reconstruct(doc.model, 1);
        try {
            (void)cald::foe_normalize(doc.model);
        } catch (const cald::InvalidArgumentError&) {
            // a degree-0 model or a flat or infinite ellipsoid: refused, not crashed
        }
    }
    return 0;
}
