/* SPDX-License-Identifier: Apache-2.0
 *
 * BatDeck wiring on the Crazyflie deck connector: CONFIGURABLE DEFAULTS. Override any of
 * them with -D... in EXTRA_CFLAGS (see README.md) to match your deck.
 *
 *   SPI    deck SPI1: SCK, MISO, MOSI (shared with Flow deck v2, Loco deck, SD-card deck, ...)
 *   CS     DECK_GPIO_IO1 (PB8), active low
 *   INT1   DECK_GPIO_IO2 (PB5) -> EXTI line 5 (EXTI9_5 interrupt, EXTI5_Callback)
 *
 * INT1 needs an EXTI line that no firmware driver owns. An STM32 EXTI line serves one pin
 * number on one port, and its EXTIn_Callback is a single symbol, so BATDECK_INT1_IO picks one
 * of the two deck pins whose line is free in a default build:
 *   2  IO2 PB5   EXTI line 5   EXTI5_Callback   (the default; the Loco deck takes line 5
 *                                                only with its alternative pins)
 *   4  IO4 PC12  EXTI line 12  EXTI12_Callback  (then CS must stay off IO4)
 * IO3 (PB4) is refused: line 4 belongs to the syslink flow-control pin (PA4, EXTI4_Callback
 * in the firmware's uart_syslink.c). IO1 (PB8) is the chip select; line 8 is the load-cell
 * deck's.
 */
#ifndef BATDECK_BOARD_H
#define BATDECK_BOARD_H

#ifndef BATDECK_CS_PIN
#define BATDECK_CS_PIN DECK_GPIO_IO1
#endif

#ifndef BATDECK_INT1_IO
#define BATDECK_INT1_IO 2
#endif
#if BATDECK_INT1_IO == 2
#define BATDECK_INT1_PIN DECK_GPIO_IO2
#define BATDECK_INT1_EXTI_PORT_SOURCE EXTI_PortSourceGPIOB
#define BATDECK_INT1_EXTI_PIN_SOURCE EXTI_PinSource5
#define BATDECK_INT1_EXTI_LINE EXTI_Line5
#define BATDECK_INT1_EXTI_CALLBACK EXTI5_Callback
#elif BATDECK_INT1_IO == 4
#define BATDECK_INT1_PIN DECK_GPIO_IO4
#define BATDECK_INT1_EXTI_PORT_SOURCE EXTI_PortSourceGPIOC
#define BATDECK_INT1_EXTI_PIN_SOURCE EXTI_PinSource12
#define BATDECK_INT1_EXTI_LINE EXTI_Line12
#define BATDECK_INT1_EXTI_CALLBACK EXTI12_Callback
#elif BATDECK_INT1_IO == 3
#error "BatDeck: INT1 cannot be on IO3 (PB4): EXTI line 4 is the syslink flow-control pin's (EXTI4_Callback in uart_syslink.c); use BATDECK_INT1_IO=4"
#else
#error "BatDeck: BATDECK_INT1_IO must be 2 (IO2, PB5) or 4 (IO4, PC12)"
#endif

/* Deck SPI clock: prescaler 8 of the 84 MHz APB2 clock (10.5 MHz; the firmware calls it
 * "12 MHz"). The ICU-30201 allows up to 13 MHz, SPI mode 3 (see README: DECK_SPI_MODE3). */
#ifndef BATDECK_SPI_BAUDRATE
#define BATDECK_SPI_BAUDRATE SPI_BAUDRATE_12MHZ
#endif

/* Bytes per DMA transfer: SonicLib's reads and writes are split into chunks of this size so
 * that the dummy transmit / scratch receive buffers stay small (they are static, in main RAM:
 * the deck SPI uses DMA, which cannot reach CCM RAM). */
#ifndef BATDECK_SPI_CHUNK
#define BATDECK_SPI_CHUNK 128
#endif

#endif /* BATDECK_BOARD_H */
