// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Ringdown calibration (paper: "Future work": self-calibration that compensates ringdown).
///
/// After the transmit burst the PMUT rings for tens of samples, and its ringing has the same
/// phase in every measurement: it is the transducer's own response to the same excitation.
/// So its I/Q template can be learned by averaging frames (the noise, random in phase,
/// averages out) and subtracted as a complex value: |iq - template| leaves the echo of an
/// obstacle inside the ringdown, which the fixed 20-sample mask hides (< ~0.3 m at N = 4).
/// The template is an EMA per sample over the first W samples, with an exact division-free
/// update, 4 bytes per sample (4-byte aligned: a sample is one 32-bit word for the kernels, which
/// update both components at once when the frame is aligned too). `learn_alternate` is the
/// amortised form (one half of the window per call, K_t / 2: the same time constant per second).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/dsp/kernels/adaptive.hpp"
#include "batdeck/dsp/kernels/packed_adaptive.hpp"
#include "batdeck/profile/arch.hpp"

namespace batdeck {

/// The phase-stable ringdown of the transmit burst, learned as an I/Q average over measurements
/// (EMA of length K_t) and subtracted as a complex value, so that obstacles inside the old ringdown
/// mask become visible (paper: future work, self-calibration). Allocation-free.
template <std::size_t W, std::size_t Kt = 16>
class RingdownTemplate {
    static_assert(W >= 1 && W <= 1024, "RingdownTemplate: window W must be 1 .. 1024 samples");
    static_assert(detail::is_power_of_two(static_cast<std::uint32_t>(Kt)) || (Kt % 2) == 1,
                  "RingdownTemplate: K_t must be odd or a power of two");

public:
    /// W, the samples it covers.
    static constexpr std::size_t window = W;

    /// Forgets the template: the next frames learn it again.
    constexpr void reset() noexcept {
        template_ = {};
        frames_ = 0;
        phase_ = 0;
    }

    /// The amortised form of `learn` (the adaptive pipeline's steady state): averages one half of
    /// the window, the first W / 2 samples and the rest in turn, with K_t / 2 instead of K_t
    /// (seeds the whole window when nothing has been learned yet). Each sample then learns every
    /// second call, and (1 - 2 / K_t) per two calls is (1 - 1 / K_t)^2 to within 1 / K_t^2: the
    /// same time constant per second (K_t = 16 at 33 Hz: ~0.5 s either way). The template's
    /// noise grows from 1 / sqrt(2 K_t - 1) to 1 / sqrt(K_t - 1) of the frame noise (0.18 to
    /// 0.26 of sigma at K_t = 16): the noise power of |iq - template| grows from 1.032 to 1.067
    /// times the frame's (+3.3 %, 1.6 % in amplitude).
    constexpr void learn_alternate(std::span<const IqSample> frame) noexcept
        requires(Kt >= 2 && detail::is_power_of_two(static_cast<std::uint32_t>(Kt))) {
        if (frames_ == 0) {
            learn(frame);
            return;
        }
        constexpr std::size_t half = W / 2;
        const bool second = phase_ != 0;
        phase_ = second ? 0 : 1;
        const std::size_t from = second ? half : 0;
        const std::size_t to_half = second ? W : half;
        const std::size_t to = frame.size() < to_half ? frame.size() : to_half;
        if (from < to) { learn_with<Kt / 2>(frame, from, to); }
        if (frames_ < 0xFFFFU) { ++frames_; }
    }

    /// Which half `learn_alternate` averages next (0: the first).
    [[nodiscard]] constexpr std::uint8_t phase() const noexcept { return phase_; }

    /// Averages the first W samples of a frame into the template: the first frame seeds it, the
    /// next three average with K_t = 4, the four after them with K_t = 8, then K_t (a short
    /// start-up: the template is usable after a few frames, and the first frame's noise fades as
    /// fast as a running mean's would, to within a factor of two).
    constexpr void learn(std::span<const IqSample> frame) noexcept {
        if (frames_ == 0) {
            const std::size_t n = frame.size() < W ? frame.size() : W;
            for (std::size_t i = 0; i < n; ++i) { template_[i] = frame[i]; }
        } else {
            const std::size_t n = frame.size() < W ? frame.size() : W;
            if (frames_ < 4) {
                learn_with<(Kt < 4 ? Kt : 4)>(frame, 0, n);
            } else if (frames_ < 8) {
                learn_with<(Kt < 8 ? Kt : 8)>(frame, 0, n);
            } else {
                learn_with<Kt>(frame, 0, n);
            }
        }
        if (frames_ < 0xFFFFU) { ++frames_; }
    }

    /// Frames averaged so far (saturates at 65535).
    [[nodiscard]] constexpr std::uint16_t frames() const noexcept { return frames_; }

    /// Sample i minus the template (i < W), each component saturated to int16 (QSUB16 on the M4).
    /// Saturation only touches differences beyond full scale, whose magnitude is at full scale
    /// anyway (Mag16's 65535).
    [[nodiscard]] IqSample difference(std::size_t i, IqSample s) const noexcept {
        return {saturate16(std::int32_t{s.q} - template_[i].q),
                saturate16(std::int32_t{s.i} - template_[i].i)};
    }

    /// Magnitude of sample i after subtracting the template (i < W), in LSB: the sqrtf magnitude
    /// of `difference(i, s)` (an exact integer square sum, then one rounding), as for |iq|.
    [[nodiscard]] float residual(std::size_t i, IqSample s) const noexcept {
        const IqSample d = difference(i, s);
        return arch::sqrt_f32(static_cast<float>(arch::dual_square_sum(d.q, d.i)));
    }

    /// Magnitude of the template at sample i, in LSB.
    [[nodiscard]] float magnitude(std::size_t i) const noexcept {
        return arch::sqrt_f32(static_cast<float>(squared_magnitude(template_[i])));
    }

    /// First sample from which the template stays at or below `level_lsb`: where the ringdown
    /// has sunk into the noise (W when it never does inside the window).
    [[nodiscard]] std::size_t end(float level_lsb) const noexcept {
        std::size_t k = W;
        while (k > 0 && magnitude(k - 1) <= level_lsb) { --k; }
        return k;
    }

    /// The learned template, W I/Q samples.
    [[nodiscard]] constexpr std::span<const IqSample, W> values() const noexcept {
        return template_;
    }

private:
    static constexpr std::int16_t saturate16(std::int32_t v) noexcept {
        return static_cast<std::int16_t>(v > 32767 ? 32767 : (v < -32768 ? -32768 : v));
    }
    // One EMA step of samples [from, to) of the window with K (K <= K_t; to <= the frame's
    // size and W). One function per K: learn and learn_alternate share learn_with<K_t / 2>.
    template <std::size_t K>
    [[gnu::noinline]] constexpr void learn_with(std::span<const IqSample> frame, std::size_t from,
                                                std::size_t to) noexcept {
        if constexpr (packed::supports_template_kt<K>) {
            // Both components of a sample in one word (SHSUB16/SHADD16/SADD16 on the M4): the
            // same values as the loop below.
            if (!std::is_constant_evaluated() && packed::aligned4(frame.data(), template_.data())) {
                kernels::template_ema<K>(frame.data() + from, template_.data() + from, to - from);
                return;
            }
        }
        for (std::size_t i = from; i < to; ++i) {
            template_[i].q = step<K>(template_[i].q, frame[i].q);
            template_[i].i = step<K>(template_[i].i, frame[i].i);
        }
    }

    template <std::size_t K = Kt>
    static constexpr std::int16_t step(std::int16_t t, std::int16_t x) noexcept {
        const std::int32_t d = std::int32_t{x} - t;
        return static_cast<std::int16_t>(t + round_div<static_cast<std::uint32_t>(K)>(d));
    }

    // 4-byte aligned: the kernels read a sample (both components) as one 32-bit word.
    alignas(4) std::array<IqSample, W> template_{};
    std::uint16_t frames_ = 0;
    std::uint8_t phase_ = 0;  // learn_alternate's next half
};

}  // namespace batdeck
