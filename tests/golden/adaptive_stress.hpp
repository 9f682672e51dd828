// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The adaptive pipeline's kernels against its portable loops on generated measurements: the
/// synthetic world of the golden sequence with random scenes (echoes anywhere, inside the old
/// mask and the template window, bursts, full-scale and -32768 samples, clipped stretches), and
/// random resets, settings changes, on-sensor amplitude frames and rejected frames. Each frame
/// goes to two pipelines, `process()` (kernels where they apply) and `process_portable()` (or,
/// for amplitudes, the portable loop of a 2-byte aligned copy); their detections and whole states
/// must agree bit for bit. Firmware-safe: the host test suite and the bare-metal golden image
/// (which checks the hand-written Cortex-M4 assembly this way) run the same code.

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "adaptive_world.hpp"
#include "batdeck/batdeck.hpp"
#include "golden_run.hpp"
#include "stress_run.hpp"

namespace batdeck::golden {

struct StressResult : StressCounts {
    std::uint32_t calibrated = 0;  ///< frames processed with a calibrated ringdown
};

class AdaptiveStress : public StressRun<AdaptiveStress, StressResult> {
    friend StressRun<AdaptiveStress, StressResult>;

public:
    explicit AdaptiveStress(std::uint64_t seed) noexcept
        : StressRun(seed, 0x57E55ULL), world_(seed) {}

private:
    void configure_both(std::uint32_t which) noexcept {
        AdaptiveSettings a;
        PipelineSettings p;
        switch (which) {
            case 0: break;  // defaults
            case 1:
                a.peak_spreads = 0.0F;  // the lowest margins and threshold
                a.min_threshold = 0.25F;
                a.cfar_spreads = 0.0F;
                a.floor_frames = 1;
                break;
            case 2:
                a.peak_spreads = 64.0F;  // every band threshold saturates
                a.cfar_spreads = 64.0F;
                a.min_threshold = 30000.0F;
                p.threshold = 32000.0F;
                break;
            default:
                a.peak_spreads = 1.25F;
                a.cfar_spreads = 2.0F;
                a.min_threshold = 900.0F;
                a.floor_frames = 3;
                a.calibration_frames = 5;
                a.min_mask = 4;
                p.threshold = 4000.0F;
                break;
        }
        for (adaptive_pipeline* q : {&kernel_, &portable_}) {
            (void)q->configure(p);
            (void)q->configure(a);
        }
    }

    void make_frame() noexcept {
        const AdaptiveScene sc = random_scene([this](std::uint32_t n) { return below(n); });
        world_(frame_, sc);
        // edits: extreme samples (the residual's and the SMUAD's corners), clipped stretches
        const std::uint32_t edits = below(4) == 0 ? below(40) : 0;
        for (std::uint32_t e = 0; e < edits; ++e) {
            const std::size_t k = below(340);
            const std::int16_t v[] = {-32768, 32767, -32767, 0, 1, -1, 30000, -30000};
            frame_[k] = IqSample{v[below(8)], v[below(8)]};
        }
        if (below(20) == 0) {  // a long clipped stretch (not the whole frame)
            const std::size_t from = below(300);
            for (std::size_t k = from; k < from + 40 && k < 340; ++k) {
                frame_[k] = IqSample{-32768, 32767};
            }
        }
    }

    void step(StressResult& r) noexcept {
        const std::uint32_t what = below(100);
        if (what < 2) {
            kernel_.reset();
            portable_.reset();
        } else if (what < 5) {
            configure_both(below(4));
        }
        make_frame();
        Detection a{};
        Detection b{};
        const std::uint32_t kind = below(100);
        if (kind < 8) {  // on-sensor amplitudes: kernels (aligned) vs portable loop (2-byte copy)
            const ExactMagnitude magnitude{};
            for (std::size_t k = 0; k < 340; ++k) { amplitudes_[k] = magnitude(frame_[k]); }
            std::memcpy(misaligned_.samples, amplitudes_.data(), sizeof misaligned_.samples);
            a = kernel_.process(std::span<const std::uint16_t>(amplitudes_));
            b = portable_.process(std::span<const std::uint16_t>(misaligned_.samples, 340));
        } else if (kind < 10) {  // rejected: all zero
            frame_.fill(IqSample{0, 0});
            a = kernel_.process(std::span<const IqSample>(frame_));
            b = portable_.process_portable(std::span<const IqSample>(frame_));
        } else {
            a = kernel_.process(std::span<const IqSample>(frame_));
            b = portable_.process_portable(std::span<const IqSample>(frame_));
        }
        r.targets += a.has_target() ? 1U : 0U;
        r.calibrated += kernel_.ringdown_calibrated() ? 1U : 0U;
        r.compare(bits(a) == bits(b) && state_hash(kernel_) == state_hash(portable_));
    }

    AdaptiveWorld world_;
    adaptive_pipeline kernel_;
    adaptive_pipeline portable_;
    alignas(4) std::array<IqSample, frame_samples> frame_{};
    alignas(4) std::array<std::uint16_t, frame_samples> amplitudes_{};
    Misaligned<std::uint16_t> misaligned_{};
};

}  // namespace batdeck::golden
