/* SPDX-License-Identifier: Apache-2.0
 *
 * The C side of the BatDeck's sensor glue (icu_bsp.c): board bring-up, the SonicLib board
 * support functions (chbsp_*), the INT1 interrupt and the ICU "GPT" firmware settings.
 * The C++ bus (soniclib_bus.cpp) calls these; they need the firmware's and SonicLib's
 * headers, this header needs neither.
 */
#ifndef BATDECK_ICU_BSP_H
#define BATDECK_ICU_BSP_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ch_dev_t ch_dev_t;
typedef struct ch_group_t ch_group_t;

/* Board (once: chip selects, INT1 lines, EXTI, deck SPI) and bring-up of every sensor of the
 * deck (ch_group_init, ch_init with the GPT firmware, the init firmware, ch_group_start).
 * Returns 0 when every sensor answers; may be called again after a failure. `sensor` below is
 * 0 .. BATDECK_SENSOR_COUNT - 1 (SonicLib's dev_num). */
int batdeck_bsp_open(void);

/* A sensor and the group (valid after a successful batdeck_bsp_open). */
ch_dev_t *batdeck_bsp_device(uint8_t sensor);
ch_group_t *batdeck_bsp_group(void);

/* Settings of the sensor firmware's own algorithm for measurement meas_num: raw I/Q output,
 * no on-sensor ringdown cancellation or static-target filter (batdeck does the filtering).
 * Call after ch_meas_init and before the segments; 0 = ok. */
int batdeck_bsp_algo_configure(uint8_t sensor, uint8_t meas_num);

/* Writes those settings to the sensor (after ch_meas_write_config); 0 = ok. */
int batdeck_bsp_algo_apply(uint8_t sensor);

/* Forgets data-ready events seen so far; call right before triggering a measurement. */
void batdeck_bsp_clear_ready(uint8_t sensor);

/* Waits for the sensor's data-ready interrupt on INT1: 0 data ready, 1 timeout, 2 the sensor
 * reported an error. Runs SonicLib's ch_interrupt in the calling task (it reads over SPI, so
 * it cannot run in the interrupt handler). */
int batdeck_bsp_wait_ready(uint8_t sensor, uint32_t timeout_ms);

#ifdef __cplusplus
}
#endif

#endif /* BATDECK_ICU_BSP_H */
