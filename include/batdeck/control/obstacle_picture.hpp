// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The obstacle picture: the latest range of every sensor (ultrasound and laser ToF) at its
/// bearing, with its age and trust, fused per direction (the paper's future work: "fusing
/// ultrasound with laser ToF").
///
/// Each source keeps one reading: an obstacle at d, free (nothing in range), or nothing
/// trusted. A failed or rejected measurement drops the source's reading at once (as the
/// single-sensor controller stops on it); a reading older than the source's `max_age_s`
/// expires. A sector's range fuses the fresh trusted readings of the sources that look into
/// it:
///  - the closest obstacle wins, whoever saw it: a ToF "no return", or its far return through
///    glass, cannot erase an ultrasound echo, and an ultrasound miss on soft fabric cannot
///    erase a ToF return;
///  - free only when every fresh source in the sector says free;
///  - no data when none is fresh (a controller must not move toward it).
/// Memory (off by default: set_memory_hold): with a pose from the drone's state estimate
/// (set_pose: odometry x, y, yaw), every trusted obstacle is also kept as a point in the odometry
/// frame for `hold_s`, and a sector that has fresh data also counts the remembered points that
/// now lie in it. So a desk edge a side sensor saw square-on stays in the picture when the drone
/// turns toward it and the forward sensor meets it at a glancing angle (no echo comes back); a
/// remembered point only ever makes a sector closer, never free or known.
/// A pitch-catch pair (hal/bistatic.hpp: one sensor transmits, another listens) is a source of
/// its own at the pair's bisector, with its own age and trust, fused by the same rules.
/// Time is an input (microseconds of one clock for every source), never read from a clock.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "batdeck/control/setpoint.hpp"
#include "batdeck/core/angles.hpp"

namespace batdeck::control {

/// The kind of range sensor: ultrasound (ICU-30201), laser ToF (VL53L1), or an ultrasound
/// pitch-catch pair (one transmits, the other listens: hal/bistatic.hpp). Every kind is fused
/// by the same rules.
enum class RangeSensorKind : std::uint8_t { ultrasound, tof, bistatic };

/// How far a reading may be trusted.
enum class Trust : std::uint8_t {
    none,         ///< failed, rejected or never measured
    unconfirmed,  ///< measured, but possibly cross-talk: not used
    trusted,
};

/// One range sensor as the picture sees it (body frame, yaw counter-clockwise from forward).
struct RangeSource {
    /// Where the sensor looks, degrees counter-clockwise from forward.
    float bearing_deg = 0.0F;
    /// Ultrasound, ToF or a pitch-catch pair (bearing: the pair's bisector).
    RangeSensorKind kind = RangeSensorKind::ultrasound;
    float max_age_s = 0.100F;  ///< older readings expire (about its revisit period + margin)
};

/// A source's latest reading.
struct SourceReading {
    /// Obstacle, free or no data.
    RangeMeasurement::Kind kind = RangeMeasurement::Kind::no_data;
    /// Distance of the obstacle, metres.
    float distance_m = 0.0F;
    /// When it was measured (the port's clock), microseconds.
    std::uint64_t timestamp_us = 0;
    /// How far it may be trusted.
    Trust trust = Trust::none;
};

/// What the picture says about one sector.
struct SectorRange {
    /// The fused range of the sector.
    RangeMeasurement range = RangeMeasurement::missing();
    std::uint8_t fresh_sources = 0;  ///< fresh trusted sources that looked into the sector
    std::uint8_t source = 0xFF;      ///< the source of the closest obstacle (0xFF: none)

    /// Some fresh trusted source said something about the sector.
    [[nodiscard]] constexpr bool known() const noexcept {
        return range.kind != RangeMeasurement::Kind::no_data;
    }
    /// The sector's clearance: the obstacle's distance, `free_range_m` when free, 0 unknown.
    [[nodiscard]] constexpr float clearance_m(float free_range_m) const noexcept {
        switch (range.kind) {
            case RangeMeasurement::Kind::obstacle: return range.distance_m;
            case RangeMeasurement::Kind::free: return free_range_m;
            case RangeMeasurement::Kind::no_data: return 0.0F;
        }
        return 0.0F;
    }
};

/// Why configure() refused a list of sources.
enum class PictureStatus : std::uint8_t {
    ok,
    bad_count,    ///< 0 sources or more than the picture holds
    bad_bearing,  ///< a bearing not finite (or beyond +-720°)
    bad_age,      ///< a max age (or the memory's hold) not finite or not positive
};

/// Text of a status, for messages.
[[nodiscard]] constexpr const char* to_string(PictureStatus s) noexcept {
    switch (s) {
        case PictureStatus::ok: return "ok";
        case PictureStatus::bad_count: return "source count must be 1 .. the picture's capacity";
        case PictureStatus::bad_bearing: return "source bearings must be finite degrees";
        case PictureStatus::bad_age:
            return "source max ages must be finite and positive (the memory's hold 0 .. 10 s)";
    }
    return "unknown";
}

/// Where the drone stands in its odometry frame (metres, any fixed origin) and where it faces.
struct OdometryPose {
    float x_m = 0.0F;      ///< odometry x, metres
    float y_m = 0.0F;      ///< odometry y, metres
    float cos_yaw = 1.0F;  ///< cosine of the yaw (counter-clockwise from the odometry x axis)
    float sin_yaw = 0.0F;  ///< its sine

    /// The body-frame coordinates (x forward, y left) of the odometry point (px_m, py_m).
    constexpr void to_body(float px_m, float py_m, float& bx_m, float& by_m) const noexcept {
        const float dx = px_m - x_m;
        const float dy = py_m - y_m;
        bx_m = cos_yaw * dx + sin_yaw * dy;
        by_m = cos_yaw * dy - sin_yaw * dx;
    }
    /// The odometry point `distance_m` away along the body-frame direction (cos a, sin a).
    constexpr void to_odometry(float distance_m, float cos_a, float sin_a, float& px_m,
                               float& py_m) const noexcept {
        px_m = x_m + distance_m * (cos_yaw * cos_a - sin_yaw * sin_a);
        py_m = y_m + distance_m * (sin_yaw * cos_a + cos_yaw * sin_a);
    }
};

/// Ranges per bearing from up to N sources (ultrasound and ToF), each with its age and trust, fused
/// per sector so that a ToF "no return" does not erase an ultrasound echo, an ultrasound miss on a
/// soft obstacle does not erase a ToF return, and stale data expires. Allocation-free.
template <std::size_t N>
class ObstaclePicture {
    static_assert(N >= 1 && N <= 16, "a picture holds 1..16 sources");

public:
    constexpr ObstaclePicture() noexcept = default;

    /// Declares the sources; every reading is cleared. Refuses a count of 0 or above N, or a
    /// bearing or age that is not finite (ages must be positive).
    [[nodiscard]] constexpr PictureStatus configure(const RangeSource (&sources)[N],
                                                    std::size_t count) noexcept {
        if (count == 0 || count > N) { return PictureStatus::bad_count; }
        for (std::size_t i = 0; i < count; ++i) {
            const RangeSource& s = sources[i];
            if (!(s.bearing_deg > -720.0F && s.bearing_deg < 720.0F)) {
                return PictureStatus::bad_bearing;
            }
            if (!(s.max_age_s > 0.0F && s.max_age_s < 100.0F)) { return PictureStatus::bad_age; }
        }
        count_ = count;
        for (std::size_t i = 0; i < N; ++i) {
            sources_[i] = i < count ? sources[i] : RangeSource{};
            readings_[i] = SourceReading{};
            for (MemoryPoint& q : memory_[i]) { q = MemoryPoint{}; }
        }
        return PictureStatus::ok;
    }

    /// A new measurement of source `i` taken at `t_us`. An obstacle whose distance is NaN,
    /// infinite or negative, or no_data, drops the source's reading (as a failed measurement).
    constexpr void update(std::size_t i, RangeMeasurement m, std::uint64_t t_us,
                          Trust trust = Trust::trusted) noexcept {
        if (i >= count_) { return; }
        if (m.kind == RangeMeasurement::Kind::obstacle &&
            !(m.distance_m >= 0.0F && m.distance_m < 1.0e30F)) {
            m = RangeMeasurement::missing();
        }
        if (m.kind == RangeMeasurement::Kind::no_data || trust == Trust::none) {
            fail(i, t_us);
            return;
        }
        if (trust == Trust::unconfirmed) { return; }  // keep the previous trusted reading
        readings_[i] = SourceReading{m.kind, m.distance_m, t_us, Trust::trusted};
        if (m.kind == RangeMeasurement::Kind::obstacle && hold_s_ > 0.0F && has_pose_) {
            remember(i, m.distance_m, t_us);
        }
    }

    /// Keeps every trusted obstacle for `hold_s` seconds as a point in the odometry frame of
    /// set_pose() (0: no memory, the default). Refuses a hold that is not finite or outside
    /// 0 .. 10 s (bad_age) and keeps the previous one. Clears the memory.
    [[nodiscard]] constexpr PictureStatus set_memory_hold(float hold_s) noexcept {
        if (!(hold_s >= 0.0F && hold_s <= 10.0F)) { return PictureStatus::bad_age; }
        hold_s_ = hold_s;
        for (auto& points : memory_) {
            for (MemoryPoint& q : points) { q = MemoryPoint{}; }
        }
        return PictureStatus::ok;
    }
    /// The memory's hold, seconds (0: off).
    [[nodiscard]] constexpr float memory_hold_s() const noexcept { return hold_s_; }

    /// The drone's pose from its state estimate (odometry: metres and degrees counter-clockwise,
    /// any fixed origin), before this period's updates. A pose that is not finite is ignored.
    constexpr void set_pose(float x_m, float y_m, float yaw_deg) noexcept {
        if (!(x_m > -1.0e6F && x_m < 1.0e6F && y_m > -1.0e6F && y_m < 1.0e6F && yaw_deg > -1.0e6F &&
              yaw_deg < 1.0e6F)) {
            return;
        }
        const float yaw = yaw_deg * deg_to_rad;
        pose_ = OdometryPose{x_m, y_m, std::cos(yaw), std::sin(yaw)};
        has_pose_ = true;
    }

    /// Source `i` failed at `t_us` (timeout, bus error, rejected frame): its reading is gone.
    constexpr void fail(std::size_t i, std::uint64_t t_us) noexcept {
        if (i >= count_) { return; }
        readings_[i] = SourceReading{RangeMeasurement::Kind::no_data, 0.0F, t_us, Trust::none};
    }

    /// Age of source i's reading at `now_us` in seconds (0 for a reading from the future).
    [[nodiscard]] constexpr float age_s(std::size_t i, std::uint64_t now_us) const noexcept {
        if (i >= count_) { return 1.0e30F; }
        const std::uint64_t t = readings_[i].timestamp_us;
        const std::uint64_t d = now_us > t ? now_us - t : 0U;
        return static_cast<float>(static_cast<std::uint32_t>(d < 0xFFFFFFFFU ? d : 0xFFFFFFFFU)) *
               1.0e-6F;
    }

    /// Trusted and younger than the source's max age.
    [[nodiscard]] constexpr bool fresh(std::size_t i, std::uint64_t now_us) const noexcept {
        return i < count_ && readings_[i].trust == Trust::trusted &&
               age_s(i, now_us) <= sources_[i].max_age_s;
    }

    /// Fuses the sources whose bearing lies within `half_width_deg` of `centre_deg`.
    [[nodiscard]] constexpr SectorRange sector(float centre_deg, float half_width_deg,
                                               std::uint64_t now_us) const noexcept {
        SectorRange out;
        bool any_free = false;
        bool any_obstacle = false;
        float best = 0.0F;
        for (std::size_t i = 0; i < count_; ++i) {
            // fresh(i, now_us), its cheapest test first
            if (readings_[i].trust != Trust::trusted ||
                heading_difference_deg(sources_[i].bearing_deg, centre_deg) > half_width_deg ||
                age_s(i, now_us) > sources_[i].max_age_s) {
                continue;
            }
            ++out.fresh_sources;
            const SourceReading& r = readings_[i];
            if (r.kind == RangeMeasurement::Kind::obstacle) {
                if (!any_obstacle || r.distance_m < best) {
                    best = r.distance_m;
                    out.source = static_cast<std::uint8_t>(i);
                }
                any_obstacle = true;
            } else {
                any_free = true;
            }
        }
        if (hold_s_ > 0.0F && has_pose_ && out.fresh_sources > 0) {
            // remembered points that now lie in the sector (only with fresh data there)
            const float c = std::cos(centre_deg * deg_to_rad);
            const float sn = std::sin(centre_deg * deg_to_rad);
            const float cos_w =
                half_width_deg >= 180.0F ? -2.0F : std::cos(half_width_deg * deg_to_rad);
            for (std::size_t i = 0; i < count_; ++i) {
                for (const MemoryPoint& q : memory_[i]) {
                    if (q.distance_m < 0.0F || held_s(q, now_us) > hold_s_) { continue; }
                    float bx = 0.0F;
                    float by = 0.0F;
                    pose_.to_body(q.x_m, q.y_m, bx, by);
                    const float d = std::sqrt(bx * bx + by * by);
                    if (bx * c + by * sn < d * cos_w) { continue; }
                    if (!any_obstacle || d < best) {
                        best = d;
                        out.source = static_cast<std::uint8_t>(i);
                    }
                    any_obstacle = true;
                }
            }
        }
        if (any_obstacle) {
            out.range = RangeMeasurement::obstacle_at(best);
        } else if (any_free) {
            out.range = RangeMeasurement::free_range();
        }
        return out;
    }

    /// Number of sources configured.
    [[nodiscard]] constexpr std::size_t source_count() const noexcept { return count_; }
    /// Source `i`.
    [[nodiscard]] constexpr const RangeSource& source(std::size_t i) const noexcept {
        return sources_[i < N ? i : 0];
    }
    /// The latest reading of source `i`.
    [[nodiscard]] constexpr const SourceReading& reading(std::size_t i) const noexcept {
        return readings_[i < N ? i : 0];
    }

    /// Remembered obstacle points per source (the memory's capacity: the hold is split into
    /// this many intervals, the closest obstacle of each interval is kept).
    static constexpr std::size_t memory_points = 4;

private:
    static constexpr float deg_to_rad = 0.0174532925F;

    // An obstacle seen at `distance_m` on the axis of a source, in the odometry frame; the low
    // 32 bits of its timestamp (ages are taken modulo 2^32 us, 71 min: a reading from the future
    // looks ancient and is not used). Unused: distance_m < 0.
    struct MemoryPoint {
        float x_m = 0.0F;
        float y_m = 0.0F;
        float distance_m = -1.0F;  // as measured (to keep an interval's closest)
        std::uint32_t timestamp_us = 0;
    };

    [[nodiscard]] static constexpr std::uint32_t held_us(const MemoryPoint& q,
                                                         std::uint64_t now_us) noexcept {
        return static_cast<std::uint32_t>(static_cast<std::uint32_t>(now_us) - q.timestamp_us);
    }
    [[nodiscard]] static constexpr float held_s(const MemoryPoint& q,
                                                std::uint64_t now_us) noexcept {
        return static_cast<float>(held_us(q, now_us)) * 1.0e-6F;
    }

    // The newest point of source i holds the closest obstacle of its interval (hold / points);
    // a later reading starts a new interval, replacing the oldest (or an unused) point.
    constexpr void remember(std::size_t i, float distance_m, std::uint64_t t_us) noexcept {
        MemoryPoint* newest = nullptr;
        MemoryPoint* oldest = nullptr;
        for (MemoryPoint& q : memory_[i]) {
            if (q.distance_m < 0.0F) {
                if (oldest == nullptr || oldest->distance_m >= 0.0F) { oldest = &q; }
                continue;
            }
            if (newest == nullptr || held_us(q, t_us) < held_us(*newest, t_us)) { newest = &q; }
            if (oldest == nullptr ||
                (oldest->distance_m >= 0.0F && held_us(q, t_us) > held_us(*oldest, t_us))) {
                oldest = &q;
            }
        }
        const float interval_s = hold_s_ / static_cast<float>(memory_points);
        MemoryPoint* slot = oldest;
        if (newest != nullptr && held_s(*newest, t_us) < interval_s) {
            if (distance_m >= newest->distance_m) { return; }  // keep the interval's closest
            slot = newest;
        }
        const float a = sources_[i].bearing_deg * deg_to_rad;
        const float ca = std::cos(a);
        const float sa = std::sin(a);
        float px = 0.0F;
        float py = 0.0F;
        pose_.to_odometry(distance_m, ca, sa, px, py);
        *slot = MemoryPoint{px, py, distance_m, static_cast<std::uint32_t>(t_us)};
    }

    RangeSource sources_[N]{};
    SourceReading readings_[N]{};
    MemoryPoint memory_[N][memory_points]{};
    std::size_t count_ = 0;
    float hold_s_ = 0.0F;
    OdometryPose pose_{};
    bool has_pose_ = false;
};

}  // namespace batdeck::control
