/* SPDX-License-Identifier: Apache-2.0
 *
 * LOG and PARAM groups of the BatDeck app. In C because the firmware's LOG_ADD/PARAM_ADD
 * macros do not compile as C++ under -Werror. The C++ task writes batdeck_cf_log and reads
 * batdeck_cf_param (batdeck_cf_shared.h).
 */
#include "batdeck_cf_shared.h"

#include "log.h"
#include "param.h"

batdeck_cf_log_t batdeck_cf_log;

batdeck_cf_param_t batdeck_cf_param = {
    .enable = 0,
    .threshold = 6000.0f, /* the paper's Thres_const */
    .height_m = 0.30f,
};

/**
 * BatDeck obstacle avoidance: what the ICU-30201 saw and what the app commanded, once per
 * 30 ms measurement.
 */
LOG_GROUP_START(batdeck)
/** @brief Closest obstacle [m], 0 when there is none */
LOG_ADD(LOG_FLOAT, distance, &batdeck_cf_log.distance_m)
/** @brief Filtered echo magnitude at the detection [sensor LSB] */
LOG_ADD(LOG_FLOAT, amplitude, &batdeck_cf_log.amplitude)
/** @brief Sample index of the detection */
LOG_ADD(LOG_UINT16, index, &batdeck_cf_log.index)
/** @brief 1 when an obstacle crossed the threshold */
LOG_ADD(LOG_UINT8, target, &batdeck_cf_log.target)
/** @brief Frame status: 0 ok, 1 wrong length, 2 all zero, 3 saturated, 4 non-finite, 5 no frame */
LOG_ADD(LOG_UINT8, frame, &batdeck_cf_log.frame)
/** @brief Port status: 0 ok, 1 timeout, 2 bus error, 3 wrong length, 4 not configured, 6 bad config */
LOG_ADD(LOG_UINT8, port, &batdeck_cf_log.port)
/** @brief Controller mode: 0 cruising, 1 turning, 2 blocked, 3 dropout, 4 failsafe, 5 bad time step */
LOG_ADD(LOG_UINT8, mode, &batdeck_cf_log.mode)
/** @brief App state: 0 idle, 1 takeoff, 2 flying, 3 landing, 4 motors off, 5 locked out */
LOG_ADD(LOG_UINT8, state, &batdeck_cf_log.state)
/** @brief Commanded forward velocity, body frame [m/s] */
LOG_ADD(LOG_FLOAT, v_mps, &batdeck_cf_log.v_mps)
/** @brief Commanded yaw rate [deg/s], counter-clockwise positive */
LOG_ADD(LOG_FLOAT, yaw_dps, &batdeck_cf_log.yaw_dps)
/** @brief Commanded height [m] */
LOG_ADD(LOG_FLOAT, z_m, &batdeck_cf_log.z_m)
/** @brief App task stack never used so far [32-bit words] */
LOG_ADD(LOG_UINT16, stackFree, &batdeck_cf_log.stack_free)
/** @brief Periods that overran their 30 ms slot */
LOG_ADD(LOG_UINT16, overruns, &batdeck_cf_log.overruns)
LOG_GROUP_STOP(batdeck)

/**
 * BatDeck obstacle avoidance settings.
 */
PARAM_GROUP_START(batdeck)
/** @brief 1: take off and fly; 0: land and stay on the ground (default 0) */
PARAM_ADD(PARAM_UINT8, enable, &batdeck_cf_param.enable)
/** @brief Detection threshold [sensor LSB] (default 6000); invalid values are ignored */
PARAM_ADD(PARAM_FLOAT, threshold, &batdeck_cf_param.threshold)
/** @brief Hover height [m] (default 0.3, clamped to 0.2 .. 1.0) */
PARAM_ADD(PARAM_FLOAT, height, &batdeck_cf_param.height_m)
PARAM_GROUP_STOP(batdeck)
