// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: the real-sensor profile of the simulator (issue 11). It generates ICU-30201
/// on-sensor amplitude frames (SonicLib `CH_OUTPUT_AMP`, uint16 per sample) whose statistics
/// are those of the real Crazyflie recordings in SPEC.md, section "Real sensors" (the "table"
/// below): blanking, ringdown tail, a correlated noise floor of 2-6k, wall echoes that vary
/// and fade from frame to frame, two horn designs. Every frame comes with its ground truth.
///
///     RealSensorStream s(RealSensorProfile::circular_horn_2m(), StandScene{2.0F}, seed);
///     std::vector<std::uint16_t> frame(s.profile().samples);
///     const RealFrameTruth truth = s.next(frame);  // frame 0 at t = 0, then 1 / frame rate
///
/// The model, per sample i of frame n (every constant is a RealSensorProfile field, with its
/// source there):
///   value = min(65535, | g_n (N_n[i] + sum E_n,e[i]) + R[i] |),   i >= blank_samples
///   N  noise: magnitude (floor + m[i]) exp(sigma g[i]) (log-normal, so that p10/p90/p99 and
///      the spread match the table), phase of a complex Gaussian process; g and the phase are
///      white noise smoothed along fast time by a 5-tap kernel (the CIC decimation: lag-1 0.8,
///      lag-2 0.5) and AR(1) along slow time (the per-frame correlation);
///   E  echoes: complex pulses (flat-topped envelope of the table's half-height width) added to
///      the noise as complex numbers, with a log-normal peak from frame to frame;
///   R  the ringdown tail (coherent, the transducer's own);
///   g  1, or a fade of the whole received signal in a fraction of the frames (horizontal horn
///      at 2.5 m: the table's echo p10 of 2.6k and noise p10 of 0.13).
/// Echo geometry comes from the simulator's EchoModel (sim/echo_model.hpp: distances, beam,
/// 1/r, air absorption, reflection of the material), scaled so that a concrete wall on axis
/// at the profile's reference distance returns the profile's echo. The I/Q model is unchanged.

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "batdeck/core/units.hpp"
#include "batdeck/sim/echo_model.hpp"
#include "batdeck/sim/experiments.hpp"
#include "batdeck/sim/rng.hpp"
#include "batdeck/sim/scene.hpp"

namespace batdeck::sim {

/// The horn in front of the sensor: the recordings' circular and horizontal horns, or a generic
/// one.
enum class HornKind : unsigned char { circular, horizontal, generic };

/// "circular", "horizontal" or "generic".
[[nodiscard]] constexpr const char* to_string(HornKind h) noexcept {
    return enum_name(h, std::array{"circular", "horizontal", "generic"}, "unknown");
}

/// A gain drawn uniform in [min, max] (a fade's).
struct GainRange {
    double min = 1.0;  ///< lower end
    double max = 1.0;  ///< upper end
    /// Not negative, and min <= max.
    [[nodiscard]] bool valid() const noexcept { return min >= 0.0 && min <= max; }
};

/// The settings of the real-sensor model. "Table" = SPEC.md "Real sensors" (= issue 11).
struct RealSensorProfile {
    /// The profile's name (a preset's, e.g. "circular-2m").
    std::string name = "generic";
    /// The horn it models.
    HornKind horn = HornKind::generic;

    // --- measurement ----------------------------------------------------------------------
    double f_op_hz = 50000.0;           ///< SPEC sensor table (nominal f_op)
    OdrDivider odr = OdrDivider::div4;  ///< table: the recordings use N = 4
    std::size_t samples = 340;          ///< SPEC sensor table: 340 samples per measurement
    /// Frames per second; the table: below 33 Hz, the paper logs at ~4.8 Hz. Only the
    /// timestamps depend on it: every correlation below is per frame.
    float frame_rate_hz = 4.8F;

    // --- blanking (table: samples 0-13 are blanked, at most 800-950 LSB) -------------------
    /// Samples the sensor blanks at the start of a frame.
    std::size_t blank_samples = 14;
    /// Median of a blanked sample; with blank_log_sigma the maximum of the 14 lands at ~870.
    double blank_level_lsb = 640.0;
    /// Spread of a blanked sample (sigma of its log-normal magnitude).
    double blank_log_sigma = 0.15;

    // --- ringdown tail (table: a peak of 6.4-7.9k at sample 20-29) -------------------------
    /// Coherent amplitude of the tail at its peak (the measured peak is |tail + noise|,
    /// higher: the presets are calibrated so that it lands at ~7k).
    double tail_peak_lsb = 6500.0;
    /// Sample of the tail's peak.
    double tail_peak_index = 24.0;
    double tail_width_samples = 2.6;  ///< standard deviation of the Gaussian tail, samples
    /// Carrier phase of the tail, radians.
    double tail_phase_rad = 0.6;
    /// The noise rises from noise_ramp_start x the floor after the blanking to the full floor
    /// at noise_ramp_end (assumed: the table's tail peak does not grow with the floor, so the
    /// noise under the tail must be lower than the floor measured from sample 30 on).
    double noise_ramp_start = 0.1;
    /// Sample at which the noise reaches the full floor.
    std::size_t noise_ramp_end = 32;

    // --- noise -----------------------------------------------------------------------------
    /// Median of the noise floor (table: 4,456 / 4,508 / 5,670 / 5,081; other recordings
    /// 2.1-4.7k).
    double floor_lsb = 4500.0;
    /// sigma of the log-normal magnitude: p10 0.68, p90 1.48, p99 2.03, spread 0.32 x the
    /// median (table: p10 0.65, p90 1.5, p99 2.0, spread ~0.35).
    double noise_log_sigma = 0.305;
    /// Standard deviation of the per-sample means along the frame (table: the per-sample
    /// means differ by 150-550 LSB; recording_stats.py reports their standard deviation,
    /// which also holds the estimation noise of 19-108 frames).
    double mean_profile_std_lsb = 150.0;
    /// Lag-1 correlation at a fixed sample from frame to frame (table: 0.01-0.09, 0.3-0.5 in
    /// two recordings).
    double slow_correlation = 0.05;
    /// Fast-time smoothing of the noise (the CIC decimation): its autocorrelation is 0.81 at
    /// lag 1, 0.52 at lag 2, 0.21 at lag 3 (table: lag-1 0.8, lag-2 0.5).
    std::array<double, 5> fast_kernel{0.345, 1.095, 1.0, 1.095, 0.345};
    /// The noise's phase is a complex Gaussian process smoothed by a box of this many samples
    /// (an amplitude recording does not show it; assumed so that echoes keep the table's width
    /// of 9-13 samples: a phase that turns within the echo splits it into humps).
    std::size_t phase_smoothing_samples = 6;

    // --- echo ------------------------------------------------------------------------------
    /// Where the preset's echo was measured (the table's wall distance).
    double reference_distance_m = 2.0;
    /// Median coherent peak of a concrete wall on axis at reference_distance_m (the measured
    /// peak is |echo + noise| over the echo: the presets are calibrated so that its median is
    /// the table's raw wall-echo peak).
    double echo_lsb = 14000.0;
    /// Frame-to-frame variation of the coherent echo peak: relative sigma of a Gaussian factor
    /// 1 + sigma x (at least 0.05) (table: echo peak p10 / p50 / p90 of 12.1k / 14.8k / 17.0k
    /// and the like; most of the measured variation is the noise's).
    double echo_sigma = 0.14;
    /// The same above the median (a two-piece normal; negative: echo_sigma): the table's
    /// horizontal horn at 2 m varies more below its median (8.2k / 11.6k / 13.9k).
    double echo_sigma_up = -1.0;
    /// Lag-1 correlation of that factor from frame to frame (not in the table: white).
    double echo_slow_correlation = 0.0;
    /// Width of the noiseless echo envelope at half height, samples (table: 9-13). The
    /// envelope is flat-topped, exp(-x^4 / 2) (an 8-sample burst through the CIC filter); 14
    /// reads as 9-11 on the noisy frames with recording_stats.py.
    double echo_width_samples = 14.0;
    /// Oblique walls return wider echoes: the width grows by this x (1 / cos(angle) - 1)
    /// (SPEC characterization: at 45 deg the peak comes from the closest point, weaker and
    /// wider; the factor is assumed).
    double oblique_widening = 1.0;
    /// Fraction of frames in which the whole received signal fades (table: the horizontal horn
    /// at 2.5 m, echo p10 2.6k and noise p10 0.13 x the median; 0 elsewhere).
    double fade_probability = 0.0;
    /// The fade's gain on the noise (one gain on both cannot give the table's noise p10 of
    /// 0.13 x the median and echo p10 of 0.27 x its median).
    GainRange fade_noise_gain{0.03, 0.15};
    /// The fade's gain on the echo.
    GainRange fade_echo_gain{0.25, 0.6};
    /// Ground truth: an echo counts as present in a frame when it lies in the frame, did not
    /// fade, and its coherent peak (after the frame's variation) is at least this x floor_lsb
    /// (the table's weakest echo, horizontal horn at 2.5 m, has a coherent peak of ~0.8 x
    /// the floor and reads as 1.9 x).
    double present_min_echo_to_floor = 0.3;
    /// Echoes weaker than this x floor_lsb (nominal) are no candidate for the "first echo" of
    /// the ground truth (e.g. the floor far below the beam).
    double candidate_min_echo_to_floor = 0.3;
    /// Stand scenes: keep the floor-wall corner echo of the I/Q model (off: the table's wall
    /// echoes are single, 9-13 samples wide).
    bool stand_floor_corner = false;

    /// The table's rows. The coherent echo_lsb / tail_peak_lsb are calibrated so that
    /// recording_stats.py on a generated recording reports the row's figures.
    [[nodiscard]] static RealSensorProfile circular_horn_2m() {
        RealSensorProfile p;
        p.name = "circular-2m";
        p.horn = HornKind::circular;
        p.floor_lsb = 4456.0;
        p.reference_distance_m = 2.0;
        p.echo_lsb = 10900.0;  // table: 14,721 raw peak, p10/p50/p90 12.1k/14.8k/17.0k
        p.echo_sigma = 0.02;
        return p;
    }
    /// The table's row: circular horn, wall at 2.5 m.
    [[nodiscard]] static RealSensorProfile circular_horn_2_5m() {
        RealSensorProfile p = circular_horn_2m();
        p.name = "circular-2.5m";
        p.floor_lsb = 4508.0;
        p.reference_distance_m = 2.5;
        p.echo_lsb = 6700.0;  // table: 11,253 raw peak, 8.8k/11.3k/13.9k
        p.echo_sigma = 0.12;
        return p;
    }
    /// The table's row: horizontal horn, wall at 2.0 m.
    [[nodiscard]] static RealSensorProfile horizontal_horn_2m() {
        RealSensorProfile p;
        p.name = "horizontal-2m";
        p.horn = HornKind::horizontal;
        p.floor_lsb = 5670.0;
        p.reference_distance_m = 2.0;
        p.echo_lsb = 5500.0;  // table: 11,566 raw peak, 8.2k/11.6k/13.9k
        p.echo_sigma = 0.25;
        p.echo_sigma_up = 0.05;
        return p;
    }
    /// The table's row: horizontal horn, wall at 2.5 m.
    [[nodiscard]] static RealSensorProfile horizontal_horn_2_5m() {
        RealSensorProfile p = horizontal_horn_2m();
        p.name = "horizontal-2.5m";
        p.floor_lsb = 5330.0;  // table: 5,081 with the fades
        p.reference_distance_m = 2.5;
        p.echo_lsb = 4200.0;  // table: 9,614 raw peak, 2.6k/9.7k/11.5k (fades)
        p.echo_sigma = 0.0;
        p.fade_probability = 0.13;
        p.slow_correlation = 0.2;  // the fades pull the measured lag-1 down to ~0.05
        return p;
    }
    /// Any floor and echo / floor (as recording_stats.py measures it: median raw peak over
    /// floor median) for a concrete wall on axis at 2 m.
    [[nodiscard]] static RealSensorProfile generic(float floor_lsb, float echo_to_floor) {
        RealSensorProfile p;
        p.name = "generic";
        p.horn = HornKind::generic;
        p.floor_lsb = static_cast<double>(floor_lsb);
        p.reference_distance_m = 2.0;
        p.echo_lsb =
            coherent_echo_for(static_cast<double>(floor_lsb), static_cast<double>(echo_to_floor));
        p.echo_sigma = 0.12;
        return p;
    }

    /// The coherent peak whose measured peak (the maximum of |echo + noise| over the echo)
    /// has the median `echo_to_floor` x floor: the measured peak exceeds the coherent one by
    /// 0.92 x the floor at echo / floor 3.3 and by 1.17 x at 1.9 (calibrated on the presets and
    /// on generic profiles).
    [[nodiscard]] static double coherent_echo_for(double floor_lsb, double echo_to_floor) {
        const double excess = 0.92 + 0.18 * (3.3 - echo_to_floor);
        return std::max(0.0, (echo_to_floor - excess) * floor_lsb);
    }

    /// Why the profile cannot generate frames; empty when it is fine.
    [[nodiscard]] std::string problem() const {
        if (!(f_op_hz >= 20000.0 && f_op_hz <= 250000.0)) { return "f_op must be 20-250 kHz"; }
        if (samples < 32 || samples > 4096) { return "samples must be 32..4096"; }
        if (!(frame_rate_hz > 0.0F && frame_rate_hz <= 1000.0F)) {
            return "frame rate must be within (0, 1000] Hz";
        }
        if (blank_samples >= samples) { return "blanking covers the whole frame"; }
        if (!(floor_lsb > 0.0 && floor_lsb < 65535.0)) { return "floor must be 0..65535 LSB"; }
        if (!(noise_log_sigma >= 0.0 && noise_log_sigma < 2.0)) { return "bad noise sigma"; }
        if (!(slow_correlation >= 0.0 && slow_correlation < 1.0) ||
            !(echo_slow_correlation >= 0.0 && echo_slow_correlation < 1.0)) {
            return "slow-time correlations must be within [0, 1)";
        }
        if (!(echo_lsb >= 0.0) || !(echo_width_samples > 0.5) || !(reference_distance_m > 0.05)) {
            return "bad echo settings";
        }
        if (!(fade_probability >= 0.0 && fade_probability <= 1.0) || !fade_noise_gain.valid() ||
            !fade_echo_gain.valid()) {
            return "bad fade settings";
        }
        if (!(mean_profile_std_lsb >= 0.0) || !(tail_peak_lsb >= 0.0) ||
            !(blank_level_lsb >= 0.0)) {
            return "levels must not be negative";
        }
        return {};
    }

    /// The sample geometry (speed of sound of `air`).
    [[nodiscard]] SampleGeometry geometry(const Air& air = {}) const {
        SampleGeometry g;
        g.f_op_hz = static_cast<float>(f_op_hz);
        g.odr = odr;
        g.speed_of_sound_mps = static_cast<float>(air.speed_of_sound_mps());
        return g;
    }
};

/// What the stand scene's wall is made of.
enum class WallMaterial : unsigned char { concrete, glass };

/// "concrete" or "glass".
[[nodiscard]] constexpr const char* to_string(WallMaterial m) noexcept {
    return m == WallMaterial::glass ? "glass" : "concrete";
}

/// The sensor on a stand (0.7 m high, looking along +x) before a wall.
struct StandScene {
    float wall_distance_m = 2.0F;  ///< along the sensor's axis (issue 11: 0.3-3 m)
    /// 0: the wall faces the sensor; 45: turned by 45 deg (issue 11: 0-45 deg). The echo then
    /// comes from the wall's closest point, at wall_distance_m x cos(angle).
    float angle_deg = 0.0F;
    /// The wall's material.
    WallMaterial wall = WallMaterial::concrete;
    /// Height of the sensor above the floor, metres.
    float height_m = 0.7F;

    /// Empty when the scene is valid, else why not (for error messages).
    [[nodiscard]] std::string problem() const {
        if (!(wall_distance_m >= 0.1F && wall_distance_m <= 10.0F)) {
            return "wall distance must be 0.1-10 m";
        }
        if (!(angle_deg >= 0.0F && angle_deg <= 80.0F)) { return "angle must be 0-80 deg"; }
        if (!(height_m >= 0.05F && height_m <= 2.5F)) { return "height must be 0.05-2.5 m"; }
        return {};
    }
};

/// One echo of the real-sensor model (before the frame-to-frame variation).
struct RealEcho {
    double distance_m = 0.0;  ///< one-way distance to the reflecting point
    double peak_lsb = 0.0;    ///< coherent peak amplitude
    /// Carrier phase of the echo, radians.
    double phase_rad = 0.0;
    double width_samples = 10.0;  ///< at half height
    bool multipath = false;       ///< a floor-corner echo (never the truth's first echo)
    std::string obstacle;         ///< "" when unknown
    /// Its material (empty when unknown).
    std::string material;
};

/// The ground truth of one frame.
struct RealFrameTruth {
    /// Index of the frame from the start of the stream.
    std::size_t frame = 0;
    /// Its timestamp, microseconds from frame 0.
    std::uint64_t timestamp_us = 0;
    /// The first echo (nearest candidate) lies inside the frame, did not fade and is at
    /// least present_min_echo_to_floor x the floor in this frame.
    bool echo_present = false;
    bool in_range = false;  ///< the first echo lies inside the frame (present or faded)
    float distance_m = std::numeric_limits<float>::quiet_NaN();  ///< of the first echo
    std::size_t peak_index = 0;   ///< sample of the first echo's peak (CIC delay included)
    std::size_t first_index = 0;  ///< first sample at or above half its height
    std::size_t last_index = 0;   ///< last sample at or above half its height
    float peak_lsb = 0.0F;        ///< its coherent peak in this frame
    float fade_gain = 1.0F;       ///< < 1: the frame faded
    bool saturated = false;       ///< some sample clipped at 65535
    /// The obstacle that returned the first echo (empty: none or unknown).
    std::string obstacle;
    /// Its material.
    std::string material;
};

/// Turns the simulator's scene echoes (sim::EchoModel) into real-profile echoes: the same
/// distances, beam, spreading, absorption and reflection, scaled so that a concrete wall on
/// axis at the profile's reference distance returns profile.echo_lsb.
class RealEchoSource {
public:
    /// A source for `profile` in `air`, calibrated on a concrete wall at the profile's reference
    /// distance.
    explicit RealEchoSource(const RealSensorProfile& profile, Air air = {})
        : profile_(profile), model_(sensor_for(profile), air) {
        const Scene ref = wall_scene(profile.reference_distance_m, 90.0, "concrete", 0.7);
        SensorPose pose;
        pose.position = {0.0, 0.0, 0.7};
        std::vector<Echo> echoes;
        model_.echoes(ref, pose, echoes);
        double best = 0.0;
        for (const Echo& e : echoes) {
            if (!e.multipath && e.obstacle == 0) { best = std::max(best, std::abs(e.amplitude)); }
        }
        scale_ = best > 0.0 ? profile.echo_lsb / best : 0.0;
    }

    /// The echoes of `scene` seen from `pose`, strongest components only (>= 1 % of the floor).
    void echoes(const Scene& scene, const SensorPose& pose, std::vector<RealEcho>& out) const {
        out.clear();
        model_.echoes(scene, pose, scratch_);
        for (const Echo& e : scratch_) {
            RealEcho r;
            r.distance_m = e.distance_m;
            r.peak_lsb = std::abs(e.amplitude) * scale_;
            if (r.peak_lsb < 0.01 * profile_.floor_lsb) { continue; }
            r.phase_rad = std::arg(e.amplitude);
            r.width_samples = profile_.echo_width_samples;
            r.multipath = e.multipath;
            auto [obstacle, material] = scene.names_of(e.obstacle);
            r.obstacle = std::move(obstacle);
            r.material = std::move(material);
            out.push_back(std::move(r));
        }
    }

    /// The simulator's echo model it starts from.
    [[nodiscard]] const EchoModel& model() const noexcept { return model_; }
    /// The calibration factor from the echo model's amplitudes to the profile's, LSB per LSB.
    [[nodiscard]] double scale() const noexcept { return scale_; }

private:
    static UltrasoundSensor sensor_for(const RealSensorProfile& p) {
        UltrasoundSensor s;
        s.f_op_hz = p.f_op_hz;
        s.odr = p.odr;
        s.samples = p.samples;
        return s;
    }

    RealSensorProfile profile_;
    EchoModel model_;
    double scale_ = 0.0;
    mutable std::vector<Echo> scratch_;
};

/// The echoes of a stand scene (a wall before the sensor on a stand).
[[nodiscard]] inline std::vector<RealEcho> stand_echoes(const RealSensorProfile& profile,
                                                        const StandScene& stand, Air air = {}) {
    const RealEchoSource source(profile, air);
    const double angle = static_cast<double>(stand.angle_deg);
    const Scene scene = wall_scene(static_cast<double>(stand.wall_distance_m), 90.0 - angle,
                                   to_string(stand.wall), static_cast<double>(stand.height_m));
    SensorPose pose;
    pose.position = {0.0, 0.0, static_cast<double>(stand.height_m)};
    std::vector<RealEcho> echoes;
    source.echoes(scene, pose, echoes);
    const double widen =
        1.0 + profile.oblique_widening * (1.0 / std::cos(angle * std::numbers::pi / 180.0) - 1.0);
    for (RealEcho& e : echoes) {
        if (e.obstacle != "floor") { e.width_samples *= widen; }
    }
    if (!profile.stand_floor_corner) {
        std::erase_if(echoes, [](const RealEcho& e) { return e.multipath; });
    }
    return echoes;
}

/// Generates real-profile amplitude frames, deterministic for a seed.
class RealSensorStream {
public:
    /// A stand scene: the same echoes in every frame (they vary as the profile says).
    RealSensorStream(const RealSensorProfile& profile, const StandScene& stand, std::uint64_t seed)
        : RealSensorStream(profile, seed) {
        if (const std::string why = stand.problem(); !why.empty()) {
            throw std::invalid_argument("stand scene: " + why);
        }
        stand_ = sim::stand_echoes(profile_, stand);
        has_stand_ = true;
    }

    /// Echoes given per frame (flights: next(amplitudes, echoes)).
    RealSensorStream(const RealSensorProfile& profile, std::uint64_t seed)
        : profile_(profile), rng_(seed), geometry_(profile.geometry()) {
        if (const std::string why = profile_.problem(); !why.empty()) {
            throw std::invalid_argument("real-sensor profile: " + why);
        }
        const std::size_t n = profile_.samples;
        const std::size_t raw = n + profile_.fast_kernel.size() - 1;
        const std::size_t raw_phase =
            n + std::max<std::size_t>(1, profile_.phase_smoothing_samples) - 1;
        white_mag_.resize(raw);
        white_re_.resize(raw_phase);
        white_im_.resize(raw_phase);
        for (std::size_t k = 0; k < raw; ++k) { white_mag_[k] = rng_.normal(); }
        for (std::size_t k = 0; k < raw_phase; ++k) {
            white_re_[k] = rng_.normal();
            white_im_[k] = rng_.normal();
        }
        double e2 = 0.0;
        for (const double h : profile_.fast_kernel) { e2 += h * h; }
        kernel_norm_ = e2 > 0.0 ? 1.0 / std::sqrt(e2) : 0.0;
        // per-sample means: a smooth random profile (a few slow sines), standard deviation
        // mean_profile_std_lsb over the frame
        mean_.assign(n, 0.0);
        for (int h = 0; h < 4; ++h) {
            const double cycles = rng_.uniform(0.5, 4.0);
            const double phase = rng_.uniform(0.0, 2.0 * std::numbers::pi);
            const double a = rng_.normal();
            for (std::size_t k = 0; k < n; ++k) {
                mean_[k] += a * std::sin(2.0 * std::numbers::pi * cycles * static_cast<double>(k) /
                                             static_cast<double>(n) +
                                         phase);
            }
        }
        double m = 0.0;
        double v = 0.0;
        for (const double x : mean_) { m += x; }
        m /= static_cast<double>(n);
        for (const double x : mean_) { v += (x - m) * (x - m); }
        const double sd = std::sqrt(v / static_cast<double>(n));
        for (double& x : mean_) {
            x = sd > 0.0 ? (x - m) / sd * profile_.mean_profile_std_lsb : 0.0;
        }
        echo_state_ = rng_.normal();
        ramp_.assign(n, 1.0);
        const std::size_t b = profile_.blank_samples;
        const std::size_t e = std::max(profile_.noise_ramp_end, b + 1);
        for (std::size_t k = 0; k < std::min(e, n); ++k) {
            const double x = k < b ? 0.0 : static_cast<double>(k - b) / static_cast<double>(e - b);
            ramp_[k] = profile_.noise_ramp_start + (1.0 - profile_.noise_ramp_start) * x * x * x;
        }
    }

    /// The next frame of a stand scene into `amplitudes` (profile().samples values).
    RealFrameTruth next(std::span<std::uint16_t> amplitudes) {
        if (!has_stand_) {
            throw std::logic_error("RealSensorStream::next: no stand scene; pass the echoes");
        }
        return next(amplitudes, stand_);
    }

    /// The next frame with the given echoes (e.g. RealEchoSource on a flight's pose).
    RealFrameTruth next(std::span<std::uint16_t> amplitudes, const std::vector<RealEcho>& echoes) {
        const std::size_t n = profile_.samples;
        if (amplitudes.size() != n) {
            throw std::invalid_argument("RealSensorStream::next: the frame must hold " +
                                        std::to_string(n) + " samples");
        }
        RealFrameTruth truth;
        truth.frame = frame_;
        truth.timestamp_us = timestamp_us();

        // slow time: AR(1) on the white inputs (the fast-time kernel keeps its shape)
        if (frame_ > 0) {
            const double r = profile_.slow_correlation;
            const double q = std::sqrt(1.0 - r * r);
            for (double& w : white_mag_) { w = r * w + q * rng_.normal(); }
            for (std::size_t k = 0; k < white_re_.size(); ++k) {
                white_re_[k] = r * white_re_[k] + q * rng_.normal();
                white_im_[k] = r * white_im_[k] + q * rng_.normal();
            }
            const double re = profile_.echo_slow_correlation;
            echo_state_ = re * echo_state_ + std::sqrt(1.0 - re * re) * rng_.normal();
        }
        double fade_noise = 1.0;
        double fade = 1.0;  // of the echo
        // one fade at a random frame of every block of 1 / fade_probability frames (jittered
        // strata), so that a short recording holds its share and the fades stay uncorrelated
        if (profile_.fade_probability > 0.0 && frame_ % fade_block() == 0) {
            fade_at_ = frame_ +
                       static_cast<std::size_t>(rng_.uniform() * static_cast<double>(fade_block()));
        }
        bool faded = false;
        if (profile_.fade_probability > 0.0 && frame_ == fade_at_) {
            faded = true;
            fade_noise = rng_.uniform(profile_.fade_noise_gain.min, profile_.fade_noise_gain.max);
            fade = rng_.uniform(profile_.fade_echo_gain.min, profile_.fade_echo_gain.max);
        }
        const double up =
            profile_.echo_sigma_up < 0.0 ? profile_.echo_sigma : profile_.echo_sigma_up;
        const double echo_factor =
            std::max(0.05, 1.0 + (echo_state_ < 0.0 ? profile_.echo_sigma : up) * echo_state_);
        const double echo_phase = rng_.uniform(0.0, 2.0 * std::numbers::pi);
        truth.fade_gain = static_cast<float>(fade);

        // noise
        frame_buf_.assign(n, {});
        const auto& h = profile_.fast_kernel;
        const std::size_t lp = std::max<std::size_t>(1, profile_.phase_smoothing_samples);
        double zr = 0.0;  // running box sums of the phase process
        double zi = 0.0;
        for (std::size_t k = 0; k + 1 < lp; ++k) {
            zr += white_re_[k];
            zi += white_im_[k];
        }
        for (std::size_t i = 0; i < n; ++i) {
            double g = 0.0;
            for (std::size_t k = 0; k < h.size(); ++k) { g += h[k] * white_mag_[i + k]; }
            zr += white_re_[i + lp - 1];
            zi += white_im_[i + lp - 1];
            if (i > 0) {
                zr -= white_re_[i - 1];
                zi -= white_im_[i - 1];
            }
            g *= kernel_norm_;
            const double mag = std::max(0.0, profile_.floor_lsb + mean_[i]) *
                               std::exp(profile_.noise_log_sigma * g) * ramp_[i];
            const double zm = std::hypot(zr, zi);
            const std::complex<double> unit =
                zm > 0.0 ? std::complex<double>(zr / zm, zi / zm) : std::complex<double>(1.0, 0.0);
            frame_buf_[i] = fade_noise * mag * unit;
        }
        // echoes, and the ground truth's first echo
        const RealEcho* first = nullptr;
        for (const RealEcho& e : echoes) {
            const double peak = e.peak_lsb * echo_factor;
            const double centre =
                static_cast<double>(geometry_.index_at(static_cast<float>(e.distance_m)));
            const double sigma = 0.5 * e.width_samples / std::pow(2.0 * std::log(2.0), 0.25);
            const std::complex<double> a = std::polar(fade * peak, e.phase_rad + echo_phase);
            const auto lo = static_cast<long>(std::floor(centre - 3.0 * sigma));
            const auto hi = static_cast<long>(std::ceil(centre + 3.0 * sigma));
            for (long k = std::max(0L, lo); k <= std::min(static_cast<long>(n) - 1, hi); ++k) {
                const double x = (static_cast<double>(k) - centre) / sigma;
                frame_buf_[static_cast<std::size_t>(k)] += a * std::exp(-0.5 * x * x * x * x);
            }
            if (!e.multipath &&
                e.peak_lsb >= profile_.candidate_min_echo_to_floor * profile_.floor_lsb &&
                (first == nullptr || e.distance_m < first->distance_m)) {
                first = &e;
            }
        }
        if (first != nullptr) {
            const double centre =
                static_cast<double>(geometry_.index_at(static_cast<float>(first->distance_m)));
            const double half = 0.5 * first->width_samples;
            truth.distance_m = static_cast<float>(first->distance_m);
            truth.in_range = centre >= 0.0 && centre < static_cast<double>(n);
            const auto clampi = [n](double v) {
                return static_cast<std::size_t>(std::clamp(v, 0.0, static_cast<double>(n - 1)));
            };
            truth.peak_index = clampi(std::round(centre));
            truth.first_index = clampi(std::ceil(centre - half));
            truth.last_index = clampi(std::floor(centre + half));
            truth.peak_lsb = static_cast<float>(first->peak_lsb * echo_factor * fade);
            truth.echo_present = truth.in_range && !faded &&
                                 first->peak_lsb * echo_factor >=
                                     profile_.present_min_echo_to_floor * profile_.floor_lsb;
            truth.obstacle = first->obstacle;
            truth.material = first->material;
        }
        // the fade, the ringdown tail, blanking, saturation
        const std::complex<double> tail_unit = std::polar(1.0, profile_.tail_phase_rad);
        for (std::size_t i = 0; i < n; ++i) {
            std::complex<double> v = frame_buf_[i];
            const double x =
                (static_cast<double>(i) - profile_.tail_peak_index) / profile_.tail_width_samples;
            if (x > -8.0 && x < 8.0) {
                v += profile_.tail_peak_lsb * std::exp(-0.5 * x * x) * tail_unit;
            }
            double value = std::abs(v);
            if (i < profile_.blank_samples) {
                value =
                    profile_.blank_level_lsb * std::exp(profile_.blank_log_sigma * rng_.normal());
            }
            if (value >= 65535.0) {
                value = 65535.0;
                truth.saturated = true;
            }
            amplitudes[i] = static_cast<std::uint16_t>(std::lround(value));
        }
        ++frame_;
        return truth;
    }

    /// Timestamp of the next frame, microseconds from frame 0 (frame / frame rate).
    [[nodiscard]] std::uint64_t timestamp_us() const noexcept {
        return static_cast<std::uint64_t>(std::llround(
            static_cast<double>(frame_) * 1e6 / static_cast<double>(profile_.frame_rate_hz)));
    }
    /// Frames generated so far.
    [[nodiscard]] std::size_t frames() const noexcept { return frame_; }
    /// The profile it generates.
    [[nodiscard]] const RealSensorProfile& profile() const noexcept { return profile_; }
    /// The stand scene's echoes (empty for a stream fed per frame).
    [[nodiscard]] const std::vector<RealEcho>& echoes() const noexcept { return stand_; }

private:
    [[nodiscard]] std::size_t fade_block() const noexcept {
        return std::max<std::size_t>(
            1, static_cast<std::size_t>(std::lround(1.0 / profile_.fade_probability)));
    }

    RealSensorProfile profile_;
    Rng rng_;
    SampleGeometry geometry_;
    std::vector<double> white_mag_;
    std::vector<double> white_re_;
    std::vector<double> white_im_;
    std::vector<double> mean_;
    std::vector<double> ramp_;
    std::vector<std::complex<double>> frame_buf_;
    double kernel_norm_ = 1.0;
    double echo_state_ = 0.0;
    std::size_t fade_at_ = static_cast<std::size_t>(-1);
    std::vector<RealEcho> stand_;
    bool has_stand_ = false;
    std::size_t frame_ = 0;
};

}  // namespace batdeck::sim
