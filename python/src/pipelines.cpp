// SPDX-License-Identifier: Apache-2.0
// The echo pipelines in Python: the firmware's reference_pipeline and adaptive_pipeline and the
// host's runtime-shaped pipeline, frame by frame or a whole recording per call (the loop runs in
// C++ without the GIL).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <batdeck/batdeck.hpp>
#include <batdeck/dsp/adaptive_pipeline.hpp>
#include <batdeck/host/dynamic_pipeline.hpp>
#include <batdeck/host/frame.hpp>

#include "bindings.hpp"

namespace batdeck_python {

namespace {

using batdeck::Detection;
using batdeck::IqSample;

// The settings every pipeline shares (PipelineSettings), as keyword arguments.
struct CommonArgs {
    std::optional<float> threshold;
    std::optional<bool> refine;
    std::optional<float> f_op_hz;
    std::optional<unsigned> odr_div;
    std::optional<bool> cic_correction;
    std::optional<float> speed_of_sound_mps;

    [[nodiscard]] bool any() const {
        return threshold || refine || f_op_hz || odr_div || cic_correction || speed_of_sound_mps;
    }
    [[nodiscard]] batdeck::PipelineSettings applied(batdeck::PipelineSettings s) const {
        if (threshold) { s.threshold = *threshold; }
        if (refine) { s.refine = *refine; }
        if (f_op_hz) { s.geometry.f_op_hz = *f_op_hz; }
        if (odr_div) { s.geometry.odr = odr_divider(*odr_div); }
        if (cic_correction) { s.geometry.cic_correction = *cic_correction; }
        if (speed_of_sound_mps) { s.geometry.speed_of_sound_mps = *speed_of_sound_mps; }
        return s;
    }
    // what Python reads back: the same names
    static py::dict dict(const batdeck::PipelineSettings& s) {
        py::dict d;
        d["threshold"] = s.threshold;
        d["refine"] = s.refine;
        d["f_op_hz"] = s.geometry.f_op_hz;
        d["odr_div"] = batdeck::divisor(s.geometry.odr);
        d["cic_correction"] = s.geometry.cic_correction;
        d["speed_of_sound_mps"] = s.geometry.speed_of_sound_mps;
        return d;
    }
};

struct AdaptiveArgs {
    std::optional<float> level_spreads;
    std::optional<float> peak_spreads;
    std::optional<float> cfar_spreads;
    std::optional<float> min_threshold;
    std::optional<std::uint16_t> calibration_frames;
    std::optional<std::uint8_t> floor_frames;
    std::optional<std::uint16_t> min_mask;

    [[nodiscard]] bool any() const {
        return level_spreads || peak_spreads || cfar_spreads || min_threshold ||
               calibration_frames || floor_frames || min_mask;
    }
    [[nodiscard]] batdeck::AdaptiveSettings applied(batdeck::AdaptiveSettings a) const {
        if (level_spreads) { a.level_spreads = *level_spreads; }
        if (peak_spreads) { a.peak_spreads = *peak_spreads; }
        if (cfar_spreads) { a.cfar_spreads = *cfar_spreads; }
        if (min_threshold) { a.min_threshold = *min_threshold; }
        if (calibration_frames) { a.calibration_frames = *calibration_frames; }
        if (floor_frames) { a.floor_frames = *floor_frames; }
        if (min_mask) { a.min_mask = *min_mask; }
        return a;
    }
    static py::dict dict(const batdeck::AdaptiveSettings& a) {
        py::dict d;
        d["level_spreads"] = a.level_spreads;
        d["peak_spreads"] = a.peak_spreads;
        d["cfar_spreads"] = a.cfar_spreads;
        d["min_threshold"] = a.min_threshold;
        d["calibration_frames"] = a.calibration_frames;
        d["floor_frames"] = a.floor_frames;
        d["min_mask"] = a.min_mask;
        return d;
    }
};

// The sensing loop's clock over a recording's timestamps, as host::ReplayPort and
// hal::SensorChannel keep it: whole microseconds since the first frame (rounded, never below 0);
// a frame that repeats the previous frame's timestamp is stale; the controller's time step is the
// time since the previous frame, the period (whole milliseconds) for the first. A decreasing
// timestamp is refused, as the batdeck-log reader refuses it (the clock would give dt_s = 0).
class LoopClock {
public:
    LoopClock(const std::optional<carray<double>>& t_s, std::size_t frames, double period_s) {
        if (!t_s) { return; }
        require_per_frame("process_recording: t_s", *t_s, static_cast<py::ssize_t>(frames));
        require_within("period_s", period_s, 0.001, 10.0, " s");
        const auto period_ms = static_cast<std::uint16_t>(std::lround(period_s * 1000.0));
        const double* t = t_s->data();
        for (std::size_t f = 0; f < frames; ++f) {
            if (!std::isfinite(t[f])) {
                throw py::value_error("process_recording: t_s[" + std::to_string(f) +
                                      "] is not a finite number");
            }
            if (std::fabs(t[f]) > batdeck::host::max_timestamp_s) {
                // the loop's microsecond clock would wrap: the frames would turn stale
                throw py::value_error("process_recording: t_s[" + std::to_string(f) +
                                      "] = " + py::repr(py::float_(t[f])).cast<std::string>() +
                                      " is out of range (at most 9e9 s, as in a batdeck log)");
            }
            if (f > 0 && t[f] < t[f - 1]) {
                // the loop's clock never runs back: dt_s would be 0 and the frame's time wrong
                const auto text = [](double v) {
                    return py::repr(py::float_(v)).cast<std::string>();
                };
                throw py::value_error("process_recording: t_s[" + std::to_string(f) +
                                      "] = " + text(t[f]) + " is earlier than t_s[" +
                                      std::to_string(f - 1) + "] = " + text(t[f - 1]) +
                                      " (timestamps must not decrease, as in a batdeck log)");
            }
            const double us = std::round((t[f] - t[0]) * 1e6);
            const std::uint64_t now = us > 0.0 ? static_cast<std::uint64_t>(us) : 0U;
            if (f == 0) {
                dt_s_.push_back(static_cast<float>(period_ms) * 1.0e-3F);
                stale_.push_back(0U);
            } else {
                const std::uint64_t last = last_us_;
                const std::uint64_t elapsed = now >= last ? now - last : 0U;
                const auto elapsed32 =
                    static_cast<std::uint32_t>(elapsed < 0xFFFFFFFFU ? elapsed : 0xFFFFFFFFU);
                dt_s_.push_back(static_cast<float>(elapsed32) * 1.0e-6F);
                stale_.push_back(now == last ? 1U : 0U);
            }
            last_us_ = now;
        }
    }

    [[nodiscard]] bool timed() const noexcept { return !dt_s_.empty(); }
    [[nodiscard]] bool stale(std::size_t f) const noexcept {
        return f < stale_.size() && stale_[f] != 0U;
    }
    [[nodiscard]] std::vector<std::uint8_t> stale_flags() const { return stale_; }
    [[nodiscard]] std::vector<float> dt_s() const { return dt_s_; }

private:
    std::vector<std::uint8_t> stale_;
    std::vector<float> dt_s_;
    std::uint64_t last_us_ = 0;
};

// A read-only attribute of a bound class: its Python name, the C++ member it reads (a field or an
// accessor) and its doc. The tables below name each member once: the Python name is the C++ one.
template <class Member>
struct Attribute {
    const char* name;
    Member member;
    const char* doc;
};
template <class Member>
Attribute(const char*, Member, const char*) -> Attribute<Member>;

// The fields of Detection: its attributes, and the keys of process_recording's per-frame arrays.
#define BATDECK_FIELD(name, doc)                                                                   \
    Attribute { #name, &Detection::name, doc }
constexpr std::tuple detection_fields{
    BATDECK_FIELD(status, "FrameStatus: ok, or why the frame was rejected (no fresh data)."),
    BATDECK_FIELD(target, "Something crossed the threshold after the ringdown mask (else free "
                          "range up to the end of the frame)."),
    BATDECK_FIELD(index, "First sample whose filtered magnitude exceeds the threshold."),
    BATDECK_FIELD(refined_index,
                  "Fractional index of the threshold crossing (linear interpolation)."),
    BATDECK_FIELD(distance_m,
                  "One-way distance of the index (or of refined_index with refine=True), "
                  "metres, CIC delay removed; 0 without a target."),
    BATDECK_FIELD(amplitude, "Filtered magnitude at the index, sensor LSB."),
};
#undef BATDECK_FIELD

template <class F>
void for_each_detection_field(F&& f) {
    std::apply([&](const auto&... field) { (f(field), ...); }, detection_fields);
}

// The per-frame outputs of a whole recording, filled without the GIL.
struct Outputs {
    std::vector<Detection> detections;
    std::vector<float> filtered;              // frames x N, when kept
    std::vector<float> threshold;             // frames x N, when kept
    std::vector<std::uint8_t> adaptive_rule;  // the adaptive detector's rule decided the frame

    void reserve(std::size_t frames, std::size_t values) {
        detections.reserve(frames);
        filtered.reserve(values);
        threshold.reserve(values);
    }

    // the Detection fields as arrays (status as uint8, target as bool), then the kept filter state
    py::dict to_dict(std::size_t samples, bool keep_filtered) {
        py::dict r;
        for_each_detection_field(
            [&](const auto& field) { r[field.name] = column(detections, field.member); });
        if (keep_filtered) {
            const auto f = static_cast<py::ssize_t>(detections.size());
            const auto s = static_cast<py::ssize_t>(samples);
            r["filtered"] = to_numpy(std::move(filtered), {f, s});
            r["threshold"] = to_numpy(std::move(threshold), {f, s});
        }
        return r;
    }
};

// One pipeline type behind the Python class.
template <class P>
class Pipeline {
public:
    template <class... A>
    explicit Pipeline(A&&... a) : p_(std::forward<A>(a)...) {}

    P& get() { return p_; }
    const P& get() const { return p_; }

    [[nodiscard]] std::size_t samples() const { return p_.sample_count(); }

    static constexpr bool takes_magnitudes = requires(P & p, std::span<const float> f) {
        p.process(f);
    };

    // The frames C-contiguous as their kind (a view when they already are).
    static py::array contiguous(Samples kind, const py::array& a) {
        switch (kind) {
            case Samples::iq: return carray<std::int16_t>::ensure(a);
            case Samples::amplitudes: return carray<std::uint16_t>::ensure(a);
            case Samples::magnitudes: break;
        }
        if (!takes_magnitudes) {
            throw py::type_error("this pipeline takes I/Q (int16) or amplitudes (uint16)");
        }
        return carray<float>::ensure(a);
    }

    // One frame of `n` samples of `kind` at `data` (no GIL needed).
    Detection process_at(Samples kind, const void* data, std::size_t n) {
        switch (kind) {
            case Samples::iq:
                return p_.process(std::span<const IqSample>(static_cast<const IqSample*>(data), n));
            case Samples::amplitudes:
                return p_.process(
                    std::span<const std::uint16_t>(static_cast<const std::uint16_t*>(data), n));
            case Samples::magnitudes:
                if constexpr (takes_magnitudes) {
                    return p_.process(std::span<const float>(static_cast<const float*>(data), n));
                }
                break;
        }
        return Detection::rejected(batdeck::FrameStatus::missing);
    }

    Detection process_one(const py::array& frame) {
        const Samples kind = kind_of(frame, 1, "process");
        const py::array owned = contiguous(kind, frame);
        const auto n = static_cast<std::size_t>(owned.shape(0));
        py::gil_scoped_release release;
        return process_at(kind, owned.data(), n);
    }

    py::dict process_recording(const py::array& frames, bool keep_filtered,
                               const std::optional<carray<double>>& t_s, double period_s) {
        const Samples kind = kind_of(frames, 2, "process_recording");
        // the C-contiguous frames (a view when they already were)
        const py::array owned = contiguous(kind, frames);
        const auto count = static_cast<std::size_t>(owned.shape(0));
        const auto n = static_cast<std::size_t>(owned.shape(1));
        const std::size_t bytes =
            n * static_cast<std::size_t>(owned.itemsize()) * (kind == Samples::iq ? 2U : 1U);
        const auto* data = static_cast<const std::byte*>(owned.data());
        const LoopClock clock(t_s, count, period_s);
        Outputs out;
        {
            py::gil_scoped_release release;
            out.reserve(count, keep_filtered ? count * samples() : 0);
            for (std::size_t f = 0; f < count; ++f) {
                if constexpr (requires { p_.calibrated(); }) {
                    out.adaptive_rule.push_back(p_.calibrated() ? 1U : 0U);
                }
                // the sensing loop passes no stale frame (a repeated timestamp) to the pipeline
                const Detection d = clock.stale(f)
                                        ? Detection::rejected(batdeck::FrameStatus::missing)
                                        : process_at(kind, data + f * bytes, n);
                out.detections.push_back(d);
                if (keep_filtered) {
                    for (std::size_t k = 0; k < samples(); ++k) {
                        // a rejected frame touched no state: NaN, not the previous frame's values
                        out.filtered.push_back(d.valid() ? p_.filtered(k) : std::nanf(""));
                        out.threshold.push_back(d.valid() ? threshold(k) : std::nanf(""));
                    }
                }
            }
        }
        py::dict r = out.to_dict(samples(), keep_filtered);
        if constexpr (requires { p_.calibrated(); }) {
            r["adaptive_rule"] =
                to_numpy_bool(std::move(out.adaptive_rule), {static_cast<py::ssize_t>(count)});
        }
        if (clock.timed()) {
            r["stale"] = to_numpy_bool(clock.stale_flags(), {static_cast<py::ssize_t>(count)});
            r["dt_s"] = to_numpy(clock.dt_s(), {static_cast<py::ssize_t>(count)});
        }
        return r;
    }

    [[nodiscard]] float threshold(std::size_t i) const {
        if constexpr (requires(const P& p) { p.threshold(i); }) {
            return p_.threshold(i);
        } else {
            return batdeck::from_mag16(
                batdeck::threshold_as<batdeck::Mag16>(p_.settings().threshold));
        }
    }

    py::array_t<float> filtered() const {
        std::vector<float> v(samples());
        for (std::size_t k = 0; k < v.size(); ++k) { v[k] = p_.filtered(k); }
        return to_numpy(std::move(v), {static_cast<py::ssize_t>(samples())});
    }
    py::array_t<float> thresholds() const {
        std::vector<float> v(samples());
        for (std::size_t k = 0; k < v.size(); ++k) { v[k] = threshold(k); }
        return to_numpy(std::move(v), {static_cast<py::ssize_t>(samples())});
    }

    void configure(const CommonArgs& c) {
        if (c.any()) { check(p_.configure(c.applied(p_.settings()))); }
    }

private:
    P p_;
};

CommonArgs common_args(std::optional<float> threshold, std::optional<bool> refine,
                       std::optional<float> f_op_hz, std::optional<unsigned> odr_div,
                       std::optional<bool> cic_correction,
                       std::optional<float> speed_of_sound_mps) {
    return CommonArgs{threshold, refine, f_op_hz, odr_div, cic_correction, speed_of_sound_mps};
}

// configure() of a pipeline that has only the shared settings (ReferencePipeline,
// RuntimePipeline)
template <class P>
void configure_common(Pipeline<P>& p, std::optional<float> threshold, std::optional<bool> refine,
                      std::optional<float> f_op_hz, std::optional<unsigned> odr_div,
                      std::optional<bool> cic, std::optional<float> c) {
    p.configure(common_args(threshold, refine, f_op_hz, odr_div, cic, c));
}
constexpr const char* configure_doc = "Changes the given settings; refused ones raise ValueError.";

#define BATDECK_COMMON_KWARGS                                                                      \
    py::arg("threshold") = py::none(), py::arg("refine") = py::none(),                             \
    py::arg("f_op_hz") = py::none(), py::arg("odr_div") = py::none(),                              \
    py::arg("cic_correction") = py::none(), py::arg("speed_of_sound_mps") = py::none()
#define BATDECK_ADAPTIVE_KWARGS                                                                    \
    py::arg("level_spreads") = py::none(), py::arg("peak_spreads") = py::none(),                   \
    py::arg("cfar_spreads") = py::none(), py::arg("min_threshold") = py::none(),                   \
    py::arg("calibration_frames") = py::none(), py::arg("floor_frames") = py::none(),              \
    py::arg("min_mask") = py::none()

constexpr const char* process_doc =
    "Processes one frame: (N, 2) int16 (q, i) pairs, (N,) uint16 on-sensor amplitudes or (N,) "
    "float32 magnitudes in LSB. Returns a Detection.";
constexpr const char* recording_doc =
    "Processes a whole recording: (frames, N, 2) int16 I/Q, (frames, N) uint16 amplitudes or "
    "(frames, N) float32 magnitudes, frame after frame as process() would (the loop runs in C++ "
    "without the GIL; a C-contiguous array is read in place). Returns a dict of arrays, one value "
    "per frame: status (uint8 FrameStatus), target (bool), index (uint16), refined_index, "
    "distance_m and amplitude (float32; 0 without a target, as the C++ Detection); with "
    "keep_filtered=True also filtered and threshold, (frames, N) float32 in LSB after each frame "
    "(NaN for a rejected frame, which touches no state). With t_s (the frames' timestamps, "
    "seconds, as a batdeck log's Recording.t_s) the frames go through the sensing loop's clock as "
    "on the firmware and in batdeck-replay: a frame that repeats the previous timestamp (in whole "
    "microseconds) is stale and not processed (status missing, as the loop reports it), a "
    "decreasing timestamp raises ValueError (as a batdeck log refuses it), and the "
    "result also holds stale (bool) and dt_s (float32: the time step the loop gives the "
    "controller, period_s rounded to whole ms for the first frame), so that Controller.run(status, "
    "target, distance_m, dt_s) repeats batdeck-replay's setpoints. The adaptive pipeline also "
    "gives adaptive_rule (bool): its own rule decided the frame (else the reference rule, while "
    "it calibrates), batdeck-replay's detector column.";

template <class P, class Class>
void common_methods(Class& c) {
    c.def("process", &Pipeline<P>::process_one, py::arg("frame"), process_doc)
        .def("process_recording", &Pipeline<P>::process_recording, py::arg("frames"),
             py::arg("keep_filtered") = false, py::arg("t_s") = py::none(),
             py::arg("period_s") = 0.03, recording_doc)
        .def("filtered", &Pipeline<P>::filtered,
             "Filtered magnitude (LSB) of every sample after the latest frame (0 inside the "
             "ringdown mask of the fixed chains).")
        .def("threshold", &Pipeline<P>::thresholds,
             "Detection threshold (LSB) of every sample after the latest frame, as the filters "
             "compare it.")
        .def(
            "reset", [](Pipeline<P>& p) { p.get().reset(); },
            "Forgets the slow-time history (and what an adaptive pipeline learned).")
        .def(
            "set_threshold",
            [](Pipeline<P>& p, float t) {
                if constexpr (requires(P & q) { q.set_threshold(t); }) {
                    check(p.get().set_threshold(t));
                } else {
                    batdeck::PipelineSettings s = p.get().settings();
                    s.threshold = t;
                    check(p.get().configure(s));
                }
            },
            py::arg("lsb"),
            "Changes only the threshold (LSB). On the adaptive pipelines it is the reference "
            "rule's, used until they calibrate; afterwards the threshold follows the measured "
            "noise (configure min_threshold and the spreads instead).")
        .def(
            "distances",
            [](const Pipeline<P>& p) {
                std::vector<float> v(p.samples());
                const batdeck::SampleGeometry& g = p.get().settings().geometry;
                for (std::size_t k = 0; k < v.size(); ++k) {
                    v[k] = g.distance_m(static_cast<float>(k));
                }
                return to_numpy(std::move(v), {static_cast<py::ssize_t>(p.samples())});
            },
            "One-way distance (m) of every sample index with the pipeline's geometry (f_op, ODR "
            "divider, speed of sound, CIC delay): the range axis of filtered().")
        .def_property_readonly("samples", &Pipeline<P>::samples, "Samples per frame (N).")
        .def_property_readonly(
            "ringdown", [](const Pipeline<P>& p) { return p.get().ringdown_samples(); },
            "The fixed ringdown mask R in samples.")
        .def_property_readonly(
            "settings", [](const Pipeline<P>& p) { return CommonArgs::dict(p.get().settings()); },
            "The pipeline's settings (threshold, refine, geometry) as a dict.");
}

}  // namespace

// An adaptive detector (adaptive_pipeline, adaptive_static_pipeline): one binding for each shape.
template <class Ada>
void bind_adaptive(py::module_& m, const char* name, const char* doc) {
    py::class_<Pipeline<Ada>> ada(m, name, doc);
    const auto ada_configure = [](Pipeline<Ada>& p, const CommonArgs& c, const AdaptiveArgs& a) {
        p.configure(c);
        if (!a.any()) { return; }
        const batdeck::AdaptiveSettings s = a.applied(p.get().adaptive_settings());
        const batdeck::ConfigStatus st = p.get().configure(s);
        // bad_timing's own words are the controller's too: name the adaptive settings
        if (st == batdeck::ConfigStatus::bad_timing) {
            throw py::value_error("invalid adaptive settings: calibration_frames (" +
                                  std::to_string(s.calibration_frames) +
                                  ") must exceed floor_frames (" + std::to_string(s.floor_frames) +
                                  "), and floor_frames must be at least 1");
        }
        check(st);
    };
    // the detector's state, read-only: the accessors
#define BATDECK_STATE(name, doc)                                                                   \
    Attribute { #name, &Ada::name, doc }
    const std::tuple state{
        BATDECK_STATE(
            calibrated,
            "True from frame calibration_frames on: the adaptive rule is in use (the reference "
            "rule before)."),
        BATDECK_STATE(valid_frames, "Valid frames seen since the last reset (saturates at 65535)."),
        BATDECK_STATE(amplitude_frames, "Of those, on-sensor amplitude frames."),
        BATDECK_STATE(
            noise_level,
            "The noise level L (LSB): the robust typical band maximum beyond the ringdown window."),
        BATDECK_STATE(
            noise_spread,
            "The noise spread S (LSB); every threshold term is a number of spreads above a level."),
        BATDECK_STATE(
            level_threshold,
            "The level term of the threshold (LSB): max(min_threshold, L + level_spreads x S)."),
        BATDECK_STATE(ringdown_calibrated,
                      "The ringdown template has learned from its calibration frames."),
        BATDECK_STATE(
            ringdown_end,
            "Sample where the learned ringdown sinks below the threshold (R until calibrated)."),
        BATDECK_STATE(mask,
                      "First sample that can be detected: min_mask once calibrated, R before."),
    };
#undef BATDECK_STATE
    std::apply(
        [&](const auto&... a) {
            (ada.def_property_readonly(
                 a.name, [get = a.member](const Pipeline<Ada>& p) { return (p.get().*get)(); },
                 a.doc),
             ...);
        },
        state);
    ada.def(py::init([ada_configure](
                         std::optional<float> threshold, std::optional<bool> refine,
                         std::optional<float> f_op_hz, std::optional<unsigned> odr_div,
                         std::optional<bool> cic, std::optional<float> c,
                         std::optional<float> level_spreads, std::optional<float> peak_spreads,
                         std::optional<float> cfar_spreads, std::optional<float> min_threshold,
                         std::optional<std::uint16_t> calibration_frames,
                         std::optional<std::uint8_t> floor_frames,
                         std::optional<std::uint16_t> min_mask) {
                auto p = std::make_unique<Pipeline<Ada>>();
                ada_configure(*p, common_args(threshold, refine, f_op_hz, odr_div, cic, c),
                              AdaptiveArgs{level_spreads, peak_spreads, cfar_spreads, min_threshold,
                                           calibration_frames, floor_frames, min_mask});
                return p;
            }),
            BATDECK_COMMON_KWARGS, BATDECK_ADAPTIVE_KWARGS)
        .def(
            "configure",
            [ada_configure](
                Pipeline<Ada>& p, std::optional<float> threshold, std::optional<bool> refine,
                std::optional<float> f_op_hz, std::optional<unsigned> odr_div,
                std::optional<bool> cic, std::optional<float> c, std::optional<float> level_spreads,
                std::optional<float> peak_spreads, std::optional<float> cfar_spreads,
                std::optional<float> min_threshold, std::optional<std::uint16_t> calibration_frames,
                std::optional<std::uint8_t> floor_frames, std::optional<std::uint16_t> min_mask) {
                ada_configure(p, common_args(threshold, refine, f_op_hz, odr_div, cic, c),
                              AdaptiveArgs{level_spreads, peak_spreads, cfar_spreads, min_threshold,
                                           calibration_frames, floor_frames, min_mask});
            },
            BATDECK_COMMON_KWARGS, BATDECK_ADAPTIVE_KWARGS,
            "Changes the given settings (the pipeline's, then the detector's, as two configure "
            "calls in C++); refused ones raise ValueError.")
        .def(
            "band_calibrated",
            [](const Pipeline<Ada>& p, std::size_t i) { return p.get().band_calibrated(i); },
            py::arg("sample"),
            "The noise band of this sample has learned from floor_frames target-free frames.")
        .def_property_readonly(
            "adaptive_settings",
            [](const Pipeline<Ada>& p) { return AdaptiveArgs::dict(p.get().adaptive_settings()); },
            "The adaptive detector's own settings as a dict.");
    common_methods<Ada>(ada);
}

void bind_pipelines(py::module_& m) {
    py::enum_<batdeck::FrameStatus>(m, "FrameStatus", "Why a frame was rejected (ok: processed).")
        .value("ok", batdeck::FrameStatus::ok, "processed (a target or no target)")
        .value("wrong_length", batdeck::FrameStatus::wrong_length,
               "the frame does not hold the pipeline's sample count")
        .value("all_zero", batdeck::FrameStatus::all_zero,
               "every sample is zero: a dead bus or a sensor that did not measure")
        .value("saturated", batdeck::FrameStatus::saturated,
               "clipped samples after the ringdown mask: no usable echo")
        .value("non_finite", batdeck::FrameStatus::non_finite,
               "a float magnitude is out of range: negative, NaN or infinite (the firmware's one "
               "status for all three)")
        .value("missing", batdeck::FrameStatus::missing,
               "no frame: the port reported an error, or (process_recording with t_s) a stale "
               "frame");

    py::class_<Detection> detection(m, "Detection",
                                    "What one measurement says about the closest obstacle.");
    for_each_detection_field(
        [&](const auto& field) { detection.def_readonly(field.name, field.member, field.doc); });
    detection.def(py::init<>())
        .def_property_readonly("valid", &Detection::valid, "The frame was processed (status ok).")
        .def_property_readonly("has_target", &Detection::has_target, "valid and target.")
        .def("__repr__", [](const Detection& d) {
            if (!d.valid()) {
                return std::string("Detection(rejected: ") + batdeck::to_string(d.status) + ")";
            }
            if (!d.target) { return std::string("Detection(no target)"); }
            return "Detection(index " + std::to_string(d.index) + ", " +
                   std::to_string(d.distance_m) + " m, amplitude " + std::to_string(d.amplitude) +
                   " LSB)";
        });

    using Ref = batdeck::reference_pipeline;
    py::class_<Pipeline<Ref>> ref(
        m, "ReferencePipeline",
        "The paper's chain, batdeck::reference_pipeline (340 samples, sqrtf magnitude, K_s = 3, "
        "K_f = 1, 20-sample ringdown mask, 16-bit state), the firmware's code.");
    ref.def(py::init([](std::optional<float> threshold, std::optional<bool> refine,
                        std::optional<float> f_op_hz, std::optional<unsigned> odr_div,
                        std::optional<bool> cic, std::optional<float> c) {
                auto p = std::make_unique<Pipeline<Ref>>();
                p->configure(common_args(threshold, refine, f_op_hz, odr_div, cic, c));
                return p;
            }),
            BATDECK_COMMON_KWARGS)
        .def("configure", &configure_common<Ref>, BATDECK_COMMON_KWARGS, configure_doc)
        .def(
            "filtered_values",
            [](py::object self) {
                auto& p = self.cast<Pipeline<Ref>&>();
                const auto v = p.get().tracked_values();
                // a read-only view of the filter state (Mag16: half LSB), kept alive by self
                py::array_t<std::uint16_t> a({static_cast<py::ssize_t>(v.size())}, v.data(), self);
                py::detail::array_proxy(a.ptr())->flags &=
                    ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
                return a;
            },
            "The filter state itself, a read-only view (uint16, half LSB) of samples "
            "ringdown .. N-1 after the latest frame.");
    common_methods<Ref>(ref);

    bind_adaptive<batdeck::adaptive_pipeline>(
        m, "AdaptivePipeline",
        "The self-calibrating detector, batdeck::adaptive_pipeline (K_s 3, for flight): learned "
        "ringdown, a threshold in noise spreads that follows the noise, the reference rule until "
        "calibrated.");
    bind_adaptive<batdeck::adaptive_static_pipeline>(
        m, "AdaptiveStaticPipeline",
        "batdeck::adaptive_static_pipeline: the self-calibrating detector with K_s 8, for a sensor "
        "on a stand or a hovering drone (finds weaker echoes, lags a moving one by ~8 frames).");

    using Dyn = batdeck::host::DynamicEchoPipeline;
    py::class_<Pipeline<Dyn>> dyn(
        m, "RuntimePipeline",
        "The echo pipeline with its shape chosen at run time (host::DynamicEchoPipeline, 16-bit "
        "state, the firmware's stages): samples, ringdown, K_s, K_f, magnitude.");
    dyn.def(py::init([](std::size_t samples, std::size_t ringdown, std::uint32_t ks,
                        std::uint32_t kf, const std::string& magnitude,
                        std::optional<float> threshold, std::optional<bool> refine,
                        std::optional<float> f_op_hz, std::optional<unsigned> odr_div,
                        std::optional<bool> cic, std::optional<float> c) {
                batdeck::host::PipelineShape shape;
                shape.samples = samples;
                shape.ringdown = ringdown;
                shape.ks = ks;
                shape.kf = kf;
                using batdeck::host::MagnitudeKind;
                const MagnitudeKind kinds[] = {MagnitudeKind::sqrtf, MagnitudeKind::exact,
                                               MagnitudeKind::alpha_max_beta_min};
                shape.magnitude =
                    kinds[require_one_of("magnitude", magnitude, {"sqrtf", "exact", "fast"})];
                if (const batdeck::ShapeStatus why = shape.validate();
                    why != batdeck::ShapeStatus::ok) {
                    throw py::value_error(batdeck::to_string(why));
                }
                auto p = std::make_unique<Pipeline<Dyn>>(shape);
                p->configure(common_args(threshold, refine, f_op_hz, odr_div, cic, c));
                return p;
            }),
            py::arg("samples") = 340, py::arg("ringdown") = 20, py::arg("ks") = 3,
            py::arg("kf") = 1, py::arg("magnitude") = "sqrtf", BATDECK_COMMON_KWARGS)
        .def("configure", &configure_common<Dyn>, BATDECK_COMMON_KWARGS, configure_doc);
    common_methods<Dyn>(dyn);

    m.def(
        "magnitude",
        [](const py::array& iq, const std::string& kind) -> py::array {
            if (kind_of(iq, iq.ndim() - 1, "magnitude") != Samples::iq) {
                throw py::type_error("magnitude: expected int16 (q, i) pairs");
            }
            const auto a = carray<std::int16_t>::ensure(iq);
            const auto n = static_cast<std::size_t>(a.size() / 2);
            const auto* s = reinterpret_cast<const IqSample*>(a.data());
            std::vector<py::ssize_t> shape(a.shape(), a.shape() + a.ndim() - 1);
            const std::size_t which = require_one_of("kind", kind, {"sqrtf", "exact", "fast"});
            if (which == 1) {
                std::vector<std::uint16_t> out(n);
                const batdeck::ExactMagnitude mag{};
                for (std::size_t k = 0; k < n; ++k) { out[k] = mag(s[k]); }
                return to_numpy(std::move(out), shape);
            }
            std::vector<float> out(n);
            if (which == 0) {
                const batdeck::SqrtfMagnitude mag{};
                for (std::size_t k = 0; k < n; ++k) { out[k] = mag(s[k]); }
            } else {
                const batdeck::AlphaMaxBetaMin mag{};
                for (std::size_t k = 0; k < n; ++k) { out[k] = mag(s[k]); }
            }
            return to_numpy(std::move(out), shape);
        },
        py::arg("iq"), py::arg("kind") = "sqrtf",
        "The I/Q magnitude stages: sqrtf (the reference, float32), exact (the driver's integer "
        "root, uint16) or fast (alpha-max-beta-min, float32), over (..., 2) int16 pairs.");
}

}  // namespace batdeck_python
