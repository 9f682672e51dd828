// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Pitch-catch echoes as ranges (issue 13): in a pitch-catch slot one sensor transmits and its
/// partner listens in sync; the listener's first detection is a bistatic range, the path
/// transmitter -> obstacle -> listener. BistaticGeometry turns it into a range at a bearing
/// between the two sensors' axes, for the obstacle picture.
///
/// Geometry. The pipeline converts a time of flight t into the one-way distance d = c t / 2, so
/// the path is 2 d: the reflector lies on the ellipse whose foci are the two sensors (T, L) and
/// whose semi-major axis is a = d. Its half focal distance is f = |L - T| / 2 (half the
/// baseline); no reflector gives a path shorter than the baseline (a <= f is refused). The
/// range is taken along the bisector u of the two axes, from the baseline's midpoint M (a
/// monostatic range is measured from its sensor): P = M + r u on the ellipse gives
///     r^2 = (a^2 - f^2) / (1 - (u . h)^2 / a^2),   h = (L - T) / 2,
/// the ellipse's polar equation about its centre. For two sensors at the drone's centre (f = 0)
/// the ellipse is a circle and r = d.
/// Error: the true reflector lies somewhere on the ellipse's arc inside both beams, not
/// necessarily on the bisector. Along that arc the radius from M stays between the semi-minor
/// axis sqrt(a^2 - f^2) and a, so the range errs by at most a - sqrt(a^2 - f^2) ~ f^2 / (2 a):
/// negligible for a deck-sized baseline. The bearing errs by up to half the beams' overlap (as
/// a monostatic range's bearing errs by up to half its beam). A wall square to the bisector of
/// a symmetric pair reflects on the bisector: exact.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "batdeck/control/setpoint.hpp"
#include "batdeck/core/angles.hpp"
#include "batdeck/hal/schedule.hpp"

namespace batdeck::hal {

/// Which sensor pairs are fused and how strictly a listener's frame is checked.
struct BistaticSettings {
    /// Axes farther apart than this have no beam overlap to fuse (the schedule's reach: beam
    /// width 55° + side-lobe guard 35°, within which the listener hears the transmitter's
    /// reflections); below 180°.
    float max_separation_deg = 90.0F;
    /// Most the listener's timestamp may differ from the transmitter's: the listener's time of
    /// flight counts from its own start, so a skew of s microseconds shortens the path by c s
    /// (200 us: 7 cm of path, 3.4 cm of one-way distance).
    std::uint32_t max_skew_us = 200;
    /// The path must exceed the baseline by at least this, metres (shorter: the direct path
    /// across the deck, or no reflector at all).
    float min_excess_m = 0.01F;

    /// Every limit finite and in range.
    [[nodiscard]] constexpr bool valid() const noexcept {
        return max_separation_deg >= 0.0F && max_separation_deg < 180.0F && min_excess_m >= 0.0F &&
               min_excess_m < 1.0F && max_skew_us <= 100000U;
    }
};

/// Why a configuration or a pitch-catch echo was refused.
enum class BistaticStatus : std::uint8_t {
    ok,
    not_configured,   ///< configure() has not succeeded
    bad_count,        ///< 0 sensors or more than the geometry holds
    bad_mount,        ///< a yaw outside ±720° or a position not finite
    bad_settings,     ///< BistaticSettings::valid() is false
    bad_pair,         ///< a sensor index beyond the count, or transmitter == listener
    no_overlap,       ///< the axes are farther apart than max_separation_deg
    no_ping,          ///< the transmitter's own measurement failed: no known ping
    stale,            ///< the listener's timestamp was not after its previous one
    no_reading,       ///< the listener's frame failed or was rejected
    out_of_sync,      ///< listener and transmitter timestamps more than max_skew_us apart
    inside_baseline,  ///< a path no longer than the baseline (+ min_excess_m)
};

/// Text of a status, for messages.
[[nodiscard]] constexpr const char* to_string(BistaticStatus s) noexcept {
    switch (s) {
        case BistaticStatus::ok: return "ok";
        case BistaticStatus::not_configured: return "bistatic geometry not configured";
        case BistaticStatus::bad_count: return "sensor count must be 1 .. the geometry's capacity";
        case BistaticStatus::bad_mount:
            return "mount yaw must be within -720 .. 720 degrees and position finite";
        case BistaticStatus::bad_settings:
            return "max separation must be 0 .. 180 degrees, min excess 0 .. 1 m, skew <= 0.1 s";
        case BistaticStatus::bad_pair: return "transmitter and listener must be two sensors";
        case BistaticStatus::no_overlap: return "the two sensors' beams do not overlap";
        case BistaticStatus::no_ping: return "the transmitter's measurement failed";
        case BistaticStatus::stale:
            return "the listener's timestamp was not after its previous one";
        case BistaticStatus::no_reading: return "the listener's frame failed or was rejected";
        case BistaticStatus::out_of_sync: return "listener not in sync with the transmitter";
        case BistaticStatus::inside_baseline: return "path not longer than the baseline";
    }
    return "unknown";
}

/// A listener's measurement in a pitch-catch slot, with what the check needs of its transmitter.
struct PitchCatchEcho {
    /// The sensor that transmitted.
    std::uint8_t transmitter = 0;
    /// The sensor that listened.
    std::uint8_t listener = 0;
    /// The listener's first detection as its pipeline reports it (one-way distance: half the
    /// path), free, or no data.
    control::RangeMeasurement heard = control::RangeMeasurement::missing();
    std::uint64_t listen_us = 0;    ///< the listener's timestamp
    std::uint64_t transmit_us = 0;  ///< the transmitter's timestamp
    bool stale = false;             ///< the listener's timestamp was not after its previous one
    bool pinged = true;             ///< the transmitter's own measurement succeeded
};

/// The range a pitch-catch echo gives, or why there is none.
struct BistaticRange {
    /// ok, or why the echo cannot be fused.
    BistaticStatus status = BistaticStatus::not_configured;
    /// An obstacle at `distance_m` from the baseline's midpoint, free, or no data (refused).
    control::RangeMeasurement range = control::RangeMeasurement::missing();
    /// The bisector of the two axes, degrees counter-clockwise from forward.
    float bearing_deg = 0.0F;

    /// The echo was converted.
    [[nodiscard]] constexpr bool ok() const noexcept { return status == BistaticStatus::ok; }
};

/// The pair geometry of up to N sensors, computed once from their mounts: which pairs overlap,
/// their bisectors and baselines; converts pitch-catch echoes into ranges. Allocation-free.
template <std::size_t N>
class BistaticGeometry {
    static_assert(N >= 1 && N <= 8, "a bistatic geometry holds 1..8 sensors");

public:
    constexpr BistaticGeometry() noexcept = default;

    /// Computes every pair of `count` sensors mounted as `mounts[0..count)`.
    [[nodiscard]] BistaticStatus configure(const SensorMount (&mounts)[N], std::size_t count,
                                           const BistaticSettings& s = {}) noexcept {
        count_ = 0;
        if (count == 0 || count > N) { return BistaticStatus::bad_count; }
        if (!s.valid()) { return BistaticStatus::bad_settings; }
        const auto finite = [](float x) { return x > -1.0e30F && x < 1.0e30F; };
        for (std::size_t i = 0; i < count; ++i) {
            const SensorMount& m = mounts[i];
            if (!(m.yaw_deg > -720.0F && m.yaw_deg < 720.0F && finite(m.x_m) && finite(m.y_m))) {
                return BistaticStatus::bad_mount;
            }
        }
        settings_ = s;
        for (std::size_t i = 0; i < N; ++i) {
            overlap_[i] = 0;
            for (std::size_t j = 0; j < N; ++j) { pairs_[i][j] = Pair{}; }
        }
        for (std::size_t i = 0; i < count; ++i) {
            for (std::size_t j = 0; j < count; ++j) {
                if (i == j || heading_difference_deg(mounts[i].yaw_deg, mounts[j].yaw_deg) >
                                  s.max_separation_deg) {
                    continue;
                }
                const float ai = mounts[i].yaw_deg * deg_to_rad;
                const float aj = mounts[j].yaw_deg * deg_to_rad;
                float ux = std::cos(ai) + std::cos(aj);
                float uy = std::sin(ai) + std::sin(aj);
                const float norm = std::sqrt(ux * ux + uy * uy);
                ux /= norm;  // norm >= 2 cos(90°) > 0: the separation is below 180°
                uy /= norm;
                const float hx = 0.5F * (mounts[j].x_m - mounts[i].x_m);
                const float hy = 0.5F * (mounts[j].y_m - mounts[i].y_m);
                Pair& p = pairs_[i][j];
                p.bearing_deg = std::atan2(uy, ux) * rad_to_deg;
                p.f_m = std::sqrt(hx * hx + hy * hy);
                p.uh_m = ux * hx + uy * hy;
                overlap_[i] = static_cast<std::uint8_t>(overlap_[i] | (1U << j));
            }
        }
        count_ = count;
        return BistaticStatus::ok;
    }

    /// Sensors configured (0 before configure() succeeded).
    [[nodiscard]] constexpr std::size_t sensor_count() const noexcept { return count_; }
    /// Transmitter `tx` and listener `rx` are two configured sensors whose beams overlap.
    [[nodiscard]] constexpr bool fusable(std::size_t tx, std::size_t rx) const noexcept {
        return tx < count_ && rx < count_ && ((overlap_[tx] >> rx) & 1U) != 0U;
    }
    /// The bisector of the pair's axes, degrees counter-clockwise from forward (0 unless
    /// fusable).
    [[nodiscard]] constexpr float bearing_deg(std::size_t tx, std::size_t rx) const noexcept {
        return fusable(tx, rx) ? pairs_[tx][rx].bearing_deg : 0.0F;
    }
    /// The pair's baseline (distance between the two sensors), metres (0 unless fusable).
    [[nodiscard]] constexpr float baseline_m(std::size_t tx, std::size_t rx) const noexcept {
        return fusable(tx, rx) ? 2.0F * pairs_[tx][rx].f_m : 0.0F;
    }
    /// The settings in use.
    [[nodiscard]] constexpr const BistaticSettings& settings() const noexcept { return settings_; }

    /// The range of a pitch-catch echo at the pair's bisector, or why it cannot be fused.
    [[nodiscard]] BistaticRange operator()(const PitchCatchEcho& e) const noexcept {
        BistaticRange out;
        if (count_ == 0) { return out; }
        const std::size_t tx = e.transmitter;
        const std::size_t rx = e.listener;
        if (tx >= count_ || rx >= count_ || tx == rx) { return refuse(BistaticStatus::bad_pair); }
        if (!fusable(tx, rx)) { return refuse(BistaticStatus::no_overlap); }
        out.bearing_deg = pairs_[tx][rx].bearing_deg;
        if (!e.pinged) { return refuse(BistaticStatus::no_ping, out.bearing_deg); }
        if (e.stale) { return refuse(BistaticStatus::stale, out.bearing_deg); }
        using Kind = control::RangeMeasurement::Kind;
        if (e.heard.kind == Kind::no_data ||
            (e.heard.kind == Kind::obstacle &&
             !(e.heard.distance_m >= 0.0F && e.heard.distance_m < 1.0e30F))) {
            return refuse(BistaticStatus::no_reading, out.bearing_deg);
        }
        const std::uint64_t skew =
            e.listen_us > e.transmit_us ? e.listen_us - e.transmit_us : e.transmit_us - e.listen_us;
        if (skew > settings_.max_skew_us) {
            return refuse(BistaticStatus::out_of_sync, out.bearing_deg);
        }
        out.status = BistaticStatus::ok;
        if (e.heard.kind == Kind::free) {
            out.range = control::RangeMeasurement::free_range();  // nothing in the overlap
            return out;
        }
        const Pair& p = pairs_[tx][rx];
        const float a = e.heard.distance_m;  // semi-major axis: half the path
        if (!(2.0F * a > 2.0F * p.f_m + settings_.min_excess_m)) {
            return refuse(BistaticStatus::inside_baseline, out.bearing_deg);
        }
        const float a2 = a * a;
        const float r2 = (a2 - p.f_m * p.f_m) / (1.0F - p.uh_m * p.uh_m / a2);
        out.range = control::RangeMeasurement::obstacle_at(std::sqrt(r2));
        return out;
    }

private:
    static constexpr float deg_to_rad = 0.0174532925F;
    static constexpr float rad_to_deg = 57.2957795F;

    // One ordered pair: the bisector, half the baseline, and its projection on the bisector.
    struct Pair {
        float bearing_deg = 0.0F;
        float f_m = 0.0F;
        float uh_m = 0.0F;
    };

    [[nodiscard]] static constexpr BistaticRange refuse(BistaticStatus s,
                                                        float bearing_deg = 0.0F) noexcept {
        BistaticRange r;
        r.status = s;
        r.bearing_deg = bearing_deg;
        return r;
    }

    Pair pairs_[N][N]{};
    BistaticSettings settings_{};
    std::uint8_t overlap_[N]{};
    std::size_t count_ = 0;
};

}  // namespace batdeck::hal
