// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The signal chain composed at compile time (paper: "OA Algorithm Implementation"):
/// I/Q -> magnitude -> fast-time box (K_f) -> slow-time EMA (K_s) -> ringdown mask ->
/// first-peak ranging -> one-way distance.
///
/// One object holds the whole state; `sizeof` is its RAM cost. `process` takes a frame of
/// I/Q samples, of on-sensor amplitudes (uint16, SonicLib's CH_OUTPUT_AMP) or of float
/// magnitudes, and returns a Detection. A frame that cannot be trusted (wrong length, all
/// zero, saturated, NaN) is rejected before it touches any state.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include "batdeck/core/detection.hpp"
#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/status.hpp"
#include "batdeck/core/units.hpp"
#include "batdeck/dsp/box.hpp"
#include "batdeck/dsp/ema.hpp"
#include "batdeck/dsp/first_peak.hpp"
#include "batdeck/dsp/frame_checks.hpp"
#include "batdeck/dsp/kernels/reference.hpp"
#include "batdeck/dsp/magnitude.hpp"
#include "batdeck/dsp/pipeline_settings.hpp"
#include "batdeck/dsp/pipeline_shape.hpp"
#include "batdeck/dsp/ringdown.hpp"

namespace batdeck {

/// The echo pipeline. Template parameters in the order every pipeline uses (N, K_s, R, then
/// its own):
/// \tparam N          samples per measurement (ICU-30201: at most 340)
/// \tparam Ks         slow-time EMA length (1 = off)
/// \tparam R          ringdown mask in samples
/// \tparam Kf         fast-time box length (1 = off)
/// \tparam Magnitude  I/Q -> magnitude stage (`SqrtfMagnitude`, `ExactMagnitude`, `AlphaMaxBetaMin`)
/// \tparam Value      number type of the filters: `Mag16` (16-bit state, firmware) or `float`
template <std::size_t N, std::size_t Ks = 3, std::size_t R = paper_ringdown_samples,
          std::size_t Kf = 1, class Magnitude = SqrtfMagnitude, class Value = Mag16>
class EchoPipeline {
    static_assert(N >= 2 && N <= 4096, "EchoPipeline: N (samples per frame) must be in 2 .. 4096");
    static_assert(R < N,
                  "EchoPipeline: the ringdown mask R must be shorter than the frame (R < N)");
    static_assert(Ks >= 1, "EchoPipeline: K_s must be at least 1 (1 = no slow-time filter)");
    static_assert(Kf >= 1, "EchoPipeline: K_f must be at least 1 (1 = no fast-time filter)");
    static_assert(Kf <= N, "EchoPipeline: K_f cannot exceed the frame length N");
    static_assert(std::is_same_v<Value, Mag16> || std::is_same_v<Value, float>,
                  "EchoPipeline: Value must be batdeck::Mag16 or float");
    static_assert(std::is_invocable_v<const Magnitude&, IqSample>,
                  "EchoPipeline: Magnitude must be callable with an IqSample");

public:
    using value_type = Value;                            ///< the filters' number type
    using magnitude_type = Magnitude;                    ///< the I/Q -> magnitude stage
    static constexpr std::size_t samples = N;            ///< samples per frame
    static constexpr std::size_t ringdown = R;           ///< ringdown mask, samples
    static constexpr std::size_t slow_time_length = Ks;  ///< K_s (1 = off)
    static constexpr std::size_t fast_time_length = Kf;  ///< K_f (1 = off)
    /// Samples after the mask: the ones with filter state.
    static constexpr std::size_t tracked = N - R;
    /// First sample whose magnitude is computed (the box needs K_f - 1 samples of history).
    static constexpr std::size_t first_computed = R >= Kf - 1 ? R - (Kf - 1) : 0;
    /// Largest threshold the value type can exceed, in LSB.
    static constexpr float full_scale = std::is_same_v<Value, Mag16> ? mag16_full_scale : 3.0e38F;

    /// constexpr: a pipeline at namespace scope can be `constinit` (the Crazyflie runs no
    /// global constructors).
    constexpr EchoPipeline() noexcept : ranger_{threshold_as<Value>(settings_.threshold)} {}

    /// N: process() accepts frames of exactly this many samples.
    [[nodiscard]] static constexpr std::size_t sample_count() noexcept { return N; }
    /// R, samples.
    [[nodiscard]] static constexpr std::size_t ringdown_samples() noexcept { return R; }
    /// The template arguments as a PipelineShape (what the host's runtime pipeline takes).
    [[nodiscard]] static constexpr PipelineShape shape() noexcept {
        return {N, R, static_cast<std::uint32_t>(Ks), static_cast<std::uint32_t>(Kf),
                magnitude_kind_of<Magnitude>};
    }

    /// Applies new settings; on error keeps the previous ones and says why.
    [[nodiscard]] constexpr ConfigStatus configure(const PipelineSettings& s) noexcept {
        const ConfigStatus status = s.validate(full_scale);
        if (status == ConfigStatus::ok) { apply(s); }
        return status;
    }
    /// The settings in use.
    [[nodiscard]] const PipelineSettings& settings() const noexcept { return settings_; }
    /// Changes only the threshold (LSB), keeping the geometry a SensingLoop set from the
    /// sensor's calibrated f_op.
    [[nodiscard]] constexpr ConfigStatus set_threshold(float threshold_lsb) noexcept {
        PipelineSettings s = settings_;
        s.threshold = threshold_lsb;
        return configure(s);
    }

    /// Forgets the slow-time history; the next frame seeds the filter again.
    constexpr void reset() noexcept { ema_.reset(); }

    /// One measurement of I/Q samples (SonicLib order).
    Detection process(std::span<const IqSample> frame) noexcept {
        if (const FrameStatus s = check_frame(frame, N, R); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        const Magnitude magnitude{};
        return run([&](std::size_t i) noexcept { return to_value(magnitude(frame[i])); },
                   [&]() noexcept { return try_kernel(frame.data()); });
    }

    /// The same as `process(frame)` on the portable per-sample loop, never a SIMD kernel:
    /// the reference the kernels are tested against, and what the M4 runs.
    Detection process_portable(std::span<const IqSample> frame) noexcept {
        if (const FrameStatus s = check_frame(frame, N, R); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        const Magnitude magnitude{};
        return run([&](std::size_t i) noexcept { return to_value(magnitude(frame[i])); },
                   []() noexcept { return no_kernel; });
    }

    /// One measurement of on-sensor amplitudes (uint16 per sample, e.g. CH_OUTPUT_AMP logs).
    Detection process(std::span<const std::uint16_t> amplitudes) noexcept {
        if (const FrameStatus s = check_frame(amplitudes, N, R); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        return run([&](std::size_t i) noexcept { return to_value(amplitudes[i]); },
                   [&]() noexcept { return try_kernel(amplitudes.data()); });
    }

    /// The same as `process(amplitudes)` on the portable per-sample loop, never a kernel.
    Detection process_portable(std::span<const std::uint16_t> amplitudes) noexcept {
        if (const FrameStatus s = check_frame(amplitudes, N, R); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        return run([&](std::size_t i) noexcept { return to_value(amplitudes[i]); },
                   []() noexcept { return no_kernel; });
    }

    /// One measurement of float magnitudes in LSB (host tools, simulators).
    Detection process(std::span<const float> magnitudes) noexcept {
        if (const FrameStatus s = check_frame(magnitudes, N); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        return run([&](std::size_t i) noexcept { return to_value(magnitudes[i]); },
                   []() noexcept { return no_kernel; });
    }

    /// Filtered magnitude (LSB) of sample i after the latest frame; 0 inside the mask.
    [[nodiscard]] constexpr float filtered(std::size_t i) const noexcept {
        return i < R || i >= N ? 0.0F : value_to_lsb(ema_.values()[i - R]);
    }
    /// The latest filtered frame, all N samples (0 inside the mask).
    [[nodiscard]] constexpr FilteredFrame<Value> filtered_values() const noexcept {
        return {ema_.values(), R};
    }
    /// The filter state itself: samples R .. N-1 of the latest filtered frame.
    [[nodiscard]] constexpr std::span<const Value, tracked> tracked_values() const noexcept {
        return ema_.values();
    }

private:
    // Sentinel returned by the kernel hook when no kernel ran.
    static constexpr std::size_t no_kernel = kernels::not_run;

    template <class In>
    static Value to_value(In x) noexcept {
        if constexpr (std::is_same_v<Value, Mag16>) {
            if constexpr (std::is_floating_point_v<In>) {
                return to_mag16(static_cast<float>(x));
            } else {
                return to_mag16(static_cast<std::uint32_t>(x));
            }
        } else {
            return static_cast<float>(x);
        }
    }

    constexpr void apply(const PipelineSettings& s) noexcept {
        settings_ = s;
        ranger_.threshold = threshold_as<Value>(s.threshold);
    }

    // The kernels of the reference shape (dsp/kernels/reference.hpp decides which one runs).
    std::size_t try_kernel(const IqSample* frame) noexcept {
        if constexpr (std::is_same_v<Value, Mag16> && std::is_same_v<Magnitude, SqrtfMagnitude> &&
                      Kf == 1) {
            return kernels::reference_iq<Ks, tracked>(frame + R, ema_.data(), ema_.seeded(),
                                                      ranger_.threshold);
        } else {
            (void)frame;
            return no_kernel;
        }
    }
    std::size_t try_kernel(const std::uint16_t* amplitudes) noexcept {
        if constexpr (std::is_same_v<Value, Mag16> && Kf == 1) {
            return kernels::reference_amplitudes<Ks, tracked>(amplitudes + R, ema_.data(),
                                                              ema_.seeded(), ranger_.threshold);
        } else {
            (void)amplitudes;
            return no_kernel;
        }
    }

    template <bool Seeded, class Source>
    std::size_t filter(Source& source) noexcept {
        box_.reset();
        for (std::size_t i = first_computed; i < R; ++i) { (void)box_(source(i)); }
        std::size_t first = no_crossing;
        for (std::size_t i = R; i < N; ++i) {
            const Value b = box_(source(i));
            const Value y = Seeded ? ema_.update(i - R, b) : ema_.seed(i - R, b);
            if (ranger_.crosses(y) && first == no_crossing) { first = i - R; }
        }
        return first;
    }

    template <class Source, class Kernel>
    [[gnu::always_inline]] Detection run(Source&& source, Kernel&& kernel) noexcept {
        std::size_t first = kernel();
        if (first == no_kernel) {
            first = ema_.seeded() ? filter<true>(source) : filter<false>(source);
        }
        ema_.end_frame();
        return detection(first);
    }

    // Inlined into each process(): shared out of line it costs a call per frame.
    [[gnu::always_inline]] Detection detection(std::size_t first) const noexcept {
        return crossing_detection<Value>(ema_.values(), first, R, ranger_.threshold, settings_);
    }

    PipelineSettings settings_{};
    FirstPeakRanger<Value> ranger_{};
    [[no_unique_address]] FastTimeBox<Value, Kf> box_{};
    // 4-byte aligned (the state array is its first member): the Cortex-M4 kernels read and write
    // it as 32-bit words (LDRD/STRD, LDM/STM) and fall back to their one-sample loops on halfword
    // alignment.
    alignas(4) SlowTimeEma<Value, tracked, Ks> ema_{};
};

/// The paper's chain: single-precision magnitude, K_f = 1, K_s = 3, 20-sample ringdown mask,
/// threshold 6000, 340 samples at N = 4, with 16-bit state.
using reference_pipeline = EchoPipeline<340, 3, paper_ringdown_samples, 1, SqrtfMagnitude, Mag16>;

/// The same chain with float state, for host studies that want the unquantised filter output.
using reference_float_pipeline =
    EchoPipeline<340, 3, paper_ringdown_samples, 1, SqrtfMagnitude, float>;

}  // namespace batdeck
