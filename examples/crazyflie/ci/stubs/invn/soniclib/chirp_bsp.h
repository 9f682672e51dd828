/* SPDX-License-Identifier: Apache-2.0
 *
 * COMPILE-CHECK STUB, written for batdeck. NOT TDK's SonicLib and not derived from it.
 * Declares the board-support functions (chbsp_*) that the batdeck app implements, with
 * SonicLib's signatures, so that icu_bsp.c's definitions are checked against them.
 */
#ifndef BATDECK_CI_STUB_CHIRP_BSP_H
#define BATDECK_CI_STUB_CHIRP_BSP_H

#include <stdint.h>

#include <invn/soniclib/soniclib.h>

#ifdef __cplusplus
extern "C" {
#endif

void chbsp_group_set_int1_dir_out(ch_group_t *grp_ptr);
void chbsp_set_int1_dir_out(ch_dev_t *dev_ptr);
void chbsp_group_set_int1_dir_in(ch_group_t *grp_ptr);
void chbsp_set_int1_dir_in(ch_dev_t *dev_ptr);
void chbsp_group_int1_clear(ch_group_t *grp_ptr);
void chbsp_int1_clear(ch_dev_t *dev_ptr);
void chbsp_group_int1_set(ch_group_t *grp_ptr);
void chbsp_int1_set(ch_dev_t *dev_ptr);
void chbsp_group_int1_interrupt_enable(ch_group_t *grp_ptr);
void chbsp_int1_interrupt_enable(ch_dev_t *dev_ptr);
void chbsp_group_int1_interrupt_disable(ch_group_t *grp_ptr);
void chbsp_int1_interrupt_disable(ch_dev_t *dev_ptr);
void chbsp_delay_us(uint32_t us);
void chbsp_pulse_len_hint_us(uint32_t us);
void chbsp_delay_ms(uint32_t ms);
uint32_t chbsp_timestamp_ms(void);
uint8_t chbsp_event_wait(uint16_t time_out_ms, uint32_t event_mask);
void chbsp_event_notify(uint32_t event_mask);
void chbsp_event_wait_setup(uint32_t event_mask);
void chbsp_spi_cs_on(ch_dev_t *dev_ptr);
void chbsp_spi_cs_off(ch_dev_t *dev_ptr);
int chbsp_spi_write(ch_dev_t *dev_ptr, const uint8_t *data, uint16_t num_bytes);
int chbsp_spi_read(ch_dev_t *dev_ptr, uint8_t *data, uint16_t num_bytes);
void chbsp_print_str(const char *str);

#ifdef __cplusplus
}
#endif

#endif /* BATDECK_CI_STUB_CHIRP_BSP_H */
