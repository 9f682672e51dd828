/* SPDX-License-Identifier: Apache-2.0
 *
 * COMPILE-CHECK STUB, written for batdeck: the one Crazyflie-firmware declaration the
 * portable part of the app needs (src/hal/interface/usec_time.h in the firmware). Like the
 * firmware's header it has no extern "C" guard; the app wraps it.
 */
#ifndef BATDECK_CI_STUB_USEC_TIME_H
#define BATDECK_CI_STUB_USEC_TIME_H

#include <stdint.h>

uint64_t usecTimestamp(void);

#endif /* BATDECK_CI_STUB_USEC_TIME_H */
