// SPDX-License-Identifier: Apache-2.0
// The obstacle-avoidance controller in Python (control::OaController, the firmware's code), step
// by step or over a whole recording's detections.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include <batdeck/control/oa_controller.hpp>

#include "bindings.hpp"

namespace batdeck_python {

namespace {

using batdeck::control::OaController;
using batdeck::control::OaControllerSettings;
using batdeck::control::RangeMeasurement;
using batdeck::control::Setpoint;

// a Setpoint with the mode after it
struct Step : Setpoint {
    batdeck::control::OaMode mode;
};

Step step(OaController& c, RangeMeasurement m, float dt_s) {
    const Setpoint s = c(m, dt_s);
    return {s, c.mode()};
}

// The settings, as keyword arguments of the same names.
struct SettingName {
    const char* name;
    float OaControllerSettings::*member;
};
#define BATDECK_SETTING(field)                                                                     \
    SettingName { #field, &OaControllerSettings::field }
constexpr SettingName setting_names[] = {
    BATDECK_SETTING(stop_distance_m),       BATDECK_SETTING(turn_distance_m),
    BATDECK_SETTING(free_range_m),          BATDECK_SETTING(max_yaw_rate_dps),
    BATDECK_SETTING(velocity_per_metre_hz), BATDECK_SETTING(max_forward_mps),
    BATDECK_SETTING(max_speedup_mps),       BATDECK_SETTING(exploration_period_s),
    BATDECK_SETTING(data_timeout_s),
};
#undef BATDECK_SETTING

void apply(OaController& c, const py::kwargs& kw) {
    OaControllerSettings s = c.settings();
    for (const auto& [key, value] : kw) {
        const auto k = key.cast<std::string>();
        const auto v = value.cast<float>();
        const auto* it = std::find_if(std::begin(setting_names), std::end(setting_names),
                                      [&](const SettingName& n) { return k == n.name; });
        if (it == std::end(setting_names)) {
            throw py::type_error("Controller: unknown setting '" + k + "'");
        }
        s.*(it->member) = v;
    }
    check(c.configure(s));
}

}  // namespace

void bind_controller(py::module_& m) {
    using batdeck::control::OaMode;
    py::enum_<OaMode>(m, "OaMode", "The controller's mode after a step.")
        .value("cruising", OaMode::cruising)
        .value("turning", OaMode::turning)
        .value("blocked", OaMode::blocked)
        .value("dropout", OaMode::dropout)
        .value("failsafe", OaMode::failsafe)
        .value("bad_time_step", OaMode::bad_time_step);

    py::class_<Step>(m, "Setpoint", "One control step's output and the mode after it.")
        .def_readonly("forward_mps", &Step::forward_mps, "Commanded forward velocity, m/s.")
        .def_readonly("lateral_mps", &Step::lateral_mps,
                      "Always 0: the drone only flies forward and turns.")
        .def_readonly("yaw_rate_dps", &Step::yaw_rate_dps,
                      "Commanded yaw rate, degrees per second.")
        .def_readonly("hold_height", &Step::hold_height, "Always true: the height is held.")
        .def_readonly("mode", &Step::mode, "OaMode after the step.")
        .def("__repr__", [](const Step& s) {
            return "Setpoint(forward " + std::to_string(s.forward_mps) + " m/s, yaw " +
                   std::to_string(s.yaw_rate_dps) + " deg/s, " +
                   batdeck::control::to_string(s.mode) + ")";
        });

    py::class_<OaController>(
        m, "Controller",
        "The paper's obstacle-avoidance controller (control::OaController): forward velocity "
        "d / 4 up to 1.15 m/s, turning under 0.8 m, rotating under 0.4 m, never forward on "
        "missing data. Settings as keyword arguments (stop_distance_m, turn_distance_m, "
        "free_range_m, max_yaw_rate_dps, velocity_per_metre_hz, max_forward_mps, "
        "max_speedup_mps, exploration_period_s, data_timeout_s).")
        .def(py::init([](const py::int_& seed, const py::kwargs& kw) {
                 auto c = std::make_unique<OaController>(non_negative<std::uint64_t>("seed", seed));
                 apply(*c, kw);
                 return c;
             }),
             py::arg("seed") = 1)
        .def("configure", &apply, "Changes the given settings; refused ones raise ValueError.")
        .def("reset", &OaController::reset, py::arg("seed"),
             "Back to the state after construction with a new exploration seed (settings kept).")
        .def(
            "step",
            [](OaController& c, const batdeck::Detection& d, float dt_s) {
                return step(c, RangeMeasurement::from(d), dt_s);
            },
            py::arg("detection"), py::arg("dt_s"),
            "One step with a pipeline's Detection (a rejected one is no fresh data).")
        .def(
            "step_obstacle",
            [](OaController& c, float distance_m, float dt_s) {
                return step(c, RangeMeasurement::obstacle_at(distance_m), dt_s);
            },
            py::arg("distance_m"), py::arg("dt_s"), "One step with an obstacle at distance_m.")
        .def(
            "step_free",
            [](OaController& c, float dt_s) {
                return step(c, RangeMeasurement::free_range(), dt_s);
            },
            py::arg("dt_s"), "One step with nothing in range (free up to free_range_m).")
        .def(
            "step_missing",
            [](OaController& c, float dt_s) { return step(c, RangeMeasurement::missing(), dt_s); },
            py::arg("dt_s"), "One step without fresh data (no forward motion).")
        .def(
            "run",
            [](OaController& c, const carray<std::uint8_t>& status, const carray<bool>& target,
               const carray<float>& distance_m, const py::object& dt) {
                require_per_frame("run: status", status, status.size());
                require_per_frame("run: target", target, status.size());
                require_per_frame("run: distance_m", distance_m, status.size());
                const auto n = static_cast<std::size_t>(status.size());
                carray<float> dts = py::isinstance<py::array>(dt)
                                        ? carray<float>::ensure(dt)
                                        : carray<float>(std::vector<py::ssize_t>{1});
                const bool scalar = !py::isinstance<py::array>(dt);
                if (scalar) { *dts.mutable_data() = dt.cast<float>(); }
                if (!scalar) { require_per_frame("run: dt_s (or one number)", dts, status.size()); }
                std::vector<float> forward(n);
                std::vector<float> yaw(n);
                std::vector<std::uint8_t> mode(n);
                {
                    py::gil_scoped_release release;
                    for (std::size_t k = 0; k < n; ++k) {
                        batdeck::Detection d;
                        d.status = static_cast<batdeck::FrameStatus>(status.data()[k]);
                        d.target = target.data()[k];
                        d.distance_m = distance_m.data()[k];
                        const Setpoint s = c(RangeMeasurement::from(d), dts.data()[scalar ? 0 : k]);
                        forward[k] = s.forward_mps;
                        yaw[k] = s.yaw_rate_dps;
                        mode[k] = static_cast<std::uint8_t>(c.mode());
                    }
                }
                py::dict r;
                const auto len = static_cast<py::ssize_t>(n);
                r["forward_mps"] = to_numpy(std::move(forward), {len});
                r["yaw_rate_dps"] = to_numpy(std::move(yaw), {len});
                r["mode"] = to_numpy(std::move(mode), {len});
                return r;
            },
            py::arg("status"), py::arg("target"), py::arg("distance_m"), py::arg("dt_s"),
            "Steps over a whole recording's detections (the arrays process_recording returns): "
            "dt_s is one number or one per frame. Returns forward_mps, yaw_rate_dps (float32) "
            "and mode (uint8 OaMode) per frame.")
        .def_property_readonly("mode", &OaController::mode, "OaMode after the latest step.")
        .def_property_readonly("elapsed_s", &OaController::elapsed_s,
                               "Time the controller has run, seconds.")
        .def_property_readonly("data_age_s", &OaController::data_age_s,
                               "Time since the latest fresh measurement, seconds.")
        .def_property_readonly("distance_m", &OaController::distance_m,
                               "Latest trusted distance (free range when nothing was detected).")
        .def_property_readonly("yaw_sign", &OaController::yaw_sign,
                               "Direction of the exploration's turns: +1 or -1.");
}

}  // namespace batdeck_python
