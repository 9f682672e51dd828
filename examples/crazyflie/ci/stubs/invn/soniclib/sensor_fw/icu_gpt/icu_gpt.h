/* SPDX-License-Identifier: Apache-2.0
 *
 * COMPILE-CHECK STUB, written for batdeck. NOT TDK's SonicLib and not derived from it.
 * The few names of SonicLib's ICU "GPT" (general-purpose transceiver) firmware module that
 * the batdeck app uses. InvnAlgoRangeFinderConfig and ch_thresholds_t are PLACEHOLDERS
 * (wrong size and layout; the real ones come from SonicLib).
 */
#ifndef BATDECK_CI_STUB_ICU_GPT_H
#define BATDECK_CI_STUB_ICU_GPT_H

#include <stdint.h>

#include <invn/soniclib/soniclib.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    uint8_t placeholder_not_soniclib_layout[8];
} InvnAlgoRangeFinderConfig;

typedef struct {
    ch_thresh_t threshold[8];
} ch_thresholds_t;

typedef struct {
    uint16_t ringdown_cancel_samples;
    uint16_t static_filter_samples;
    ch_output_type_t iq_output_format;
    uint8_t num_ranges;
    uint8_t filter_update_interval;
} icu_gpt_algo_config_t;

uint8_t icu_gpt_init(ch_dev_t *dev_ptr, fw_info_t **fw_info);
uint8_t icu_gpt_algo_init(ch_dev_t *dev_ptr, InvnAlgoRangeFinderConfig *algo_cfg);
uint8_t icu_gpt_algo_configure(ch_dev_t *dev_ptr, uint8_t meas_num, const icu_gpt_algo_config_t *algo_config_ptr,
                               const ch_thresholds_t *lib_thresh_ptr);

#ifdef __cplusplus
}
#endif

#endif /* BATDECK_CI_STUB_ICU_GPT_H */
