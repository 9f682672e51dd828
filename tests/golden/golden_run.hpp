// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Runs the golden sequence through the reference pipeline, the controller and the sensing loop,
/// and the adaptive sequence through the adaptive pipeline and a controller, frame by frame, and
/// reports every output as bit patterns. Shared by the generator (which
/// records the results), the host test and the bare-metal image (which compare them with the
/// committed ones). Firmware-safe: no heap, no exceptions, no double; construct it inside a
/// function (the pipelines have no constexpr constructor, and firmware runs no global
/// constructors).
///
/// Next to the expected outputs it checks on the fly that
/// - `process_portable()` (the portable loop) agrees with `process()` (the M4 or SSE2 kernel),
/// - a frame at an address that is only 2-byte aligned (the M4 kernel's fallback) agrees too.

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "batdeck/batdeck.hpp"
#include "golden_types.hpp"

namespace batdeck::golden {

inline constexpr std::size_t frame_samples = 340;
inline constexpr std::uint64_t controller_seed = 0xBA7DEC4ULL;
inline constexpr std::uint64_t clock_start_us = 1'000'000ULL;

/// A frame at an address that is 2 but not 4 modulo 4 (the M4 kernels' fallback).
template <class Sample>
struct alignas(4) Misaligned {
    std::uint16_t pad;
    Sample samples[frame_samples];
};
static_assert(offsetof(Misaligned<IqSample>, samples) % 4 == 2);
static_assert(offsetof(Misaligned<std::uint16_t>, samples) % 4 == 2);

[[nodiscard]] inline DetectionBits bits(const Detection& d) noexcept {
    return DetectionBits{static_cast<std::uint8_t>(d.status),
                         static_cast<std::uint8_t>(d.target ? 1 : 0),
                         d.index,
                         std::bit_cast<std::uint32_t>(d.refined_index),
                         std::bit_cast<std::uint32_t>(d.distance_m),
                         std::bit_cast<std::uint32_t>(d.amplitude)};
}

[[nodiscard]] inline SetpointBits bits(const control::Setpoint& s, control::OaMode mode) noexcept {
    return SetpointBits{
        std::bit_cast<std::uint32_t>(s.forward_mps), std::bit_cast<std::uint32_t>(s.lateral_mps),
        std::bit_cast<std::uint32_t>(s.yaw_rate_dps),
        static_cast<std::uint8_t>(s.hold_height ? 1 : 0), static_cast<std::uint8_t>(mode)};
}

/// A port that replays the golden frames and injects the faults of FrameInput::port_fault.
class ReplayPort {
public:
    /// The frame the next read delivers (q, i interleaved int16, `length` samples).
    void load(const std::int16_t* iq, const FrameInput& in) noexcept {
        iq_ = iq;
        in_ = in;
        now_us_ += in.advance_us;
    }

    hal::PortStatus configure(const hal::MeasurementConfig& c) noexcept {
        configured_ = c.samples == frame_samples;
        return configured_ ? hal::PortStatus::ok : hal::PortStatus::bad_config;
    }
    hal::PortStatus trigger() noexcept {
        return fault() == PortFault::trigger_error ? hal::PortStatus::bus_error
                                                   : hal::PortStatus::ok;
    }
    hal::PortStatus wait_ready(std::uint32_t /*timeout_ms*/) noexcept {
        return fault() == PortFault::timeout ? hal::PortStatus::timeout : hal::PortStatus::ok;
    }
    hal::ReadResult read(std::span<IqSample> frame) noexcept {
        if (fault() == PortFault::bus_error) { return {hal::PortStatus::bus_error, 0, 0}; }
        const std::size_t n = in_.length < frame.size() ? in_.length : frame.size();
        std::memcpy(frame.data(), iq_, n * sizeof(IqSample));
        if (fault() != PortFault::stale) { timestamp_us_ = now_us_; }
        return {hal::PortStatus::ok, static_cast<std::uint16_t>(n), timestamp_us_};
    }
    [[nodiscard]] float operating_frequency_hz() const noexcept { return 50000.0F; }
    [[nodiscard]] std::uint64_t now_us() const noexcept { return now_us_; }

private:
    [[nodiscard]] PortFault fault() const noexcept {
        return static_cast<PortFault>(in_.port_fault);
    }

    const std::int16_t* iq_ = nullptr;
    FrameInput in_{};
    std::uint64_t now_us_ = clock_start_us;
    std::uint64_t timestamp_us_ = 0;
    bool configured_ = false;
};

struct FrameResult {
    Expected outputs;
    bool portable_agrees;   ///< process_portable() gave the same detection and state
    bool unaligned_agrees;  ///< a 2-byte aligned copy of the frame gave the same too
};

class GoldenRunner {
public:
    GoldenRunner() noexcept
        : controller_(controller_seed), loop_controller_(controller_seed),
          loop_(port_, loop_pipeline_, loop_controller_, std::span<IqSample>(loop_buffer_)) {
        started_ = loop_.start(hal::MeasurementConfig{}).ok();
    }
    GoldenRunner(const GoldenRunner&) = delete;
    GoldenRunner& operator=(const GoldenRunner&) = delete;

    /// False when the sensing loop refused to start (then every loop step reports it).
    [[nodiscard]] bool started() const noexcept { return started_; }

    /// Processes the next frame of the sequence (q, i interleaved, 340 pairs).
    FrameResult step(const std::int16_t* iq, const FrameInput& in) noexcept {
        FrameResult r{};
        std::memcpy(aligned_.data(), iq, sizeof aligned_);
        std::memcpy(unaligned_.samples, iq, sizeof unaligned_.samples);
        if (in.reset != 0U) {
            pipeline_.reset();
            portable_.reset();
            unaligned_pipeline_.reset();
            loop_pipeline_.reset();
        }

        const std::span<const IqSample> frame(aligned_.data(), in.length);
        const Detection d = pipeline_.process(frame);
        const Detection p = portable_.process_portable(frame);
        const Detection u =
            unaligned_pipeline_.process(std::span<const IqSample>(unaligned_.samples, in.length));
        const float dt = std::bit_cast<float>(in.dt_bits);
        const control::Setpoint sp = controller_(d, dt);

        r.outputs.detection = bits(d);
        r.outputs.setpoint = bits(sp, controller_.mode());
        r.portable_agrees = bits(p) == r.outputs.detection && same_state(portable_);
        r.unaligned_agrees = bits(u) == r.outputs.detection && same_state(unaligned_pipeline_);

        port_.load(iq, in);
        const hal::LoopStep s = loop_.step();
        r.outputs.loop = LoopBits{static_cast<std::uint8_t>(s.port),
                                  static_cast<std::uint8_t>(s.stale ? 1 : 0),
                                  bits(s.detection),
                                  bits(s.setpoint, s.mode),
                                  std::bit_cast<std::uint32_t>(s.dt_s),
                                  static_cast<std::uint32_t>(s.timestamp_us & 0xFFFFFFFFULL)};
        return r;
    }

private:
    [[nodiscard]] bool same_state(const reference_pipeline& other) const noexcept {
        const auto a = pipeline_.filtered_values();
        const auto b = other.filtered_values();
        for (std::size_t k = 0; k < a.size(); ++k) {
            if (a[k] != b[k]) { return false; }
        }
        return true;
    }

    reference_pipeline pipeline_;
    reference_pipeline portable_;
    reference_pipeline unaligned_pipeline_;
    reference_pipeline loop_pipeline_;
    control::OaController controller_;
    control::OaController loop_controller_;
    ReplayPort port_;
    alignas(4) std::array<IqSample, frame_samples> aligned_{};
    Misaligned<IqSample> unaligned_{};  // the same frame, 2-byte aligned
    alignas(4) std::array<IqSample, frame_samples> loop_buffer_{};
    hal::SensingLoop<ReplayPort, reference_pipeline> loop_;
    bool started_ = false;
};

/// FNV-1a over everything the adaptive pipeline keeps between frames: filter state, ringdown
/// template, its frame count and its half, band peaks, their frame counts and the next half,
/// the learned levels.
[[nodiscard]] inline std::uint32_t state_hash(const adaptive_pipeline& p) noexcept {
    std::uint32_t h = 2166136261U;
    const auto add16 = [&h](std::uint32_t v) noexcept {
        for (int b = 0; b < 2; ++b) { h = (h ^ ((v >> (8 * b)) & 0xFFU)) * 16777619U; }
    };
    for (const Mag16 y : p.filtered_values()) { add16(y); }
    for (const IqSample t : p.ringdown_template().values()) {
        add16(static_cast<std::uint16_t>(t.q));
        add16(static_cast<std::uint16_t>(t.i));
    }
    add16(p.ringdown_template().frames());
    add16(p.ringdown_template().phase());
    for (std::size_t b = 0; b < p.noise_peaks().bands; ++b) {
        add16(p.noise_peaks().peak(b));
        add16(p.noise_peaks().frames(b));
    }
    add16(p.noise_peaks().phase());
    // the learned level L and spread S (Mag16 half-LSB steps: x 2 is exact)
    add16(static_cast<std::uint32_t>(p.noise_level() * 2.0F));
    add16(static_cast<std::uint32_t>(p.noise_spread() * 2.0F));
    return h;
}

struct AdaptiveFrameResult {
    AdaptiveExpected outputs;
    bool portable_agrees;   ///< process_portable() gave the same detection and state
    bool unaligned_agrees;  ///< a 2-byte aligned copy of the frame gave the same too
};

/// The adaptive pipeline + controller over the adaptive sequence: process() (the kernels where
/// they apply), process_portable() and a 2-byte aligned copy side by side.
class AdaptiveGoldenRunner {
public:
    AdaptiveGoldenRunner() noexcept : controller_(controller_seed) {}
    AdaptiveGoldenRunner(const AdaptiveGoldenRunner&) = delete;
    AdaptiveGoldenRunner& operator=(const AdaptiveGoldenRunner&) = delete;

    AdaptiveFrameResult step(const std::int16_t* iq, const AdaptiveInput& in) noexcept {
        AdaptiveFrameResult r{};
        std::memcpy(aligned_.data(), iq, sizeof aligned_);
        std::memcpy(unaligned_.samples, iq, sizeof unaligned_.samples);
        adaptive_pipeline* const all[] = {&pipeline_, &portable_, &unaligned_pipeline_};
        for (adaptive_pipeline* p : all) {
            if (in.reset != 0U) { p->reset(); }
            apply(*p, static_cast<AdaptiveAction>(in.action));
        }

        Detection d{};
        Detection p{};
        Detection u{};
        if (static_cast<AdaptiveAction>(in.action) == AdaptiveAction::amplitudes) {
            const ExactMagnitude magnitude{};
            for (std::size_t k = 0; k < frame_samples; ++k) {
                amplitudes_[k] = magnitude(aligned_[k]);
            }
            const std::span<const std::uint16_t> amp(amplitudes_.data(), in.length);
            d = pipeline_.process(amp);
            p = portable_.process(amp);
            u = unaligned_pipeline_.process(amp);
        } else {
            d = pipeline_.process(std::span<const IqSample>(aligned_.data(), in.length));
            p = portable_.process_portable(std::span<const IqSample>(aligned_.data(), in.length));
            u = unaligned_pipeline_.process(
                std::span<const IqSample>(unaligned_.samples, in.length));
        }
        const control::Setpoint sp = controller_(d, std::bit_cast<float>(in.dt_bits));

        const std::uint32_t hash = state_hash(pipeline_);
        r.outputs.detection = bits(d);
        r.outputs.setpoint = bits(sp, controller_.mode());
        r.outputs.state_hash = hash;
        r.outputs.calibrated = pipeline_.ringdown_calibrated() ? 1U : 0U;
        r.outputs.mask = static_cast<std::uint8_t>(pipeline_.mask());
        r.outputs.ringdown_end = static_cast<std::uint16_t>(pipeline_.ringdown_end());
        r.portable_agrees = bits(p) == r.outputs.detection && state_hash(portable_) == hash;
        r.unaligned_agrees =
            bits(u) == r.outputs.detection && state_hash(unaligned_pipeline_) == hash;
        return r;
    }

private:
    static void apply(adaptive_pipeline& p, AdaptiveAction a) noexcept {
        switch (a) {
            case AdaptiveAction::reconfigure: {
                AdaptiveSettings s;
                s.peak_spreads = 1.6F;
                s.cfar_spreads = 2.5F;
                s.min_threshold = 2500.0F;
                (void)p.configure(s);
                break;
            }
            case AdaptiveAction::set_threshold: (void)p.set_threshold(7000.0F); break;
            case AdaptiveAction::defaults:
                (void)p.configure(PipelineSettings{});
                (void)p.configure(AdaptiveSettings{});
                break;
            default: break;
        }
    }

    adaptive_pipeline pipeline_;
    adaptive_pipeline portable_;
    adaptive_pipeline unaligned_pipeline_;
    control::OaController controller_;
    alignas(4) std::array<IqSample, frame_samples> aligned_{};
    Misaligned<IqSample> unaligned_{};
    alignas(4) std::array<std::uint16_t, frame_samples> amplitudes_{};
};

/// FNV-1a of a Mag16 filter state.
[[nodiscard]] inline std::uint32_t filter_hash(std::span<const Mag16> values) noexcept {
    std::uint32_t h = 2166136261U;
    for (const Mag16 v : values) {
        h = (h ^ (v & 0xFFU)) * 16777619U;
        h = (h ^ (v >> 8U)) * 16777619U;
    }
    return h;
}

struct AmplitudeFrameResult {
    AmplitudeExpected outputs;
    bool portable_agrees;   ///< process_portable() gave the same detection and state
    bool unaligned_agrees;  ///< a 2-byte aligned copy of the frame gave the same too
};

/// The amplitude sequence through the reference pipeline (its kernel, its portable loop and a
/// 2-byte aligned copy side by side) and a controller. Other pipelines that take amplitudes run
/// here too, on the same frames, each with its fields in `AmplitudeExpected`.
class AmplitudeGoldenRunner {
public:
    AmplitudeGoldenRunner() noexcept : controller_(controller_seed) {}
    AmplitudeGoldenRunner(const AmplitudeGoldenRunner&) = delete;
    AmplitudeGoldenRunner& operator=(const AmplitudeGoldenRunner&) = delete;

    AmplitudeFrameResult step(const std::uint16_t* amplitudes, const AmplitudeInput& in) noexcept {
        AmplitudeFrameResult r{};
        std::memcpy(aligned_.data(), amplitudes, sizeof aligned_);
        std::memcpy(unaligned_.samples, amplitudes, sizeof unaligned_.samples);
        if (in.reset != 0U) {
            reference_.reset();
            portable_.reset();
            unaligned_reference_.reset();
            adaptive_.reset();
            unaligned_adaptive_.reset();
        }
        const std::span<const std::uint16_t> frame(aligned_.data(), in.length);
        const Detection d = reference_.process(frame);
        const Detection p = portable_.process_portable(frame);
        const Detection u = unaligned_reference_.process(
            std::span<const std::uint16_t>(unaligned_.samples, in.length));
        const control::Setpoint sp = controller_(d, std::bit_cast<float>(in.dt_bits));
        // The adaptive pipeline calibrates on these frames (a wall in view from the first):
        // its kernels on the aligned frame, its portable loops on the 2-byte aligned copy.
        const Detection a = adaptive_.process(frame);
        const Detection au = unaligned_adaptive_.process(
            std::span<const std::uint16_t>(unaligned_.samples, in.length));
        r.outputs.adaptive = bits(a);
        r.outputs.adaptive_state = state_hash(adaptive_);

        const std::uint32_t hash = filter_hash(reference_.tracked_values());
        r.outputs.reference = bits(d);
        r.outputs.setpoint = bits(sp, controller_.mode());
        r.outputs.reference_state = hash;
        r.portable_agrees =
            bits(p) == r.outputs.reference && filter_hash(portable_.tracked_values()) == hash;
        r.unaligned_agrees = bits(u) == r.outputs.reference &&
                             filter_hash(unaligned_reference_.tracked_values()) == hash &&
                             bits(au) == r.outputs.adaptive &&
                             state_hash(unaligned_adaptive_) == r.outputs.adaptive_state;
        return r;
    }

private:
    reference_pipeline reference_;
    reference_pipeline portable_;
    reference_pipeline unaligned_reference_;
    adaptive_pipeline adaptive_;
    adaptive_pipeline unaligned_adaptive_;
    control::OaController controller_;
    alignas(4) std::array<std::uint16_t, frame_samples> aligned_{};
    Misaligned<std::uint16_t> unaligned_{};
};

}  // namespace batdeck::golden
