// SPDX-License-Identifier: Apache-2.0
// appMain of the BatDeck app: the Crazyflie-firmware side of the task. Everything that needs
// no firmware header (sensor port, sensing loop, flight rules, setpoint conversion) lives in
// app_instance.cpp / oa_app.hpp and is compiled in CI; this file only glues it to FreeRTOS,
// the commander and the LOG/PARAM variables.

#include <cstdint>

extern "C" {
// The firmware's headers have no extern "C" guards.
#include "FreeRTOS.h"
#include "app.h"
#include "commander.h"
#include "debug.h"
#include "log.h"
#include "param.h"
#include "range.h"
#include "stabilizer_types.h"
#include "task.h"
#include "usec_time.h"
}

#include "app_instance.hpp"
#include "batdeck_cf_shared.h"

#define DEBUG_MODULE "BATDECK"

namespace {

// commanderSetSetpoint priority 3 (COMMANDER_PRIORITY_EXTRX): above the radio's (2), so the
// client's setpoints are ignored while the app flies.
constexpr int commander_priority = 3;

setpoint_t to_setpoint(const batdeck_cf::VelocityCommand& c) {
    setpoint_t sp{};  // all modes modeDisable, thrust 0: what "motors off" sends
    if (c.motors_off) { return sp; }
    sp.mode.x = modeVelocity;
    sp.mode.y = modeVelocity;
    sp.velocity.x = c.vx_mps;
    sp.velocity.y = c.vy_mps;
    sp.velocity_body = true;
    sp.mode.z = modeAbs;
    sp.position.z = c.z_m;
    sp.mode.yaw = modeVelocity;
    sp.attitudeRate.yaw = c.yaw_rate_dps;
    return sp;
}

#if BATDECK_SPATIAL_APP
// The Multi-ranger deck's driver (multiranger.c) publishes its ranges through the range API;
// the deck's presence is its "deck.bcMultiranger" parameter. NOT YET VERIFIED ON HARDWARE.
bool multiranger_present() {
    if (!batdeck_cf::use_multiranger) { return false; }
    const paramVarId_t id = paramGetVarId("deck", "bcMultiranger");
    return PARAM_VARID_IS_VALID(id) && paramGetUint(id) != 0;
}

// The state estimate's x, y and yaw (the stabilizer's "stateEstimate" log group; with the Flow
// deck, odometry): the picture's memory keeps obstacles in that frame. The IDs are looked up
// once, in appMain (no function-local static: its guard is a __cxa_guard call). NOT YET
// VERIFIED ON HARDWARE.
struct PoseIds {
    logVarId_t x, y, yaw;
};

PoseIds pose_ids() {
    return {logGetVarId("stateEstimate", "x"), logGetVarId("stateEstimate", "y"),
            logGetVarId("stateEstimate", "yaw")};
}

// nullptr when the firmware has no such variables
const batdeck_cf::EstimatedPose* read_pose(const PoseIds& ids, batdeck_cf::EstimatedPose& pose) {
    if (!logVarIdIsValid(ids.x) || !logVarIdIsValid(ids.y) || !logVarIdIsValid(ids.yaw)) {
        return nullptr;
    }
    pose.x_m = logGetFloat(ids.x);
    pose.y_m = logGetFloat(ids.y);
    pose.yaw_deg = logGetFloat(ids.yaw);
    return &pose;
}

batdeck_cf::TofRanges read_multiranger() {
    batdeck_cf::TofRanges r;
    r.front_m = rangeGet(rangeFront);
    r.back_m = rangeGet(rangeBack);
    r.left_m = rangeGet(rangeLeft);
    r.right_m = rangeGet(rangeRight);
    return r;
}
#endif

batdeck_cf::AppParams read_params() {
    const volatile batdeck_cf_param_t& p = batdeck_cf_param;  // written by the param task
    batdeck_cf::AppParams a;
    a.enable = p.enable != 0;
    a.threshold_lsb = p.threshold;
    a.height_m = p.height_m;
    return a;
}

}  // namespace

void appMain() {
    // Every object is constructed here, in static storage (app_instance.cpp): the firmware
    // never runs global constructors.
    batdeck_cf::App& app = batdeck_cf::create_app(usecTimestamp());
    const batdeck::hal::MeasurementConfig config = batdeck_cf::paper_measurement();
#if BATDECK_SPATIAL_APP
    batdeck::hal::SensorMount mounts[batdeck_cf::sensor_count]{};
    for (std::size_t k = 0; k < batdeck_cf::sensor_count; ++k) {
        mounts[k] = batdeck_cf::deck_mount(k);
    }
    const bool multiranger = multiranger_present();
    const PoseIds poses = pose_ids();
    const batdeck::hal::PortStatus started = app.start(
        mounts, batdeck_cf::sensor_count, multiranger, config, batdeck_cf_param.threshold);
    DEBUG_PRINT("%u x ICU-30201 %s, %u slots, Multi-ranger %s, %u B static RAM\n",
                static_cast<unsigned>(batdeck_cf::sensor_count), batdeck::hal::to_string(started),
                static_cast<unsigned>(app.array().schedule().slot_count()),
                multiranger ? "fused" : "not used",
                static_cast<unsigned>(batdeck_cf::app_static_ram_bytes()));
#else
    const batdeck::hal::StartResult started = app.start(config, batdeck_cf_param.threshold);
    DEBUG_PRINT("ICU-30201 %s, %u B static RAM\n", batdeck::hal::to_string(started),
                static_cast<unsigned>(batdeck_cf::app_static_ram_bytes()));
#endif

    const TickType_t period = M2T(config.period_ms);
    TickType_t last_wake = xTaskGetTickCount();
    std::uint16_t overruns = 0;
    while (true) {
#if BATDECK_SPATIAL_APP
        const batdeck_cf::TofRanges tof =
            multiranger ? read_multiranger() : batdeck_cf::TofRanges{};
        batdeck_cf::EstimatedPose pose;
        const auto out =
            app.tick(read_params(), multiranger ? &tof : nullptr, read_pose(poses, pose));
#else
        const batdeck_cf::AppOutput out = app.tick(read_params());
#endif
        if (out.send) {
            setpoint_t sp = to_setpoint(out.command);
            commanderSetSetpoint(&sp, commander_priority);
        }
        if (out.relax_priority) { commanderRelaxPriority(); }

        app.publish(batdeck_cf_log);
        batdeck_cf_log.stack_free =
            static_cast<std::uint16_t>(uxTaskGetStackHighWaterMark(nullptr));

        // 33 Hz. A period that ran past its slot (sensor slower than 30 ms) starts the next one
        // at once; the schedule is re-anchored instead of catching up with a burst.
        const TickType_t now = xTaskGetTickCount();
        if (now - last_wake >= period) {
            batdeck_cf_log.overruns = ++overruns;
            last_wake = now;
            taskYIELD();
        } else {
            vTaskDelayUntil(&last_wake, period);
        }
    }
}
