// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Noise-floor tracking per range band, across measurements.
///
/// Real Crazyflie recordings differ from the paper's drone: noise floors of 2-6k AU and noise
/// peaks up to ~10.6k AU even after K_s = 3, where the paper's constant 6000 reports phantom
/// obstacles. What decides a false alarm is how high the noise *peaks* reach, so each band of
/// B samples tracks the typical maximum of its filtered values: an asymmetric EMA that rises
/// by 1/4 of the excess and decays by 1/32 of the deficit per measurement, which settles near
/// the upper tail of the band maximum (a detector then sets its threshold a margin above).
/// Only bands that lie before the frame's first detection are updated (first-peak logic makes
/// them target-free), and rejected frames never reach it, so a broken frame cannot lower it.
///
/// The tracker also keeps each band's detector threshold as a `PeakThresholdRule` derives it from
/// the band's peak, current after every update (the adaptive pipeline's prefilter reads it). On
/// the Cortex-M4 the update runs two bands per step on packed halfwords (dsp/kernels/packed_bands.hpp),
/// with the same results.
///
/// `update_alternate` is the amortised form the adaptive pipeline uses after its start-up: one
/// half of the bands per call, in turn, with a rise of 1/2 and a fall of 1/16, which keeps the
/// time constants per second and the rise-to-fall ratio (8) of the every-frame form.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include "batdeck/core/fixed.hpp"
#include "batdeck/dsp/kernels/packed_bands.hpp"

namespace batdeck {

/// A band's detector threshold from its tracked peak: `fixed` until the band has been updated
/// `floor_frames` times, then max(`min`, peak x `margin_q8` / 256), saturated at 65535 (Mag16).
struct PeakThresholdRule {
    std::uint32_t margin_q8 = 256;  ///< Q8: 256 is 1.0; at most 64 x 256
    /// Lowest threshold after calibration, Mag16 (half-LSB steps).
    Mag16 min = 0;
    /// Threshold of a band that is not calibrated yet (the reference rule), Mag16.
    Mag16 fixed = 0xFFFF;
    /// Updates before a band counts as calibrated.
    std::uint8_t floor_frames = 1;

    /// The threshold of a band whose tracked peak is `peak` after `frames` updates.
    [[nodiscard]] constexpr Mag16 operator()(Mag16 peak, std::uint8_t frames) const noexcept {
        if (frames < floor_frames) { return fixed; }
        const std::uint32_t by_peak = (std::uint32_t{peak} * margin_q8) >> 8U;
        const std::uint32_t t = by_peak > min ? by_peak : min;
        return static_cast<Mag16>(t < mag16_max ? t : mag16_max);
    }
};

template <std::size_t N, std::size_t B = 8>
/// Typical noise peak per range band of B samples (paper: future work, self-calibration): an
/// asymmetric EMA of each band's maximum over target-free measurements (rises fast, falls slowly),
/// and each band's threshold from a PeakThresholdRule. Allocation-free; N and B are template
/// parameters.
class BandPeakTracker {
    static_assert(N >= 1, "BandPeakTracker: N must be at least 1");
    static_assert(B >= 1 && B <= N, "BandPeakTracker: band width must be 1 .. N");

public:
    /// Samples per band.
    static constexpr std::size_t band_width = B;
    /// Bands covering the N samples (the last may be shorter).
    static constexpr std::size_t bands = (N + B - 1) / B;

    constexpr BandPeakTracker() noexcept { refresh(0, bands); }
    /// Every band unseeded, its threshold from `rule`.
    constexpr explicit BandPeakTracker(const PeakThresholdRule& rule) noexcept { set_rule(rule); }

    /// Forgets every band: peaks and frame counts back to zero, thresholds back to the fixed one.
    constexpr void reset() noexcept {
        words_ = {};
        phase_ = 0;
        unseeded_from_ = 0;
        unseeded_to_ = bands;
        refresh(0, bands);
    }
    /// Forgets the bands that begin before `sample` (peak and frame count zero: not calibrated).
    constexpr void reset_bands_before(std::size_t sample) noexcept {
        const std::size_t b = restart_before(sample, 0);
        if (b != 0) {  // [0, b) is unseeded now (the range may keep bands that are not)
            unseeded_to_ = static_cast<std::uint16_t>(
                unseeded_from_ < unseeded_to_ && unseeded_to_ > b ? unseeded_to_ : b);
            unseeded_from_ = 0;
        }
    }

    /// Restarts every band that begins before `sample` from a peak of zero, as if updated once
    /// (frame count 1): the asymmetric EMA then rises by 1/4 of the excess per measurement, so
    /// after `floor_frames - 1` more updates the peak has climbed to within about 1 % of the
    /// bands' typical maximum, whereas a peak seeded from a maximum that is too high (the
    /// unsubtracted ringdown) would decay by only 1/32 per measurement. Until then the bands keep
    /// the rule's fixed threshold.
    constexpr void restart_bands_before(std::size_t sample) noexcept {
        const std::size_t b = restart_before(sample, 1);
        if (unseeded_from_ < unseeded_to_ && unseeded_from_ < b) {  // [0, b) is seeded now
            unseeded_from_ = static_cast<std::uint16_t>(b < unseeded_to_ ? b : unseeded_to_);
        }
    }

    /// The rule of `threshold()`; recomputes every band's threshold.
    constexpr void set_rule(const PeakThresholdRule& rule) noexcept {
        rule_ = rule;
        packed_rule_ = packed::BandRule{rule.margin_q8, std::uint32_t{rule.min} * 0x00010001U,
                                        std::uint32_t{rule.fixed} * 0x00010001U,
                                        std::uint32_t{rule.floor_frames} * 0x00010001U};
        refresh(0, bands);
    }
    /// The rule the thresholds come from.
    [[nodiscard]] constexpr const PeakThresholdRule& rule() const noexcept { return rule_; }

    /// Updates every band that ends at or before `clear_until` (exclusive sample index) with
    /// the maximum of `filtered` over the band, and its threshold.
    constexpr void update(std::span<const Mag16, N> filtered, std::size_t clear_until) noexcept {
        update(filtered, clear_until, nullptr);
    }

    /// Words of `band_maxima`: one per pair of bands.
    static constexpr std::size_t pair_words = (bands + 1) / 2;
    /// True when `prefilter` and the update from its maxima take the packed path: B = 8, at most
    /// 32 pairs of bands, and whole pairs but for a last band of four values.
    static constexpr bool packed = packed::supports_band_pairs<B> && pair_words <= 32 &&
                                   (N / B) % 2 == 0 && (N % B == 0 || N % B == B / 2);

    /// The first step of a first-peak search against the thresholds (`packed` trackers,
    /// `filtered` 4-byte aligned): every band's maximum into maxima[k] (band 2k in the low half,
    /// 2k + 1 in the high half), and the set of pairs of bands (bit k) in which a band's maximum
    /// is above its threshold: no sample of the other bands exceeds its threshold. The maxima
    /// then serve the update that follows (`update(filtered, clear_until, maxima)`).
    std::uint32_t prefilter(std::span<const Mag16, N> filtered,
                            std::uint32_t* maxima) const noexcept requires packed {
        constexpr bool half = N % B == B / 2;
        return packed::band_maxima(filtered.data(), thresholds(), maxima, (N / B) / 2,
                                   half && (N / B) % 2 == 0);
    }

    /// `update(filtered, clear_until)` with the maxima of `prefilter` over the same values
    /// (nullptr: computed here).
    constexpr void update(std::span<const Mag16, N> filtered, std::size_t clear_until,
                          const std::uint32_t* maxima) noexcept {
        // Band b ends at min((b + 1) B, N): every band when the whole frame is clear, else the
        // first clear_until / B.
        const std::size_t count = clear_until >= N ? bands : clear_until / B;
        std::size_t b = 0;
        if constexpr (packed) {
            if (!std::is_constant_evaluated() && maxima != nullptr) {
                seed_peaks(0, count, maxima);
                // Two bands per step on packed halfwords; the last band too when it holds four
                // values.
                constexpr bool half = N % B == B / 2;
                const std::size_t whole = count == bands && N % B != 0 ? count - 1 : count;
                const std::size_t pairs = whole / 2;
                const bool last = half && count == bands;
                packed::band_pairs<padded>(maxima, words_.data(), pairs, last, packed_rule_);
                b = 2 * pairs + (last ? 1U : 0U);
            }
        }
        if (b != count) { one_by_one(filtered, b, count); }
        if (unseeded_from_ < count) {  // [0, count) is seeded now
            unseeded_from_ =
                static_cast<std::uint16_t>(count < unseeded_to_ ? count : unseeded_to_);
        }
    }

    /// The alternating form of `update` (the adaptive pipeline's steady state): every call
    /// updates one half of the bands, the first `half_bands` (the pairs [0, pair_words / 2)) and
    /// the rest in turn, each of those that ends at or before `clear_until`, with the steps
    /// rise 1/2 and fall 1/16 of the difference. A band then learns every second measurement, and
    /// two such steps move its peak about as far as two of `update`'s (rise 1 - (3/4)^2 = 0.44,
    /// fall 1 - (31/32)^2 = 0.06): the same time constants per second, the same ratio of rise
    /// to fall (8), so the peak settles at about the same upper tail of the band maximum.
    constexpr void update_alternate(std::span<const Mag16, N> filtered, std::size_t clear_until,
                                    const std::uint32_t* maxima) noexcept {
        const std::size_t count = clear_until >= N ? bands : clear_until / B;
        const bool second = phase_ != 0;
        phase_ = second ? 0 : 1;
        const std::size_t from = second ? half_bands : 0;
        const std::size_t to_half = second ? bands : half_bands;
        const std::size_t to = count < to_half ? count : to_half;
        if (from >= to) { return; }
        std::size_t b = from;
        if constexpr (packed) {
            if (!std::is_constant_evaluated() && maxima != nullptr) {
                seed_peaks(from, to, maxima);  // (empty after the adaptive pipeline's start-up)
                constexpr bool half = N % B == B / 2;
                const std::size_t whole = to == bands && N % B != 0 ? to - 1 : to;
                const std::size_t pairs = (whole - from) / 2;
                const bool last = half && to == bands;
                packed::band_pairs<padded, true>(maxima + from / 2, words_.data() + from, pairs,
                                                 last, packed_rule_);
                b = from + 2 * pairs + (last ? 1U : 0U);
            }
        }
        if (b != to) { one_by_one<true>(filtered, b, to); }
        if (unseeded_from_ >= from && unseeded_from_ < to) {  // [unseeded_from_, to) is seeded
            unseeded_from_ = static_cast<std::uint16_t>(to < unseeded_to_ ? to : unseeded_to_);
        }
    }
    /// Bands of the first half of `update_alternate` (whole pairs).
    static constexpr std::size_t half_bands =
        2 * (pair_words / 2) < bands ? 2 * (pair_words / 2) : bands;
    /// Which half `update_alternate` updates next (0: the first).
    [[nodiscard]] constexpr std::uint8_t phase() const noexcept { return phase_; }

    /// The band that holds sample `i`.
    [[nodiscard]] static constexpr std::size_t band_of(std::size_t i) noexcept { return i / B; }

    /// The tracked noise peak of a band, Mag16.
    [[nodiscard]] constexpr Mag16 peak(std::size_t band) const noexcept {
        return words_[peak_at + band];
    }
    /// Updates the band has seen (saturates at 255).
    [[nodiscard]] constexpr std::uint8_t frames(std::size_t band) const noexcept {
        return static_cast<std::uint8_t>(words_[frames_at + band]);
    }
    /// The rule's threshold for the band's current peak and frame count.
    [[nodiscard]] constexpr Mag16 threshold(std::size_t band) const noexcept {
        return words_[threshold_at + band];
    }
    /// The thresholds of all bands (band b at index b).
    [[nodiscard]] constexpr const Mag16* thresholds() const noexcept {
        return words_.data() + threshold_at;
    }

private:
    // The maximum of band b of `filtered`.
    [[nodiscard]] static constexpr Mag16 max_of(std::span<const Mag16, N> filtered,
                                                std::size_t b) noexcept {
        const std::size_t begin = b * B;
        const std::size_t stop = begin + B < N ? begin + B : N;
        Mag16 hi = 0;
        for (std::size_t i = begin; i < stop; ++i) { hi = filtered[i] > hi ? filtered[i] : hi; }
        return hi;
    }

    // Sets the peak of every band that begins before `sample` to zero and its frame count to
    // `frames`, with the thresholds; returns the number of those bands.
    constexpr std::size_t restart_before(std::size_t sample, Mag16 frames) noexcept {
        std::size_t b = 0;
        for (; b < bands && b * B < sample; ++b) {
            words_[peak_at + b] = 0;
            words_[frames_at + b] = frames;
        }
        refresh(0, b);
        return b;
    }

    // A band's first packed update copies its maximum: with the peak set to it first, the packed
    // step (hi - p = 0) leaves it there, so every band takes the same path. Bands [from, to).
    [[gnu::always_inline]] constexpr void seed_peaks(std::size_t from, std::size_t to,
                                                     const std::uint32_t* maxima) noexcept {
        const std::size_t seed_from = unseeded_from_ > from ? unseeded_from_ : from;
        const std::size_t seed_to = unseeded_to_ < to ? unseeded_to_ : to;
        for (std::size_t k = seed_from; k < seed_to; ++k) {
            if (words_[frames_at + k] == 0) {
                words_[peak_at + k] = static_cast<Mag16>(maxima[k / 2] >> (16U * (k % 2)));
            }
        }
    }

    // The portable update of the bands [from, to) (Alternate: the steps of update_alternate).
    template <bool Alternate = false>
    constexpr void one_by_one(std::span<const Mag16, N> filtered, std::size_t from,
                              std::size_t to) noexcept {
        for (std::size_t b = from; b < to; ++b) {
            const Mag16 hi = max_of(filtered, b);
            Mag16& peak = words_[peak_at + b];
            std::uint16_t& frames = words_[frames_at + b];
            if (frames == 0) {
                peak = hi;
            } else {
                const std::int32_t p = peak;
                const std::int32_t d = std::int32_t{hi} - p;
                if constexpr (Alternate) {
                    peak = static_cast<Mag16>(p + (d > 0 ? round_div<2>(d) : round_div<16>(d)));
                } else {
                    peak = static_cast<Mag16>(p + (d > 0 ? round_div<4>(d) : round_div<32>(d)));
                }
            }
            if (frames < 0xFFU) { ++frames; }
            words_[threshold_at + b] = rule_(peak, static_cast<std::uint8_t>(frames));
        }
    }

    constexpr void refresh(std::size_t from, std::size_t to) noexcept {
        for (std::size_t b = from; b < to; ++b) {
            words_[threshold_at + b] = rule_(peak(b), frames(b));
        }
    }

    // One array of halfwords, so that a band's peak, frame count (at most 255) and threshold lie
    // at fixed offsets from each other and a pair of bands is one 32-bit word in each: peaks at
    // [0, padded), frame counts at [padded, 2 padded), thresholds at [2 padded, 3 padded).
    static constexpr std::size_t padded = bands + (bands % 2);
    static constexpr std::size_t peak_at = 0;
    static constexpr std::size_t frames_at = padded;
    static constexpr std::size_t threshold_at = 2 * padded;

    alignas(4) std::array<std::uint16_t, 3 * padded> words_{};
    PeakThresholdRule rule_{};
    packed::BandRule packed_rule_{256U, 0U, 0xFFFFFFFFU, 0x00010001U};  // rule_, packed
    // Bands that may not have been updated yet: [unseeded_from_, unseeded_to_) (every other band
    // has a frame count of at least 1).
    std::uint16_t unseeded_from_ = 0;
    std::uint16_t unseeded_to_ = bands;
    std::uint8_t phase_ = 0;  // update_alternate's next half
};

}  // namespace batdeck
