/* SPDX-License-Identifier: Apache-2.0
 *
 * SonicLib board support for BATDECK_SENSOR_COUNT (1..4, default 1) TDK ICU-30201s on the
 * BatDeck, each on its own chip select and INT1 line (batdeck_board.h): the chbsp_* functions SonicLib
 * calls (see SonicLib's chirp_bsp.h), sensor bring-up, the data-ready wait and the sensor
 * firmware's algorithm settings. Written for batdeck against SonicLib's public API (SonicLib is
 * supplied by the user). Uses the board only through batdeck_board_io.h: no firmware header, so
 * CI compiles this file against the stub headers in ci/stubs.
 *
 * Concurrency: SonicLib's ch_interrupt reads the sensor over SPI and the deck SPI driver blocks
 * on FreeRTOS semaphores, so ch_interrupt never runs in the interrupt handler: the handler only
 * wakes the task waiting in batdeck_bsp_wait_ready or chbsp_event_wait, which then calls it.
 */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <invn/soniclib/chirp_bsp.h>
#include <invn/soniclib/sensor_fw/icu_gpt/icu_gpt.h>
#include <invn/soniclib/sensor_fw/icu_init/icu_init.h>
#include <invn/soniclib/soniclib.h>

#include "batdeck_board_io.h"
#include "batdeck_icu_bsp.h"

#ifndef BATDECK_SENSOR_COUNT
#define BATDECK_SENSOR_COUNT 1
#endif

static ch_group_t s_group;
static ch_dev_t s_dev[BATDECK_SENSOR_COUNT];
static InvnAlgoRangeFinderConfig s_algo_config[BATDECK_SENSOR_COUNT];
static bool s_sensor_ready;
static volatile uint32_t s_events;                              /* chbsp_event_notify() bits */
static volatile uint16_t s_last_int_type[BATDECK_SENSOR_COUNT]; /* ch_interrupt_type_t */

static void on_sensor_interrupt(ch_group_t *grp_ptr, uint8_t io_index, ch_interrupt_type_t int_type) {
    (void)grp_ptr;
    if (io_index < BATDECK_SENSOR_COUNT) { s_last_int_type[io_index] = (uint16_t)int_type; }
}

static uint8_t index_of(ch_dev_t *dev_ptr) {
    const uint8_t k = ch_get_dev_num(dev_ptr);
    return k < BATDECK_SENSOR_COUNT ? k : 0;
}

static uint32_t all_sensors(void) { return (1u << BATDECK_SENSOR_COUNT) - 1u; }

/* INT1 edges of the sensors in `mask`, then SonicLib reads why each interrupted (in this
 * task); the sensors whose INT1 fired, 0 after timeout_ms without one. */
static uint32_t take_interrupts(uint32_t mask, uint32_t timeout_ms) {
    const uint32_t fired = batdeck_board_int1_wait(mask, timeout_ms);
    for (uint8_t k = 0; k < BATDECK_SENSOR_COUNT; ++k) {
        if ((fired & (1u << k)) == 0) { continue; }
        s_last_int_type[k] = (uint16_t)CH_INTERRUPT_TYPE_UNKNOWN;
        ch_interrupt(&s_group, k);
    }
    return fired;
}

/* ---- The C API of the C++ bus (batdeck_icu_bsp.h) -------------------------------------- */

int batdeck_bsp_open(void) {
    batdeck_board_init();
    if (s_sensor_ready) { return 0; }
    uint8_t err = ch_group_init(&s_group, CHIRP_MAX_NUM_SENSORS, CHIRP_NUM_BUSES, CHIRP_RTC_CAL_PULSE_MS);
    for (uint8_t k = 0; k < BATDECK_SENSOR_COUNT; ++k) {
        err |= ch_init(&s_dev[k], &s_group, k, icu_gpt_init);   /* main firmware: raw I/Q ("GPT") */
        err |= ch_set_init_firmware(&s_dev[k], icu_init_init); /* calibration, transmit optimisation */
    }
    if (err == 0) {
        ch_io_int_callback_set(&s_group, on_sensor_interrupt);
        err |= ch_group_start(&s_group); /* programs the sensors, calibrates RTC and f_op */
    }
    for (uint8_t k = 0; err == 0 && k < BATDECK_SENSOR_COUNT; ++k) {
        if (!ch_sensor_is_connected(&s_dev[k])) { err = 1; }
    }
    s_sensor_ready = (err == 0);
    if (!s_sensor_ready) { batdeck_board_print("BATDECK: ICU-30201 did not start (SPI, CS, INT1?)\n"); }
    return s_sensor_ready ? 0 : 1;
}

ch_dev_t *batdeck_bsp_device(uint8_t sensor) {
    return &s_dev[sensor < BATDECK_SENSOR_COUNT ? sensor : 0];
}

ch_group_t *batdeck_bsp_group(void) { return &s_group; }

/* NOT YET VERIFIED ON HARDWARE: the GPT firmware's algorithm settings for raw I/Q. */
int batdeck_bsp_algo_configure(uint8_t sensor, uint8_t meas_num) {
    static const icu_gpt_algo_config_t config = {
        .ringdown_cancel_samples = 0, /* batdeck masks the ringdown itself */
        .static_filter_samples = 0,   /* no static-target rejection on the sensor */
        .iq_output_format = CH_OUTPUT_IQ,
        .num_ranges = 1,
        .filter_update_interval = 0,
    };
    /* The sensor's own detector is not used: a threshold it never reaches. */
    static const ch_thresholds_t thresholds = {.threshold = {{.start_sample = 0, .level = UINT16_MAX}}};
    if (sensor >= BATDECK_SENSOR_COUNT) { return 1; }
    uint8_t err = icu_gpt_algo_init(&s_dev[sensor], &s_algo_config[sensor]);
    err |= icu_gpt_algo_configure(&s_dev[sensor], meas_num, &config, &thresholds);
    return err == 0 ? 0 : 1;
}

int batdeck_bsp_algo_apply(uint8_t sensor) {
    if (sensor >= BATDECK_SENSOR_COUNT) { return 1; }
    uint8_t err = ch_set_algo_config(&s_dev[sensor], &s_algo_config[sensor]);
    err |= ch_init_algo(&s_dev[sensor]);
    return err == 0 ? 0 : 1;
}

void batdeck_bsp_clear_ready(uint8_t sensor) {
    if (sensor < BATDECK_SENSOR_COUNT) { batdeck_board_int1_clear(1u << sensor); }
}

int batdeck_bsp_wait_ready(uint8_t sensor, uint32_t timeout_ms) {
    if (sensor >= BATDECK_SENSOR_COUNT) { return 2; }
    const uint32_t start = batdeck_board_millis();
    for (;;) {
        const uint32_t spent = batdeck_board_millis() - start;
        if (spent >= timeout_ms || take_interrupts(1u << sensor, timeout_ms - spent) == 0) { return 1; }
        const uint16_t type = s_last_int_type[sensor];
        if ((type & (uint16_t)CH_INTERRUPT_TYPE_DATA_RDY) != 0) { return 0; }
        if ((type & ((uint16_t)CH_INTERRUPT_TYPE_ERROR | (uint16_t)CH_INTERRUPT_TYPE_WATCHDOG)) != 0) {
            return 2;
        }
        /* another interrupt type: keep waiting */
    }
}

/* ---- chbsp_*: each sensor on its own chip select and INT1 line ------------------------- */

void chbsp_set_int1_dir_out(ch_dev_t *dev_ptr) {
    batdeck_board_int1_output(index_of(dev_ptr), true);
    batdeck_board_int1_irq(index_of(dev_ptr), false);
}

void chbsp_group_set_int1_dir_out(ch_group_t *grp_ptr) {
    (void)grp_ptr;
    for (uint8_t k = 0; k < BATDECK_SENSOR_COUNT; ++k) {
        batdeck_board_int1_output(k, true);
        batdeck_board_int1_irq(k, false);
    }
}

void chbsp_set_int1_dir_in(ch_dev_t *dev_ptr) { batdeck_board_int1_output(index_of(dev_ptr), false); }

void chbsp_group_set_int1_dir_in(ch_group_t *grp_ptr) {
    (void)grp_ptr;
    for (uint8_t k = 0; k < BATDECK_SENSOR_COUNT; ++k) { batdeck_board_int1_output(k, false); }
}

void chbsp_int1_clear(ch_dev_t *dev_ptr) { batdeck_board_int1_write(index_of(dev_ptr), false); }

void chbsp_group_int1_clear(ch_group_t *grp_ptr) {
    (void)grp_ptr;
    for (uint8_t k = 0; k < BATDECK_SENSOR_COUNT; ++k) { batdeck_board_int1_write(k, false); }
}

void chbsp_int1_set(ch_dev_t *dev_ptr) { batdeck_board_int1_write(index_of(dev_ptr), true); }

void chbsp_group_int1_set(ch_group_t *grp_ptr) {
    (void)grp_ptr;
    for (uint8_t k = 0; k < BATDECK_SENSOR_COUNT; ++k) { batdeck_board_int1_write(k, true); }
}

void chbsp_int1_interrupt_enable(ch_dev_t *dev_ptr) { batdeck_board_int1_irq(index_of(dev_ptr), true); }

void chbsp_group_int1_interrupt_enable(ch_group_t *grp_ptr) {
    (void)grp_ptr;
    for (uint8_t k = 0; k < BATDECK_SENSOR_COUNT; ++k) { batdeck_board_int1_irq(k, true); }
}

void chbsp_int1_interrupt_disable(ch_dev_t *dev_ptr) { batdeck_board_int1_irq(index_of(dev_ptr), false); }

void chbsp_group_int1_interrupt_disable(ch_group_t *grp_ptr) {
    (void)grp_ptr;
    for (uint8_t k = 0; k < BATDECK_SENSOR_COUNT; ++k) { batdeck_board_int1_irq(k, false); }
}

void chbsp_delay_us(uint32_t us) { batdeck_board_delay_us(us); }

void chbsp_pulse_len_hint_us(uint32_t us) { batdeck_board_delay_us(us); }

void chbsp_delay_ms(uint32_t ms) { batdeck_board_delay_ms(ms); }

uint32_t chbsp_timestamp_ms(void) { return batdeck_board_millis(); }

void chbsp_event_wait_setup(uint32_t event_mask) {
    (void)event_mask;
    s_events = 0;
}

void chbsp_event_notify(uint32_t event_mask) { s_events |= event_mask; }

uint8_t chbsp_event_wait(uint16_t time_out_ms, uint32_t event_mask) {
    const uint32_t start = batdeck_board_millis();
    while ((s_events & event_mask) == 0) {
        const uint32_t spent = batdeck_board_millis() - start;
        if (spent >= time_out_ms || take_interrupts(all_sensors(), time_out_ms - spent) == 0) { return 1; }
    }
    return 0;
}

void chbsp_spi_cs_on(ch_dev_t *dev_ptr) {
    batdeck_board_spi_begin(); /* the deck SPI is held until chbsp_spi_cs_off */
    batdeck_board_cs(index_of(dev_ptr), true);
}

void chbsp_spi_cs_off(ch_dev_t *dev_ptr) {
    batdeck_board_cs(index_of(dev_ptr), false);
    batdeck_board_spi_end();
}

int chbsp_spi_write(ch_dev_t *dev_ptr, const uint8_t *data, uint16_t num_bytes) {
    (void)dev_ptr;
    return batdeck_board_spi_write(data, num_bytes);
}

int chbsp_spi_read(ch_dev_t *dev_ptr, uint8_t *data, uint16_t num_bytes) {
    (void)dev_ptr;
    return batdeck_board_spi_read(data, num_bytes);
}

void chbsp_print_str(const char *str) { batdeck_board_print(str); }
