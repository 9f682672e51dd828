/* SPDX-License-Identifier: Apache-2.0
 *
 * BatDeck wiring on the Crazyflie deck connector: CONFIGURABLE DEFAULTS. Override any of
 * them with -D... in EXTRA_CFLAGS (see README.md) to match your deck.
 *
 *   SPI    deck SPI1: SCK, MISO, MOSI (shared with Flow deck v2, Loco deck, SD-card deck, ...)
 *   CS     DECK_GPIO_IO1 (PB8), active low
 *   INT1   DECK_GPIO_IO2 (PB5) -> EXTI line 5 (EXTI9_5 interrupt, EXTI5_Callback)
 *
 * The INT1 pin, its EXTI port/pin source/line and its callback must match each other:
 *   IO1 PB8  EXTI_PortSourceGPIOB EXTI_PinSource8  EXTI_Line8  EXTI8_Callback
 *   IO2 PB5  EXTI_PortSourceGPIOB EXTI_PinSource5  EXTI_Line5  EXTI5_Callback
 *   IO3 PB4  EXTI_PortSourceGPIOB EXTI_PinSource4  EXTI_Line4  EXTI4_Callback
 *   IO4 PC12 EXTI_PortSourceGPIOC EXTI_PinSource12 EXTI_Line12 EXTI12_Callback
 * Another deck driver that defines the same EXTIn_Callback fails to link (duplicate symbol).
 */
#ifndef BATDECK_BOARD_H
#define BATDECK_BOARD_H

#ifndef BATDECK_CS_PIN
#define BATDECK_CS_PIN DECK_GPIO_IO1
#endif

#ifndef BATDECK_INT1_PIN
#define BATDECK_INT1_PIN DECK_GPIO_IO2
#define BATDECK_INT1_EXTI_PORT_SOURCE EXTI_PortSourceGPIOB
#define BATDECK_INT1_EXTI_PIN_SOURCE EXTI_PinSource5
#define BATDECK_INT1_EXTI_LINE EXTI_Line5
#define BATDECK_INT1_EXTI_CALLBACK EXTI5_Callback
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
