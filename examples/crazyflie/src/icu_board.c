/* SPDX-License-Identifier: Apache-2.0
 *
 * Board I/O of the BatDeck on the Crazyflie 2.1 (batdeck_board_io.h): deck GPIO, deck SPI,
 * the INT1 EXTI interrupt and FreeRTOS. Pins and clock: batdeck_board.h. No SonicLib header
 * here (see batdeck_board_io.h for why).
 */
#include <stdbool.h>
#include <stdint.h>

#include "FreeRTOS.h"
#include "semphr.h"
#include "task.h"

#include "deck.h"
#include "debug.h"
#include "exti.h"
#include "stm32fxxx.h"
#include "usec_time.h"

#include "batdeck_board.h"
#include "batdeck_board_io.h"

#define DEBUG_MODULE "BATDECK"

/* Defined in the firmware's deck_spi.c but not declared in deck_spi.h: true once spiBegin()
 * ran. spiBegin() is not idempotent (it re-creates the bus mutex and semaphores), so it must
 * not run again when another deck on the bus already called it. */
bool spiTest(void);

static bool s_init;
static StaticSemaphore_t s_int1_buffer;
static SemaphoreHandle_t s_int1; /* given by the INT1 interrupt */

/* DMA-safe (main RAM, not CCM) dummy bytes for the direction of a transfer without data. */
static uint8_t s_tx_zeros[BATDECK_SPI_CHUNK];
static uint8_t s_rx_scratch[BATDECK_SPI_CHUNK];

static void int1_exti(FunctionalState on) {
    EXTI_InitTypeDef exti;
    exti.EXTI_Line = BATDECK_INT1_EXTI_LINE;
    exti.EXTI_Mode = EXTI_Mode_Interrupt;
    exti.EXTI_Trigger = EXTI_Trigger_Falling; /* ICU interrupts are active low */
    exti.EXTI_LineCmd = on;
    EXTI_Init(&exti);
}

/* The only code that runs in interrupt context: wake the waiting task. */
void __attribute__((used)) BATDECK_INT1_EXTI_CALLBACK(void) {
    BaseType_t woken = pdFALSE;
    if (s_int1 != NULL) { xSemaphoreGiveFromISR(s_int1, &woken); }
    portYIELD_FROM_ISR(woken);
}

void batdeck_board_init(void) {
    if (s_init) { return; }
    s_int1 = xSemaphoreCreateBinaryStatic(&s_int1_buffer);
    if (!spiTest()) { spiBegin(); }
    pinMode(BATDECK_CS_PIN, OUTPUT);
    digitalWrite(BATDECK_CS_PIN, HIGH);
    pinMode(BATDECK_INT1_PIN, INPUT_PULLUP);
    RCC_APB2PeriphClockCmd(RCC_APB2Periph_SYSCFG, ENABLE);
    SYSCFG_EXTILineConfig(BATDECK_INT1_EXTI_PORT_SOURCE, BATDECK_INT1_EXTI_PIN_SOURCE);
    int1_exti(DISABLE);
    s_init = true;
}

void batdeck_board_spi_begin(void) { spiBeginTransaction(BATDECK_SPI_BAUDRATE); }

void batdeck_board_spi_end(void) { spiEndTransaction(); }

void batdeck_board_cs(bool selected) { digitalWrite(BATDECK_CS_PIN, selected ? LOW : HIGH); }

int batdeck_board_spi_write(const uint8_t *data, uint16_t num_bytes) {
    while (num_bytes > 0) {
        const uint16_t n = num_bytes < BATDECK_SPI_CHUNK ? num_bytes : BATDECK_SPI_CHUNK;
        if (!spiExchange(n, data, s_rx_scratch)) { return 1; }
        data += n;
        num_bytes = (uint16_t)(num_bytes - n);
    }
    return 0;
}

int batdeck_board_spi_read(uint8_t *data, uint16_t num_bytes) {
    while (num_bytes > 0) {
        const uint16_t n = num_bytes < BATDECK_SPI_CHUNK ? num_bytes : BATDECK_SPI_CHUNK;
        if (!spiExchange(n, s_tx_zeros, data)) { return 1; }
        data += n;
        num_bytes = (uint16_t)(num_bytes - n);
    }
    return 0;
}

void batdeck_board_int1_output(bool output) {
    pinMode(BATDECK_INT1_PIN, output ? OUTPUT : INPUT_PULLUP);
}

void batdeck_board_int1_write(bool high) { digitalWrite(BATDECK_INT1_PIN, high ? HIGH : LOW); }

void batdeck_board_int1_irq(bool enable) {
    if (enable) { EXTI_ClearITPendingBit(BATDECK_INT1_EXTI_LINE); }
    int1_exti(enable ? ENABLE : DISABLE);
}

void batdeck_board_int1_clear(void) {
    while (xSemaphoreTake(s_int1, 0) == pdTRUE) {}
}

bool batdeck_board_int1_wait(uint32_t timeout_ms) {
    return xSemaphoreTake(s_int1, M2T(timeout_ms)) == pdTRUE;
}

uint32_t batdeck_board_millis(void) { return (uint32_t)T2M(xTaskGetTickCount()); }

void batdeck_board_delay_us(uint32_t us) {
    const uint64_t start = usecTimestamp();
    while (usecTimestamp() - start < us) {}
}

/* Also times SonicLib's RTC calibration pulse: sleeps for most of it, spins the last 2 ms for
 * sub-tick accuracy. */
void batdeck_board_delay_ms(uint32_t ms) {
    const uint64_t start = usecTimestamp();
    if (ms > 2) { vTaskDelay(M2T(ms - 2)); }
    while (usecTimestamp() - start < (uint64_t)ms * 1000u) {}
}

void batdeck_board_print(const char *str) { DEBUG_PRINT("%s", str); }
