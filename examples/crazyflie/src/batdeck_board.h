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

/* Several ICU-30201s (issue 13's spatial perception): BATDECK_SENSOR_COUNT = 1..4 sensors,
 * each on its own chip select and INT1 line. Sensor 0 uses BATDECK_CS_PIN and BATDECK_INT1_IO
 * above; sensors 1..3 use BATDECK_CS<k>_PIN and BATDECK_INT<k>_IO, where an INT choice is
 * one of these deck pins (line 11 only without the Loco deck's driver, below):
 *   2  IO2 PB5 line 5    4  IO4 PC12 line 12    10  TX1 PC10 line 10    11  RX1 PC11 line 11
 * Defaults: CS on TX2 (PA2), RX2 (PA3), IO3 (PB4); INT on IO4, TX1, RX1. Four sensors take
 * all eight free deck GPIOs: with the Flow deck v2 (its chip select is IO3) at most three.
 * NOT YET VERIFIED ON HARDWARE. The count must reach SonicLib too (CHIRP_MAX_NUM_SENSORS in
 * chirp_board_config.h): pass -DBATDECK_SENSOR_COUNT=n in EXTRA_CFLAGS. */
#ifndef BATDECK_SENSOR_COUNT
#define BATDECK_SENSOR_COUNT 1
#endif
#if BATDECK_SENSOR_COUNT < 1 || BATDECK_SENSOR_COUNT > 4
#error "BatDeck: BATDECK_SENSOR_COUNT must be 1..4"
#endif
#ifndef BATDECK_CS1_PIN
#define BATDECK_CS1_PIN DECK_GPIO_TX2
#endif
#ifndef BATDECK_CS2_PIN
#define BATDECK_CS2_PIN DECK_GPIO_RX2
#endif
#ifndef BATDECK_CS3_PIN
#define BATDECK_CS3_PIN DECK_GPIO_IO3
#endif
#ifndef BATDECK_INT1_S1_IO
#define BATDECK_INT1_S1_IO 4
#endif
#ifndef BATDECK_INT1_S2_IO
#define BATDECK_INT1_S2_IO 10
#endif
#ifndef BATDECK_INT1_S3_IO
#define BATDECK_INT1_S3_IO 11
#endif
/* The EXTI details of an INT choice: BATDECK_IO_<what>(choice). */
#define BATDECK_IO_PIN_2 DECK_GPIO_IO2
#define BATDECK_IO_PIN_4 DECK_GPIO_IO4
#define BATDECK_IO_PIN_10 DECK_GPIO_TX1
#define BATDECK_IO_PIN_11 DECK_GPIO_RX1
#define BATDECK_IO_PORT_2 EXTI_PortSourceGPIOB
#define BATDECK_IO_PORT_4 EXTI_PortSourceGPIOC
#define BATDECK_IO_PORT_10 EXTI_PortSourceGPIOC
#define BATDECK_IO_PORT_11 EXTI_PortSourceGPIOC
#define BATDECK_IO_SOURCE_2 EXTI_PinSource5
#define BATDECK_IO_SOURCE_4 EXTI_PinSource12
#define BATDECK_IO_SOURCE_10 EXTI_PinSource10
#define BATDECK_IO_SOURCE_11 EXTI_PinSource11
#define BATDECK_IO_LINE_2 EXTI_Line5
#define BATDECK_IO_LINE_4 EXTI_Line12
#define BATDECK_IO_LINE_10 EXTI_Line10
#define BATDECK_IO_LINE_11 EXTI_Line11
#define BATDECK_IO_CALLBACK_2 EXTI5_Callback
#define BATDECK_IO_CALLBACK_4 EXTI12_Callback
#define BATDECK_IO_CALLBACK_10 EXTI10_Callback
#define BATDECK_IO_CALLBACK_11 EXTI11_Callback
#define BATDECK_IO_CAT_(a, b) a##b
#define BATDECK_IO_X_(a, b) BATDECK_IO_CAT_(a, b)
#define BATDECK_IO_(what, choice) BATDECK_IO_X_(BATDECK_IO_##what##_, choice)
#define BATDECK_IO_VALID_(c) ((c) == 2 || (c) == 4 || (c) == 10 || (c) == 11)
#if BATDECK_SENSOR_COUNT > 1 && (!BATDECK_IO_VALID_(BATDECK_INT1_S1_IO) || BATDECK_INT1_S1_IO == BATDECK_INT1_IO)
#error "BatDeck: BATDECK_INT1_S1_IO must be 2, 4, 10 or 11 and differ from the other sensors' INT1"
#endif
#if BATDECK_SENSOR_COUNT > 2 && (!BATDECK_IO_VALID_(BATDECK_INT1_S2_IO) || BATDECK_INT1_S2_IO == BATDECK_INT1_IO || BATDECK_INT1_S2_IO == BATDECK_INT1_S1_IO)
#error "BatDeck: BATDECK_INT1_S2_IO must be 2, 4, 10 or 11 and differ from the other sensors' INT1"
#endif
#if BATDECK_SENSOR_COUNT > 3 && (!BATDECK_IO_VALID_(BATDECK_INT1_S3_IO) || BATDECK_INT1_S3_IO == BATDECK_INT1_IO || BATDECK_INT1_S3_IO == BATDECK_INT1_S1_IO || BATDECK_INT1_S3_IO == BATDECK_INT1_S2_IO)
#error "BatDeck: BATDECK_INT1_S3_IO must be 2, 4, 10 or 11 and differ from the other sensors' INT1"
#endif

/* The Loco deck's driver (CONFIG_DECK_LOCO, on in cf2_defconfig; Kconfig's autoconf.h is
 * included in every firmware file) defines EXTI11_Callback (its IRQ on RX1), or EXTI5_Callback
 * with CONFIG_DECK_LOCODECK_USE_ALT_PINS (IO2): an INT1 on that line would not link. The Loco
 * deck cannot share the BatDeck's default pins anyway (its chip select is IO1): leave its driver
 * out with the line "# CONFIG_DECK_LOCO is not set" in app-config (README.md). */
#if defined(CONFIG_DECK_LOCO) && defined(CONFIG_DECK_LOCODECK_USE_ALT_PINS)
#define BATDECK_LOCO_INT_ 2
#elif defined(CONFIG_DECK_LOCO)
#define BATDECK_LOCO_INT_ 11
#endif
#ifdef BATDECK_LOCO_INT_
#if BATDECK_INT1_IO == BATDECK_LOCO_INT_ || \
    (BATDECK_SENSOR_COUNT > 1 && BATDECK_INT1_S1_IO == BATDECK_LOCO_INT_) || \
    (BATDECK_SENSOR_COUNT > 2 && BATDECK_INT1_S2_IO == BATDECK_LOCO_INT_) || \
    (BATDECK_SENSOR_COUNT > 3 && BATDECK_INT1_S3_IO == BATDECK_LOCO_INT_)
#error "BatDeck: an INT1 is on the Loco deck driver's EXTI line (11 on RX1, or 5 on IO2 with its alternative pins): add '# CONFIG_DECK_LOCO is not set' to app-config or choose another INT1 pin (README.md)"
#endif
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
