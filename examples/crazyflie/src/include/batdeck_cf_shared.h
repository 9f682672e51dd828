/* SPDX-License-Identifier: Apache-2.0
 *
 * Data shared between the app's C++ task and its C file of LOG/PARAM groups
 * (batdeck_logparam.c; LOG_ADD/PARAM_ADD do not compile as C++ under -Werror).
 * Every field is at most one 32-bit word, so readers on other tasks (log, param) never see a
 * torn value; a reader may see fields of two consecutive periods, which is harmless.
 */
#ifndef BATDECK_CF_SHARED_H
#define BATDECK_CF_SHARED_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* LOG group "batdeck": written by the app task once per period (33 Hz). */
typedef struct {
    float distance_m;    /* closest obstacle this period, m (0 without a target)   */
    float amplitude;     /* filtered magnitude at the detection, sensor LSB          */
    float v_mps;         /* commanded forward velocity, body frame, m/s              */
    float yaw_dps;       /* commanded yaw rate, deg/s, counter-clockwise positive    */
    float z_m;           /* commanded height, m                                       */
    uint16_t index;      /* sample index of the detection                            */
    uint16_t stack_free; /* app task stack never used so far, 32-bit words           */
    uint16_t overruns;   /* periods that ended later than their 30 ms slot           */
    uint8_t target;      /* 1: an obstacle crossed the threshold this period          */
    uint8_t frame;       /* batdeck::FrameStatus of this period's frame (0 = ok)     */
    uint8_t port;        /* batdeck::hal::PortStatus of this period (0 = ok)         */
    uint8_t mode;        /* batdeck::control::OaMode                                  */
    uint8_t state;       /* batdeck_cf::FlightState                                   */
} batdeck_cf_log_t;

/* PARAM group "batdeck": written by the param task (cfclient), read by the app task. */
typedef struct {
    uint8_t enable;    /* 1: take off and fly; 0: land (or stay on the ground)           */
    float threshold;   /* detection threshold, sensor LSB (paper: 6000)                  */
    float height_m;    /* hover height, m                                                */
} batdeck_cf_param_t;

extern batdeck_cf_log_t batdeck_cf_log;
extern batdeck_cf_param_t batdeck_cf_param;

#ifdef __cplusplus
}
#endif

#endif /* BATDECK_CF_SHARED_H */
