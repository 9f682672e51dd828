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

/* Chip select, INT1 (input, pull-up, EXTI routed but disabled), deck SPI, the data-ready
 * semaphore. Idempotent. */
void batdeck_board_init(void);

/* Deck SPI, held from begin to end (spiBeginTransaction at the BatDeck's clock). */
void batdeck_board_spi_begin(void);
void batdeck_board_spi_end(void);
/* Chip select: true drives it low. */
void batdeck_board_cs(bool selected);
/* Full-duplex transfers in DMA chunks; 0 = ok. */
int batdeck_board_spi_write(const uint8_t *data, uint16_t num_bytes);
int batdeck_board_spi_read(uint8_t *data, uint16_t num_bytes);

/* INT1 as an output (SonicLib drives it for hardware triggers and calibration) or an input. */
void batdeck_board_int1_output(bool output);
void batdeck_board_int1_write(bool high);
/* The falling-edge interrupt on INT1. */
void batdeck_board_int1_irq(bool enable);
/* Forgets INT1 edges seen so far. */
void batdeck_board_int1_clear(void);
/* Waits for an INT1 edge; false after timeout_ms without one. */
bool batdeck_board_int1_wait(uint32_t timeout_ms);

uint32_t batdeck_board_millis(void);
void batdeck_board_delay_us(uint32_t us);
void batdeck_board_delay_ms(uint32_t ms);
void batdeck_board_print(const char *str);

#ifdef __cplusplus
}
#endif

#endif /* BATDECK_BOARD_IO_H */
