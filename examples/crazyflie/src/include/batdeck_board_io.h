/* SPDX-License-Identifier: Apache-2.0
 *
 * Board I/O of the BatDeck (icu_board.c): the Crazyflie firmware's deck GPIO, deck SPI, EXTI
 * and FreeRTOS behind plain C functions. The SonicLib side (icu_bsp.c) uses only these and so
 * includes no firmware header -- it cannot: the firmware's estimator.h (pulled in by deck.h)
 * and SonicLib's shasta_external_regs.h both define a type `measurement_t`.
 */
#ifndef BATDECK_BOARD_IO_H
#define BATDECK_BOARD_IO_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Chip selects, INT1 lines (input, pull-up, EXTI routed but disabled), deck SPI, the
 * data-ready semaphore. Idempotent. `sensor` below is 0 .. BATDECK_SENSOR_COUNT - 1; a mask
 * has bit k for sensor k. */
void batdeck_board_init(void);

/* Deck SPI, held from begin to end (spiBeginTransaction at the BatDeck's clock). */
void batdeck_board_spi_begin(void);
void batdeck_board_spi_end(void);
/* A sensor's chip select: true drives it low. */
void batdeck_board_cs(uint8_t sensor, bool selected);
/* Full-duplex transfers in DMA chunks; 0 = ok. */
int batdeck_board_spi_write(const uint8_t *data, uint16_t num_bytes);
int batdeck_board_spi_read(uint8_t *data, uint16_t num_bytes);

/* A sensor's INT1 as an output (SonicLib drives it for hardware triggers and calibration) or
 * an input. */
void batdeck_board_int1_output(uint8_t sensor, bool output);
void batdeck_board_int1_write(uint8_t sensor, bool high);
/* The falling-edge interrupt on a sensor's INT1. */
void batdeck_board_int1_irq(uint8_t sensor, bool enable);
/* Forgets the INT1 edges seen so far of the sensors in `mask`. */
void batdeck_board_int1_clear(uint32_t mask);
/* Waits for an INT1 edge of a sensor in `mask`; returns (and forgets) the edges seen of
 * `mask`, 0 after timeout_ms without one. */
uint32_t batdeck_board_int1_wait(uint32_t mask, uint32_t timeout_ms);

uint32_t batdeck_board_millis(void);
void batdeck_board_delay_us(uint32_t us);
void batdeck_board_delay_ms(uint32_t ms);
void batdeck_board_print(const char *str);

#ifdef __cplusplus
}
#endif

#endif /* BATDECK_BOARD_IO_H */
