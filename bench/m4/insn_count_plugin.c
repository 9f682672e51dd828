/* SPDX-License-Identifier: Apache-2.0 */
/*
 * batdeck's instruction counter: a QEMU TCG plugin (built with the host compiler, loaded with
 * qemu-system-arm -plugin ./libbatdeck_insn_count.so,base=0x...,out=FILE).
 *
 * Every executed guest instruction adds one to a 64-bit counter (an inline add QEMU emits before
 * the instruction: exact, no callback). The guest marks regions by storing to a marker array at
 * `base` (the image's batdeck_cost_markers): a store to base + 4*id (id 1..63) opens region id, a
 * store to base + 0 closes the open region. At exit the plugin writes, per region, how often it
 * ran and the total, smallest and largest number of instructions between the opening and the
 * closing store (the closing store included); with runs=FILE also every run, in order. Counts
 * are instructions, not cycles.
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qemu_plugin_api.h"

BATDECK_QEMU_PLUGIN_EXPORT int qemu_plugin_version = BATDECK_QEMU_PLUGIN_API_VERSION;

#define REGIONS 64
#define PAUSE_ID 63
#define RESUME_ID 62

struct region {
    uint64_t hits;
    uint64_t total;
    uint64_t min;
    uint64_t max;
};

static uint64_t executed;
static uint64_t marker_base;
static int open_region = -1;
static uint64_t opened_at;
static struct region regions[REGIONS];
static uint64_t paused_total[REGIONS]; /* instructions between pause and resume, per region */
static uint64_t paused_at;
static int paused;
static char out_path[512];
static FILE* runs; /* runs=<file>: one line "<id> <instructions>" per closed region, in order */

static void on_store(unsigned int vcpu, batdeck_qemu_meminfo info, uint64_t vaddr, void* userdata) {
    (void)vcpu;
    (void)info;
    (void)userdata;
    if (vaddr < marker_base || vaddr >= marker_base + 4U * REGIONS) { return; }
    const unsigned id = (unsigned)((vaddr - marker_base) / 4U);
    if (id == PAUSE_ID) {
        if (open_region > 0 && !paused) {
            paused = 1;
            paused_at = executed;
        }
        return;
    }
    if (id == RESUME_ID) {
        if (open_region > 0 && paused) {
            const uint64_t n = executed - paused_at;
            opened_at += n;
            paused_total[open_region] += n;
        }
        paused = 0;
        return;
    }
    paused = 0;
    if (id == 0) {
        if (open_region > 0) {
            struct region* r = &regions[open_region];
            const uint64_t n = executed - opened_at;
            r->total += n;
            if (r->hits == 0 || n < r->min) { r->min = n; }
            if (n > r->max) { r->max = n; }
            ++r->hits;
            if (runs != NULL) { fprintf(runs, "%d %" PRIu64 "\n", open_region, n); }
        }
        open_region = -1;
    } else {
        open_region = (int)id;
        opened_at = executed;
    }
}

static void on_translate(batdeck_qemu_plugin_id id, struct qemu_plugin_tb* tb) {
    (void)id;
    const size_t n = qemu_plugin_tb_n_insns(tb);
    for (size_t i = 0; i < n; ++i) {
        struct qemu_plugin_insn* insn = qemu_plugin_tb_get_insn(tb, i);
        qemu_plugin_register_vcpu_insn_exec_inline(insn, BATDECK_QEMU_INLINE_ADD_U64, &executed, 1);
        qemu_plugin_register_vcpu_mem_cb(insn, on_store, BATDECK_QEMU_CB_NO_REGS,
                                         BATDECK_QEMU_MEM_W, NULL);
    }
}

static void on_exit_report(batdeck_qemu_plugin_id id, void* userdata) {
    (void)id;
    (void)userdata;
    FILE* f = out_path[0] != '\0' ? fopen(out_path, "w") : stderr;
    if (f == NULL) { f = stderr; }
    fprintf(f, "batdeck-insn-count total %" PRIu64 "\n", executed);
    for (int k = 1; k < REGIONS; ++k) {
        const struct region* r = &regions[k];
        if (r->hits == 0) { continue; }
        fprintf(f, "region %d hits %" PRIu64 " total %" PRIu64 " min %" PRIu64 " max %" PRIu64 "\n",
                k, r->hits, r->total, r->min, r->max);
        if (paused_total[k] != 0) {
            fprintf(f, "paused %d total %" PRIu64 "\n", k, paused_total[k]);
        }
    }
    if (f != stderr) { fclose(f); }
    if (runs != NULL) { fclose(runs); }
}

BATDECK_QEMU_PLUGIN_EXPORT int qemu_plugin_install(batdeck_qemu_plugin_id id,
                                                   const struct qemu_info_t* info, int argc,
                                                   char** argv) {
    (void)info;
    for (int k = 0; k < argc; ++k) {
        if (strncmp(argv[k], "base=", 5) == 0) {
            marker_base = strtoull(argv[k] + 5, NULL, 0);
        } else if (strncmp(argv[k], "out=", 4) == 0) {
            snprintf(out_path, sizeof out_path, "%s", argv[k] + 4);
        } else if (strncmp(argv[k], "runs=", 5) == 0) {
            runs = fopen(argv[k] + 5, "w");
            if (runs == NULL) {
                fprintf(stderr, "batdeck insn-count plugin: cannot write %s\n", argv[k] + 5);
                return -1;
            }
        } else {
            fprintf(stderr,
                    "batdeck insn-count plugin: unknown argument '%s' (base=, out=, runs=)\n",
                    argv[k]);
            return -1;
        }
    }
    if (marker_base == 0) {
        fprintf(stderr,
                "batdeck insn-count plugin: base=<address of batdeck_cost_markers> needed\n");
        return -1;
    }
    qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
    qemu_plugin_register_atexit_cb(id, on_exit_report, NULL);
    return 0;
}
