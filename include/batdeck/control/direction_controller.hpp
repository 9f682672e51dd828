// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// A direction-aware obstacle-avoidance controller over the obstacle picture.
///
///  - The paper's forward rules (OaController, unchanged) on the fused forward sector.
///  - When a turn begins (the forward range drops below the turn distance while cruising) and
///    both sides are known, it turns toward the side with more clearance, if that side is
///    freer by at least `side_margin_m`; otherwise, and without side information, it keeps
///    the paper's random exploration sign. The chosen side holds until the drone cruises
///    again, so it does not oscillate in front of an obstacle (the paper's rule of not
///    redrawing while blocked).
///  - A side obstacle closer than `side_stop_m` counts as an obstacle ahead at
///    `side_turn_range_m` (inside the paper's turning band): the drone slows to a crawl and
///    turns away from that side. Its flank is where it meets what the forward beam passed at a
///    glancing angle (a desk top's edge it flies along, a chair's edge). Not a stop: a drone
///    rotating in place between two close sides never leaves (the drift takes it into one).
///    A turn in progress toward a side that is that close turns the other way.
///  - Fail-safe as the paper's controller: a forward sector without fresh trusted data is "no
///    fresh data" (no forward motion; hover after the data timeout).
/// With one forward sensor its outputs are those of OaController on the same measurements,
/// bit for bit: no side is ever known, so the exploration sign always decides.

#include <cstddef>
#include <cstdint>

#include "batdeck/control/oa_controller.hpp"
#include "batdeck/control/obstacle_picture.hpp"
#include "batdeck/control/setpoint.hpp"
#include "batdeck/core/status.hpp"

namespace batdeck::control {

/// What the direction-aware controller adds to the paper's rules: which bearings make the forward
/// range and the two sides, and how much freer a side must be to be chosen.
struct DirectionSettings {
    /// The paper's rules, applied to the fused forward range.
    OaControllerSettings oa{};
    float forward_half_width_deg = 35.0F;  ///< sources within this of 0° form the forward range
    float side_from_deg = 15.0F;           ///< sides: sources at bearings in [from, to] ...
    float side_to_deg = 135.0F;            ///< ... (left) and [-to, -from] (right)
    float side_margin_m = 0.20F;           ///< a side must be freer by this to be preferred
    /// A side obstacle closer than this is treated as ahead (0: off): the paper's stop distance
    /// (0.40 m) plus how far the propellers reach beyond a side sensor (0.065 - 0.02 m), so the
    /// flank keeps the clearance the nose keeps.
    float side_stop_m = 0.45F;
    /// The forward range a side obstacle closer than side_stop_m stands for: inside the turning
    /// band (stop < it <= turn), so the paper's rules slow down and turn, but never stop.
    float side_turn_range_m = 0.60F;

    /// ok, or why not (the paper's rules' reason, or bad_distance_band for the sectors, margin
    /// and side distances).
    [[nodiscard]] constexpr ConfigStatus validate() const noexcept {
        if (const ConfigStatus s = oa.validate(); s != ConfigStatus::ok) { return s; }
        if (!(forward_half_width_deg >= 0.0F && forward_half_width_deg <= 180.0F &&
              side_from_deg >= 0.0F && side_from_deg <= side_to_deg && side_to_deg <= 180.0F &&
              side_margin_m >= 0.0F && side_margin_m < 100.0F && side_stop_m >= 0.0F &&
              side_stop_m < 100.0F && side_turn_range_m > oa.stop_distance_m &&
              side_turn_range_m <= oa.turn_distance_m)) {
            return ConfigStatus::bad_distance_band;
        }
        return ConfigStatus::ok;
    }
};

/// What the controller saw in one step (for logs and tests).
struct DirectionView {
    /// The fused range ahead.
    SectorRange forward{};
    /// The fused range to the left.
    SectorRange left{};
    /// The fused range to the right.
    SectorRange right{};
    int preferred = 0;  ///< +1 left, -1 right, 0 the exploration sign
};

/// The paper's controller on a fused obstacle picture, turning toward the freer side instead of a
/// random sign wherever side information exists; with one forward sensor it is exactly
/// OaController. The same fail-safe: no forward motion without a trusted forward range.
class DirectionController {
public:
    /// A controller whose exploration sign (used when no side is known) is drawn from `seed`.
    constexpr explicit DirectionController(std::uint64_t seed = 1) noexcept : oa_(seed) {}

    /// Back to the state after construction with a new seed; the settings are kept.
    constexpr void reset(std::uint64_t seed) noexcept {
        oa_.reset(seed);
        turning_ = false;
        view_ = DirectionView{};
    }

    /// Applies new settings; on error keeps the previous ones and says why.
    constexpr ConfigStatus configure(const DirectionSettings& s) noexcept {
        const ConfigStatus status = s.validate();
        if (status != ConfigStatus::ok) { return status; }
        const ConfigStatus oa = oa_.configure(s.oa);
        if (oa == ConfigStatus::ok) { s_ = s; }
        return oa;
    }
    /// The settings in force.
    [[nodiscard]] constexpr const DirectionSettings& settings() const noexcept { return s_; }

    /// One control step on the picture as it stands at `now_us`; `dt_s` since the last step.
    template <std::size_t N>
    Setpoint operator()(const ObstaclePicture<N>& picture, std::uint64_t now_us,
                        float dt_s) noexcept {
        const float half_side = 0.5F * (s_.side_to_deg - s_.side_from_deg);
        const float mid_side = 0.5F * (s_.side_to_deg + s_.side_from_deg);
        DirectionView v;
        v.forward = picture.sector(0.0F, s_.forward_half_width_deg, now_us);
        v.left = picture.sector(mid_side, half_side, now_us);
        v.right = picture.sector(-mid_side, half_side, now_us);
        return (*this)(v, dt_s);
    }

    /// One control step on sector ranges already fused (e.g. by another picture).
    Setpoint operator()(DirectionView v, float dt_s) noexcept {
        RangeMeasurement f = v.forward.range;
        const float free_m = s_.oa.free_range_m;
        // a side obstacle that close counts as ahead (only on trusted forward data)
        const float l_near = near_side(v.left);
        const float r_near = near_side(v.right);
        const float side_near = l_near < r_near ? l_near : r_near;
        const bool side_close = f.kind != RangeMeasurement::Kind::no_data && side_near < 1.0e29F;
        const float side_range = s_.side_turn_range_m;
        if (side_close && (f.kind == RangeMeasurement::Kind::free || side_range < f.distance_m)) {
            f = RangeMeasurement::obstacle_at(side_range);
        }
        const bool cruise =
            f.kind == RangeMeasurement::Kind::free ||
            (f.kind == RangeMeasurement::Kind::obstacle && f.distance_m >= s_.oa.turn_distance_m);
        const bool turn =
            f.kind == RangeMeasurement::Kind::obstacle && f.distance_m < s_.oa.turn_distance_m;
        const bool both_known = v.left.known() && v.right.known();
        if (cruise) {
            turning_ = false;
            oa_.prefer_turn(0);
        } else if (turn && !turning_) {
            turning_ = true;
            int side = 0;
            if (both_known) {
                const float l = v.left.clearance_m(free_m);
                const float r = v.right.clearance_m(free_m);
                if (l >= r + s_.side_margin_m) { side = 1; }
                if (r >= l + s_.side_margin_m) { side = -1; }
                if (side == 0 && side_close) { side = l_near < r_near ? -1 : 1; }  // away
            }
            oa_.prefer_turn(side);
        } else if (turn && both_known && side_close) {
            // turning toward a side that came that close: the other way, if it is farther
            const int side = oa_.preferred_turn() != 0 ? oa_.preferred_turn() : oa_.yaw_sign();
            if (side > 0 && l_near < r_near) { oa_.prefer_turn(-1); }
            if (side < 0 && r_near < l_near) { oa_.prefer_turn(1); }
        }
        v.preferred = oa_.preferred_turn();
        view_ = v;
        return oa_(f, dt_s);
    }

    /// What the controller did in its latest step.
    [[nodiscard]] constexpr OaMode mode() const noexcept { return oa_.mode(); }
    /// The sector ranges of the latest step.
    [[nodiscard]] constexpr const DirectionView& view() const noexcept { return view_; }
    /// The paper's controller inside it.
    [[nodiscard]] constexpr const OaController& oa() const noexcept { return oa_; }
    /// The setpoint of the latest step.
    [[nodiscard]] constexpr Setpoint last() const noexcept { return oa_.last(); }

private:
    // The side's obstacle distance when closer than side_stop_m, else a large value.
    [[nodiscard]] constexpr float near_side(const SectorRange& side) const noexcept {
        const bool near = side.range.kind == RangeMeasurement::Kind::obstacle &&
                          side.range.distance_m < s_.side_stop_m;
        return near ? side.range.distance_m : 1.0e30F;
    }

    DirectionSettings s_{};
    OaController oa_;
    DirectionView view_{};
    bool turning_ = false;
};

}  // namespace batdeck::control
