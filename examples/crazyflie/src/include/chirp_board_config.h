/* SPDX-License-Identifier: Apache-2.0
 *
 * Board configuration that SonicLib asks every board support package for
 * (`chirp_board_config.h`, see SonicLib's chirp_bsp.h). The BatDeck carries one ICU-30201 on
 * the Crazyflie's deck SPI bus. SonicLib itself must be compiled with this header on its
 * include path (and without INVN_SONICLIB_INTERNAL_BOARD_CONFIG), so that the library and
 * the app agree on these numbers.
 */
#ifndef BATDECK_CHIRP_BOARD_CONFIG_H
#define BATDECK_CHIRP_BOARD_CONFIG_H

/* ICU-x0201 family ("Shasta"), not CH101/CH201 */
#ifndef INCLUDE_SHASTA_SUPPORT
#define INCLUDE_SHASTA_SUPPORT
#endif

#ifndef BATDECK_SENSOR_COUNT
#define BATDECK_SENSOR_COUNT 1
#endif
#define CHIRP_MAX_NUM_SENSORS BATDECK_SENSOR_COUNT /* 1..4 ICU-30201s on the deck */
#define CHIRP_NUM_BUSES 1        /* the deck SPI */
#define CHIRP_SENSOR_INT_PIN 1   /* data-ready on INT1 */
#define CHIRP_SENSOR_TRIG_PIN 1  /* hardware trigger (if used) on INT1 */
#define CHIRP_RTC_CAL_PULSE_MS 100 /* RTC calibration pulse, timed by chbsp_delay_ms */

#endif /* BATDECK_CHIRP_BOARD_CONFIG_H */
