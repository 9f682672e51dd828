// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// batdeck's Setpoint as the Crazyflie's body-frame hover setpoint, in a plain struct.
///
/// This header needs no firmware header: `app_main.cpp` copies a VelocityCommand into a
/// `setpoint_t` field by field (mode.x = mode.y = modeVelocity, velocity_body = true,
/// mode.z = modeAbs with position.z, mode.yaw = modeVelocity with attitudeRate.yaw), so the
/// conversion itself is compiled and tested off the drone.

#include "batdeck/control/setpoint.hpp"

namespace batdeck_cf {

/// One command for the commander: a hover setpoint, or "motors off".
struct VelocityCommand {
    float vx_mps = 0.0F;        ///< forward, body frame
    float vy_mps = 0.0F;        ///< left, body frame
    float z_m = 0.0F;           ///< absolute height (mode.z = modeAbs)
    float yaw_rate_dps = 0.0F;  ///< counter-clockwise seen from above is positive
    bool motors_off = false;    ///< all modes disabled, thrust 0: the motors stop

    friend constexpr bool operator==(const VelocityCommand&, const VelocityCommand&) = default;
};

/// Limits applied to every command before it reaches the commander.
struct CommandLimits {
    float max_speed_mps = 1.5F;       ///< |vx|, |vy|
    float max_yaw_rate_dps = 120.0F;  ///< |yaw rate|
    float max_height_m = 1.5F;        ///< z is clamped to [0, max_height_m]
};

/// `x` limited to [-limit, limit]; NaN and infinities become 0 (never a wild command).
[[nodiscard]] constexpr float clamp_finite(float x, float limit) noexcept {
    if (!(x > -1.0e30F && x < 1.0e30F)) { return 0.0F; }  // NaN fails both comparisons
    if (x > limit) { return limit; }
    if (x < -limit) { return -limit; }
    return x;
}

/// Hovering at `z_m` without moving.
[[nodiscard]] constexpr VelocityCommand hover_at(float z_m,
                                                 const CommandLimits& lim = {}) noexcept {
    VelocityCommand c;
    const float z = clamp_finite(z_m, lim.max_height_m);
    c.z_m = z > 0.0F ? z : 0.0F;
    return c;
}

/// Motors off (sent after landing).
[[nodiscard]] constexpr VelocityCommand motors_off() noexcept {
    VelocityCommand c;
    c.motors_off = true;
    return c;
}

/// The controller's setpoint at height `z_m`. The controller always holds height
/// (`hold_height`); its forward velocity and yaw rate pass through, limited.
[[nodiscard]] constexpr VelocityCommand
to_velocity_command(const batdeck::control::Setpoint& sp, float z_m,
                    const CommandLimits& lim = {}) noexcept {
    VelocityCommand c = hover_at(z_m, lim);
    c.vx_mps = clamp_finite(sp.forward_mps, lim.max_speed_mps);
    c.vy_mps = clamp_finite(sp.lateral_mps, lim.max_speed_mps);
    c.yaw_rate_dps = clamp_finite(sp.yaw_rate_dps, lim.max_yaw_rate_dps);
    return c;
}

}  // namespace batdeck_cf
