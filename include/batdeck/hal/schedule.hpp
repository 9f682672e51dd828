// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// When each of up to N ICU-30201s on one deck transmits (the paper's future work: "up to
/// four sensors on the deck for full spatial perception").
///
/// Sensors at the same f_op hear each other's pings. Two sensors "hear each other" when
///  - their beams overlap: a ping of one reflects off an obstacle both beams see and reaches
///    the other as if it were its own echo (axes no farther apart than the beam width plus a guard for
///    the side lobes), or
///  - one lies inside the other's beam (a direct path across the deck), or
///  - the horn's back lobe does not isolate them: an obstacle in the other's beam, behind this
///    sensor, returns the other's ping into this sensor's back lobe; a close wall's echo is so
///    strong that the back lobe must be `isolation_db` down for it to stay under the threshold
///    (otherwise back-to-back sensors hear each other too),
///  and their operating frequencies are closer than the receive band (sensors far apart in f_op
///  do not demodulate each other's pings).
/// Modes:
///  - groups:       firing groups by greedy colouring of that graph: sensors that hear each
///                  other never share a slot, the others fire together (fewer slots, every
///                  sensor measures more often); the forward sensor's group repeated before
///                  each other group (`forward_repeat`: two periods of every three);
///  - round_robin:  one sensor per slot;
///  - pitch_catch:  one sensor transmits per slot (in the groups' forward-repeated order) and
///                  the sensors whose partner it is listen in sync (SonicLib's triggered
///                  receive-only mode): bistatic echoes for free (hal/bistatic.hpp). A
///                  sensor's partner is the one whose axis is closest to its own within the
///                  reach (beam width + side-lobe guard) at a frequency it receives (ties: the
///                  clockwise one), so each listener only ever hears one transmitter and its
///                  listen pipeline's slow-time EMA never mixes two paths;
///  - all_together: every sensor in one slot (the cross-talk baseline; not for flight).
/// One slot per measurement period; slots repeat in order.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "batdeck/core/angles.hpp"

namespace batdeck::hal {

/// Where a sensor sits on the deck and where it looks (body frame: x forward, y left, yaw
/// counter-clockwise from forward).
struct SensorMount {
    /// Where its axis points, degrees counter-clockwise from forward.
    float yaw_deg = 0.0F;
    /// Position forward of the deck's centre, metres.
    float x_m = 0.0F;
    /// Position left of the deck's centre, metres.
    float y_m = 0.0F;
    float f_op_hz = 50000.0F;  ///< the calibrated f_op (SonicLib's ch_get_frequency)
};

/// How the sensors of an array take turns: firing groups computed from the mounts, round-robin,
/// pitch-catch (one transmits, the others listen in sync), or all at once (for comparison).
enum class ScheduleMode : std::uint8_t { groups, round_robin, pitch_catch, all_together };

/// "groups", "round-robin", "pitch-catch" or "all together".
[[nodiscard]] constexpr const char* to_string(ScheduleMode m) noexcept {
    switch (m) {
        case ScheduleMode::groups: return "groups";
        case ScheduleMode::round_robin: return "round-robin";
        case ScheduleMode::pitch_catch: return "pitch-catch";
        case ScheduleMode::all_together: return "all together";
    }
    return "unknown";
}

/// How a FiringSchedule is computed.
struct ScheduleSettings {
    /// The kind of schedule.
    ScheduleMode mode = ScheduleMode::groups;
    float beam_width_deg = 55.0F;  ///< the horn's FoV (paper: 55°)
    /// Added to the beam width for the side lobes: axes no farther apart than width + guard
    /// (90° with the defaults: sensors 90° apart still hear each other's reflections).
    float side_lobe_guard_deg = 35.0F;
    float receive_band_hz = 6000.0F;  ///< PMUT bandwidth: farther apart in f_op: deaf
    /// The horn's front-to-back ratio: how much weaker a sensor receives from straight behind
    /// than on its axis, dB (one way).
    float back_lobe_db = 25.0F;
    /// How far down a foreign echo must arrive for it never to cross the detection threshold:
    /// a wall 0.3 m away on the other's axis echoes ~120,000 LSB (A_ref 36,000 at 1 m), the
    /// threshold (6000) less the motor noise's peaks leaves ~2500: 20 log10(120000 / 2500)
    /// = 34 dB. A back lobe at least this far down isolates back-to-back sensors; a stronger
    /// one does not.
    float isolation_db = 34.0F;
    /// groups: when more than two groups take turns, the group of the sensor that looks
    /// closest to forward fires this many times before each other group (0: plain turns; 2:
    /// two slots of every three). The paper's forward rules stop on its range and the
    /// pipeline's slow-time EMA rises over a few of its frames, so its revisit is the detection
    /// delay; the others only choose the turn. At most 3.
    std::uint8_t forward_repeat = 2;
};

/// Why FiringSchedule::configure() refused.
enum class ScheduleStatus : std::uint8_t {
    ok,
    bad_count,     ///< 0 sensors or more than the array holds
    bad_mount,     ///< a yaw outside ±720°, a position or f_op not finite, f_op not positive
    bad_settings,  ///< beam width, guard, band or lobe levels not finite or negative, the width
                   ///< 0, or forward_repeat above 3
};

/// Text of a status, for messages.
[[nodiscard]] constexpr const char* to_string(ScheduleStatus s) noexcept {
    switch (s) {
        case ScheduleStatus::ok: return "ok";
        case ScheduleStatus::bad_count: return "sensor count must be 1 .. the array's capacity";
        case ScheduleStatus::bad_mount:
            return "mount yaw must be within -720 .. 720 degrees, position finite and f_op "
                   "positive";
        case ScheduleStatus::bad_settings:
            return "beam width must be positive and the guard, band, back lobe and isolation "
                   "finite and >= 0";
    }
    return "unknown";
}

/// One measurement period: who transmits, who only listens (bit i = sensor i).
struct FiringSlot {
    /// Bit i set: sensor i transmits in this slot.
    std::uint8_t transmit = 0;
    /// Bit i set: sensor i only listens (pitch-catch).
    std::uint8_t listen = 0;

    /// Sensor `i` transmits in this slot.
    [[nodiscard]] constexpr bool transmits(std::size_t i) const noexcept {
        return ((transmit >> i) & 1U) != 0U;
    }
    /// Sensor `i` listens without transmitting.
    [[nodiscard]] constexpr bool listens(std::size_t i) const noexcept {
        return ((listen >> i) & 1U) != 0U;
    }
    /// Sensor `i` takes a measurement in this slot.
    [[nodiscard]] constexpr bool measures(std::size_t i) const noexcept {
        return transmits(i) || listens(i);
    }
    /// More than one transmitter: another sensor's ping may arrive (cross-talk possible).
    [[nodiscard]] constexpr bool shared() const noexcept {
        return (transmit & static_cast<std::uint8_t>(transmit - 1U)) != 0U;
    }
};

/// The firing slots of up to N sensors: sensors whose beams or direct paths can hear each other
/// never transmit in the same slot. Allocation-free; computed once from the mounts.
template <std::size_t N>
class FiringSchedule {
    static_assert(N >= 1 && N <= 8, "a schedule holds 1..8 sensors (8-bit masks)");

public:
    constexpr FiringSchedule() noexcept = default;

    /// Computes the slots for `count` sensors mounted as `mounts[0..count)`.
    [[nodiscard]] ScheduleStatus configure(const SensorMount (&mounts)[N], std::size_t count,
                                           const ScheduleSettings& s) noexcept {
        const auto finite = [](float x) { return x > -1.0e30F && x < 1.0e30F; };
        if (count == 0 || count > N) { return ScheduleStatus::bad_count; }
        if (!(s.beam_width_deg > 0.0F && finite(s.beam_width_deg) &&
              s.side_lobe_guard_deg >= 0.0F && finite(s.side_lobe_guard_deg) &&
              s.receive_band_hz >= 0.0F && finite(s.receive_band_hz) && s.back_lobe_db >= 0.0F &&
              finite(s.back_lobe_db) && s.isolation_db >= 0.0F && finite(s.isolation_db) &&
              s.forward_repeat <= 3)) {
            return ScheduleStatus::bad_settings;
        }
        for (std::size_t i = 0; i < count; ++i) {
            const SensorMount& m = mounts[i];
            if (!(m.yaw_deg > -720.0F && m.yaw_deg < 720.0F && finite(m.x_m) && finite(m.y_m) &&
                  m.f_op_hz > 0.0F && finite(m.f_op_hz))) {
                return ScheduleStatus::bad_mount;
            }
        }
        count_ = count;
        settings_ = s;
        for (std::size_t i = 0; i < count; ++i) { yaw_[i] = mounts[i].yaw_deg; }
        for (std::size_t i = 0; i < N; ++i) {
            hears_[i] = 0;
            partner_[i] = no_partner;
        }
        if (s.mode == ScheduleMode::pitch_catch) { pair_up(mounts, s); }
        for (std::size_t i = 0; i < count; ++i) {
            for (std::size_t j = i + 1; j < count; ++j) {
                if (hear(mounts[i], mounts[j], s)) {
                    hears_[i] = static_cast<std::uint8_t>(hears_[i] | (1U << j));
                    hears_[j] = static_cast<std::uint8_t>(hears_[j] | (1U << i));
                }
            }
        }
        build();
        next_ = 0;
        return ScheduleStatus::ok;
    }

    /// Sensors configured.
    [[nodiscard]] constexpr std::size_t sensor_count() const noexcept { return count_; }
    /// Slots in one cycle.
    [[nodiscard]] constexpr std::size_t slot_count() const noexcept { return slot_count_; }
    /// Slot `k` of the cycle (an empty slot past the end; at most 4N slots).
    [[nodiscard]] constexpr FiringSlot slot(std::size_t k) const noexcept {
        return k < slot_count_ ? slots_[k] : FiringSlot{};
    }
    /// The longest run of periods from one measurement of sensor `i` to its next, round the
    /// cycle: its worst revisit time in periods (0 when it never measures).
    [[nodiscard]] constexpr std::size_t revisit_slots(std::size_t i) const noexcept {
        return worst_gap(i, false);
    }
    /// The transmitter sensor `i` listens to in pitch-catch (0xFF: none, or another mode).
    [[nodiscard]] constexpr std::uint8_t listens_to(std::size_t i) const noexcept {
        return i < count_ ? partner_[i] : no_partner;
    }
    /// Like revisit_slots(), for sensor `i`'s listening only (0 when it never listens).
    [[nodiscard]] constexpr std::size_t listen_revisit_slots(std::size_t i) const noexcept {
        return worst_gap(i, true);
    }
    /// listens_to() when a sensor has no partner.
    static constexpr std::uint8_t no_partner = 0xFF;

    /// Sensors i and j can hear each other's pings.
    [[nodiscard]] constexpr bool hear(std::size_t i, std::size_t j) const noexcept {
        return i < N && j < N && ((hears_[i] >> j) & 1U) != 0U;
    }
    /// The settings it was computed with.
    [[nodiscard]] constexpr const ScheduleSettings& settings() const noexcept { return settings_; }

    /// The slot for this period; the next call returns the following one (round the cycle).
    constexpr FiringSlot advance() noexcept {
        if (slot_count_ == 0) { return FiringSlot{}; }
        const FiringSlot s = slots_[next_];
        next_ = next_ + 1 < slot_count_ ? next_ + 1 : 0;
        return s;
    }
    /// Index of the slot advance() returns next.
    [[nodiscard]] constexpr std::size_t next_slot() const noexcept { return next_; }

private:
    // The longest run of slots from one where sensor i measures (or only listens) to the next,
    // round the cycle.
    [[nodiscard]] constexpr std::size_t worst_gap(std::size_t i, bool listening) const noexcept {
        std::uint32_t in = 0;  // bit k: slot k counts (at most 4 N = 32 slots)
        for (std::size_t k = 0; k < slot_count_; ++k) {
            const bool hit = listening ? slots_[k].listens(i) : slots_[k].measures(i);
            in |= hit ? 1U << k : 0U;
        }
        std::size_t worst = 0;
        for (std::size_t k = 0; k < slot_count_; ++k) {
            if (((in >> k) & 1U) == 0U) { continue; }
            std::size_t gap = 1;
            while (gap < slot_count_ && ((in >> ((k + gap) % slot_count_)) & 1U) == 0U) { ++gap; }
            worst = gap > worst ? gap : worst;
        }
        return worst;
    }

    // Overlapping beams, one sensor inside the other's beam, or a back lobe too strong to
    // isolate them, at frequencies both receive.
    [[nodiscard]] static bool hear(const SensorMount& a, const SensorMount& b,
                                   const ScheduleSettings& s) noexcept {
        const float df = a.f_op_hz > b.f_op_hz ? a.f_op_hz - b.f_op_hz : b.f_op_hz - a.f_op_hz;
        if (df > s.receive_band_hz) { return false; }
        // every direction off the axis receives at least as well as straight behind
        if (s.back_lobe_db < s.isolation_db) { return true; }
        const float reach_deg = s.beam_width_deg + s.side_lobe_guard_deg;
        if (heading_difference_deg(a.yaw_deg, b.yaw_deg) <= reach_deg) { return true; }
        // direct path: the other sensor within half the reach of an axis
        const float dx = b.x_m - a.x_m;
        const float dy = b.y_m - a.y_m;
        const float len = std::sqrt(dx * dx + dy * dy);
        if (!(len > 1.0e-4F)) { return false; }  // co-located: the beams decide
        const float half = 0.5F * reach_deg * 0.0174532925F;
        const float cos_half = std::cos(half);
        const float ya = a.yaw_deg * 0.0174532925F;
        const float yb = b.yaw_deg * 0.0174532925F;
        const bool b_in_a = (std::cos(ya) * dx + std::sin(ya) * dy) / len > cos_half;
        const bool a_in_b = -(std::cos(yb) * dx + std::sin(yb) * dy) / len > cos_half;
        return b_in_a || a_in_b;
    }

    // Each sensor's pitch-catch partner: the closest axis within the reach, at a frequency it
    // receives, not opposite; ties go to the clockwise one (us-x4: every adjacent pair once).
    constexpr void pair_up(const SensorMount (&mounts)[N], const ScheduleSettings& s) noexcept {
        const float reach_deg = s.beam_width_deg + s.side_lobe_guard_deg;
        for (std::size_t i = 0; i < count_; ++i) {
            float best = 1.0e30F;
            for (std::size_t j = 0; j < count_; ++j) {
                if (j == i) { continue; }
                const float df = mounts[i].f_op_hz > mounts[j].f_op_hz
                                     ? mounts[i].f_op_hz - mounts[j].f_op_hz
                                     : mounts[j].f_op_hz - mounts[i].f_op_hz;
                const float sep = heading_difference_deg(yaw_[i], yaw_[j]);
                if (df > s.receive_band_hz || sep > reach_deg || !(sep < 179.9F)) { continue; }
                // clockwise: j's axis lies clockwise of i's (a small negative turn)
                const bool clockwise = heading_difference_deg(yaw_[i] - sep, yaw_[j]) < 1.0e-3F;
                const float key = sep - (clockwise ? 1.0e-3F : 0.0F);
                if (key < best) {
                    best = key;
                    partner_[i] = static_cast<std::uint8_t>(j);
                }
            }
        }
    }

    constexpr void build() noexcept {
        slot_count_ = 0;
        const auto all = static_cast<std::uint8_t>((1U << count_) - 1U);
        switch (settings_.mode) {
            case ScheduleMode::all_together: slots_[slot_count_++] = FiringSlot{all, 0}; break;
            case ScheduleMode::round_robin:
                for (std::size_t i = 0; i < count_; ++i) {
                    slots_[slot_count_++] = FiringSlot{static_cast<std::uint8_t>(1U << i), 0};
                }
                break;
            case ScheduleMode::pitch_catch:
                for (std::size_t i = 0; i < count_; ++i) {
                    std::uint8_t listeners = 0;
                    for (std::size_t j = 0; j < count_; ++j) {
                        if (partner_[j] == i) {
                            listeners = static_cast<std::uint8_t>(listeners | (1U << j));
                        }
                    }
                    slots_[slot_count_++] =
                        FiringSlot{static_cast<std::uint8_t>(1U << i), listeners};
                }
                if (settings_.forward_repeat > 0 && slot_count_ > 2) { interleave_forward(); }
                break;
            case ScheduleMode::groups:
                // greedy colouring in sensor order: each sensor joins the first slot none of
                // whose members hears it
                for (std::size_t i = 0; i < count_; ++i) {
                    std::size_t k = 0;
                    while (k < slot_count_ && (slots_[k].transmit & hears_[i]) != 0U) { ++k; }
                    if (k == slot_count_) { slots_[slot_count_++] = FiringSlot{}; }
                    slots_[k].transmit = static_cast<std::uint8_t>(slots_[k].transmit | (1U << i));
                }
                if (settings_.forward_repeat > 0 && slot_count_ > 2) { interleave_forward(); }
                break;
        }
    }

    // The group of the sensor looking closest to forward `forward_repeat` times before each
    // other group.
    constexpr void interleave_forward() noexcept {
        std::size_t lead = 0;
        for (std::size_t i = 1; i < count_; ++i) {
            if (heading_difference_deg(yaw_[i], 0.0F) < heading_difference_deg(yaw_[lead], 0.0F)) {
                lead = i;
            }
        }
        FiringSlot groups[N]{};
        const std::size_t n = slot_count_;
        std::size_t home = 0;
        for (std::size_t k = 0; k < n; ++k) {
            groups[k] = slots_[k];
            if (slots_[k].transmits(lead)) { home = k; }
        }
        slot_count_ = 0;
        for (std::size_t k = 0; k < n; ++k) {
            if (k == home) { continue; }
            for (std::uint8_t r = 0; r < settings_.forward_repeat; ++r) {
                slots_[slot_count_++] = groups[home];
            }
            slots_[slot_count_++] = groups[k];
        }
    }

    ScheduleSettings settings_{};
    FiringSlot slots_[4 * N]{};
    float yaw_[N]{};
    std::uint8_t hears_[N]{};
    std::uint8_t partner_[N]{};
    std::size_t count_ = 0;
    std::size_t slot_count_ = 0;
    std::size_t next_ = 0;
};

}  // namespace batdeck::hal
