/* SPDX-License-Identifier: Apache-2.0
 *
 * SonicLib board support for one TDK ICU-30201 on the BatDeck: the chbsp_* functions SonicLib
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

static ch_group_t s_group;
static ch_dev_t s_dev;
static InvnAlgoRangeFinderConfig s_algo_config;
static bool s_sensor_ready;
static volatile uint32_t s_events;        /* chbsp_event_notify() bits */
static volatile uint16_t s_last_int_type; /* ch_interrupt_type_t of the last interrupt */

static void on_sensor_interrupt(ch_group_t *grp_ptr, uint8_t io_index, ch_interrupt_type_t int_type) {
    (void)grp_ptr;
    (void)io_index;
    s_last_int_type = (uint16_t)int_type;
}

/* One INT1 edge, then SonicLib reads why the sensor interrupted (in this task). */
static bool take_interrupt(uint32_t timeout_ms) {
    if (!batdeck_board_int1_wait(timeout_ms)) { return false; }
    s_last_int_type = (uint16_t)CH_INTERRUPT_TYPE_UNKNOWN;
    ch_interrupt(&s_group, 0);
    return true;
}

/* ---- The C API of the C++ bus (batdeck_icu_bsp.h) -------------------------------------- */

int batdeck_bsp_open(void) {
    batdeck_board_init();
    if (s_sensor_ready) { return 0; }
    uint8_t err = ch_group_init(&s_group, CHIRP_MAX_NUM_SENSORS, CHIRP_NUM_BUSES, CHIRP_RTC_CAL_PULSE_MS);
    err |= ch_init(&s_dev, &s_group, 0, icu_gpt_init);   /* main firmware: raw I/Q ("GPT") */
    err |= ch_set_init_firmware(&s_dev, icu_init_init); /* calibration, transmit optimisation */
    if (err == 0) {
        ch_io_int_callback_set(&s_group, on_sensor_interrupt);
        err |= ch_group_start(&s_group); /* programs the sensor, calibrates RTC and f_op */
    }
    if (err == 0 && !ch_sensor_is_connected(&s_dev)) { err = 1; }
    s_sensor_ready = (err == 0);
    if (!s_sensor_ready) { batdeck_board_print("BATDECK: ICU-30201 did not start (SPI, CS, INT1?)\n"); }
    return s_sensor_ready ? 0 : 1;
}

ch_dev_t *batdeck_bsp_device(void) { return &s_dev; }

ch_group_t *batdeck_bsp_group(void) { return &s_group; }

/* NOT YET VERIFIED ON HARDWARE: the GPT firmware's algorithm settings for raw I/Q. */
int batdeck_bsp_algo_configure(uint8_t meas_num) {
    static const icu_gpt_algo_config_t config = {
        .ringdown_cancel_samples = 0, /* batdeck masks the ringdown itself */
        .static_filter_samples = 0,   /* no static-target rejection on the sensor */
        .iq_output_format = CH_OUTPUT_IQ,
        .num_ranges = 1,
        .filter_update_interval = 0,
    };
    /* The sensor's own detector is not used: a threshold it never reaches. */
    static const ch_thresholds_t thresholds = {.threshold = {{.start_sample = 0, .level = UINT16_MAX}}};
    uint8_t err = icu_gpt_algo_init(&s_dev, &s_algo_config);
    err |= icu_gpt_algo_configure(&s_dev, meas_num, &config, &thresholds);
    return err == 0 ? 0 : 1;
}

int batdeck_bsp_algo_apply(void) {
    uint8_t err = ch_set_algo_config(&s_dev, &s_algo_config);
    err |= ch_init_algo(&s_dev);
    return err == 0 ? 0 : 1;
}

void batdeck_bsp_clear_ready(void) { batdeck_board_int1_clear(); }

int batdeck_bsp_wait_ready(uint32_t timeout_ms) {
    const uint32_t start = batdeck_board_millis();
    for (;;) {
        const uint32_t spent = batdeck_board_millis() - start;
        if (spent >= timeout_ms || !take_interrupt(timeout_ms - spent)) { return 1; }
        const uint16_t type = s_last_int_type;
        if ((type & (uint16_t)CH_INTERRUPT_TYPE_DATA_RDY) != 0) { return 0; }
        if ((type & ((uint16_t)CH_INTERRUPT_TYPE_ERROR | (uint16_t)CH_INTERRUPT_TYPE_WATCHDOG)) != 0) {
            return 2;
        }
        /* another interrupt type: keep waiting */
    }
}

/* ---- chbsp_*: one sensor, on INT1 ------------------------------------------------------ */

void chbsp_set_int1_dir_out(ch_dev_t *dev_ptr) {
    (void)dev_ptr;
    batdeck_board_int1_output(true);
}

void chbsp_group_set_int1_dir_out(ch_group_t *grp_ptr) {
    (void)grp_ptr;
    batdeck_board_int1_output(true);
}

void chbsp_set_int1_dir_in(ch_dev_t *dev_ptr) {
    (void)dev_ptr;
    batdeck_board_int1_output(false);
}

void chbsp_group_set_int1_dir_in(ch_group_t *grp_ptr) {
    (void)grp_ptr;
    batdeck_board_int1_output(false);
}

void chbsp_int1_clear(ch_dev_t *dev_ptr) {
    (void)dev_ptr;
    batdeck_board_int1_write(false);
}

void chbsp_group_int1_clear(ch_group_t *grp_ptr) {
    (void)grp_ptr;
    batdeck_board_int1_write(false);
}

void chbsp_int1_set(ch_dev_t *dev_ptr) {
    (void)dev_ptr;
    batdeck_board_int1_write(true);
}

void chbsp_group_int1_set(ch_group_t *grp_ptr) {
    (void)grp_ptr;
    batdeck_board_int1_write(true);
}

void chbsp_int1_interrupt_enable(ch_dev_t *dev_ptr) {
    (void)dev_ptr;
    batdeck_board_int1_irq(true);
}

void chbsp_group_int1_interrupt_enable(ch_group_t *grp_ptr) {
    (void)grp_ptr;
    batdeck_board_int1_irq(true);
}

void chbsp_int1_interrupt_disable(ch_dev_t *dev_ptr) {
    (void)dev_ptr;
    batdeck_board_int1_irq(false);
}

void chbsp_group_int1_interrupt_disable(ch_group_t *grp_ptr) {
    (void)grp_ptr;
    batdeck_board_int1_irq(false);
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
        if (spent >= time_out_ms || !take_interrupt(time_out_ms - spent)) { return 1; }
    }
    return 0;
}

void chbsp_spi_cs_on(ch_dev_t *dev_ptr) {
    (void)dev_ptr;
    batdeck_board_spi_begin(); /* the deck SPI is held until chbsp_spi_cs_off */
    batdeck_board_cs(true);
}

void chbsp_spi_cs_off(ch_dev_t *dev_ptr) {
    (void)dev_ptr;
    batdeck_board_cs(false);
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
