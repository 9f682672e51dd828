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
#include <type_traits>
#include <utility>
#include <vector>

#include <batdeck/batdeck.hpp>
#include <batdeck/dsp/adaptive_pipeline.hpp>
#include <batdeck/host/dynamic_pipeline.hpp>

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
        if (odr_div) {
            if (!batdeck::odr_divider_from(*odr_div, s.geometry.odr)) {
                throw py::value_error("odr_div must be 2, 4 or 8");
            }
        }
        if (cic_correction) { s.geometry.cic_correction = *cic_correction; }
        if (speed_of_sound_mps) { s.geometry.speed_of_sound_mps = *speed_of_sound_mps; }
        return s;
    }
};

struct AdaptiveArgs {
    std::optional<float> peak_spreads;
    std::optional<float> cfar_spreads;
    std::optional<float> min_threshold;
    std::optional<std::uint16_t> calibration_frames;
    std::optional<std::uint8_t> floor_frames;
    std::optional<std::uint16_t> min_mask;

    [[nodiscard]] bool any() const {
        return peak_spreads || cfar_spreads || min_threshold || calibration_frames ||
               floor_frames || min_mask;
    }
    [[nodiscard]] batdeck::AdaptiveSettings applied(batdeck::AdaptiveSettings a) const {
        if (peak_spreads) { a.peak_spreads = *peak_spreads; }
        if (cfar_spreads) { a.cfar_spreads = *cfar_spreads; }
        if (min_threshold) { a.min_threshold = *min_threshold; }
        if (calibration_frames) { a.calibration_frames = *calibration_frames; }
        if (floor_frames) { a.floor_frames = *floor_frames; }
        if (min_mask) { a.min_mask = *min_mask; }
        return a;
    }
};

void check(batdeck::ConfigStatus s) {
    if (s != batdeck::ConfigStatus::ok) { throw py::value_error(batdeck::to_string(s)); }
}

// The per-frame outputs of a whole recording, filled without the GIL.
struct Outputs {
    std::vector<std::uint8_t> status;
    std::vector<std::uint8_t> target;
    std::vector<std::uint16_t> index;
    std::vector<float> refined_index;
    std::vector<float> distance_m;
    std::vector<float> amplitude;
    std::vector<float> filtered;   // frames x N, when kept
    std::vector<float> threshold;  // frames x N, when kept

    void add(const Detection& d) {
        status.push_back(static_cast<std::uint8_t>(d.status));
        target.push_back(d.target ? 1U : 0U);
        index.push_back(d.index);
        refined_index.push_back(d.refined_index);
        distance_m.push_back(d.distance_m);
        amplitude.push_back(d.amplitude);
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

    Detection process_one(const py::array& frame) {
        switch (kind_of(frame, 1, "process")) {
            case Samples::iq: {
                const auto a = carray<std::int16_t>::ensure(frame);
                const std::span<const IqSample> s(reinterpret_cast<const IqSample*>(a.data()),
                                                  static_cast<std::size_t>(a.shape(0)));
                py::gil_scoped_release release;
                return p_.process(s);
            }
            case Samples::amplitudes: {
                const auto a = carray<std::uint16_t>::ensure(frame);
                const std::span<const std::uint16_t> s(a.data(),
                                                       static_cast<std::size_t>(a.shape(0)));
                py::gil_scoped_release release;
                return p_.process(s);
            }
            case Samples::magnitudes: break;
        }
        if constexpr (requires(P & p, std::span<const float> f) { p.process(f); }) {
            const auto a = carray<float>::ensure(frame);
            const std::span<const float> s(a.data(), static_cast<std::size_t>(a.shape(0)));
            py::gil_scoped_release release;
            return p_.process(s);
        } else {
            throw py::type_error("this pipeline takes I/Q (int16) or amplitudes (uint16)");
        }
    }

    py::dict process_recording(const py::array& frames, bool keep_filtered) {
        const Samples kind = kind_of(frames, 2, "process_recording");
        py::array owned;  // keeps the C-contiguous frames (a view when they already were)
        const void* data = nullptr;
        switch (kind) {
            case Samples::iq: owned = carray<std::int16_t>::ensure(frames); break;
            case Samples::amplitudes: owned = carray<std::uint16_t>::ensure(frames); break;
            case Samples::magnitudes:
                if constexpr (!requires(P & p, std::span<const float> f) { p.process(f); }) {
                    throw py::type_error("this pipeline takes I/Q (int16) or amplitudes (uint16)");
                }
                owned = carray<float>::ensure(frames);
                break;
        }
        data = owned.data();
        const auto count = static_cast<std::size_t>(owned.shape(0));
        const auto n = static_cast<std::size_t>(owned.shape(1));
        Outputs out;
        {
            py::gil_scoped_release release;
            out.status.reserve(count);
            out.target.reserve(count);
            out.index.reserve(count);
            out.refined_index.reserve(count);
            out.distance_m.reserve(count);
            out.amplitude.reserve(count);
            if (keep_filtered) {
                out.filtered.reserve(count * samples());
                out.threshold.reserve(count * samples());
            }
            for (std::size_t f = 0; f < count; ++f) {
                Detection d;
                switch (kind) {
                    case Samples::iq:
                        d = p_.process(std::span<const IqSample>(
                            static_cast<const IqSample*>(data) + f * n, n));
                        break;
                    case Samples::amplitudes:
                        d = p_.process(std::span<const std::uint16_t>(
                            static_cast<const std::uint16_t*>(data) + f * n, n));
                        break;
                    case Samples::magnitudes:
                        if constexpr (requires(P & p, std::span<const float> s) { p.process(s); }) {
                            d = p_.process(
                                std::span<const float>(static_cast<const float*>(data) + f * n, n));
                        }
                        break;
                }
                out.add(d);
                if (keep_filtered) {
                    for (std::size_t k = 0; k < samples(); ++k) {
                        // a rejected frame touched no state: NaN, not the previous frame's values
                        out.filtered.push_back(d.valid() ? p_.filtered(k) : std::nanf(""));
                        out.threshold.push_back(d.valid() ? threshold(k) : std::nanf(""));
                    }
                }
            }
        }
        py::dict r;
        const auto frames_n = static_cast<py::ssize_t>(count);
        r["status"] = to_numpy(std::move(out.status), {frames_n});
        r["target"] = to_numpy_bool(std::move(out.target), {frames_n});
        r["index"] = to_numpy(std::move(out.index), {frames_n});
        r["refined_index"] = to_numpy(std::move(out.refined_index), {frames_n});
        r["distance_m"] = to_numpy(std::move(out.distance_m), {frames_n});
        r["amplitude"] = to_numpy(std::move(out.amplitude), {frames_n});
        if (keep_filtered) {
            const auto s = static_cast<py::ssize_t>(samples());
            r["filtered"] = to_numpy(std::move(out.filtered), {frames_n, s});
            r["threshold"] = to_numpy(std::move(out.threshold), {frames_n, s});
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

#define BATDECK_COMMON_KWARGS                                                                      \
    py::arg("threshold") = py::none(), py::arg("refine") = py::none(),                             \
    py::arg("f_op_hz") = py::none(), py::arg("odr_div") = py::none(),                              \
    py::arg("cic_correction") = py::none(), py::arg("speed_of_sound_mps") = py::none()
#define BATDECK_ADAPTIVE_KWARGS                                                                    \
    py::arg("peak_spreads") = py::none(), py::arg("cfar_spreads") = py::none(),                    \
    py::arg("min_threshold") = py::none(), py::arg("calibration_frames") = py::none(),             \
    py::arg("floor_frames") = py::none(), py::arg("min_mask") = py::none()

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
    "(NaN for a rejected frame, which touches no state).";

template <class P, class Class>
void common_methods(Class& c) {
    c.def("process", &Pipeline<P>::process_one, py::arg("frame"), process_doc)
        .def("process_recording", &Pipeline<P>::process_recording, py::arg("frames"),
             py::arg("keep_filtered") = false, recording_doc)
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
            py::arg("lsb"), "Changes only the threshold (LSB).")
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
            "settings",
            [](const Pipeline<P>& p) {
                const batdeck::PipelineSettings& s = p.get().settings();
                py::dict d;
                d["threshold"] = s.threshold;
                d["refine"] = s.refine;
                d["f_op_hz"] = s.geometry.f_op_hz;
                d["odr_div"] = batdeck::divisor(s.geometry.odr);
                d["cic_correction"] = s.geometry.cic_correction;
                d["speed_of_sound_mps"] = s.geometry.speed_of_sound_mps;
                return d;
            },
            "The pipeline's settings (threshold, refine, geometry) as a dict.");
}

}  // namespace

void bind_pipelines(py::module_& m) {
    py::enum_<batdeck::FrameStatus>(m, "FrameStatus", "Why a frame was rejected (ok: processed).")
        .value("ok", batdeck::FrameStatus::ok)
        .value("wrong_length", batdeck::FrameStatus::wrong_length)
        .value("all_zero", batdeck::FrameStatus::all_zero)
        .value("saturated", batdeck::FrameStatus::saturated)
        .value("non_finite", batdeck::FrameStatus::non_finite)
        .value("missing", batdeck::FrameStatus::missing);

    py::class_<Detection>(m, "Detection", "What one measurement says about the closest obstacle.")
        .def(py::init<>())
        .def_readonly("status", &Detection::status,
                      "FrameStatus: ok, or why the frame was rejected (no fresh data).")
        .def_readonly("target", &Detection::target,
                      "Something crossed the threshold after the ringdown mask (else free "
                      "range up to the end of the frame).")
        .def_readonly("index", &Detection::index,
                      "First sample whose filtered magnitude exceeds the threshold.")
        .def_readonly("refined_index", &Detection::refined_index,
                      "Fractional index of the threshold crossing (linear interpolation).")
        .def_readonly("distance_m", &Detection::distance_m,
                      "One-way distance of the index (or of refined_index with refine=True), "
                      "metres, CIC delay removed; 0 without a target.")
        .def_readonly("amplitude", &Detection::amplitude,
                      "Filtered magnitude at the index, sensor LSB.")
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
        .def(
            "configure",
            [](Pipeline<Ref>& p, std::optional<float> threshold, std::optional<bool> refine,
               std::optional<float> f_op_hz, std::optional<unsigned> odr_div,
               std::optional<bool> cic, std::optional<float> c) {
                p.configure(common_args(threshold, refine, f_op_hz, odr_div, cic, c));
            },
            BATDECK_COMMON_KWARGS, "Changes the given settings; refused ones raise ValueError.")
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

    using Ada = batdeck::adaptive_pipeline;
    py::class_<Pipeline<Ada>> ada(
        m, "AdaptivePipeline",
        "The self-calibrating detector, batdeck::adaptive_pipeline: learned ringdown, a threshold "
        "that follows the noise, the reference rule until calibrated.");
    const auto ada_configure = [](Pipeline<Ada>& p, const CommonArgs& c, const AdaptiveArgs& a) {
        p.configure(c);
        if (a.any()) { check(p.get().configure(a.applied(p.get().adaptive_settings()))); }
    };
    ada.def(py::init([ada_configure](std::optional<float> threshold, std::optional<bool> refine,
                                     std::optional<float> f_op_hz, std::optional<unsigned> odr_div,
                                     std::optional<bool> cic, std::optional<float> c,
                                     std::optional<float> peak_spreads,
                                     std::optional<float> cfar_spreads,
                                     std::optional<float> min_threshold,
                                     std::optional<std::uint16_t> calibration_frames,
                                     std::optional<std::uint8_t> floor_frames,
                                     std::optional<std::uint16_t> min_mask) {
                auto p = std::make_unique<Pipeline<Ada>>();
                ada_configure(*p, common_args(threshold, refine, f_op_hz, odr_div, cic, c),
                              AdaptiveArgs{peak_spreads, cfar_spreads, min_threshold,
                                           calibration_frames, floor_frames, min_mask});
                return p;
            }),
            BATDECK_COMMON_KWARGS, BATDECK_ADAPTIVE_KWARGS)
        .def(
            "configure",
            [ada_configure](
                Pipeline<Ada>& p, std::optional<float> threshold, std::optional<bool> refine,
                std::optional<float> f_op_hz, std::optional<unsigned> odr_div,
                std::optional<bool> cic, std::optional<float> c, std::optional<float> peak_spreads,
                std::optional<float> cfar_spreads, std::optional<float> min_threshold,
                std::optional<std::uint16_t> calibration_frames,
                std::optional<std::uint8_t> floor_frames, std::optional<std::uint16_t> min_mask) {
                ada_configure(p, common_args(threshold, refine, f_op_hz, odr_div, cic, c),
                              AdaptiveArgs{peak_spreads, cfar_spreads, min_threshold,
                                           calibration_frames, floor_frames, min_mask});
            },
            BATDECK_COMMON_KWARGS, BATDECK_ADAPTIVE_KWARGS,
            "Changes the given settings (the pipeline's, then the detector's, as two configure "
            "calls in C++); refused ones raise ValueError.")
        .def_property_readonly(
            "ringdown_calibrated",
            [](const Pipeline<Ada>& p) { return p.get().ringdown_calibrated(); },
            "The ringdown template has learned from its calibration frames.")
        .def_property_readonly(
            "ringdown_end", [](const Pipeline<Ada>& p) { return p.get().ringdown_end(); },
            "Sample where the learned ringdown sinks below the threshold (R until calibrated).")
        .def_property_readonly(
            "mask", [](const Pipeline<Ada>& p) { return p.get().mask(); },
            "First sample that can be detected: min_mask once calibrated, R before.")
        .def(
            "band_calibrated",
            [](const Pipeline<Ada>& p, std::size_t i) { return p.get().band_calibrated(i); },
            py::arg("sample"),
            "The noise band of this sample has learned from floor_frames target-free frames.")
        .def_property_readonly(
            "adaptive_settings",
            [](const Pipeline<Ada>& p) {
                const batdeck::AdaptiveSettings& a = p.get().adaptive_settings();
                py::dict d;
                d["peak_spreads"] = a.peak_spreads;
                d["cfar_spreads"] = a.cfar_spreads;
                d["min_threshold"] = a.min_threshold;
                d["calibration_frames"] = a.calibration_frames;
                d["floor_frames"] = a.floor_frames;
                d["min_mask"] = a.min_mask;
                return d;
            },
            "The adaptive detector's own settings as a dict.");
    common_methods<Ada>(ada);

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
                if (magnitude == "exact") {
                    shape.magnitude = batdeck::host::MagnitudeKind::exact;
                } else if (magnitude == "fast") {
                    shape.magnitude = batdeck::host::MagnitudeKind::alpha_max_beta_min;
                } else if (magnitude != "sqrtf") {
                    throw py::value_error("magnitude must be sqrtf, exact or fast");
                }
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
        .def(
            "configure",
            [](Pipeline<Dyn>& p, std::optional<float> threshold, std::optional<bool> refine,
               std::optional<float> f_op_hz, std::optional<unsigned> odr_div,
               std::optional<bool> cic, std::optional<float> c) {
                p.configure(common_args(threshold, refine, f_op_hz, odr_div, cic, c));
            },
            BATDECK_COMMON_KWARGS, "Changes the given settings; refused ones raise ValueError.");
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
            if (kind == "exact") {
                std::vector<std::uint16_t> out(n);
                const batdeck::ExactMagnitude mag{};
                for (std::size_t k = 0; k < n; ++k) { out[k] = mag(s[k]); }
                return to_numpy(std::move(out), shape);
            }
            std::vector<float> out(n);
            if (kind == "sqrtf") {
                const batdeck::SqrtfMagnitude mag{};
                for (std::size_t k = 0; k < n; ++k) { out[k] = mag(s[k]); }
            } else if (kind == "fast") {
                const batdeck::AlphaMaxBetaMin mag{};
                for (std::size_t k = 0; k < n; ++k) { out[k] = mag(s[k]); }
            } else {
                throw py::value_error("kind must be sqrtf, exact or fast");
            }
            return to_numpy(std::move(out), shape);
        },
        py::arg("iq"), py::arg("kind") = "sqrtf",
        "The I/Q magnitude stages: sqrtf (the reference, float32), exact (the driver's integer "
        "root, uint16) or fast (alpha-max-beta-min, float32), over (..., 2) int16 pairs.");
}

}  // namespace batdeck_python
