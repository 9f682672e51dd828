/* SPDX-License-Identifier: Apache-2.0
 *
 * COMPILE-CHECK STUB, written for batdeck. NOT TDK's SonicLib and not derived from it.
 *
 * Minimal declarations of the SonicLib (v4) API names and signatures that the batdeck
 * Crazyflie app calls, so that its sources compile in CI without SonicLib. Names,
 * parameter lists and enum codes follow SonicLib's public API; the struct bodies of
 * ch_dev_t / ch_group_t are PLACEHOLDERS with the wrong size and layout. Nothing built
 * against this header can run: a real build uses the user's SonicLib.
 */
#ifndef BATDECK_CI_STUB_SONICLIB_H
#define BATDECK_CI_STUB_SONICLIB_H

#include <stdint.h>

#include "chirp_board_config.h" /* the app's own board configuration, as SonicLib expects */

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ch_dev_t ch_dev_t;
typedef struct ch_group_t ch_group_t;
struct ch_dev_t {
    uint8_t placeholder_not_soniclib_layout[8];
};
struct ch_group_t {
    uint8_t placeholder_not_soniclib_layout[8];
};
typedef struct fw_info_st fw_info_t;
typedef struct batdeck_stub_measurement_queue measurement_queue_t;

#define CH_DEFAULT_MEAS_NUM (0)

typedef struct {
    int16_t q;
    int16_t i;
} ch_iq_sample_t;

typedef struct {
    uint16_t start_sample;
    uint16_t level;
} ch_thresh_t;

typedef enum {
    CH_ODR_FREQ_DIV_32 = 2,
    CH_ODR_FREQ_DIV_16 = 3,
    CH_ODR_FREQ_DIV_8 = 4,
    CH_ODR_FREQ_DIV_4 = 5,
    CH_ODR_FREQ_DIV_2 = 6
} ch_odr_t;

typedef enum {
    CH_MODE_IDLE = 0x00,
    CH_MODE_FREERUN = 0x02,
    CH_MODE_TRIGGERED_TX_RX = 0x10,
    CH_MODE_TRIGGERED_RX_ONLY = 0x20,
    CH_MODE_CONTINUOUS_RX = 0x40
} ch_mode_t;

typedef enum { CH_MEAS_MODE_ACTIVE = 0, CH_MEAS_MODE_STANDBY = 1 } ch_meas_mode_t;
typedef enum { CH_TRIGGER_TYPE_HW = 0, CH_TRIGGER_TYPE_SW = 1 } ch_trigger_type_t;
typedef enum { CH_INTERRUPT_MODE_PULSE = 0, CH_INTERRUPT_MODE_LATCH = 1 } ch_interrupt_mode_t;
typedef enum { CH_IO_MODE_BLOCK = 0, CH_IO_MODE_NONBLOCK = 1 } ch_io_mode_t;
typedef enum { CH_OUTPUT_IQ = 0, CH_OUTPUT_AMP_THRESH = 1, CH_OUTPUT_AMP = 2 } ch_output_type_t;
typedef enum {
    CH_INTERRUPT_TYPE_UNKNOWN = 0x0000,
    CH_INTERRUPT_TYPE_DATA_RDY = 0x0001,
    CH_INTERRUPT_TYPE_WATCHDOG = 0x0400,
    CH_INTERRUPT_TYPE_ERROR = 0x8000
} ch_interrupt_type_t;

typedef struct {
    ch_odr_t odr;
    uint16_t meas_period;
    ch_meas_mode_t mode;
} ch_meas_config_t;

typedef uint8_t (*ch_fw_init_func_t)(ch_dev_t *dev_ptr, fw_info_t **fw_info);
typedef void (*ch_io_int_callback_t)(ch_group_t *grp_ptr, uint8_t io_index, ch_interrupt_type_t int_type);

uint8_t ch_group_init(ch_group_t *grp_ptr, uint8_t num_devices, uint8_t num_buses, uint16_t rtc_cal_pulse_ms);
uint8_t ch_init(ch_dev_t *dev_ptr, ch_group_t *grp_ptr, uint8_t dev_num, ch_fw_init_func_t fw_init_func);
uint8_t ch_set_init_firmware(ch_dev_t *dev_ptr, ch_fw_init_func_t fw_init_func);
uint8_t ch_group_start(ch_group_t *grp_ptr);
uint8_t ch_sensor_is_connected(ch_dev_t *dev_ptr);
void ch_io_int_callback_set(ch_group_t *grp_ptr, ch_io_int_callback_t callback_func_ptr);
void ch_interrupt(ch_group_t *grp_ptr, uint8_t dev_num);
uint8_t ch_get_dev_num(ch_dev_t *dev_ptr);

uint8_t ch_meas_init(ch_dev_t *dev_ptr, uint8_t meas_num, const ch_meas_config_t *meas_config_ptr,
                     const void *thresh_ptr);
uint8_t ch_meas_add_segment_tx(ch_dev_t *dev_ptr, uint8_t meas_num, uint16_t num_cycles, uint8_t pulse_width,
                               uint8_t phase, uint8_t int_enable);
uint8_t ch_meas_add_segment_rx(ch_dev_t *dev_ptr, uint8_t meas_num, uint16_t num_samples, uint8_t gain_reduce,
                               uint8_t atten, uint8_t int_enable);
uint8_t ch_meas_write_config(ch_dev_t *dev_ptr);
uint8_t ch_meas_optimize(ch_dev_t *dev_ptr, measurement_queue_t *meas_queue_ptr, void *algo_cfg_ptr);
uint8_t ch_meas_set_iq_output(ch_dev_t *dev_ptr, uint8_t meas_num, ch_output_type_t output_format);
uint16_t ch_meas_get_num_samples(ch_dev_t *dev_ptr, uint8_t meas_num);
uint8_t ch_set_algo_config(ch_dev_t *dev_ptr, const void *algo_cfg_ptr);
uint8_t ch_init_algo(ch_dev_t *dev_ptr);

uint8_t ch_set_interrupt_mode(ch_dev_t *dev_ptr, ch_interrupt_mode_t mode);
void ch_set_trigger_type(ch_dev_t *dev_ptr, ch_trigger_type_t trig_type);
uint8_t ch_set_mode(ch_dev_t *dev_ptr, ch_mode_t mode);
void ch_trigger(ch_dev_t *dev_ptr);
uint8_t ch_get_iq_data(ch_dev_t *dev_ptr, ch_iq_sample_t *buf_ptr, uint16_t start_sample, uint16_t num_samples,
                       ch_io_mode_t mode);
uint32_t ch_get_frequency(ch_dev_t *dev_ptr);

#ifdef __cplusplus
}
#endif

#endif /* BATDECK_CI_STUB_SONICLIB_H */
