// SPDX-License-Identifier: Apache-2.0
// Test only: the golden vectors (tests/golden/golden_vectors.hpp) as numpy arrays, so the Python
// tests check the module against the very bits the host and the emulated M4 are held to.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "golden/golden_vectors.hpp"

namespace py = pybind11;
using namespace batdeck::golden;

namespace {

template <class Rec, std::size_t N, class Get>
py::array_t<std::uint64_t> column(const Rec (&recs)[N], Get&& get) {
    py::array_t<std::uint64_t> a(static_cast<py::ssize_t>(N));
    auto* p = a.mutable_data();
    for (std::size_t k = 0; k < N; ++k) { p[k] = static_cast<std::uint64_t>(get(recs[k])); }
    return a;
}

template <std::size_t F>
py::array_t<std::int16_t> frames_of(const std::int16_t (&f)[F][680]) {
    py::array_t<std::int16_t> a({static_cast<py::ssize_t>(F), py::ssize_t{340}, py::ssize_t{2}});
    std::int16_t* p = a.mutable_data();
    for (std::size_t k = 0; k < F; ++k) {
        for (std::size_t j = 0; j < 680; ++j) { p[k * 680 + j] = f[k][j]; }
    }
    return a;
}

template <std::size_t F>
py::array_t<std::uint16_t> frames_of(const std::uint16_t (&f)[F][340]) {
    py::array_t<std::uint16_t> a({static_cast<py::ssize_t>(F), py::ssize_t{340}});
    std::uint16_t* p = a.mutable_data();
    for (std::size_t k = 0; k < F; ++k) {
        for (std::size_t j = 0; j < 340; ++j) { p[k * 340 + j] = f[k][j]; }
    }
    return a;
}

// The detection (`det`, the record's `detection` or `reference`) and setpoint of every record.
template <class Rec, std::size_t N>
void detection_columns(py::dict& d, const Rec (&recs)[N], DetectionBits Rec::*det) {
    d["status"] = column(recs, [det](const Rec& r) { return (r.*det).status; });
    d["target"] = column(recs, [det](const Rec& r) { return (r.*det).target; });
    d["index"] = column(recs, [det](const Rec& r) { return (r.*det).index; });
    d["refined_index_bits"] = column(recs, [det](const Rec& r) { return (r.*det).refined_index; });
    d["distance_bits"] = column(recs, [det](const Rec& r) { return (r.*det).distance_m; });
    d["amplitude_bits"] = column(recs, [det](const Rec& r) { return (r.*det).amplitude; });
    d["forward_bits"] = column(recs, [](const Rec& r) { return r.setpoint.forward_mps; });
    d["lateral_bits"] = column(recs, [](const Rec& r) { return r.setpoint.lateral_mps; });
    d["yaw_bits"] = column(recs, [](const Rec& r) { return r.setpoint.yaw_rate_dps; });
    d["hold_height"] = column(recs, [](const Rec& r) { return r.setpoint.hold_height; });
    d["mode"] = column(recs, [](const Rec& r) { return r.setpoint.mode; });
}

// A sequence: its frames, what each frame's input says (length, reset, time step) and its
// committed detection (`det`) and setpoint.
template <class Frames, class In, class Rec, std::size_t N>
py::dict sequence(const Frames& f, const In (&inputs)[N], const Rec (&recs)[N],
                  DetectionBits Rec::*det) {
    py::dict d;
    d["frames"] = frames_of(f);
    d["length"] = column(inputs, [](const In& r) { return r.length; });
    d["reset"] = column(inputs, [](const In& r) { return r.reset; });
    d["dt_bits"] = column(inputs, [](const In& r) { return r.dt_bits; });
    detection_columns(d, recs, det);
    return d;
}

}  // namespace

PYBIND11_MODULE(_batdeck_golden, m) {
    m.doc() = "test only: tests/golden/golden_vectors.hpp as numpy arrays";
    m.attr("controller_seed") = std::uint64_t{0xBA7DEC4ULL};
    m.def("reference", []() { return sequence(frames, inputs, expected, &Expected::detection); });
    m.def("adaptive", []() {
        py::dict d = sequence(adaptive_frames, adaptive_inputs, adaptive_expected,
                              &AdaptiveExpected::detection);
        d["action"] = column(adaptive_inputs, [](const AdaptiveInput& r) { return r.action; });
        d["calibrated"] =
            column(adaptive_expected, [](const AdaptiveExpected& r) { return r.calibrated; });
        d["mask"] = column(adaptive_expected, [](const AdaptiveExpected& r) { return r.mask; });
        d["ringdown_end"] =
            column(adaptive_expected, [](const AdaptiveExpected& r) { return r.ringdown_end; });
        return d;
    });
    m.def("amplitude", []() {
        return sequence(amplitude_frames, amplitude_inputs, amplitude_expected,
                        &AmplitudeExpected::reference);
    });
}
