// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: the physical echo model of the ICU-30201 with its 55° horn, producing the I/Q
/// frames the sensor delivers, so the firmware's pipeline runs on them unchanged.
///
/// One measurement = the sum, in complex baseband, of
///  - the transmit feed-through and ringdown: saturated while the 512-MUTCLK-cycle burst is
///    sent (32 f_op periods = 8 samples at N = 4, plus the CIC delay), then decaying with the
///    45-cycle active damping so that it meets the noise floor at about sample 18-20 (the
///    paper masks the first 20 samples);
///  - one echo per reflecting surface, from its closest point (the specular point of a plane
///    is the foot of the perpendicular; an angled wall's echo therefore comes from its closest
///    point, not from the centre of the beam: the paper's 45° result). Its complex amplitude:
///        A_ref * R * (1 m / rho) * 10^(-alpha (2 rho - 2 m) / 20) * g(theta)^2 * F
///    A_ref   the echo of an ideal infinite plane 1 m ahead, on axis (calibrated, see below)
///    R       the material's acoustic reflection coefficient
///    1/rho   spherical spreading of the image source (rho: distance to the reflecting point)
///    alpha   air absorption at f_op (ISO 9613-1: 1.7 dB/m at 50 kHz, 22 °C, 45 % RH)
///    g^2     the horn's two-way beam gain toward the reflecting point (BeamPattern)
///    F       how much of the first Fresnel zone the surface covers (fresnel_strip along
///            each axis of a finite face: a 2.5 cm desk edge returns ~0.4 of a wall at 1 m);
///            for curved surfaces the geometric-optics factor sqrt(a / (a + rho)) of a convex
///            cylinder of radius a (a 3 cm bicycle tube at 1 m: 0.12)
///    and the carrier phase exp(-j 2 pi L / lambda) of the round trip L, with the Doppler
///    rotation of a moving drone across the pulse;
///  - ground multipath: a surface standing on the floor forms a dihedral with it; its corner
///    returns a second echo at round trip 2 sqrt(rho_h^2 + h^2) (h: flight height), with the
///    floor's reflection coefficient and the beam gain toward the corner, overlapping and
///    interfering with the direct echo beyond ~2 m (the paper's "additional signal peaks");
///  - the motor noise (MotorNoise).
/// Each echo has the pulse shape of pulse_envelope: the burst through the transducer twice,
/// with the PMUT's bandwidth (6 kHz assumed: Q ~ 8) setting rise and decay, its rising edge (at
/// 30 % of the height) at round-trip time x ODR + the CIC delay, which the pipeline subtracts
/// again.
///
/// Calibration of A_ref (the one amplitude constant): the paper detects a concrete wall at 90°
/// reliably up to 2.5 m with the 6000 threshold after K_s = 3. A_ref = 36000 LSB puts the wall
/// at 2.5 m at a mean peak of ~8600 LSB (detected in 100 of 100 measurements) and at 3 m at
/// ~5300 LSB (detected in ~40 of 100), as `batdeck-sim characterize` shows. Closer than ~1.1 m
/// a hard wall saturates the int16 receive chain, as a real sensor does.
///
///  - concave right-angle corners between upright faces (room corners, a cupboard against a
///    wall): dihedral retro-reflectors seen from anywhere in front of both faces, and with the
///    floor trihedrals;
///  - rounded edges of upholstery (Obstacle::edge_radius_m), which return like tubes from any
///    direction between their faces.
///
/// Not modelled: occlusion (reflectors behind others still echo; first-peak ranging never
/// reaches them, as they are farther), higher-order reflections (never the first peak),
/// diffuse scattering from surface roughness (at 7 mm wavelength painted walls are mirrors:
/// its backscatter is far below the threshold).

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/units.hpp"
#include "batdeck/sim/acoustics.hpp"
#include "batdeck/sim/rng.hpp"
#include "batdeck/sim/scene.hpp"

namespace batdeck::sim {

/// The motor noise picked up by the PMUT while the drone flies (paper: "Motor Noise"): complex
/// Gaussian I and Q, so its magnitude is Rayleigh distributed with mean `mean_lsb` (the
/// paper's ~1700 AU floor; its largest values over a 100-frame characterisation reach ~6000,
/// the paper's threshold). Correlated in fast time (neighbouring samples) by the receive
/// bandwidth, and in slow time (consecutive measurements, 30 ms apart) because the motor
/// harmonics drift slowly: `slow_correlation` = 0.45 (complex) is fitted so that the
/// K_s = 3 EMA halves the noise standard deviation as the paper measured (white noise across
/// measurements would give -55 %).
///
/// Beyond the paper's drone (other Crazyflies, other motors and props: noise floors of 2-6k AU,
/// bursts), three more knobs, all off by default so that the default noise, and every random
/// number drawn, stays what it was:
///  - `range_variation`: the level varies slowly along the frame, mean_lsb x (1 + v sin(k /
///    `range_variation_samples`)) at sample k (the motor harmonics leak unevenly through the
///    receive chain's band-pass);
///  - `burst_probability`: per measurement, a motor-noise burst raises the level by a factor
///    drawn from [`burst_gain_min`, `burst_gain_max`] over `burst_min_samples` ..
///    `burst_max_samples` samples starting anywhere in the first `burst_start_max` samples
///    (a prop passing a cable, a motor's speed step). Its random draws come from the same
///    generator, only when the probability is above zero.
struct MotorNoiseSettings {
    /// false: no motor noise at all (an ideal receiver).
    bool enabled = true;
    /// Mean magnitude of the noise, LSB (the paper's floor: 1.7k).
    double mean_lsb = 1700.0;
    double slow_correlation = 0.45;  ///< complex correlation between consecutive measurements
    double fast_correlation = -1.0;  ///< between neighbouring samples; < 0: exp(-pi B T_s)
    double range_variation = 0.0;    ///< relative level ripple along the frame (0: flat)
    double range_variation_samples = 45.0;  ///< its scale: sin(k / this)
    double burst_probability = 0.0;         ///< per measurement (0: no bursts)
    double burst_gain_min = 1.3;            ///< level factor during a burst
    /// Upper end of that factor.
    double burst_gain_max = 1.7;
    double burst_min_samples = 30.0;  ///< burst length
    /// Longest burst, samples.
    double burst_max_samples = 90.0;
    double burst_start_max = 250.0;  ///< bursts start at sample 0 .. this
};

/// The propellers' acoustic noise as the ICU-30201 receives it: complex Gaussian, correlated across
/// measurements and along the frame, with optional bursts (paper: "Motor Noise").
class MotorNoise {
public:
    /// A noise source with the given settings; its state starts with the first measurement.
    explicit MotorNoise(MotorNoiseSettings s = {}) : s_(s) {}

    /// Its settings.
    [[nodiscard]] const MotorNoiseSettings& settings() const { return s_; }
    /// Forgets the slow-time state: the next measurement starts uncorrelated.
    void reset() { started_ = false; }

    /// Adds one measurement of noise; `fast` is the fast-time correlation to use when the
    /// settings leave it to the sensor (fast_correlation < 0).
    void add(std::span<std::complex<double>> frame, double fast, Rng& rng) {
        if (!s_.enabled) { return; }
        const double sigma = s_.mean_lsb / std::sqrt(0.5 * std::numbers::pi);  // Rayleigh mean
        const double rf = s_.fast_correlation >= 0.0 ? s_.fast_correlation : fast;
        const double rs = s_.slow_correlation;
        const double gf = std::sqrt(1.0 - rf * rf);
        const double gs = std::sqrt(1.0 - rs * rs);
        if (slow_.size() != frame.size()) {
            slow_.assign(frame.size(), {});
            started_ = false;
        }
        std::size_t burst_from = frame.size();
        std::size_t burst_to = frame.size();
        double burst_gain = 1.0;
        if (s_.burst_probability > 0.0 && rng.uniform() < s_.burst_probability) {
            burst_from = static_cast<std::size_t>(rng.uniform(0.0, s_.burst_start_max));
            burst_to = burst_from + static_cast<std::size_t>(
                                        rng.uniform(s_.burst_min_samples, s_.burst_max_samples));
            burst_gain = rng.uniform(s_.burst_gain_min, s_.burst_gain_max);
        }
        const bool shaped = s_.range_variation != 0.0 || burst_from < frame.size();
        std::complex<double> w(sigma * rng.normal(), sigma * rng.normal());
        for (std::size_t k = 0; k < frame.size(); ++k) {
            if (k > 0) {
                w = rf * w + gf * std::complex<double>(sigma * rng.normal(), sigma * rng.normal());
            }
            slow_[k] = started_ ? rs * slow_[k] + gs * w : w;
            if (shaped) {
                double level = 1.0 + s_.range_variation * std::sin(static_cast<double>(k) /
                                                                   s_.range_variation_samples);
                if (k >= burst_from && k < burst_to) { level *= burst_gain; }
                frame[k] += level * slow_[k];
            } else {
                frame[k] += slow_[k];
            }
        }
        started_ = true;
    }

private:
    MotorNoiseSettings s_;
    std::vector<std::complex<double>> slow_;
    bool started_ = false;
};

/// One ICU-30201 with its horn: what differs from sensor to sensor is here (f_op above all:
/// it is calibrated at start-up and reported by the port, never hard-coded).
struct UltrasoundSensor {
    double f_op_hz = 50000.0;  ///< this sensor's operating frequency
    /// ODR divider N of the measurement.
    OdrDivider odr = OdrDivider::div4;
    /// Samples per measurement.
    std::size_t samples = 340;
    unsigned tx_cycles = 512;                  ///< MUTCLK cycles (16 per f_op period)
    unsigned damping_cycles = 45;              ///< active ringdown damping
    double reference_amplitude_lsb = 36000.0;  ///< ideal plane at 1 m on axis (see the file)
    double bandwidth_hz = 6000.0;              ///< PMUT bandwidth (Q ~ 8): rise time, noise
    /// The horn's directivity.
    BeamPattern beam{};
    double ringdown_lsb = 30000.0;        ///< while transmitting (the receive chain saturates)
    double ringdown_decay_samples = 2.1;  ///< after the burst and damping: floor at ~sample 19
    /// Carrier phase of the ringdown, radians.
    double ringdown_phase_rad = 0.6;
    /// Measurement-to-measurement jitter of the ringdown (temperature, supply): relative
    /// amplitude and phase (rad) standard deviations. 0 (the default): a stable ringdown, and no
    /// random numbers drawn for it.
    double ringdown_gain_jitter = 0.0;
    /// Standard deviation of the ringdown's phase from measurement to measurement, radians.
    double ringdown_phase_jitter_rad = 0.0;
    double full_scale = 32767.0;  ///< int16 I and Q
    bool transmit = true;         ///< false: receive only (the paper's noise measurement)
    /// The propellers' noise it receives.
    MotorNoiseSettings noise{};
};

/// Where the sensor is and how it moves (its axis: yaw and pitch of the drone).
struct SensorPose {
    /// Position of the sensor, metres.
    Eigen::Vector3d position{0.0, 0.0, 0.7};
    /// Heading of its axis, radians, counter-clockwise from east.
    double yaw = 0.0;
    /// Pitch of its axis, radians, positive up.
    double pitch = 0.0;
    /// Its velocity, m/s (Doppler).
    Eigen::Vector3d velocity{0.0, 0.0, 0.0};

    /// Unit vector along the sensor's axis.
    [[nodiscard]] Eigen::Vector3d axis() const {
        return {std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch), std::sin(pitch)};
    }
};

/// One echo component.
struct Echo {
    double delay_samples = 0.0;           ///< start of the envelope, fractional index
    std::complex<double> amplitude{};     ///< peak complex amplitude, LSB
    double doppler_rad_per_sample = 0.0;  ///< carrier rotation across the pulse
    double distance_m = 0.0;              ///< one-way distance to the reflecting point
    std::size_t obstacle = 0;             ///< Scene::floor_index for the floor
    bool multipath = false;               ///< the floor-corner echo
};

/// The echo model: the echoes a scene returns to a sensor at a pose (spreading, air absorption, the
/// horn's beam, the closest point of angled surfaces, floor multipath), rendered into an int16 I/Q
/// frame with the pulse shape, the ringdown and motor noise.
class EchoModel {
public:
    /// A model of `sensor` in `air`.
    explicit EchoModel(UltrasoundSensor sensor = {}, Air air = {}) : s_(sensor), air_(air) {
        update();
    }

    /// Changes the measurement (the port's configure()): sample count, ODR, transmit length.
    void set_measurement(std::size_t samples, OdrDivider odr, unsigned tx_cycles) {
        s_.samples = samples;
        s_.odr = odr;
        s_.tx_cycles = tx_cycles;
        update();
    }
    /// Changes the air (speed of sound, absorption).
    void set_air(const Air& air) {
        air_ = air;
        update();
    }

    /// The sensor it models.
    [[nodiscard]] const UltrasoundSensor& sensor() const { return s_; }
    /// The sensor, to change its settings in place (call set_measurement() or set_air() after
    /// changes that affect the geometry).
    [[nodiscard]] UltrasoundSensor& sensor_mut() { return s_; }
    /// The air it models.
    [[nodiscard]] const Air& air() const { return air_; }
    /// Speed of sound in that air, m/s.
    [[nodiscard]] double speed_of_sound_mps() const { return c_; }
    /// Wavelength at f_op, metres.
    [[nodiscard]] double wavelength_m() const { return lambda_; }
    /// Air absorption at f_op, dB per metre.
    [[nodiscard]] double absorption_db_per_m() const { return alpha_db_; }
    /// Seconds per sample.
    [[nodiscard]] double sample_period_s() const { return ts_; }
    /// Length of the transmit burst, seconds.
    [[nodiscard]] double burst_s() const { return burst_s_; }
    /// The true geometry: the sensor's f_op and ODR with the actual speed of sound.
    [[nodiscard]] SampleGeometry geometry() const {
        SampleGeometry g;
        g.f_op_hz = static_cast<float>(s_.f_op_hz);
        g.odr = s_.odr;
        g.speed_of_sound_mps = static_cast<float>(c_);
        return g;
    }
    /// Fractional sample index of an echo from `distance` (its rising edge, CIC delay
    /// included): what the driver's range conversion assumes.
    [[nodiscard]] double index_at(double distance_m) const {
        return 2.0 * distance_m / c_ / ts_ + static_cast<double>(cic_delay_samples(s_.odr));
    }
    /// Farthest one-way distance a frame covers.
    [[nodiscard]] double max_range_m() const {
        return (static_cast<double>(s_.samples) + 2.0) * c_ * ts_ / 2.0;
    }

    /// Every echo the scene returns to a sensor at `pose` (unsorted).
    void echoes(const Scene& scene, const SensorPose& pose, std::vector<Echo>& out) const {
        out.clear();
        if (!s_.transmit) { return; }
        const Eigen::Vector3d up = up_of(pose);
        Ctx ctx{scene,         pose,        pose.axis(), up,   scene.floor().acoustic_reflection,
                max_range_m(), pose.axis(), up,          false};
        collect(ctx, out);
    }

    /// Cross-talk: what a sensor at `rx` receives of the ping of another sensor at `tx` that
    /// transmitted `delay_s` after the receiver's own trigger (negative: before). The sensors
    /// sit centimetres apart and the reflectors decimetres away, so every reflected path is
    /// taken from the midpoint of the two, with the transmitter's beam gain on the way out
    /// and the receiver's on the way back; plus the direct path across the deck (spreading
    /// over its length, both beams' gains along it). Appended to `out`; the echoes'
    /// `distance_m` is the one-way distance the receiver's frame puts them at.
    void crosstalk_echoes(const Scene& scene, const SensorPose& tx, const SensorPose& rx,
                          double delay_s, std::vector<Echo>& out) const {
        SensorPose mid = rx;
        mid.position = 0.5 * (tx.position + rx.position);
        mid.velocity = 0.5 * (tx.velocity + rx.velocity);
        const std::size_t first = out.size();
        Ctx ctx{scene,         mid,       tx.axis(), up_of(tx), scene.floor().acoustic_reflection,
                max_range_m(), rx.axis(), up_of(rx), true};
        collect(ctx, out);
        // the direct path
        const Eigen::Vector3d d = rx.position - tx.position;
        const double l = d.norm();
        if (l > 1e-4) {
            const Eigen::Vector3d u = d / l;
            double gt = gain(u.dot(ctx.axis));
            if (u.dot(ctx.up) < shadow_sin_) { gt *= shadow_; }
            double gr = gain(-u.dot(ctx.axis_rx));
            if (-u.dot(ctx.up_rx) < shadow_sin_) { gr *= shadow_; }
            const double absorb = std::pow(10.0, -alpha_db_ * (l - 2.0) / 20.0);
            Echo e;
            e.delay_samples = l / c_ / ts_ + static_cast<double>(cic_delay_samples(s_.odr)) - rise_;
            e.amplitude = s_.reference_amplitude_lsb * (2.0 / l) * absorb * gt * gr *
                          std::polar(1.0, -2.0 * std::numbers::pi * l / lambda_);
            e.distance_m = 0.5 * l;
            e.obstacle = direct_path;
            out.push_back(e);
        }
        const double shift = delay_s / ts_;
        for (std::size_t i = first; i < out.size(); ++i) {
            out[i].delay_samples += shift;
            out[i].distance_m += 0.5 * c_ * delay_s;
        }
    }

    /// Echo::obstacle of the direct path between two sensors.
    static constexpr std::size_t direct_path = static_cast<std::size_t>(-2);

private:
    struct Ctx;
    static Eigen::Vector3d up_of(const SensorPose& pose) {
        return {-std::sin(pose.pitch) * std::cos(pose.yaw),
                -std::sin(pose.pitch) * std::sin(pose.yaw), std::cos(pose.pitch)};
    }

    void collect(const Ctx& ctx, std::vector<Echo>& out) const {
        const Scene& scene = ctx.scene;
        const SensorPose& pose = ctx.pose;
        for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
            const Obstacle& o = scene.obstacles[i];
            if ((pose.position.head<2>() - o.bound_center).norm() - o.bound_radius >
                ctx.max_range) {
                continue;
            }
            const double r = scene.materials[o.material].acoustic_reflection;
            switch (o.shape) {
                case Shape::box: box_echoes(ctx, o, i, r, out); break;
                case Shape::cylinder: cylinder_echoes(ctx, o, i, r, out); break;
                case Shape::tube: tube_echoes(ctx, o, i, r, out); break;
            }
        }
        for (const Corner& k : scene.corners) { corner_echoes(ctx, k, out); }
        // the floor itself: straight below, far outside the main lobe
        const double h = pose.position.z();
        if (h > 0.01) {
            const Eigen::Vector3d p(pose.position.x(), pose.position.y(), 0.0);
            add_echo(ctx, p, ctx.floor_r, 1.0, Scene::floor_index, false, out);
        }
    }

public:
    /// Renders one I/Q frame from a list of echoes: ringdown, echoes, motor noise, int16.
    void render(const std::vector<Echo>& echoes, std::span<IqSample> out, MotorNoise& noise,
                Rng& rng) {
        const std::size_t n = out.size();
        buf_.assign(n, {});
        if (s_.transmit) {
            double ring_lsb = s_.ringdown_lsb;
            double ring_phase = s_.ringdown_phase_rad;
            if (s_.ringdown_gain_jitter > 0.0 || s_.ringdown_phase_jitter_rad > 0.0) {
                ring_lsb *= 1.0 + s_.ringdown_gain_jitter * rng.normal();
                ring_phase += s_.ringdown_phase_jitter_rad * rng.normal();
            }
            const std::complex<double> ring = std::polar(ring_lsb, ring_phase);
            const double end = burst_s_ / ts_ + static_cast<double>(cic_delay_samples(s_.odr));
            for (std::size_t k = 0; k < n; ++k) {
                const double x = static_cast<double>(k) - end;
                if (x > 12.0 * s_.ringdown_decay_samples) { break; }
                buf_[k] += x <= 0.0 ? ring : ring * std::exp(-x / s_.ringdown_decay_samples);
            }
        }
        for (const Echo& e : echoes) { add_pulse(e); }
        noise.add(buf_, fast_correlation_, rng);
        for (std::size_t k = 0; k < n; ++k) {
            out[k] = IqSample{clamp16(buf_[k].imag()), clamp16(buf_[k].real())};
        }
    }

    /// Echoes + render in one call.
    void measure(const Scene& scene, const SensorPose& pose, std::span<IqSample> out,
                 MotorNoise& noise, Rng& rng) {
        echoes(scene, pose, scratch_);
        render(scratch_, out, noise, rng);
    }

    /// The complex frame of the latest render (before int16 conversion), for plots.
    [[nodiscard]] const std::vector<std::complex<double>>& last_frame() const { return buf_; }

private:
    struct Ctx {
        const Scene& scene;
        const SensorPose& pose;
        Eigen::Vector3d axis;
        Eigen::Vector3d up;
        double floor_r;
        double max_range;
        Eigen::Vector3d axis_rx;  ///< the receiver's axis (cross-talk; else `axis`)
        Eigen::Vector3d up_rx;
        bool bistatic;
    };

    void update() {
        c_ = air_.speed_of_sound_mps();
        lambda_ = c_ / s_.f_op_hz;
        alpha_db_ = air_absorption_db_per_m(s_.f_op_hz, air_);
        ts_ = static_cast<double>(divisor(s_.odr)) / s_.f_op_hz;
        burst_s_ = static_cast<double>(s_.tx_cycles) / (16.0 * s_.f_op_hz);
        tau_s_ = 1.0 / (std::numbers::pi * s_.bandwidth_hz);
        fast_correlation_ = std::exp(-ts_ / tau_s_);
        // the receive chain's delay (the CIC delay the driver subtracts) refers to the rising
        // edge at 30 % of the echo's height, where the 6000 threshold cuts typical echoes of
        // 8000 .. 30000 LSB: the envelope starts that much earlier
        // (1 - (1 + x) e^-x = 0.3 at x = 1.097)
        rise_ = 1.097 * tau_s_ / ts_;
        shadow_sin_ = -std::sin(s_.beam.shadow_deg * std::numbers::pi / 180.0);
        shadow_ = std::pow(10.0, s_.beam.shadow_db / 20.0);
        gain_.resize(2049);
        {
            BeamPattern b = s_.beam;
            const double ka = b.ka();
            for (std::size_t i = 0; i < gain_.size(); ++i) {
                const double th = std::numbers::pi * static_cast<double>(i) /
                                  static_cast<double>(gain_.size() - 1);
                gain_[i] = b.one_way(th, ka);
            }
        }
        // envelope table, 64 steps per sample
        const double span_s = burst_s_ + 9.0 * tau_s_;
        const auto steps = static_cast<std::size_t>(std::ceil(span_s / ts_ * table_steps)) + 2;
        env_.resize(steps);
        for (std::size_t i = 0; i < steps; ++i) {
            env_[i] = pulse_envelope(static_cast<double>(i) / table_steps * ts_, burst_s_, tau_s_);
        }
    }

    // one-way beam gain from a table over the angle (the pattern's Bessel function is slow)
    [[nodiscard]] double gain(double cos_theta) const {
        const double th = std::acos(std::clamp(cos_theta, -1.0, 1.0));
        const double x = th / std::numbers::pi * static_cast<double>(gain_.size() - 1);
        const auto i = std::min(static_cast<std::size_t>(x), gain_.size() - 2);
        const double f = x - static_cast<double>(i);
        return gain_[i] + f * (gain_[i + 1] - gain_[i]);
    }

    static std::int16_t clamp16(double v) {
        const double r = std::round(v);
        return static_cast<std::int16_t>(r > 32767.0 ? 32767.0 : (r < -32767.0 ? -32767.0 : r));
    }

    // The echo of reflecting point p with the factor `f` (reflection x coverage), amplitude
    // from the distance; skipped when negligible.
    void add_echo(const Ctx& ctx, const Eigen::Vector3d& p, double reflection,
                  std::complex<double> f, std::size_t obstacle, bool multipath,
                  std::vector<Echo>& out) const {
        const Eigen::Vector3d d = p - ctx.pose.position;
        const double rho = d.norm();
        if (rho < 1e-3 || rho > ctx.max_range) { return; }
        const Eigen::Vector3d u = d / rho;
        double g = gain(u.dot(ctx.axis));
        if (u.dot(ctx.up) < shadow_sin_) { g *= shadow_; }
        double g_rx = g;
        if (ctx.bistatic) {
            g_rx = gain(u.dot(ctx.axis_rx));
            if (u.dot(ctx.up_rx) < shadow_sin_) { g_rx *= shadow_; }
        }
        const double spread = 1.0 / rho;  // reference distance 1 m
        const double absorb = std::pow(10.0, -alpha_db_ * (2.0 * rho - 2.0) / 20.0);
        const double mag = s_.reference_amplitude_lsb * reflection * spread * absorb * g * g_rx;
        if (mag * std::abs(f) < min_echo_lsb) { return; }
        Echo e;
        const double l = 2.0 * rho;
        e.delay_samples = l / c_ / ts_ + static_cast<double>(cic_delay_samples(s_.odr)) - rise_;
        e.amplitude = mag * f * std::polar(1.0, -2.0 * std::numbers::pi * l / lambda_);
        const double v_r = ctx.pose.velocity.dot(u);  // > 0: closing in
        e.doppler_rad_per_sample = 2.0 * std::numbers::pi * (2.0 * v_r / lambda_) * ts_;
        e.distance_m = rho;
        e.obstacle = obstacle;
        e.multipath = multipath;
        out.push_back(e);
    }

    // A planar face: `foot` is the foot of the perpendicular from the sensor onto the face's
    // plane, `clamped` the closest point of the face; (u0, u1) x (v0, v1) the face's extent
    // around the foot along its two axes. `curv` > 0: convex with that horizontal radius
    // (applied along u).
    void face(const Ctx& ctx, const Eigen::Vector3d& clamped, double u0, double u1, double v0,
              double v1, double reflection, double curv, std::size_t obstacle, bool vertical,
              double z0, std::vector<Echo>& out) const {
        const double rho = (clamped - ctx.pose.position).norm();
        if (rho < 1e-3 || rho > ctx.max_range) { return; }
        std::complex<double> fu = fresnel_strip(u0, u1, rho, lambda_);
        if (curv > 0.0) { fu *= std::sqrt(curv / (curv + rho)); }
        const std::complex<double> fv = fresnel_strip(v0, v1, rho, lambda_);
        add_echo(ctx, clamped, reflection, fu * fv, obstacle, false, out);
        // the dihedral with the floor: a face standing on the floor
        if (vertical && z0 <= 0.02 && ctx.pose.position.z() > 0.05) {
            const Eigen::Vector3d corner(clamped.x(), clamped.y(), 0.0);
            const double rc = (corner - ctx.pose.position).norm();
            std::complex<double> fc = fresnel_strip(u0, u1, rc, lambda_);
            if (curv > 0.0) { fc *= std::sqrt(curv / (curv + rc)); }
            add_echo(ctx, corner, reflection * ctx.floor_r, fc, obstacle, true, out);
        }
    }

    void box_echoes(const Ctx& ctx, const Obstacle& o, std::size_t idx, double r,
                    std::vector<Echo>& out) const {
        const Eigen::Vector3d& s = ctx.pose.position;
        const Eigen::Vector2d l = o.to_local(s.head<2>());
        const double hx = o.half.x();
        const double hy = o.half.y();
        const double pz = s.z();
        const double zc = std::clamp(pz, o.z0, o.z1);
        const auto world = [&o](double lx, double ly, double z) {
            const Eigen::Vector2d w = o.center + lx * o.ax + ly * o.ay;
            return Eigen::Vector3d(w.x(), w.y(), z);
        };
        const double v0 = o.z0 - pz;
        const double v1 = o.z1 - pz;
        if (l.x() > hx) {  // +x face
            face(ctx, world(hx, std::clamp(l.y(), -hy, hy), zc), -hy - l.y(), hy - l.y(), v0, v1, r,
                 o.curvature_m, idx, true, o.z0, out);
        } else if (l.x() < -hx) {
            face(ctx, world(-hx, std::clamp(l.y(), -hy, hy), zc), -hy - l.y(), hy - l.y(), v0, v1,
                 r, o.curvature_m, idx, true, o.z0, out);
        }
        if (l.y() > hy) {  // +y face
            face(ctx, world(std::clamp(l.x(), -hx, hx), hy, zc), -hx - l.x(), hx - l.x(), v0, v1, r,
                 o.curvature_m, idx, true, o.z0, out);
        } else if (l.y() < -hy) {
            face(ctx, world(std::clamp(l.x(), -hx, hx), -hy, zc), -hx - l.x(), hx - l.x(), v0, v1,
                 r, o.curvature_m, idx, true, o.z0, out);
        }
        if (o.edge_radius_m > 0.0) { rounded_edges(ctx, o, idx, r, l, out); }
        if (pz > o.z1 || pz < o.z0) {  // top seen from above, or the underside from below
            const double zf = pz > o.z1 ? o.z1 : o.z0;
            face(ctx, world(std::clamp(l.x(), -hx, hx), std::clamp(l.y(), -hy, hy), zf),
                 -hx - l.x(), hx - l.x(), -hy - l.y(), hy - l.y(), r, 0.0, idx, false, o.z0, out);
        }
    }

    // Rounded edges of a box: each convex edge facing the sensor (the sensor outside both of
    // its faces) returns like a tube of the edge radius lying along the edge.
    void rounded_edges(const Ctx& ctx, const Obstacle& o, std::size_t idx, double r,
                       const Eigen::Vector2d& l, std::vector<Echo>& out) const {
        const Eigen::Vector3d& s = ctx.pose.position;
        const double a = o.edge_radius_m;
        const double hx = o.half.x();
        const double hy = o.half.y();
        const double pz = s.z();
        const auto world = [&o](double lx, double ly, double z) {
            const Eigen::Vector2d w = o.center + lx * o.ax + ly * o.ay;
            return Eigen::Vector3d(w.x(), w.y(), z);
        };
        // an edge as a tube along p0 -> p1 (world points), the sensor's foot on it
        const auto tube = [&](const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
            const Eigen::Vector3d axis = p1 - p0;
            const double len = axis.norm();
            const Eigen::Vector3d u = axis / len;
            const double foot = (s - p0).dot(u);
            const Eigen::Vector3d q = p0 + std::clamp(foot, 0.0, len) * u;
            const Eigen::Vector3d d = s - q;
            const double dist = d.norm();
            if (dist <= a) { return; }
            const double rho = dist - a;
            const std::complex<double> fa = fresnel_strip(-foot, len - foot, rho, lambda_);
            add_echo(ctx, q + a * d / dist, r, fa * std::sqrt(a / (a + rho)), idx, false, out);
        };
        const double sx = l.x() > hx ? 1.0 : (l.x() < -hx ? -1.0 : 0.0);
        const double sy = l.y() > hy ? 1.0 : (l.y() < -hy ? -1.0 : 0.0);
        if (sx != 0.0 && sy != 0.0) {  // a vertical edge
            tube(world(sx * hx, sy * hy, o.z0), world(sx * hx, sy * hy, o.z1));
        }
        const double sz = pz > o.z1 ? 1.0 : (pz < o.z0 ? -1.0 : 0.0);
        if (sz != 0.0) {
            const double z = sz > 0.0 ? o.z1 : o.z0;
            if (sx != 0.0) { tube(world(sx * hx, -hy, z), world(sx * hx, hy, z)); }
            if (sy != 0.0) { tube(world(-hx, sy * hy, z), world(hx, sy * hy, z)); }
        }
    }

    void cylinder_echoes(const Ctx& ctx, const Obstacle& o, std::size_t idx, double r,
                         std::vector<Echo>& out) const {
        const Eigen::Vector3d& s = ctx.pose.position;
        const Eigen::Vector2d q = s.head<2>() - o.center;
        const double dh = q.norm();
        if (dh <= o.radius) { return; }
        const Eigen::Vector2d ph = o.center + o.radius * q / dh;
        const Eigen::Vector3d p(ph.x(), ph.y(), std::clamp(s.z(), o.z0, o.z1));
        const double rho = (p - s).norm();
        const std::complex<double> fv = fresnel_strip(o.z0 - s.z(), o.z1 - s.z(), rho, lambda_);
        add_echo(ctx, p, r, fv * std::sqrt(o.radius / (o.radius + rho)), idx, false, out);
        if (o.z0 <= 0.02 && s.z() > 0.05) {
            const Eigen::Vector3d corner(ph.x(), ph.y(), 0.0);
            const double rc = (corner - s).norm();
            add_echo(ctx, corner, r * ctx.floor_r, std::sqrt(o.radius / (o.radius + rc)), idx, true,
                     out);
        }
    }

    void tube_echoes(const Ctx& ctx, const Obstacle& o, std::size_t idx, double r,
                     std::vector<Echo>& out) const {
        const Eigen::Vector3d& s = ctx.pose.position;
        const Eigen::Vector3d axis = o.p1 - o.p0;
        const double len = axis.norm();
        if (len < 1e-6) { return; }
        const Eigen::Vector3d u = axis / len;
        const double foot = (s - o.p0).dot(u);
        const Eigen::Vector3d q = o.p0 + std::clamp(foot, 0.0, len) * u;
        const Eigen::Vector3d d = s - q;
        const double dist = d.norm();
        if (dist <= o.radius) { return; }
        const Eigen::Vector3d p = q + o.radius * d / dist;
        const double rho = dist - o.radius;
        const std::complex<double> fa = fresnel_strip(-foot, len - foot, rho, lambda_);
        add_echo(ctx, p, r, fa * std::sqrt(o.radius / (o.radius + rho)), idx, false, out);
    }

    // A concave right-angle corner between two upright faces is a dihedral retro-reflector in
    // the horizontal plane: seen from anywhere in front of both faces, it returns like a plane
    // facing the sensor at the edge, over the aperture the two faces offer in that direction
    // (min(l1 sin a1, l2 sin a2) either side of the edge), and like a plane vertically. Where
    // both faces stand on the floor, the floor closes it into a trihedral whose apex returns
    // from any direction as well.
    void corner_echoes(const Ctx& ctx, const Corner& k, std::vector<Echo>& out) const {
        const Eigen::Vector3d& s = ctx.pose.position;
        const Eigen::Vector2d d = s.head<2>() - k.at;
        if (d.dot(k.n1) <= 0.0 || d.dot(k.n2) <= 0.0) { return; }
        const double dh = d.norm();
        if (dh < 1e-3 || dh > ctx.max_range) { return; }
        const Eigen::Vector2d u = d / dh;
        const double w1 = k.l1 * std::abs(u.x() * k.s1.y() - u.y() * k.s1.x());
        const double w2 = k.l2 * std::abs(u.x() * k.s2.y() - u.y() * k.s2.x());
        const double w = std::min(w1, w2);
        const Scene& sc = ctx.scene;
        const double r = sc.materials[sc.obstacles[k.a].material].acoustic_reflection *
                         sc.materials[sc.obstacles[k.b].material].acoustic_reflection;
        const Eigen::Vector3d p(k.at.x(), k.at.y(), std::clamp(s.z(), k.z0, k.z1));
        const double rho = (p - s).norm();
        const std::complex<double> fh = fresnel_strip(-w, w, rho, lambda_);
        const std::complex<double> fv = fresnel_strip(k.z0 - s.z(), k.z1 - s.z(), rho, lambda_);
        add_echo(ctx, p, r, fh * fv, k.a, false, out);
        if (k.z0 <= 0.02 && s.z() > 0.05) {
            const Eigen::Vector3d apex(k.at.x(), k.at.y(), 0.0);
            const double ra = (apex - s).norm();
            add_echo(ctx, apex, r * ctx.floor_r, fresnel_strip(-w, w, ra, lambda_), k.a, true, out);
        }
    }

    void add_pulse(const Echo& e) {
        const auto n = static_cast<std::ptrdiff_t>(buf_.size());
        auto k = static_cast<std::ptrdiff_t>(std::ceil(e.delay_samples));
        if (k < 0) { k = 0; }
        const std::complex<double> step = std::polar(1.0, e.doppler_rad_per_sample);
        std::complex<double> rot =
            std::polar(1.0, e.doppler_rad_per_sample * (static_cast<double>(k) - e.delay_samples));
        for (; k < n; ++k) {
            const double x = (static_cast<double>(k) - e.delay_samples) * table_steps;
            const auto i = static_cast<std::size_t>(x);
            if (i + 1 >= env_.size()) { break; }
            const double frac = x - static_cast<double>(i);
            const double env = env_[i] + frac * (env_[i + 1] - env_[i]);
            buf_[static_cast<std::size_t>(k)] += e.amplitude * env * rot;
            rot *= step;
        }
    }

    static constexpr double table_steps = 64.0;
    static constexpr double min_echo_lsb = 15.0;  ///< echoes weaker than this are dropped

    UltrasoundSensor s_;
    Air air_;
    double c_ = 343.0;
    double lambda_ = 0.00686;
    double alpha_db_ = 1.5;
    double ts_ = 8e-5;
    double burst_s_ = 6.4e-4;
    double tau_s_ = 5.3e-5;
    double fast_correlation_ = 0.2;
    double rise_ = 0.72;
    std::vector<double> env_;
    std::vector<double> gain_;
    double shadow_sin_ = -0.866;
    double shadow_ = 0.316;
    std::vector<std::complex<double>> buf_;
    std::vector<Echo> scratch_;
};

}  // namespace batdeck::sim
