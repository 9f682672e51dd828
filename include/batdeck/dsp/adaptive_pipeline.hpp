// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Self-calibrating detection (paper, "Future work") without a free-space start: it calibrates on
/// whatever the sensor sees from its first frame, I/Q or on-sensor amplitudes, and uses its rule
/// from frame `calibration_frames` (10) on (the reference rule before). Per frame: magnitude
/// (|iq - template| in the first W samples once learned), slow-time EMA, band maxima, then the
/// first sample above T(i) = max(min_threshold, L + k_L S, band peak + k_P S, CFAR mean + k_C S)
/// whose 8-sample mean and y[i + 4] lie above T(i) too; L, S: dsp/noise_level.hpp. Why it never
/// learns an echo as noise, and the rates: docs/detectors.md. Rejected frames touch no state.
///
/// `process()` runs the kernels that dsp/kernels/adaptive.hpp picks when the frame is 4-byte
/// aligned (alignas(4)) and the shape is the reference one (K_s odd or a power of two, N a
/// multiple of 4, W of 8); `process_portable()` is the specification, the same bits.
/// State: N x 2 B (EMA) + W x 4 B (template) + 6 B per band + levels and settings.

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "batdeck/core/detection.hpp"
#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/status.hpp"
#include "batdeck/dsp/adaptive_settings.hpp"
#include "batdeck/dsp/cfar_confirmation.hpp"
#include "batdeck/dsp/ema.hpp"
#include "batdeck/dsp/first_peak.hpp"
#include "batdeck/dsp/frame_checks.hpp"
#include "batdeck/dsp/kernels/adaptive.hpp"
#include "batdeck/dsp/kernels/packed_adaptive.hpp"
#include "batdeck/dsp/kernels/packed_bands.hpp"
#include "batdeck/dsp/magnitude.hpp"
#include "batdeck/dsp/noise_floor.hpp"
#include "batdeck/dsp/noise_level.hpp"
#include "batdeck/dsp/pipeline_settings.hpp"
#include "batdeck/dsp/pipeline_shape.hpp"
#include "batdeck/dsp/ringdown.hpp"
#include "batdeck/dsp/ringdown_template.hpp"

namespace batdeck {

/// The self-calibrating echo detector (the paper's future work; docs/detectors.md): the reference
/// chain's stages plus a learned ringdown template (I/Q) or magnitude ringdown (amplitudes), a
/// robust noise level, band noise peaks and a CFAR term, the reference rule until calibrated.
/// Allocation-free; `sizeof` is its RAM cost.
template <std::size_t N = 340, std::size_t Ks = 3, std::size_t R = paper_ringdown_samples,
          std::size_t W = 64, std::size_t B = 8>
class AdaptiveEchoPipeline {
    static_assert(N >= 32 && N <= 4096, "AdaptiveEchoPipeline: N must be 32 .. 4096");
    static_assert(R < N, "AdaptiveEchoPipeline: the ringdown mask R must be shorter than N");
    static_assert(W >= R && W < N, "AdaptiveEchoPipeline: the template window must cover the "
                                   "mask and be shorter than the frame (R <= W < N)");
    static_assert(Ks >= 1, "AdaptiveEchoPipeline: K_s must be at least 1");
    static_assert((W % B) == 0 && N >= W + 4 * B,
                  "AdaptiveEchoPipeline: the window must be whole bands, with at least four "
                  "whole bands after it for the noise level");

public:
    /// The filters' number type: Mag16.
    using value_type = Mag16;
    /// N, samples per measurement.
    static constexpr std::size_t samples = N;
    /// R, the reference rule's ringdown mask.
    static constexpr std::size_t ringdown = R;
    /// W, the samples the ringdown template covers.
    static constexpr std::size_t template_window = W;
    /// Reference cells of the CFAR mean (dsp/cfar_confirmation.hpp).
    static constexpr std::uint32_t cfar_cells = CfarConfirmation<N, B>::cells;
    /// Guard cells between the cell under test and its reference cells.
    static constexpr std::uint32_t cfar_guard = CfarConfirmation<N, B>::guard;
    /// Fast-time confirmation: the mean of y[i .. i + 7] and y[i + 4] above T(i) too.
    static constexpr std::size_t confirm_span = CfarConfirmation<N, B>::span;
    /// The bands the noise level L is taken over: the whole bands after the window.
    static constexpr std::size_t level_from_band = W / B;
    /// One past the last band of the noise level.
    static constexpr std::size_t level_to_band = N / B;

    /// constexpr: a namespace-scope pipeline is constinit-able (no global constructor). The
    /// members' initializers are the default settings applied, computed at compile time, so a
    /// pipeline built at run time stores constants (tests/dsp: the same as configuring them).
    constexpr AdaptiveEchoPipeline() noexcept = default;

    /// N.
    [[nodiscard]] static constexpr std::size_t sample_count() noexcept { return N; }
    /// R.
    [[nodiscard]] static constexpr std::size_t ringdown_samples() noexcept { return R; }
    /// The shape as a PipelineShape (N, R, K_s; K_f = 1 and the sqrtf magnitude).
    [[nodiscard]] static constexpr PipelineShape shape() noexcept {
        return {N, R, static_cast<std::uint32_t>(Ks), 1, MagnitudeKind::sqrtf};
    }
    /// Largest threshold the 16-bit state can exceed, LSB.
    static constexpr float full_scale = mag16_full_scale;

    /// Applies new pipeline settings; on error keeps the previous ones and says why.
    ConfigStatus configure(const PipelineSettings& s) noexcept {
        const ConfigStatus status = s.validate(mag16_full_scale);
        if (status == ConfigStatus::ok) { apply(s, adaptive_); }
        return status;
    }
    /// Applies new adaptive settings; on error keeps the previous ones and says why (bad_mask:
    /// min_mask not below N).
    ConfigStatus configure(const AdaptiveSettings& a) noexcept {
        ConfigStatus status = a.validate();
        if (status == ConfigStatus::ok && a.min_mask >= N) { status = ConfigStatus::bad_mask; }
        if (status == ConfigStatus::ok) { apply(settings_, a); }
        return status;
    }
    /// The pipeline settings in force.
    [[nodiscard]] const PipelineSettings& settings() const noexcept { return settings_; }
    /// Changes only the threshold (LSB), keeping the geometry a SensingLoop set from the
    /// sensor's calibrated f_op.
    ConfigStatus set_threshold(float threshold_lsb) noexcept {
        PipelineSettings s = settings_;
        s.threshold = threshold_lsb;
        return configure(s);
    }
    /// The adaptive settings in force.
    [[nodiscard]] const AdaptiveSettings& adaptive_settings() const noexcept { return adaptive_; }

    /// Forgets everything it learned: the next frames calibrate again (the reference rule
    /// meanwhile).
    void reset() noexcept {
        ema_.reset();
        ringdown_.reset();
        floor_.reset();
        reseed_window_ = false;
        valid_frames_ = 0;
        amplitude_frames_ = 0;
        noise_.reset();
        cfar_offset_ = 0;
        peak_offset_ = 0;
        level_threshold_ = fixed_threshold_;
    }

    /// One measurement of I/Q samples (SonicLib order); a frame it cannot trust is rejected before
    /// it touches any state, and never lowers a threshold.
    Detection process(std::span<const IqSample> frame) noexcept {
        if (const FrameStatus s = check_frame(frame, N, R); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        std::uint32_t maxima[pair_words];
        if constexpr (kernel_shape) {
            // The kernels need a 4-byte aligned frame (declare it alignas(4)); otherwise the
            // portable loops run.
            if (packed::aligned(frame.data(), ema_.data())) {
                kernel_filter(frame.data());
                band_maxima(maxima);
                return finish(frame, maxima);
            }
        }
        return portable(frame, maxima);
    }

    /// The same as `process(frame)` on the portable per-sample loops: the reference the kernels
    /// are tested against.
    Detection process_portable(std::span<const IqSample> frame) noexcept {
        if (const FrameStatus s = check_frame(frame, N, R); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        std::uint32_t maxima[pair_words];
        return portable(frame, maxima);
    }

    /// On-sensor amplitudes carry no phase: no ringdown subtraction; the window's bands learn
    /// the blanking and the ringdown tail in the magnitude domain.
    Detection process(std::span<const std::uint16_t> amplitudes) noexcept {
        if (const FrameStatus s = check_frame(amplitudes, N, R); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        std::uint32_t maxima[pair_words];
        bool done = false;
        if constexpr (kernel_shape) {
            // One UQADD16 per pair (a + a saturates at 65535: to_mag16), the EMA, the band
            // maxima. The first frame after the I/Q calibration (which re-seeds the window) and
            // a buffer without alignas(4) take the portable loops.
            if (!reseed_window_ && packed::aligned4(amplitudes.data(), ema_.data())) {
                if (ema_.seeded()) {
                    kernels::amplitude_ema<Ks, N>(amplitudes.data(), ema_.data());
                } else {
                    kernels::amplitude_ema<Ks, N, true>(amplitudes.data(), ema_.data());
                }
                ema_.end_frame();
                band_maxima(maxima);
                done = true;
            }
        }
        return without_phase(
            [&](std::size_t i) noexcept { return to_mag16(std::uint32_t{amplitudes[i]}); }, maxima,
            done);
    }

    /// Float magnitudes in LSB (host tools, simulators): as amplitudes, on the portable loops.
    Detection process(std::span<const float> magnitudes) noexcept {
        if (const FrameStatus s = check_frame(magnitudes, N); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        std::uint32_t maxima[pair_words];
        return without_phase([&](std::size_t i) noexcept { return to_mag16(magnitudes[i]); },
                             maxima, false);
    }

    /// True from frame `calibration_frames` on: the adaptive rule is in use.
    [[nodiscard]] bool calibrated() const noexcept {
        return valid_frames_ >= adaptive_.calibration_frames;
    }
    /// Valid frames seen since the last reset (saturates at 65535).
    [[nodiscard]] std::uint16_t valid_frames() const noexcept { return valid_frames_; }
    /// Of those, on-sensor amplitude frames.
    [[nodiscard]] std::uint16_t amplitude_frames() const noexcept { return amplitude_frames_; }
    /// The noise level L (LSB): the robust typical band maximum beyond the window.
    [[nodiscard]] float noise_level() const noexcept { return from_mag16(noise_.level()); }
    /// The noise spread S (LSB): the robust mean distance of the band maxima from their mean;
    /// every threshold term is a number of spreads above its level.
    [[nodiscard]] float noise_spread() const noexcept { return from_mag16(noise_.spread()); }
    /// The level term of the threshold (LSB): max(min_threshold, L + level_spreads x S).
    [[nodiscard]] float level_threshold() const noexcept { return from_mag16(level_threshold_); }

    /// The ringdown has been learned.
    [[nodiscard]] bool ringdown_calibrated() const noexcept {
        return ringdown_.frames() >= template_frames();
    }
    /// Where the learned ringdown sinks below the fixed threshold (R until calibrated).
    [[nodiscard]] std::size_t ringdown_end() const noexcept {
        return ringdown_calibrated() ? ringdown_.end(settings_.threshold) : R;
    }
    /// First sample that may produce a detection now.
    [[nodiscard]] std::size_t mask() const noexcept {
        return calibrated() ? adaptive_.min_mask : R;
    }
    /// Threshold (LSB) at sample i for the latest frame's statistics (before the confirmation).
    [[nodiscard]] float threshold(std::size_t i) const noexcept {
        if (!calibrated() || i >= N) { return from_mag16(fixed_threshold_); }
        const std::uint32_t tb = band_threshold(i / B);
        const std::uint32_t m = cfar_mean_at(i);
        const std::uint32_t c = m != 0 ? m + cfar_offset_ : 0U;
        const std::uint32_t t = c > tb ? c : tb;
        return from_mag16(static_cast<Mag16>(t < mag16_max ? t : mag16_max));
    }
    /// The noise band of sample `i` has been learned from enough frames.
    [[nodiscard]] bool band_calibrated(std::size_t i) const noexcept {
        return floor_.frames(floor_.band_of(i)) >= adaptive_.floor_frames;
    }
    /// Filtered magnitude (LSB) of sample `i` after the latest frame.
    [[nodiscard]] float filtered(std::size_t i) const noexcept {
        return i < N ? from_mag16(ema_.values()[i]) : 0.0F;
    }
    /// The filtered frame, all N samples (Mag16).
    [[nodiscard]] std::span<const Mag16, N> filtered_values() const noexcept {
        return ema_.values();
    }
    /// The learned ringdown template.
    [[nodiscard]] const RingdownTemplate<W>& ringdown_template() const noexcept {
        return ringdown_;
    }
    /// The band noise-peak tracker.
    [[nodiscard]] const BandPeakTracker<N, B>& noise_peaks() const noexcept { return floor_; }

private:
    using Tracker = BandPeakTracker<N, B>;
    using Level = RobustNoiseLevel<level_from_band, level_to_band>;
    using Confirmation = CfarConfirmation<N, B>;
    static constexpr std::size_t pair_words = Tracker::pair_words;
    // Shapes the kernels take: groups of four samples, bands of 8 that the packed band kernels
    // take (BandPeakTracker::packed), a template window of whole bands.
    static constexpr bool kernel_shape =
        packed::supports_ks<Ks> && Tracker::packed && (N % 4) == 0 && (W % B) == 0;

    static constexpr std::uint32_t q8(float f) noexcept {
        return static_cast<std::uint32_t>(f * 256.0F + 0.5F);
    }

    [[nodiscard]] std::uint16_t template_frames() const noexcept {
        return static_cast<std::uint16_t>(adaptive_.calibration_frames - adaptive_.floor_frames);
    }

    constexpr void apply(const PipelineSettings& s, const AdaptiveSettings& a) noexcept {
        settings_ = s;
        adaptive_ = a;
        fixed_threshold_ = threshold_as<Mag16>(s.threshold);
        min_threshold_ = threshold_as<Mag16>(a.min_threshold);
        level_q8_ = q8(a.level_spreads);
        peak_q8_ = q8(a.peak_spreads);
        cfar_q8_ = q8(a.cfar_spreads);
        floor_.set_rule(peak_rule(min_threshold_, adaptive_));
        if (valid_frames_ == 0) {
            level_threshold_ = fixed_threshold_;
        } else {
            derive_thresholds();
        }
    }

    // The level term (Mag16): max(min_threshold, L + level_spreads x S).
    [[nodiscard]] constexpr Mag16 level_rule(std::uint32_t level,
                                             std::uint32_t spread) const noexcept {
        std::uint32_t t = level + ((spread * level_q8_) >> 8U);
        t = t > min_threshold_ ? t : min_threshold_;
        return static_cast<Mag16>(t < mag16_max ? t : mag16_max);
    }

    // Band b's threshold before the CFAR term, once calibrated.
    [[nodiscard]] std::uint32_t band_threshold(std::size_t b) const noexcept {
        std::uint32_t tb = floor_.threshold(b);
        tb = tb != 0 ? tb + peak_offset_ : 0U;
        tb = tb < mag16_max ? tb : mag16_max;
        return tb > level_threshold_ ? tb : level_threshold_;
    }

    // The chain on the portable per-sample loops (the specification of the kernels).
    Detection portable(std::span<const IqSample> frame, std::uint32_t* maxima) noexcept {
        const bool subtract = ringdown_calibrated();
        const SqrtfMagnitude magnitude{};
        filter([&](std::size_t i) noexcept {
            return subtract && i < W ? to_mag16(ringdown_.residual(i, frame[i]))
                                     : to_mag16(magnitude(frame[i]));
        });
        portable_maxima(maxima);
        return finish(frame, maxima);
    }

    // The band maxima of the filtered frame (kernel path): the machine's kernel, else the
    // tracker's packed prefilter.
    void band_maxima(std::uint32_t* maxima) const noexcept {
        static_assert(B == 8, "the band kernels take bands of 8 samples");
        if (!kernels::band_maxima<N>(ema_.values().data(), maxima)) {
            (void)floor_.prefilter(ema_.values(), maxima);
        }
    }

    // Every band's maximum in the layout of BandPeakTracker::prefilter (band 2k low half, 2k + 1
    // high half; the padding band after an odd last band 0).
    void portable_maxima(std::uint32_t* maxima) const noexcept {
        const Mag16* const y = ema_.values().data();
        for (std::size_t k = 0; k < pair_words; ++k) { maxima[k] = 0; }
        for (std::size_t b = 0; b < Tracker::bands; ++b) {
            const std::size_t end = (b + 1) * B < N ? (b + 1) * B : N;
            std::uint32_t hi = 0;
            for (std::size_t i = b * B; i < end; ++i) { hi = y[i] > hi ? y[i] : hi; }
            maxima[b / 2] |= hi << (16U * (b % 2));
        }
    }

    // Detection, then learning, of a valid I/Q frame whose filtered values and band maxima are
    // in place.
    Detection finish(std::span<const IqSample> frame, const std::uint32_t* maxima) noexcept {
        const bool calibrated = this->calibrated();
        const std::size_t first = search(maxima, calibrated);
        const bool subtracting = ringdown_calibrated();
        if (learn(first, maxima)) {
            if (!subtracting) {
                ringdown_.learn(frame);
                if (ringdown_calibrated()) {
                    // The window's inputs change from |iq| to |iq - template| from the next
                    // frame on: its filter re-seeds, its bands restart from a peak of zero
                    // (after this frame's update, which still saw |iq|) and climb to the
                    // subtracted noise peaks (rise 1/4) in the last floor_frames calibration
                    // frames; the level term is the threshold meanwhile.
                    floor_.restart_bands_before(W);
                    reseed_window_ = true;
                }
            } else if (calibrated && (first == no_crossing || first >= W + cfar_guard)) {
                ringdown_.learn_alternate(frame);
            }
        }
        return crossing_detection<Mag16>(ema_.values(), first, 0, threshold_at_, settings_);
    }

    // The kernel path of process(): magnitudes (|iq - template| in the window once the template
    // is learned) and the EMA in groups of four samples.
    void kernel_filter(const IqSample* frame) noexcept {
        if constexpr (kernel_shape) {
            Mag16* const y = ema_.data();
            if (!ema_.seeded()) {  // the first frame after a reset: y = x
                kernels::magnitude_ema<Ks, N, true>(frame, y);
            } else if (ringdown_calibrated()) {
                const IqSample* const t = ringdown_.values().data();
                if (reseed_window_) {  // the first frame after the switch: y = x in the window
                    kernels::residual_ema<Ks, W, true>(frame, t, y);
                } else {
                    kernels::residual_ema<Ks, W>(frame, t, y);
                }
                kernels::magnitude_ema<Ks, N - W>(frame + W, y + W);
            } else {
                kernels::magnitude_ema<Ks, N>(frame, y);
            }
            ema_.end_frame();
            reseed_window_ = false;
        }
    }

    // The first peak of the filtered frame: before calibration the reference rule (fixed
    // threshold, mask R), afterwards the adaptive one. Every band's threshold is at least the
    // level term (or the fixed threshold), so a pair of bands whose maxima both lie at or below
    // it is skipped with one packed test; a band is searched only when its maximum lies above its
    // threshold before the CFAR term (no sample of it can be above otherwise).
    std::size_t search(const std::uint32_t* maxima, bool calibrated) noexcept {
        if (!calibrated) {
            threshold_at_ = fixed_threshold_;
            const std::uint32_t t = fixed_threshold_;
            const Mag16* const y = ema_.data();
            return over_pairs(maxima, R / B, t, [&](std::size_t b, std::uint32_t m) noexcept {
                if (m <= t) { return no_crossing; }
                const std::size_t end = (b + 1) * B < N ? (b + 1) * B : N;
                for (std::size_t i = b * B < R ? R : b * B; i < end; ++i) {
                    if (y[i] > t) { return i; }
                }
                return no_crossing;
            });
        }
        // Both bands of a pair at once: their thresholds before the CFAR term (band_threshold)
        // from the tracker's packed thresholds, the maxima tested against them with UQSUB16.
        const std::size_t start = adaptive_.min_mask;
        const std::size_t from = start / B;
        const std::uint32_t level2 = std::uint32_t{level_threshold_} * 0x00010001U;
        const std::uint32_t offset = peak_offset_ < mag16_max ? peak_offset_ : mag16_max;
        const std::uint32_t offset2 = offset * 0x00010001U;
        const std::uint32_t first_mask = from % 2 == 0 ? 0xFFFFFFFFU : 0xFFFF0000U;  // odd band
        over_band_ = learning_gate(maxima, from, first_mask, level2, offset2);
        const Mag16* const peak_terms = floor_.thresholds();
        std::uint32_t mask = first_mask;
        std::size_t first = no_crossing;
        for (std::size_t k = from / 2; k < pair_words; ++k) {
            const std::uint32_t w = maxima[k] & mask;
            mask = 0xFFFFFFFFU;
            // every band's threshold is at least the level term
            if (packed::uqsub16(w, level2) == 0U) { continue; }
            const std::uint32_t tb2 = packed::raised_terms(peak_terms + 2 * k, offset2, level2);
            const std::uint32_t above = packed::uqsub16(w, tb2);
            if (above == 0U) { continue; }
            first = confirmed_in_pair(k, above, tb2, start);
            if (first != no_crossing) { break; }
        }
        if (first == no_crossing) { threshold_at_ = level_threshold_; }
        return first;
    }

    // The first band from `from` on whose maximum reaches above its learning gate (the level
    // term; inside the window its own threshold, the ringdown's), or `bands`: it ends the
    // learning, detected or not, so that an echo that is missed is not learned as noise (a band
    // term learned from values up to the level term never exceeds the level term +
    // peak_spreads x S). Past the first detection's pair it changes nothing (learning stops at
    // the detection anyway), so it is a scan of its own, which stops at the first such band.
    [[nodiscard]] std::uint16_t learning_gate(const std::uint32_t* maxima, std::size_t from,
                                              std::uint32_t mask, std::uint32_t level2,
                                              std::uint32_t offset2) const noexcept {
        for (std::size_t k = from / 2; k < pair_words; ++k) {
            const std::uint32_t w = maxima[k] & mask;
            mask = 0xFFFFFFFFU;
            if (packed::uqsub16(w, level2) == 0U) { continue; }  // every gate >= the level term
            std::uint32_t gate = level2;
            if (2 * k < W / B) {
                const std::uint32_t tb2 =
                    packed::raised_terms(floor_.thresholds() + 2 * k, offset2, level2);
                gate = 2 * k + 1 < W / B ? tb2 : (tb2 & 0xFFFFU) | (level2 & 0xFFFF0000U);
            }
            if (const std::uint32_t crossed = packed::uqsub16(w, gate); crossed != 0U) {
                return static_cast<std::uint16_t>(2 * k + ((crossed & 0xFFFFU) == 0U ? 1 : 0));
            }
        }
        return static_cast<std::uint16_t>(Tracker::bands);
    }

    // The rule on the bands of pair k whose maxima lie above their thresholds (`above`'s
    // halves; tb2: the thresholds): the first sample found in either, or no_crossing. Not
    // inlined: the scan over the pairs keeps its few registers.
    [[gnu::noinline]] std::size_t confirmed_in_pair(std::size_t k, std::uint32_t above,
                                                    std::uint32_t tb2, std::size_t start) noexcept {
        const Mag16* const y = ema_.data();
        if ((above & 0xFFFFU) != 0U && Confirmation::may_pass(y, 2 * k, tb2 & 0xFFFFU)) {
            if (const std::size_t i = confirmed_in(2 * k, tb2 & 0xFFFFU, start); i != no_crossing) {
                return i;
            }
        }
        if ((above >> 16U) != 0U && 2 * k + 1 < Tracker::bands &&
            Confirmation::may_pass(y, 2 * k + 1, tb2 >> 16U)) {
            return confirmed_in(2 * k + 1, tb2 >> 16U, start);
        }
        return no_crossing;
    }

    // band(b, maximum) for the bands from `from` on, in order, until one returns a sample; the
    // pairs of bands whose maxima both lie at or below `floor` are skipped (band() would find
    // nothing there).
    template <class Band>
    static std::size_t over_pairs(const std::uint32_t* maxima, std::size_t from,
                                  std::uint32_t floor, Band&& band) noexcept {
        const std::uint32_t both = floor * 0x00010001U;
        for (std::size_t k = from / 2; k < pair_words; ++k) {
            std::uint32_t w = maxima[k];
            const std::size_t b0 = 2 * k < from ? from : 2 * k;  // an odd first band
            if (b0 != 2 * k) { w &= 0xFFFF0000U; }
            if (packed::uqsub16(w, both) == 0U) { continue; }
            for (std::size_t b = b0; b < 2 * k + 2 && b < Tracker::bands; ++b) {
                const std::uint32_t m = (w >> (16U * (b % 2))) & 0xFFFFU;
                if (const std::size_t i = band(b, m); i != no_crossing) { return i; }
            }
        }
        return no_crossing;
    }

    // The adaptive rule on band b (maximum above tb): dsp/cfar_confirmation.hpp.
    std::size_t confirmed_in(std::size_t b, std::uint32_t tb, std::size_t start) noexcept {
        return Confirmation{}(ema_.data(), b, tb, start, cfar_offset_, threshold_at_);
    }

    // Magnitudes without phase (amplitudes, floats): no ringdown subtraction, mask R. `done`:
    // a kernel already filtered the frame and found the band maxima.
    template <class Source>
    Detection without_phase(Source&& source, std::uint32_t* maxima, bool done) noexcept {
        if (!done) {
            filter(source);
            portable_maxima(maxima);
        }
        if (amplitude_frames_ < 0xFFFFU) { ++amplitude_frames_; }
        const bool calibrated = this->calibrated();
        const std::size_t first = search(maxima, calibrated);
        (void)learn(first, maxima);
        return crossing_detection<Mag16>(ema_.values(), first, 0, threshold_at_, settings_);
    }

    template <class Source>
    void filter(Source&& source) noexcept {
        if (!ema_.seeded()) {
            for (std::size_t i = 0; i < N; ++i) { (void)ema_.seed(i, source(i)); }
        } else {
            for (std::size_t i = 0; i < N; ++i) {
                const Mag16 x = source(i);
                (void)(reseed_window_ && i < W ? ema_.seed(i, x) : ema_.update(i, x));
            }
        }
        ema_.end_frame();
        reseed_window_ = false;
    }

    // Mean of the CFAR reference cells of sample i, or 0 when the window is not complete.
    [[nodiscard]] std::uint32_t cfar_mean_at(std::size_t i) const noexcept {
        return Confirmation::mean_at(ema_.values().data(), i, mask());
    }

    // L and S learn from the frame's statistics; the thresholds follow.
    void learn_level(const NoiseLevelSample& f) noexcept {
        noise_.learn(f, valid_frames_);
        derive_thresholds();
    }

    // The threshold terms from L and S: the level term and the offsets of the band and CFAR
    // terms, each a number of spreads.
    constexpr void derive_thresholds() noexcept {
        const std::uint32_t spread = noise_.spread();
        cfar_offset_ = (spread * cfar_q8_) >> 8U;
        peak_offset_ = (spread * peak_q8_) >> 8U;
        level_threshold_ = level_rule(noise_.level(), spread);
    }

    // Learning after the first peak `first` of a valid frame (its band maxima `maxima`).
    // Calibrating: the level, and the window's bands from every frame (the ringdown is there);
    // afterwards the level, and one half of the bands per frame, each only when it ends
    // cfar_guard samples before the first detection.
    bool learn(std::size_t first, const std::uint32_t* maxima) noexcept {
        const NoiseLevelSample f = Level::measure(maxima);
        // A frame whose level lies below half of L broke the model (the whole received signal
        // faded): it must not lower any threshold, so nothing learns from it.
        if (valid_frames_ != 0 && f.level < (std::uint32_t{noise_.level()} >> 1U)) { return false; }
        const bool calibrating = !calibrated();
        learn_level(f);
        if (calibrating) {
            floor_.update(ema_.values(), W, maxima);
        } else {
            std::size_t clear =
                first == no_crossing ? N : (first > cfar_guard ? first - cfar_guard : 0);
            const std::size_t over = std::size_t{over_band_} * B;
            clear = over < clear ? over : clear;
            floor_.update_alternate(ema_.values(), clear, maxima);
        }
        if (valid_frames_ < 0xFFFFU) { ++valid_frames_; }
        return true;
    }

    // Each band's peak term from the adaptive settings (0 until the band is trusted: then the
    // level term rules).
    static constexpr PeakThresholdRule peak_rule(Mag16 min_threshold,
                                                 const AdaptiveSettings& a) noexcept {
        return PeakThresholdRule{256U, min_threshold, 0, a.floor_frames};
    }

    // What apply(PipelineSettings{}, AdaptiveSettings{}) sets, as initializers.
    PipelineSettings settings_{};
    AdaptiveSettings adaptive_{};
    SlowTimeEma<Mag16, N, Ks> ema_{};
    RingdownTemplate<W> ringdown_{};
    Tracker floor_{
        peak_rule(threshold_as<Mag16>(AdaptiveSettings{}.min_threshold), AdaptiveSettings{})};
    Level noise_{};                                                  // L and S
    std::uint32_t level_q8_ = q8(AdaptiveSettings{}.level_spreads);  // Q8 spreads
    std::uint32_t peak_q8_ = q8(AdaptiveSettings{}.peak_spreads);
    std::uint32_t cfar_q8_ = q8(AdaptiveSettings{}.cfar_spreads);
    Mag16 fixed_threshold_ = threshold_as<Mag16>(PipelineSettings{}.threshold);
    Mag16 min_threshold_ = threshold_as<Mag16>(AdaptiveSettings{}.min_threshold);
    Mag16 threshold_at_ = fixed_threshold_;
    std::uint32_t cfar_offset_ = 0;             // cfar_spreads x S
    std::uint32_t peak_offset_ = 0;             // peak_spreads x S
    Mag16 level_threshold_ = fixed_threshold_;  // max(min_threshold, L + level_spreads x S)
    std::uint16_t valid_frames_ = 0;
    std::uint16_t amplitude_frames_ = 0;
    std::uint16_t over_band_ = 0;  // the latest search's first band above its learning gate
    bool reseed_window_ = false;
};

/// The reference chain with self-calibration: N = 340, K_s = 3, a 64-sample ringdown
/// template, 8-sample noise bands. For a moving drone (the paper's K_s).
using adaptive_pipeline = AdaptiveEchoPipeline<340, 3, paper_ringdown_samples, 64, 8>;

/// The same with K_s = 8: for a sensor on a stand or a hovering drone. The longer slow-time
/// filter leaves less noise (weak echoes of real horns are found: docs/detectors.md) and lags
/// a moving echo by about 8 frames.
using adaptive_static_pipeline = AdaptiveEchoPipeline<340, 8, paper_ringdown_samples, 64, 8>;

}  // namespace batdeck
