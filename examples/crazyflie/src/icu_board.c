/* SPDX-License-Identifier: Apache-2.0
 *
 * Board I/O of the BatDeck on the Crazyflie 2.1 (batdeck_board_io.h): deck GPIO, deck SPI,
 * the INT1 EXTI interrupts of BATDECK_SENSOR_COUNT sensors and FreeRTOS. Pins and clock: batdeck_board.h. No SonicLib header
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
static SemaphoreHandle_t s_int1;    /* given by any sensor's INT1 interrupt */
static volatile uint32_t s_pending; /* bit k: sensor k's INT1 fired since it was last taken */

/* DMA-safe (main RAM, not CCM) dummy bytes for the direction of a transfer without data. */
static uint8_t s_tx_zeros[BATDECK_SPI_CHUNK];
static uint8_t s_rx_scratch[BATDECK_SPI_CHUNK];

/* Each sensor's pins and EXTI line (batdeck_board.h); filled in batdeck_board_init (the
 * firmware's deck pins need not be constant expressions). */
typedef struct {
    deckPin_t cs_pin;
    deckPin_t int1_pin;
    uint8_t port_source;
    uint8_t pin_source;
    uint32_t line;
} sensor_pins_t;

static sensor_pins_t s_pins[BATDECK_SENSOR_COUNT];

static void set_pins(uint8_t k, deckPin_t cs, deckPin_t int1, uint8_t port, uint8_t source, uint32_t line) {
    s_pins[k].cs_pin = cs;
    s_pins[k].int1_pin = int1;
    s_pins[k].port_source = port;
    s_pins[k].pin_source = source;
    s_pins[k].line = line;
}

static void fill_pins(void) {
    set_pins(0, BATDECK_CS_PIN, BATDECK_INT1_PIN, BATDECK_INT1_EXTI_PORT_SOURCE, BATDECK_INT1_EXTI_PIN_SOURCE,
             BATDECK_INT1_EXTI_LINE);
#if BATDECK_SENSOR_COUNT > 1
    set_pins(1, BATDECK_CS1_PIN, BATDECK_IO_(PIN, BATDECK_INT1_S1_IO), BATDECK_IO_(PORT, BATDECK_INT1_S1_IO),
             BATDECK_IO_(SOURCE, BATDECK_INT1_S1_IO), BATDECK_IO_(LINE, BATDECK_INT1_S1_IO));
#endif
#if BATDECK_SENSOR_COUNT > 2
    set_pins(2, BATDECK_CS2_PIN, BATDECK_IO_(PIN, BATDECK_INT1_S2_IO), BATDECK_IO_(PORT, BATDECK_INT1_S2_IO),
             BATDECK_IO_(SOURCE, BATDECK_INT1_S2_IO), BATDECK_IO_(LINE, BATDECK_INT1_S2_IO));
#endif
#if BATDECK_SENSOR_COUNT > 3
    set_pins(3, BATDECK_CS3_PIN, BATDECK_IO_(PIN, BATDECK_INT1_S3_IO), BATDECK_IO_(PORT, BATDECK_INT1_S3_IO),
             BATDECK_IO_(SOURCE, BATDECK_INT1_S3_IO), BATDECK_IO_(LINE, BATDECK_INT1_S3_IO));
#endif
}

static void int1_exti(uint8_t sensor, FunctionalState on) {
    EXTI_InitTypeDef exti;
    exti.EXTI_Line = s_pins[sensor].line;
    exti.EXTI_Mode = EXTI_Mode_Interrupt;
    exti.EXTI_Trigger = EXTI_Trigger_Falling; /* ICU interrupts are active low */
    exti.EXTI_LineCmd = on;
    EXTI_Init(&exti);
}

/* The only code that runs in interrupt context: note the sensor, wake the waiting task. */
static void int1_fired(uint32_t bit) {
    BaseType_t woken = pdFALSE;
    s_pending |= bit;
    if (s_int1 != NULL) { xSemaphoreGiveFromISR(s_int1, &woken); }
    portYIELD_FROM_ISR(woken);
}

void __attribute__((used)) BATDECK_INT1_EXTI_CALLBACK(void) { int1_fired(1u << 0); }
#if BATDECK_SENSOR_COUNT > 1
void __attribute__((used)) BATDECK_IO_(CALLBACK, BATDECK_INT1_S1_IO)(void) { int1_fired(1u << 1); }
#endif
#if BATDECK_SENSOR_COUNT > 2
void __attribute__((used)) BATDECK_IO_(CALLBACK, BATDECK_INT1_S2_IO)(void) { int1_fired(1u << 2); }
#endif
#if BATDECK_SENSOR_COUNT > 3
void __attribute__((used)) BATDECK_IO_(CALLBACK, BATDECK_INT1_S3_IO)(void) { int1_fired(1u << 3); }
#endif

void batdeck_board_init(void) {
    if (s_init) { return; }
    s_int1 = xSemaphoreCreateBinaryStatic(&s_int1_buffer);
    if (!spiTest()) { spiBegin(); }
    RCC_APB2PeriphClockCmd(RCC_APB2Periph_SYSCFG, ENABLE);
    fill_pins();
    for (uint8_t k = 0; k < BATDECK_SENSOR_COUNT; ++k) {
        pinMode(s_pins[k].cs_pin, OUTPUT);
        digitalWrite(s_pins[k].cs_pin, HIGH);
        pinMode(s_pins[k].int1_pin, INPUT_PULLUP);
        SYSCFG_EXTILineConfig(s_pins[k].port_source, s_pins[k].pin_source);
        int1_exti(k, DISABLE);
    }
    s_init = true;
}

void batdeck_board_spi_begin(void) { spiBeginTransaction(BATDECK_SPI_BAUDRATE); }

void batdeck_board_spi_end(void) { spiEndTransaction(); }

void batdeck_board_cs(uint8_t sensor, bool selected) {
    if (sensor < BATDECK_SENSOR_COUNT) { digitalWrite(s_pins[sensor].cs_pin, selected ? LOW : HIGH); }
}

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

void batdeck_board_int1_output(uint8_t sensor, bool output) {
    if (sensor < BATDECK_SENSOR_COUNT) { pinMode(s_pins[sensor].int1_pin, output ? OUTPUT : INPUT_PULLUP); }
}

void batdeck_board_int1_write(uint8_t sensor, bool high) {
    if (sensor < BATDECK_SENSOR_COUNT) { digitalWrite(s_pins[sensor].int1_pin, high ? HIGH : LOW); }
}

void batdeck_board_int1_irq(uint8_t sensor, bool enable) {
    if (sensor >= BATDECK_SENSOR_COUNT) { return; }
    if (enable) { EXTI_ClearITPendingBit(s_pins[sensor].line); }
    int1_exti(sensor, enable ? ENABLE : DISABLE);
}

void batdeck_board_int1_clear(uint32_t mask) {
    taskENTER_CRITICAL();
    s_pending &= ~mask;
    taskEXIT_CRITICAL();
}

uint32_t batdeck_board_int1_wait(uint32_t mask, uint32_t timeout_ms) {
    const TickType_t start = xTaskGetTickCount();
    const TickType_t limit = M2T(timeout_ms);
    for (;;) {
        taskENTER_CRITICAL();
        const uint32_t fired = s_pending & mask;
        s_pending &= ~fired;
        taskEXIT_CRITICAL();
        if (fired != 0) { return fired; }
        const TickType_t spent = xTaskGetTickCount() - start;
        if (spent >= limit || xSemaphoreTake(s_int1, limit - spent) != pdTRUE) {
            taskENTER_CRITICAL();
            const uint32_t late = s_pending & mask;
            s_pending &= ~late;
            taskEXIT_CRITICAL();
            return late;
        }
    }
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
