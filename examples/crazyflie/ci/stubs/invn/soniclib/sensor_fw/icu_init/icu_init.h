/* SPDX-License-Identifier: Apache-2.0
 *
 * COMPILE-CHECK STUB, written for batdeck. NOT TDK's SonicLib and not derived from it.
 * The init-firmware entry of SonicLib's ICU "init" firmware (used for calibration and
 * transmit optimisation), as the batdeck app names it.
 */
#ifndef BATDECK_CI_STUB_ICU_INIT_H
#define BATDECK_CI_STUB_ICU_INIT_H

#include <stdint.h>

#include <invn/soniclib/soniclib.h>

#ifdef __cplusplus
extern "C" {
#endif

uint8_t icu_init_init(ch_dev_t *dev_ptr, fw_info_t **fw_info);

#ifdef __cplusplus
}
#endif

#endif /* BATDECK_CI_STUB_ICU_INIT_H */
