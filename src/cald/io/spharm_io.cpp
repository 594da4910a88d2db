#include "cald/io/spharm_io.h"

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cald/core/errors.h"
#include "cald/io/files.h"
#include "cald/sh/basis.h"

namespace cald {
namespace {

using json = nlohmann::ordered_json;

constexpr const char* format_name = "cald-spharm";
constexpr int format_version = 1;

json matrix_rows(const Eigen::Matrix3d& m) {
    json rows = json::array();
    for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
    return rows;
}

json vector3(const Eigen::Vector3d& v) { return {v(0), v(1), v(2)}; }

json basis_description() {
    return {{"type", "real"},
            {"normalization", "orthonormal"},
            {"condon_shortley_phase", false},
            {"index", "l*l + l + m"},
            {"positive_m", "sqrt(2) Pbar_lm(cos theta) cos(m phi)"},
            {"negative_m", "sqrt(2) Pbar_l|m|(cos theta) sin(|m| phi)"},
            {"zero_m", "Pbar_l0(cos theta)"},
            {"theta", "colatitude from +z"},
            {"phi", "atan2(y, x)"}};
}

json to_json(const FoeNormalization& n) {
    json warnings = json::array();
    for (const std::string& w : n.warnings) warnings.push_back(w);
    return {{"method", "foe"},
            {"translation_applied", n.translation_applied},
            {"rotation_applied", n.rotation_applied},
            {"scale_mode", to_string(n.scale_mode)},
            {"translation", vector3(n.translation)},
            {"scale", n.scale},
            {"surface_area", n.surface_area},
            {"parameter_rotation", matrix_rows(n.parameter_rotation)},
            {"object_rotation", matrix_rows(n.object_rotation)},
            {"semi_axes", vector3(n.semi_axes)},
            {"sign_choice", n.sign_choice},
            {"third_moments", vector3(n.third_moments)},
            {"orientation_reversed", n.orientation_reversed},
            {"warnings", warnings}};
}

// Reading: every accessor names the file and the field, so a user can find the problem.
class Reader {
  public:
    explicit Reader(std::string where) : where_(std::move(where)) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw IoError("read_spharm: " + where_ + ": " + what);
    }
    const json& field(const json& object, const char* name, const std::string& path) const {
        if (!object.is_object()) fail(path + " is not a JSON object");
        const auto it = object.find(name);
        if (it == object.end()) fail("missing field \"" + path + name + "\"");
        return *it;
    }
    double number(const json& value, const std::string& path) const {
        if (!value.is_number()) fail("\"" + path + "\" is not a number");
        const double d = value.get<double>();
        if (!std::isfinite(d)) fail("\"" + path + "\" is not finite");
        return d;
    }
    long long integer(const json& value, const std::string& path) const {
        if (!value.is_number_integer()) fail("\"" + path + "\" is not an integer");
        return value.get<long long>();
    }
    bool boolean(const json& value, const std::string& path) const {
        if (!value.is_boolean()) fail("\"" + path + "\" is not true or false");
        return value.get<bool>();
    }
    std::string string(const json& value, const std::string& path) const {
        if (!value.is_string()) fail("\"" + path + "\" is not a string");
        return value.get<std::string>();
    }
    Eigen::Vector3d vector(const json& value, const std::string& path) const {
        if (!value.is_array() || value.size() != 3) fail("\"" + path + "\" is not 3 numbers");
        return {number(value[0], path + "[0]"), number(value[1], path + "[1]"),
                number(value[2], path + "[2]")};
    }
    Eigen::Matrix3d matrix(const json& value, const std::string& path) const {
        if (!value.is_array() || value.size() != 3) fail("\"" + path + "\" is not 3 rows");
        Eigen::Matrix3d m;
        for (int r = 0; r < 3; ++r) {
            m.row(r) =
                vector(value[static_cast<std::size_t>(r)], path + "[" + std::to_string(r) + "]")
                    .transpose();
        }
        return m;
    }

  private:
    std::string where_;
};

FoeNormalization read_normalization(const Reader& r, const json& j) {
    FoeNormalization n;
    const std::string p = "normalization.";
    n.translation_applied =
        r.boolean(r.field(j, "translation_applied", p), p + "translation_applied");
    n.rotation_applied = r.boolean(r.field(j, "rotation_applied", p), p + "rotation_applied");
    const std::string mode = r.string(r.field(j, "scale_mode", p), p + "scale_mode");
    if (mode == "surface_area") {
        n.scale_mode = ScaleNormalization::surface_area;
    } else if (mode == "none") {
        n.scale_mode = ScaleNormalization::none;
    } else {
        r.fail("\"normalization.scale_mode\" is \"" + mode + "\", not surface_area or none");
    }
    n.translation = r.vector(r.field(j, "translation", p), p + "translation");
    n.scale = r.number(r.field(j, "scale", p), p + "scale");
    n.surface_area = r.number(r.field(j, "surface_area", p), p + "surface_area");
    n.parameter_rotation = r.matrix(r.field(j, "parameter_rotation", p), p + "parameter_rotation");
    n.object_rotation = r.matrix(r.field(j, "object_rotation", p), p + "object_rotation");
    n.semi_axes = r.vector(r.field(j, "semi_axes", p), p + "semi_axes");
    n.sign_choice = static_cast<int>(r.integer(r.field(j, "sign_choice", p), p + "sign_choice"));
    n.third_moments = r.vector(r.field(j, "third_moments", p), p + "third_moments");
    n.orientation_reversed =
        r.boolean(r.field(j, "orientation_reversed", p), p + "orientation_reversed");
    // What composition and application of the record rely on: a positive scale and rotations.
    if (!(n.scale > 0.0)) r.fail("\"normalization.scale\" must be positive");
    for (const auto& [m, name] : {std::pair{&n.parameter_rotation, "parameter_rotation"},
                                  std::pair{&n.object_rotation, "object_rotation"}}) {
        const double deviation =
            (m->transpose() * *m - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
        if (deviation > 1e-6 || m->determinant() < 0.0) {
            r.fail(std::string("\"normalization.") + name + "\" is not a rotation");
        }
    }
    if (n.sign_choice < 0 || n.sign_choice > 3) {
        r.fail("\"normalization.sign_choice\" must be 0, 1, 2 or 3");
    }
    const json& warnings = r.field(j, "warnings", p);
    if (!warnings.is_array()) r.fail("\"normalization.warnings\" is not an array");
    for (std::size_t i = 0; i < warnings.size(); ++i) {
        n.warnings.push_back(r.string(warnings[i], p + "warnings[" + std::to_string(i) + "]"));
    }
    return n;
}

}  // namespace

std::string spharm_to_json(const SpharmDocument& document) {
    const SpharmModel& model = document.model;
    validate_model(model, "spharm_to_json");
    if (model.normalization) {
        const FoeNormalization& n = *model.normalization;
        if (!n.translation.allFinite() || !std::isfinite(n.scale) ||
            !std::isfinite(n.surface_area) || !n.parameter_rotation.allFinite() ||
            !n.object_rotation.allFinite() || !n.semi_axes.allFinite() ||
            !n.third_moments.allFinite()) {
            // JSON has no infinities: the file would not read back.
            throw InvalidArgumentError("spharm_to_json: the normalisation record is not finite");
        }
    }
    const SpharmProvenance& s = document.provenance;
    json j;
    j["format"] = format_name;
    j["version"] = format_version;
    j["basis"] = basis_description();
    j["degree"] = model.degree;
    json rows = json::array();
    for (Eigen::Index k = 0; k < model.coefficients.rows(); ++k) {
        rows.push_back(
            {model.coefficients(k, 0), model.coefficients(k, 1), model.coefficients(k, 2)});
    }
    j["coefficients"] = std::move(rows);
    j["normalization"] = model.normalization ? to_json(*model.normalization) : json(nullptr);
    j["source"] = {
        {"mesh", s.mesh}, {"sphere", s.sphere}, {"vertices", s.vertices}, {"faces", s.faces}};
    json errors = json::array();
    for (const DegreeError& e : s.errors) {
        errors.push_back({{"degree", e.degree},
                          {"mean", e.mean},
                          {"rms", e.rms},
                          {"max", e.max},
                          {"max_vertex", e.max_vertex}});
    }
    j["fit"] = {{"area_weighted", s.area_weighted}, {"condition", s.condition}, {"errors", errors}};
    if (s.map_report_json.empty()) {
        j["map"] = nullptr;
    } else {
        json map = json::parse(s.map_report_json, nullptr, false);
        if (map.is_discarded() || !map.is_object()) {
            throw InvalidArgumentError("spharm_to_json: the map report is not a JSON object");
        }
        j["map"] = std::move(map);
    }
    // Paths that are not valid UTF-8 are written with replacement characters, not refused.
    return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

SpharmDocument spharm_from_json(std::string_view text, const std::string& where) {
    const Reader r(where);
    json j;
    try {
        j = json::parse(text);
    } catch (const json::parse_error& e) {
        r.fail(std::string("not valid JSON at byte ") + std::to_string(e.byte) +
               "; a coefficient file is one JSON object");
    } catch (const json::exception& e) {
        // A number too large for a double (found by fuzzing), or another limit of the parser.
        r.fail(std::string("not readable JSON: ") + e.what());
    }
    if (!j.is_object()) r.fail("not a JSON object");
    const std::string format = r.string(r.field(j, "format", ""), "format");
    if (format != format_name) {
        r.fail("\"format\" is \"" + format + "\", not \"" + format_name + "\"");
    }
    const long long version = r.integer(r.field(j, "version", ""), "version");
    if (version != format_version) {
        r.fail("format version " + std::to_string(version) + " is not supported (this cald reads " +
               std::to_string(format_version) + "); use a newer cald");
    }
    SpharmDocument doc;
    const long long degree = r.integer(r.field(j, "degree", ""), "degree");
    if (degree < 0 || degree > 200) {
        r.fail("\"degree\" is " + std::to_string(degree) + ", outside [0, 200]");
    }
    doc.model.degree = static_cast<int>(degree);
    const json& rows = r.field(j, "coefficients", "");
    const auto expected = static_cast<std::size_t>(sh_count(doc.model.degree));
    if (!rows.is_array() || rows.size() != expected) {
        r.fail("degree " + std::to_string(degree) + " needs " + std::to_string(expected) +
               " coefficient rows, found " +
               (rows.is_array() ? std::to_string(rows.size()) : std::string("no array")));
    }
    doc.model.coefficients.resize(static_cast<Eigen::Index>(expected), 3);
    for (std::size_t k = 0; k < expected; ++k) {
        doc.model.coefficients.row(static_cast<Eigen::Index>(k)) =
            r.vector(rows[k], "coefficients[" + std::to_string(k) + "]").transpose();
    }
    const json& normalization = r.field(j, "normalization", "");
    if (!normalization.is_null()) doc.model.normalization = read_normalization(r, normalization);

    if (const auto it = j.find("source"); it != j.end() && it->is_object()) {
        SpharmProvenance& s = doc.provenance;
        if (it->contains("mesh")) s.mesh = r.string((*it)["mesh"], "source.mesh");
        if (it->contains("sphere")) s.sphere = r.string((*it)["sphere"], "source.sphere");
        if (it->contains("vertices")) s.vertices = r.integer((*it)["vertices"], "source.vertices");
        if (it->contains("faces")) s.faces = r.integer((*it)["faces"], "source.faces");
    }
    if (const auto it = j.find("fit"); it != j.end() && it->is_object()) {
        SpharmProvenance& s = doc.provenance;
        if (it->contains("area_weighted")) {
            s.area_weighted = r.boolean((*it)["area_weighted"], "fit.area_weighted");
        }
        if (it->contains("condition")) s.condition = r.number((*it)["condition"], "fit.condition");
        if (const auto e = it->find("errors"); e != it->end() && e->is_array()) {
            for (std::size_t i = 0; i < e->size(); ++i) {
                const std::string p = "fit.errors[" + std::to_string(i) + "].";
                const json& x = (*e)[i];
                DegreeError d;
                d.degree = static_cast<int>(r.integer(r.field(x, "degree", p), p + "degree"));
                d.mean = r.number(r.field(x, "mean", p), p + "mean");
                d.rms = r.number(r.field(x, "rms", p), p + "rms");
                d.max = r.number(r.field(x, "max", p), p + "max");
                d.max_vertex = r.integer(r.field(x, "max_vertex", p), p + "max_vertex");
                s.errors.push_back(d);
            }
        }
    }
    if (const auto it = j.find("map"); it != j.end() && it->is_object()) {
        doc.provenance.map_report_json = it->dump();
    }
    return doc;
}

std::string spharm_to_csv(const SpharmModel& model) {
    validate_model(model, "spharm_to_csv");
    std::string out = "l,m,x,y,z\n";
    char buffer[160];
    for (int l = 0; l <= model.degree; ++l) {
        for (int m = -l; m <= l; ++m) {
            const Eigen::Index k = sh_index(l, m);
            std::snprintf(buffer, sizeof buffer, "%d,%d,%.17g,%.17g,%.17g\n", l, m,
                          model.coefficients(k, 0), model.coefficients(k, 1),
                          model.coefficients(k, 2));
            out += buffer;
        }
    }
    return out;
}

void write_spharm(const std::filesystem::path& path, const SpharmDocument& document) {
    const bool csv = path.extension() == ".csv";
    write_file_atomically(path, csv ? spharm_to_csv(document.model) : spharm_to_json(document));
}

SpharmDocument read_spharm(const std::filesystem::path& path) {
    return spharm_from_json(read_file_bytes(path), path.string());
}

}  // namespace cald
