// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: scenes as JSON files (nlohmann-json), for users' own rooms.
///
///     {
///       "name": "my office",
///       "area": {"min": [0.1, 0.1], "max": [9.9, 6.9]},     where flights may start
///       "flight_height_m": 0.7,
///       "floor": "carpet",                                    a material name
///       "air": {"temperature_c": 22, "relative_humidity": 0.45, "pressure_kpa": 101.325},
///       "materials": [                                        optional: new or overridden
///         {"name": "cork", "acoustic_reflection": 0.5, "optical_reflectance": 0.3,
///          "optical_transmission": 0, "soft": false}
///       ],
///       "obstacles": [
///         {"name": "wall", "shape": "box", "material": "concrete",
///          "center": [5, -0.075], "size": [10, 0.15], "z": [0, 2.8],
///          "yaw_deg": 0, "curvature_m": 0, "edge_radius_m": 0},
///         {"name": "desk leg", "shape": "cylinder", "material": "metal",
///          "center": [2.5, 2.8], "radius": 0.03, "z": [0, 0.715]},
///         {"name": "bicycle", "shape": "tube", "material": "metal",
///          "from": [1.0, 6.4, 0.28], "to": [1.5, 6.4, 0.66], "radius": 0.017}
///       ]
///     }
///
/// Built-in materials: concrete, glass, soft fabric, dark fabric, metal, wood, white laminate,
/// plastic, rubber, spokes, carpet, tiles. Every error names the file and the field, e.g.
/// `room.json: obstacles[3].material: unknown material "concreet" (known: ...)`; a syntax error
/// names the line and column. Unknown fields are errors too (a typo must not pass silently).

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "batdeck/sim/scene.hpp"

namespace batdeck::sim {

/// A scene file that cannot be used; what() is "FILE: FIELD: reason".
class SceneError : public std::runtime_error {
public:
    /// The error of `file` at `field` (a JSON path such as "obstacles[3].material"; empty for the
    /// whole file).
    SceneError(std::string file, std::string field, const std::string& reason)
        : std::runtime_error(file + ": " + (field.empty() ? "" : field + ": ") + reason),
          file_(std::move(file)), field_(std::move(field)) {}
    /// The scene file.
    [[nodiscard]] const std::string& file() const noexcept { return file_; }
    /// The JSON path of the field that is wrong (empty: the file as a whole).
    [[nodiscard]] const std::string& field() const noexcept { return field_; }

private:
    std::string file_;
    std::string field_;
};

namespace detail {

class SceneReader {
public:
    explicit SceneReader(std::string file) : file_(std::move(file)) {}

    [[noreturn]] void fail(const std::string& field, const std::string& reason) const {
        throw SceneError(file_, field, reason);
    }

    void only(const nlohmann::json& obj, const std::string& path,
              std::initializer_list<std::string_view> keys) const {
        for (const auto& [k, v] : obj.items()) {
            (void)v;
            bool ok = false;
            for (const std::string_view key : keys) { ok = ok || key == k; }
            if (!ok) {
                std::string known;
                for (const std::string_view key : keys) {
                    known += (known.empty() ? "" : ", ") + std::string(key);
                }
                fail(join(path, k), "unknown field (expected one of: " + known + ")");
            }
        }
    }

    [[nodiscard]] const nlohmann::json& object(const nlohmann::json& j,
                                               const std::string& path) const {
        if (!j.is_object()) { fail(path, "must be an object, found " + type(j)); }
        return j;
    }

    [[nodiscard]] double number(const nlohmann::json& obj, const std::string& path, const char* key,
                                std::optional<double> fallback = std::nullopt, double lo = -1e9,
                                double hi = 1e9) const {
        const std::string field = join(path, key);
        if (!obj.contains(key)) {
            if (fallback) { return *fallback; }
            fail(field, "missing (a number)");
        }
        return number_value(obj.at(key), field, lo, hi);
    }

    [[nodiscard]] double number_value(const nlohmann::json& v, const std::string& field, double lo,
                                      double hi) const {
        if (!v.is_number()) { fail(field, "must be a number, found " + type(v)); }
        const double x = v.get<double>();
        if (!std::isfinite(x) || x < lo || x > hi) {
            std::ostringstream os;
            os << "must be within " << lo << " .. " << hi << ", found " << v.dump();
            fail(field, os.str());
        }
        return x;
    }

    [[nodiscard]] std::string string(const nlohmann::json& obj, const std::string& path,
                                     const char* key,
                                     std::optional<std::string> fallback = std::nullopt) const {
        const std::string field = join(path, key);
        if (!obj.contains(key)) {
            if (fallback) { return *fallback; }
            fail(field, "missing (a string)");
        }
        const auto& v = obj.at(key);
        if (!v.is_string()) { fail(field, "must be a string, found " + type(v)); }
        return v.get<std::string>();
    }

    [[nodiscard]] bool boolean(const nlohmann::json& obj, const std::string& path, const char* key,
                               bool fallback) const {
        if (!obj.contains(key)) { return fallback; }
        const auto& v = obj.at(key);
        if (!v.is_boolean()) { fail(join(path, key), "must be true or false, found " + type(v)); }
        return v.get<bool>();
    }

    template <int N>
    [[nodiscard]] Eigen::Matrix<double, N, 1> vec(const nlohmann::json& obj,
                                                  const std::string& path, const char* key) const {
        const std::string field = join(path, key);
        if (!obj.contains(key)) {
            fail(field, "missing (an array of " + std::to_string(N) + " numbers)");
        }
        const auto& v = obj.at(key);
        if (!v.is_array() || v.size() != static_cast<std::size_t>(N)) {
            fail(field, "must be an array of " + std::to_string(N) + " numbers, found " + v.dump());
        }
        Eigen::Matrix<double, N, 1> out;
        for (int i = 0; i < N; ++i) {
            out[i] = number_value(v[static_cast<std::size_t>(i)],
                                  field + "[" + std::to_string(i) + "]", -1e6, 1e6);
        }
        return out;
    }

    [[nodiscard]] static std::string join(const std::string& path, std::string_view key) {
        return path.empty() ? std::string(key) : path + "." + std::string(key);
    }
    [[nodiscard]] static std::string type(const nlohmann::json& v) {
        return std::string(v.type_name()) + " " + v.dump();
    }
    [[nodiscard]] const std::string& file() const { return file_; }

private:
    std::string file_;
};

inline std::string line_column(const std::string& text, std::size_t byte) {
    std::size_t line = 1;
    std::size_t col = 1;
    for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
        if (text[i] == '\n') {
            ++line;
            col = 1;
        } else {
            ++col;
        }
    }
    return std::to_string(line) + ":" + std::to_string(col);
}

}  // namespace detail

/// Parses a scene from JSON text; `file` names it in errors.
[[nodiscard]] inline Scene scene_from_json(const std::string& text, const std::string& file) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        const std::size_t at = e.byte > 0 ? e.byte - 1 : 0;
        throw SceneError(file + ":" + detail::line_column(text, at), "",
                         std::string("invalid JSON: ") + e.what());
    }
    const detail::SceneReader r(file);
    (void)r.object(j, "(top level)");
    r.only(j, "", {"name", "area", "flight_height_m", "floor", "air", "materials", "obstacles"});

    Scene s;
    s.name = r.string(j, "", "name", std::string("scene"));
    s.flight_height_m = r.number(j, "", "flight_height_m", 0.7, 0.1, 3.0);

    if (j.contains("air")) {
        const auto& a = r.object(j.at("air"), "air");
        r.only(a, "air", {"temperature_c", "relative_humidity", "pressure_kpa"});
        s.air.temperature_c = r.number(a, "air", "temperature_c", 22.0, -20.0, 50.0);
        s.air.relative_humidity = r.number(a, "air", "relative_humidity", 0.45, 0.0, 1.0);
        s.air.pressure_kpa = r.number(a, "air", "pressure_kpa", 101.325, 50.0, 120.0);
    }

    if (j.contains("materials")) {
        const auto& ms = j.at("materials");
        if (!ms.is_array()) { r.fail("materials", "must be an array, found " + r.type(ms)); }
        for (std::size_t i = 0; i < ms.size(); ++i) {
            const std::string p = "materials[" + std::to_string(i) + "]";
            const auto& m = r.object(ms[i], p);
            r.only(m, p,
                   {"name", "acoustic_reflection", "optical_reflectance", "optical_transmission",
                    "soft"});
            Material mat;
            mat.name = r.string(m, p, "name");
            mat.acoustic_reflection = r.number(m, p, "acoustic_reflection", std::nullopt, 0.0, 1.0);
            mat.optical_reflectance = r.number(m, p, "optical_reflectance", std::nullopt, 0.0, 1.0);
            mat.optical_transmission = r.number(m, p, "optical_transmission", 0.0, 0.0, 1.0);
            mat.soft = r.boolean(m, p, "soft", false);
            if (const auto at = s.find_material(mat.name)) {
                s.materials[*at] = mat;
            } else {
                s.materials.push_back(mat);
            }
        }
    }
    const auto material = [&](const std::string& field, const std::string& name) {
        if (const auto at = s.find_material(name)) { return *at; }
        std::string known;
        for (const Material& m : s.materials) { known += (known.empty() ? "" : ", ") + m.name; }
        r.fail(field, "unknown material \"" + name + "\" (known: " + known + ")");
    };
    s.floor_material = material("floor", r.string(j, "", "floor", std::string("carpet")));

    if (!j.contains("area")) { r.fail("area", "missing (an object with min and max corners)"); }
    {
        const auto& a = r.object(j.at("area"), "area");
        r.only(a, "area", {"min", "max"});
        s.area_min = r.vec<2>(a, "area", "min");
        s.area_max = r.vec<2>(a, "area", "max");
        if (!(s.area_max.x() > s.area_min.x() && s.area_max.y() > s.area_min.y())) {
            r.fail("area.max", "must be above and to the right of area.min");
        }
    }

    if (!j.contains("obstacles")) { r.fail("obstacles", "missing (an array)"); }
    const auto& os = j.at("obstacles");
    if (!os.is_array()) { r.fail("obstacles", "must be an array, found " + r.type(os)); }
    for (std::size_t i = 0; i < os.size(); ++i) {
        const std::string p = "obstacles[" + std::to_string(i) + "]";
        const auto& o = r.object(os[i], p);
        Obstacle ob;
        ob.name = r.string(o, p, "name");
        const std::string shape = r.string(o, p, "shape");
        ob.material = material(p + ".material", r.string(o, p, "material"));
        const auto z_range = [&]() {
            const Eigen::Vector2d z = r.vec<2>(o, p, "z");
            if (!(z.y() > z.x()) || z.x() < 0.0) {
                r.fail(p + ".z", "must be [bottom, top] with 0 <= bottom < top");
            }
            ob.z0 = z.x();
            ob.z1 = z.y();
        };
        if (shape == "box") {
            r.only(o, p,
                   {"name", "shape", "material", "center", "size", "z", "yaw_deg", "curvature_m",
                    "edge_radius_m"});
            ob.shape = Shape::box;
            ob.center = r.vec<2>(o, p, "center");
            const Eigen::Vector2d size = r.vec<2>(o, p, "size");
            if (!(size.x() > 0.0 && size.y() > 0.0)) { r.fail(p + ".size", "must be positive"); }
            ob.half = 0.5 * size;
            ob.yaw = r.number(o, p, "yaw_deg", 0.0, -360.0, 360.0) * std::numbers::pi / 180.0;
            ob.curvature_m = r.number(o, p, "curvature_m", 0.0, 0.0, 100.0);
            ob.edge_radius_m = r.number(o, p, "edge_radius_m", 0.0, 0.0, 1.0);
            z_range();
        } else if (shape == "cylinder") {
            r.only(o, p, {"name", "shape", "material", "center", "radius", "z"});
            ob.shape = Shape::cylinder;
            ob.center = r.vec<2>(o, p, "center");
            ob.radius = r.number(o, p, "radius", std::nullopt, 1e-4, 100.0);
            z_range();
        } else if (shape == "tube") {
            r.only(o, p, {"name", "shape", "material", "from", "to", "radius"});
            ob.shape = Shape::tube;
            ob.p0 = r.vec<3>(o, p, "from");
            ob.p1 = r.vec<3>(o, p, "to");
            ob.radius = r.number(o, p, "radius", std::nullopt, 1e-4, 10.0);
            if ((ob.p1 - ob.p0).norm() < 1e-6) { r.fail(p + ".to", "must differ from \"from\""); }
        } else {
            r.fail(p + ".shape", "unknown shape \"" + shape + "\" (box, cylinder or tube)");
        }
        s.obstacles.push_back(std::move(ob));
    }
    s.finalize();
    return s;
}

/// Loads a scene file (errors name the file and the field).
[[nodiscard]] inline Scene load_scene(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) { throw SceneError(path.string(), "", "cannot open the file"); }
    std::ostringstream os;
    os << in.rdbuf();
    return scene_from_json(os.str(), path.string());
}

/// The scene as JSON (what load_scene reads back).
[[nodiscard]] inline nlohmann::json scene_to_json(const Scene& s) {
    using nlohmann::json;
    json j;
    j["name"] = s.name;
    j["area"] = {{"min", {s.area_min.x(), s.area_min.y()}},
                 {"max", {s.area_max.x(), s.area_max.y()}}};
    j["flight_height_m"] = s.flight_height_m;
    j["floor"] = s.floor().name;
    j["air"] = {{"temperature_c", s.air.temperature_c},
                {"relative_humidity", s.air.relative_humidity},
                {"pressure_kpa", s.air.pressure_kpa}};
    const std::vector<Material> builtin = builtin_materials();
    json mats = json::array();
    for (const Material& m : s.materials) {
        bool same = false;
        for (const Material& b : builtin) {
            same = same || (b.name == m.name && b.acoustic_reflection == m.acoustic_reflection &&
                            b.optical_reflectance == m.optical_reflectance &&
                            b.optical_transmission == m.optical_transmission && b.soft == m.soft);
        }
        if (!same) {
            mats.push_back({{"name", m.name},
                            {"acoustic_reflection", m.acoustic_reflection},
                            {"optical_reflectance", m.optical_reflectance},
                            {"optical_transmission", m.optical_transmission},
                            {"soft", m.soft}});
        }
    }
    if (!mats.empty()) { j["materials"] = mats; }
    json obs = json::array();
    for (const Obstacle& o : s.obstacles) {
        json e;
        e["name"] = o.name;
        e["shape"] = to_string(o.shape);
        e["material"] = s.materials[o.material].name;
        switch (o.shape) {
            case Shape::box:
                e["center"] = {o.center.x(), o.center.y()};
                e["size"] = {2.0 * o.half.x(), 2.0 * o.half.y()};
                e["z"] = {o.z0, o.z1};
                if (o.yaw != 0.0) { e["yaw_deg"] = o.yaw * 180.0 / std::numbers::pi; }
                if (o.curvature_m > 0.0) { e["curvature_m"] = o.curvature_m; }
                if (o.edge_radius_m > 0.0) { e["edge_radius_m"] = o.edge_radius_m; }
                break;
            case Shape::cylinder:
                e["center"] = {o.center.x(), o.center.y()};
                e["radius"] = o.radius;
                e["z"] = {o.z0, o.z1};
                break;
            case Shape::tube:
                e["from"] = {o.p0.x(), o.p0.y(), o.p0.z()};
                e["to"] = {o.p1.x(), o.p1.y(), o.p1.z()};
                e["radius"] = o.radius;
                break;
        }
        obs.push_back(e);
    }
    j["obstacles"] = obs;
    return j;
}

}  // namespace batdeck::sim
