// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The reference pipeline's amplitude kernel against its portable loop on generated on-sensor
/// amplitude frames: noisy floors of 2-6k LSB with echoes anywhere, full-range random values,
/// 0 and 65535 (and the clipped 32768 .. 65535 that `to_mag16` saturates), frames whose samples
/// sit exactly at the threshold or half an LSB above it, random resets and thresholds, and frames
/// in a 2-byte aligned buffer (the kernel's fallback). Each frame goes to two pipelines,
/// `process()` (the kernel where this machine has one) and `process_portable()`; detections and
/// whole states must agree bit for bit. Firmware-safe: the host test suite and the bare-metal
/// golden image (which checks the hand-written Cortex-M4 assembly this way) run the same code,
/// for every K_s given as a template argument.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "batdeck/batdeck.hpp"
#include "golden_run.hpp"
#include "stress_run.hpp"

namespace batdeck::golden {

struct AmplitudeStressResult : StressCounts {
    std::uint32_t exact = 0;      ///< frames with a sample exactly at the threshold
    std::uint32_t clipped = 0;    ///< frames with an amplitude of 32768 or more
    std::uint32_t late = 0;       ///< detections in the last eight tracked samples
    std::uint32_t unaligned = 0;  ///< frames given in a 2-byte aligned buffer
};

template <std::size_t Ks>
class AmplitudeStress : public StressRun<AmplitudeStress<Ks>, AmplitudeStressResult> {
    using Base = StressRun<AmplitudeStress<Ks>, AmplitudeStressResult>;
    friend Base;

public:
    using Pipeline = EchoPipeline<frame_samples, Ks>;

    explicit AmplitudeStress(std::uint64_t seed) noexcept : Base(seed, 0xA3B1ULL) {}

private:
    using Base::below;

    /// A noisy floor around `floor` LSB (spread about a third of it), blanked start, an echo.
    void floor_frame(std::uint16_t* a) noexcept {
        const std::uint32_t floor = 2000U + below(4001U);
        for (std::size_t k = 0; k < frame_samples; ++k) {
            const std::uint32_t spread = floor / 3U + 1U;
            const std::uint32_t v = floor - spread + below(2U * spread) + below(spread / 2U + 1U);
            a[k] = static_cast<std::uint16_t>(k < 14 ? below(950U) : v);
        }
        if (below(3U) != 0U) {  // an echo: 1.9 .. 3.3 x the floor, a few samples wide
            const std::size_t at = paper_ringdown_samples + below(frame_samples - 22U);
            const std::uint32_t peak = floor * (19U + below(15U)) / 10U;
            for (std::size_t k = at; k < at + 6U && k < frame_samples; ++k) {
                a[k] = static_cast<std::uint16_t>(peak > 65535U ? 65535U : peak);
            }
        }
    }

    void fill(std::uint16_t* a, AmplitudeStressResult& r) noexcept {
        switch (below(8U)) {
            case 0:  // full range
                for (std::size_t k = 0; k < frame_samples; ++k) {
                    a[k] = static_cast<std::uint16_t>(this->draw());
                }
                break;
            case 1:  // only the extremes
                for (std::size_t k = 0; k < frame_samples; ++k) {
                    a[k] = below(2U) != 0U ? std::uint16_t{65535} : std::uint16_t{0};
                }
                a[below(frame_samples)] = 1;  // never all zero
                break;
            case 2:  // at the threshold (6000 LSB = Mag16 12000) or just above, in stretches
                for (std::size_t k = 0; k < frame_samples; ++k) {
                    a[k] = static_cast<std::uint16_t>(threshold_lsb_ + (below(4U) == 0U ? 1U : 0U));
                }
                break;
            case 3:  // clipped stretches on a floor
                floor_frame(a);
                for (std::size_t k = below(frame_samples), n = 0; k < frame_samples && n < 40;
                     ++k, ++n) {
                    a[k] = static_cast<std::uint16_t>(32768U + below(32768U));
                }
                break;
            case 4:  // a quiet floor, the echo in the last eight samples (the kernel's last block)
                for (std::size_t k = 0; k < frame_samples; ++k) {
                    a[k] = static_cast<std::uint16_t>(1000U + below(1500U));
                }
                for (std::size_t k = frame_samples - 1U - below(8U); k < frame_samples; ++k) {
                    a[k] = static_cast<std::uint16_t>(threshold_lsb_ + 1U + below(20000U));
                }
                break;
            default: floor_frame(a); break;
        }
        bool exact = false;
        bool clipped = false;
        for (std::size_t k = 0; k < frame_samples; ++k) {
            exact = exact || a[k] == threshold_lsb_;
            clipped = clipped || a[k] >= 32768U;
        }
        r.exact += exact ? 1U : 0U;
        r.clipped += clipped ? 1U : 0U;
    }

    void step(AmplitudeStressResult& r) noexcept {
        if (below(16U) == 0U) {
            kernel_.reset();
            portable_.reset();
        }
        if (below(24U) == 0U) {  // another threshold: 1 .. 20000 LSB, integer or half
            const std::uint32_t t = 1U + below(20000U);
            threshold_lsb_ = t;
            const float lsb = static_cast<float>(t) + (below(2U) != 0U ? 0.5F : 0.0F);
            (void)kernel_.set_threshold(lsb);
            (void)portable_.set_threshold(lsb);
        }
        const bool unaligned = below(8U) == 0U;
        std::uint16_t* const a = unaligned ? misaligned_.samples : aligned_.data();
        fill(a, r);
        const std::span<const std::uint16_t> frame(a, frame_samples);
        const DetectionBits d = bits(kernel_.process(frame));
        const DetectionBits p = bits(portable_.process_portable(frame));
        bool same = d == p;
        const auto x = kernel_.tracked_values();
        const auto y = portable_.tracked_values();
        for (std::size_t k = 0; k < x.size(); ++k) { same = same && x[k] == y[k]; }
        r.compare(same);
        r.targets += d.target;
        r.late += d.target != 0U && d.index + 8U >= frame_samples ? 1U : 0U;
        r.unaligned += unaligned ? 1U : 0U;
    }

    Pipeline kernel_;
    Pipeline portable_;
    std::uint32_t threshold_lsb_ = 6000;
    alignas(4) std::array<std::uint16_t, frame_samples> aligned_{};
    Misaligned<std::uint16_t> misaligned_{};
};

}  // namespace batdeck::golden
