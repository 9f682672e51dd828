// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Self-calibrating detection (paper: "Future work": self-calibration that compensates
/// ringdown and motor noise): the reference chain plus a learned ringdown template and a
/// threshold that follows the noise.
///
/// Per measurement:
///  1. magnitude: sqrtf of |iq| (reference), or, once the ringdown is calibrated, of
///     |iq - template| in the first W samples (complex subtraction: RingdownTemplate);
///  2. slow-time EMA (K_s) over every sample, 16-bit state as in the reference chain;
///  3. first peak: the first sample above its own threshold,
///        max(min_threshold, peak_margin x band peak, cfar_factor x mean of the 16 cells
///            that end 4 cells before it),
///     where the band peak is the tracked typical maximum of that 8-sample band in
///     target-free measurements (BandPeakTracker). The band term sets the threshold a margin
///     above how high the noise of that range normally peaks; the leading-window CFAR term
///     lifts it at once during a motor-noise burst, before the slow band tracker can follow.
///     First-peak ranging makes the leading cells noise by definition (they precede the
///     first echo), so the CFAR never averages the target itself.
///  4. learning: at start-up the drone hovers in free space for calibration_frames +
///     floor_frames measurements (48, ~1.5 s at 33 Hz): the ringdown template learns from
///     every valid frame of the first 32, the band peaks from every band of all 48. When the
///     template is calibrated, the bands inside its window (whose inputs change from |iq| to
///     |iq - template|) restart from a peak of zero and climb to the subtracted noise peaks
///     (1/4 of the excess per measurement) during the last 16 frames of the hover, so when it
///     ends every band is calibrated and close obstacles (< ~0.3 m) are seen from the first
///     frames on. Afterwards the template learns only from frames with nothing detected inside
///     its window, and a band only from frames whose first detection lies beyond it.
///  5. amortised learning after the hover (steady state): the slow-time statistics change over
///     seconds, so they need not learn from every sample of every frame. The template learns
///     one half of its window per learning frame (samples 0-31, then 32-63, in turn) with
///     K_t = 8 instead of 16: each sample learns every second learning frame, and
///     1 - 1/8 per two frames is (1 - 1/16)^2 to within 1/256, the same time constant per
///     second (~16 frames, ~0.5 s at 33 Hz); the template's own noise grows from 0.18 to 0.26
///     of the frame noise (the residual's noise power from 1.032 to 1.067 times the frame's).
///     The band tracker updates one half of the bands per frame (bands 0-21, then 22-42, in
///     turn; a band still only when it lies before the first detection) with a rise of 1/2
///     and a fall of 1/16 of the difference instead of 1/4 and 1/32: two frames of the old
///     steps rise by 1 - (3/4)^2 = 0.44 and fall by 1 - (31/32)^2 = 0.06, so the time
///     constants per second stay about the same (a step of the noise peaks is followed to
///     90 % within one frame of the old rate, halfway down within two), and the ratio of rise
///     to fall stays 8, so the peak settles at about the same upper tail of the band maximum.
///     This takes about 600 instructions from every steady-state frame, the worst ones
///     included. The start-up hover keeps learning everything from every frame at the old
///     rates, so the calibration, and every output until the hover ends, is unchanged.
///
/// Safe degradation: a band whose peak has not been learned from `floor_frames`
/// measurements uses the reference rule (fixed threshold, ringdown mask R), so until
/// calibrated the pipeline returns exactly what the reference chain returns. Rejected frames
/// (all zero, saturated, wrong length) touch no state, so they can never lower a threshold.
///
/// Measured on simulated flights with noise floors of 1.7-6k AU, ringdown of 20-60 samples
/// and motor-noise bursts (tests/pipeline/adaptive_pipeline_test.cpp): false alarms in < 1 % of
/// target-free measurements and detection >= 95 % for an echo 6 dB above the local noise
/// peaks, where the fixed chain reports phantom obstacles in most measurements once the floor
/// exceeds ~3.5k AU.
///
/// Cost: `process()` runs the kernels of dsp/kernel_cortex_m4.hpp for the reference shape (and
/// every shape with K_s odd or a power of two, 8-sample bands, N a multiple of 4 up to 512 and W
/// a multiple of 8) when the frame is 4-byte aligned (declare it alignas(4)): on the Cortex-M4
/// about 5.2k instructions per 340-sample frame with the controller in steady state (1.39 x the
/// reference pipeline + controller), at most 5.7k on the golden sequence and 6.3k on a stream
/// with motor-noise bursts in a quarter of the frames (5.4k on average; 1.69 x the reference's
/// worst frame, 0.78 x the plain float loop's; bench/m4/README.md), at most 5.96k during the
/// start-up hover; the portable loops take ~27k. They compute the same bits: each
/// band's threshold without the CFAR term is kept up to date by the tracker, the band maxima of
/// the filtered frame serve first as a prefilter (a band whose maximum is not above that
/// threshold cannot hold the first peak, so the exact rule runs on the other bands only: one
/// word test per pair of values, the CFAR sum only for a value above the band's threshold, slid
/// by one value to its neighbour) and then for the band update.
/// `process_portable()` is the specification: the portable magnitude, EMA, first-peak and band
/// loops (the ringdown template's own EMA takes its packed form when the frame is aligned).
///
/// State: N x 2 B (EMA) + W x 4 B (template) + 6 B per band (peak, frame count, threshold) +
/// settings: 1,308 B at N = 340, W = 64 (sizeof; the halves of the amortised learning add a
/// byte each).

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
#include "batdeck/dsp/ema.hpp"
#include "batdeck/dsp/first_peak.hpp"
#include "batdeck/dsp/frame_checks.hpp"
#include "batdeck/dsp/kernel_cortex_m4.hpp"
#include "batdeck/dsp/magnitude.hpp"
#include "batdeck/dsp/noise_floor.hpp"
#include "batdeck/dsp/pipeline_settings.hpp"
#include "batdeck/dsp/pipeline_shape.hpp"
#include "batdeck/dsp/ringdown.hpp"
#include "batdeck/dsp/ringdown_template.hpp"
#include "batdeck/profile/cortex_m4.hpp"

namespace batdeck {

/// The adaptive detector's own settings (the rest is PipelineSettings).
struct AdaptiveSettings {
    float peak_margin = 1.4F;       ///< threshold >= 1.4 x band peak (3 dB above the noise peaks)
    float cfar_factor = 3.0F;       ///< threshold >= 3 x mean of the leading reference cells
    float min_threshold = 1500.0F;  ///< LSB; the threshold never goes below
    std::uint16_t calibration_frames = 32;  ///< ringdown learning at start-up (~1 s at 33 Hz)
    std::uint8_t floor_frames = 16;         ///< target-free measurements before a band is trusted
    std::uint16_t min_mask = 10;  ///< samples never detected: transmit (8 at N = 4) + damping

    [[nodiscard]] constexpr ConfigStatus validate() const noexcept {
        const auto factor_ok = [](float f) { return f >= 1.0F && f <= 64.0F; };  // NaN fails
        if (!factor_ok(peak_margin) || !factor_ok(cfar_factor)) {
            return ConfigStatus::bad_threshold;
        }
        if (!(min_threshold > 0.0F && min_threshold < mag16_full_scale)) {
            return ConfigStatus::bad_threshold;
        }
        if (calibration_frames == 0 || floor_frames == 0) { return ConfigStatus::bad_timing; }
        return ConfigStatus::ok;
    }
};

template <std::size_t N = 340, std::size_t Ks = 3, std::size_t R = paper_ringdown_samples,
          std::size_t W = 64, std::size_t B = 8>
class AdaptiveEchoPipeline {
    static_assert(N >= 32 && N <= 4096, "AdaptiveEchoPipeline: N must be 32 .. 4096");
    static_assert(R < N, "AdaptiveEchoPipeline: the ringdown mask R must be shorter than N");
    static_assert(W >= R && W < N, "AdaptiveEchoPipeline: the template window must cover the "
                                   "mask and be shorter than the frame (R <= W < N)");
    static_assert(Ks >= 1, "AdaptiveEchoPipeline: K_s must be at least 1");

public:
    using value_type = Mag16;
    static constexpr std::size_t samples = N;
    static constexpr std::size_t ringdown = R;
    static constexpr std::size_t template_window = W;
    static constexpr std::uint32_t cfar_cells = 16;  // power of two: the mean is a shift
    static constexpr std::uint32_t cfar_guard = 4;   // the echo's rising edge stays out

    AdaptiveEchoPipeline() noexcept { apply(PipelineSettings{}, AdaptiveSettings{}); }

    [[nodiscard]] static constexpr std::size_t sample_count() noexcept { return N; }
    [[nodiscard]] static constexpr std::size_t ringdown_samples() noexcept { return R; }
    [[nodiscard]] static constexpr PipelineShape shape() noexcept {
        return {N, R, static_cast<std::uint32_t>(Ks), 1, MagnitudeKind::sqrtf};
    }
    static constexpr float full_scale = mag16_full_scale;

    ConfigStatus configure(const PipelineSettings& s) noexcept {
        const ConfigStatus status = s.validate(mag16_full_scale);
        if (status == ConfigStatus::ok) { apply(s, adaptive_); }
        return status;
    }
    ConfigStatus configure(const AdaptiveSettings& a) noexcept {
        const ConfigStatus status = a.validate();
        if (status == ConfigStatus::ok) { apply(settings_, a); }
        return status;
    }
    [[nodiscard]] const PipelineSettings& settings() const noexcept { return settings_; }
    /// Changes only the threshold (LSB), keeping the geometry a SensingLoop set from the
    /// sensor's calibrated f_op.
    ConfigStatus set_threshold(float threshold_lsb) noexcept {
        PipelineSettings s = settings_;
        s.threshold = threshold_lsb;
        return configure(s);
    }
    [[nodiscard]] const AdaptiveSettings& adaptive_settings() const noexcept { return adaptive_; }

    void reset() noexcept {
        ema_.reset();
        ringdown_.reset();
        floor_.reset();
        reseed_window_ = false;
        startup_frames_ = 0;
    }

    Detection process(std::span<const IqSample> frame) noexcept {
        if (const FrameStatus s = check_frame(frame, N, R); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        if constexpr (kernel_shape) {
            // The kernels need a 4-byte aligned frame (declare it alignas(4)); otherwise the
            // portable loops run.
            if (kernel_cortex_m4::aligned(frame.data(), ema_.data())) {
                std::uint32_t maxima[BandPeakTracker<N, B>::pair_words];
                return finish(frame, kernel_first_peak(frame.data(), maxima), maxima);
            }
        }
        return portable(frame);
    }

    /// The same as `process(frame)` on the portable per-sample loops: the reference the kernels
    /// are tested against.
    Detection process_portable(std::span<const IqSample> frame) noexcept {
        if (const FrameStatus s = check_frame(frame, N, R); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        return portable(frame);
    }

    /// On-sensor amplitudes carry no phase: no ringdown subtraction (the mask stays R), the
    /// noise-following threshold still applies.
    Detection process(std::span<const std::uint16_t> amplitudes) noexcept {
        if (const FrameStatus s = check_frame(amplitudes, N); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        if constexpr (kernel_shape) {
            // The kernels: amplitudes to Mag16 with one UQADD16 per pair (a + a saturates at
            // 65535: to_mag16), the EMA, then the band prefilter as for I/Q frames. The first
            // frame after the calibration (which re-seeds the window) and a buffer without
            // alignas(4) take the portable loops.
            if (!reseed_window_ && kernel_cortex_m4::aligned4(amplitudes.data(), ema_.data())) {
                if (ema_.seeded()) {
                    kernel_cortex_m4::amplitude_ema_groups<Ks, groups>(amplitudes.data(),
                                                                       ema_.data());
                } else {
                    kernel_cortex_m4::amplitude_ema_groups<Ks, groups, true>(amplitudes.data(),
                                                                             ema_.data());
                }
                ema_.end_frame();
                std::uint32_t maxima[BandPeakTracker<N, B>::pair_words];
                const std::size_t first = prefiltered_first_peak(R, maxima);
                learn_floor(first, maxima);
                return crossing_detection<Mag16>(ema_.values(), first, 0, threshold_at_, settings_);
            }
        }
        return without_phase(
            [&](std::size_t i) noexcept { return to_mag16(std::uint32_t{amplitudes[i]}); });
    }

    /// Float magnitudes in LSB (host tools, simulators): as amplitudes, on the portable loops.
    Detection process(std::span<const float> magnitudes) noexcept {
        if (const FrameStatus s = check_frame(magnitudes, N); s != FrameStatus::ok) {
            return Detection::rejected(s);
        }
        return without_phase([&](std::size_t i) noexcept { return to_mag16(magnitudes[i]); });
    }

    [[nodiscard]] bool ringdown_calibrated() const noexcept {
        return ringdown_.frames() >= adaptive_.calibration_frames;
    }
    /// Where the learned ringdown sinks below the fixed threshold (R until calibrated).
    [[nodiscard]] std::size_t ringdown_end() const noexcept {
        return ringdown_calibrated() ? ringdown_.end(settings_.threshold) : R;
    }
    /// First sample that may produce a detection now.
    [[nodiscard]] std::size_t mask() const noexcept {
        return ringdown_calibrated() ? adaptive_.min_mask : R;
    }
    /// Threshold (LSB) at sample i for the latest frame's statistics.
    [[nodiscard]] float threshold(std::size_t i) const noexcept {
        return from_mag16(threshold_for(i, cfar_mean_at(i)));
    }
    [[nodiscard]] bool band_calibrated(std::size_t i) const noexcept {
        return floor_.frames(floor_.band_of(i)) >= adaptive_.floor_frames;
    }
    [[nodiscard]] float filtered(std::size_t i) const noexcept {
        return i < N ? from_mag16(ema_.values()[i]) : 0.0F;
    }
    [[nodiscard]] std::span<const Mag16, N> filtered_values() const noexcept {
        return ema_.values();
    }
    [[nodiscard]] const RingdownTemplate<W>& ringdown_template() const noexcept {
        return ringdown_;
    }
    [[nodiscard]] const BandPeakTracker<N, B>& noise_peaks() const noexcept { return floor_; }

private:
    static constexpr std::size_t groups = N / 4;  // groups of four samples (kernel shapes)
    // Shapes the kernels take: groups of four samples, bands of 8 that the packed band kernels
    // take (BandPeakTracker::packed), a template window of whole bands.
    static constexpr bool kernel_shape = kernel_cortex_m4::supports_ks<Ks> &&
                                         BandPeakTracker<N, B>::packed && (N % 4) == 0 &&
                                         (W % B) == 0;

    static constexpr std::uint32_t q8(float f) noexcept {
        return static_cast<std::uint32_t>(f * 256.0F + 0.5F);
    }

    void apply(const PipelineSettings& s, const AdaptiveSettings& a) noexcept {
        settings_ = s;
        adaptive_ = a;
        fixed_threshold_ = threshold_as<Mag16>(s.threshold);
        min_threshold_ = threshold_as<Mag16>(a.min_threshold);
        peak_margin_q8_ = q8(a.peak_margin);
        cfar_q8_ = q8(a.cfar_factor);
        if (adaptive_.min_mask >= N) { adaptive_.min_mask = static_cast<std::uint16_t>(R); }
        // Each band's threshold before the CFAR term (threshold_for() without it, the fixed
        // threshold while the band is not calibrated), kept by the tracker for the prefilter.
        floor_.set_rule(PeakThresholdRule{peak_margin_q8_, min_threshold_, fixed_threshold_,
                                          adaptive_.floor_frames});
    }

    // The chain on the portable per-sample loops (the specification of the kernels).
    Detection portable(std::span<const IqSample> frame) noexcept {
        const bool calibrated = ringdown_calibrated();
        const SqrtfMagnitude magnitude{};
        filter([&](std::size_t i) noexcept {
            return calibrated && i < W ? to_mag16(ringdown_.residual(i, frame[i]))
                                       : to_mag16(magnitude(frame[i]));
        });
        return finish(frame, detect(calibrated), nullptr);
    }

    // Learning after the first peak `first` of a valid I/Q frame, and its Detection (`maxima`:
    // the band maxima of the kernel path, or nullptr).
    Detection finish(std::span<const IqSample> frame, std::size_t first,
                     const std::uint32_t* maxima) noexcept {
        const bool calibrated = ringdown_calibrated();
        if (!calibrated || first == no_crossing || first >= W + cfar_guard) {
            if (in_hover()) {
                ringdown_.learn(frame);
            } else {
                ringdown_.learn_alternate(frame);
            }
        }
        learn_floor(first, maxima);
        if (!calibrated && ringdown_calibrated()) {
            // The window's inputs change from |iq| to |iq - template|: restart its filter and
            // its noise statistics from the next frame on. The window's bands restart from a
            // peak of zero (after this frame's update, which still saw |iq|), so they climb to
            // the subtracted noise peaks during the rest of the start-up hover (floor_frames
            // frames) and are calibrated, and settled, when it ends.
            floor_.restart_bands_before(W);
            reseed_window_ = true;
        }
        return crossing_detection<Mag16>(ema_.values(), first, 0, threshold_at_, settings_);
    }

    // The kernel path of process(): magnitudes (|iq - template| in the window once calibrated)
    // and the EMA in groups of four samples, then every band's maximum, which serves twice: as
    // the prefilter of the first-peak search (a band whose maximum lies at or below its
    // threshold before the CFAR term cannot hold the first peak, so detect()'s exact rule runs
    // on the other bands only, in order) and for the band update after it (`maxima`).
    std::size_t kernel_first_peak(const IqSample* frame, std::uint32_t* maxima) noexcept {
        const bool calibrated = ringdown_calibrated();
        const std::size_t start = calibrated ? adaptive_.min_mask : R;
        if constexpr (kernel_shape) {
            Mag16* const y = ema_.data();
            constexpr std::size_t wg = W / 4;
            if (!ema_.seeded()) {  // the first frame after a reset (never calibrated): y = x
                kernel_cortex_m4::sqrtf_ema_groups<Ks, groups, true>(frame, y);
            } else if (calibrated) {
                const IqSample* const t = ringdown_.values().data();
                if (reseed_window_) {  // the first frame after the calibration: y = x
                    kernel_cortex_m4::residual_ema_groups<Ks, wg, true>(frame, t, y);
                } else {
                    kernel_cortex_m4::residual_ema_groups<Ks, wg>(frame, t, y);
                }
                kernel_cortex_m4::sqrtf_ema_groups<Ks, groups - wg>(frame + W, y + W);
            } else {
                kernel_cortex_m4::sqrtf_ema_groups<Ks, groups>(frame, y);
            }
            ema_.end_frame();
            reseed_window_ = false;
            return prefiltered_first_peak(start, maxima);
        }
        threshold_at_ = fixed_threshold_;
        return no_crossing;
    }

    // detect(), from the filtered frame: every band's maximum into `maxima`, and the exact rule
    // on the bands whose maximum lies above their threshold (before the CFAR term), in order.
    std::size_t prefiltered_first_peak(std::size_t start, std::uint32_t* maxima) noexcept {
        if constexpr (kernel_shape) {
            const Mag16* const thresholds = floor_.thresholds();  // 4-byte aligned
            for (std::uint32_t bits = floor_.prefilter(ema_.values(), maxima); bits != 0;
                 bits &= bits - 1U) {
                const auto k = static_cast<std::size_t>(std::countr_zero(bits));
                // Non-zero halves: the bands of the pair whose maximum is above the threshold
                // (the padding band after an odd last band has a maximum of 0).
                std::uint32_t over;
                std::memcpy(&over, thresholds + 2 * k, sizeof over);
                over = m4::uqsub16(maxima[k], over);
                if ((over & 0xFFFFU) != 0U) {
                    if (const std::size_t i = band_first_peak(2 * k, start); i != no_crossing) {
                        return i;
                    }
                }
                if ((over >> 16U) != 0U) {
                    if (const std::size_t i = band_first_peak(2 * k + 1, start); i != no_crossing) {
                        return i;
                    }
                }
            }
        }
        threshold_at_ = fixed_threshold_;
        return no_crossing;
    }

    // detect()'s rule on band b, whose maximum is above its threshold: a calibrated band whose
    // samples all have their whole CFAR window takes band_first_peak (one word test per pair of
    // values, the CFAR sum only for a value above the band's threshold), any other first_peak_in.
    std::size_t band_first_peak(std::size_t b, std::size_t start) noexcept {
        const std::size_t begin = b * B;
        const std::size_t end = begin + B < N ? begin + B : N;
        if (begin >= start + cfar_guard + cfar_cells &&
            floor_.frames(b) >= adaptive_.floor_frames) {
            static_assert(cfar_cells == 16 && cfar_guard == 4, "band_first_peak's window");
            const std::uint32_t tb = floor_.threshold(b);
            std::uint32_t by_cfar = 0;
            const auto n = static_cast<std::uint32_t>(end - begin);
            const std::uint32_t j =
                kernel_cortex_m4::band_first_peak(ema_.data() + begin, n, tb, cfar_q8_, by_cfar);
            if (j == n) { return no_crossing; }
            threshold_at_ = static_cast<Mag16>(by_cfar > tb ? by_cfar : tb);
            return begin + j;
        }
        return end <= start ? no_crossing : first_peak_in(begin, end, start);
    }

    // detect()'s rule on the samples [begin, end) of one band whose maximum is above the band's
    // threshold, or no_crossing. The CFAR sum is computed only for a sample above the band's
    // threshold, and slid from one such sample to the next.
    std::size_t first_peak_in(std::size_t begin, std::size_t end, std::size_t start) noexcept {
        const Mag16* const y = ema_.data();
        const std::uint32_t tb = floor_.threshold(begin / B);
        std::size_t i = begin < start ? start : begin;
        if (!band_calibrated(begin)) {  // the reference rule: fixed threshold, mask R
            for (i = i < R ? R : i; i < end; ++i) {
                if (y[i] > tb) {
                    threshold_at_ = fixed_threshold_;
                    return i;
                }
            }
            return no_crossing;
        }
        const std::size_t full = start + cfar_guard + cfar_cells;  // >= 20: never 0
        std::size_t summed = 0;  // the sample whose CFAR sum `sum` holds (0: none)
        std::uint32_t sum = 0;
        for (; i < end; ++i) {
            const std::uint32_t v = y[i];
            if (v <= tb) { continue; }
            std::uint32_t t = tb;
            if (i >= full) {
                static_assert(cfar_cells == 16, "sum16 adds 16 cells");
                if (summed == 0) {
                    sum = kernel_cortex_m4::sum16(y + (i - cfar_guard - cfar_cells));
                } else {
                    for (; summed < i; ++summed) {  // slide from the previous sample
                        sum += std::uint32_t{y[summed - cfar_guard]} -
                               y[summed - cfar_guard - cfar_cells];
                    }
                }
                summed = i;
                const std::uint32_t by_cfar = ((sum / cfar_cells) * cfar_q8_) >> 8U;
                if (v <= by_cfar) { continue; }
                t = by_cfar > t ? by_cfar : t;
            }
            threshold_at_ = static_cast<Mag16>(t);
            return i;
        }
        return no_crossing;
    }

    // Magnitudes without phase (amplitudes, floats): no ringdown subtraction, mask R.
    template <class Source>
    Detection without_phase(Source&& source) noexcept {
        filter(source);
        const std::size_t first = detect(false);
        learn_floor(first);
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
        const std::size_t start = mask();
        if (i < start + cfar_guard + cfar_cells) { return 0; }
        std::uint32_t sum = 0;
        for (std::size_t j = i - cfar_guard - cfar_cells; j < i - cfar_guard; ++j) {
            sum += ema_.values()[j];
        }
        return sum / cfar_cells;
    }

    [[nodiscard]] Mag16 threshold_for(std::size_t i, std::uint32_t cfar_mean) const noexcept {
        if (!band_calibrated(i)) { return fixed_threshold_; }
        std::uint32_t t = min_threshold_;
        const std::uint32_t by_peak = (floor_.peak(floor_.band_of(i)) * peak_margin_q8_) >> 8U;
        const std::uint32_t by_cfar = (cfar_mean * cfar_q8_) >> 8U;
        t = by_peak > t ? by_peak : t;
        t = by_cfar > t ? by_cfar : t;
        return static_cast<Mag16>(t < mag16_max ? t : mag16_max);
    }

    std::size_t detect(bool calibrated) noexcept {
        const auto y = ema_.values();
        const std::size_t start = calibrated ? adaptive_.min_mask : R;
        std::uint32_t sum = 0;  // running sum of the reference cells
        for (std::size_t i = start; i < N; ++i) {
            if (i >= start + cfar_guard + 1) { sum += y[i - cfar_guard - 1]; }
            if (i >= start + cfar_guard + cfar_cells + 1) {
                sum -= y[i - cfar_guard - cfar_cells - 1];
            }
            const bool full = i >= start + cfar_guard + cfar_cells;
            const bool trusted = band_calibrated(i);
            // Uncalibrated bands follow the reference rule, mask R included.
            if (!trusted && i < R) { continue; }
            const Mag16 t =
                trusted ? threshold_for(i, full ? sum / cfar_cells : 0U) : fixed_threshold_;
            if (y[i] > t) {
                threshold_at_ = t;
                return i;
            }
        }
        threshold_at_ = fixed_threshold_;
        return no_crossing;
    }

    // At start-up (the free-space hover: template frames, then one floor_frames span more
    // for the window's bands, whose inputs changed) every band learns from every frame;
    // afterwards only the bands before the first detection do. Without the start-up phase a
    // high noise floor would trip the fixed threshold early in every frame and no band would
    // ever become target-free.
    void learn_floor(std::size_t first, const std::uint32_t* maxima = nullptr) noexcept {
        if (in_hover()) {
            ++startup_frames_;
            floor_.update(ema_.values(), N, maxima);
            return;
        }
        const std::size_t clear =
            first == no_crossing ? N : (first > cfar_guard ? first - cfar_guard : 0);
        floor_.update_alternate(ema_.values(), clear, maxima);
    }

    // True during the start-up hover (its valid frames: calibration_frames + floor_frames).
    [[nodiscard]] bool in_hover() const noexcept {
        return startup_frames_ < std::size_t{adaptive_.calibration_frames} + adaptive_.floor_frames;
    }

    PipelineSettings settings_{};
    AdaptiveSettings adaptive_{};
    SlowTimeEma<Mag16, N, Ks> ema_{};
    RingdownTemplate<W> ringdown_{};
    BandPeakTracker<N, B> floor_{};
    std::uint32_t peak_margin_q8_ = 358;
    std::uint32_t cfar_q8_ = 768;
    Mag16 fixed_threshold_ = 12000;
    Mag16 min_threshold_ = 3000;
    Mag16 threshold_at_ = 12000;
    std::uint16_t startup_frames_ = 0;
    bool reseed_window_ = false;
};

/// The reference chain with self-calibration: N = 340, K_s = 3, a 64-sample ringdown
/// template, 8-sample noise bands.
using adaptive_pipeline = AdaptiveEchoPipeline<340, 3, paper_ringdown_samples, 64, 8>;

}  // namespace batdeck
