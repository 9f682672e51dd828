/* SPDX-License-Identifier: Apache-2.0 */
/*
 * The handful of QEMU TCG plugin API entry points batdeck's instruction counter uses, declared
 * here because Debian ships neither QEMU's plugin header nor any plugin. Written from the
 * documented ABI of QEMU 7.2 (plugin API version 1): opaque handles, C functions exported by the
 * qemu-system-* binary and resolved when QEMU loads the plugin with -plugin.
 */
#ifndef BATDECK_QEMU_PLUGIN_API_H
#define BATDECK_QEMU_PLUGIN_API_H

#include <stddef.h>
#include <stdint.h>

#define BATDECK_QEMU_PLUGIN_EXPORT __attribute__((visibility("default")))
#define BATDECK_QEMU_PLUGIN_API_VERSION 1

typedef uint64_t batdeck_qemu_plugin_id; /* qemu_plugin_id_t */
typedef uint32_t batdeck_qemu_meminfo;   /* qemu_plugin_meminfo_t */

struct qemu_info_t;      /* opaque here: target name, version, system-emulation flag */
struct qemu_plugin_tb;   /* a translation block being translated */
struct qemu_plugin_insn; /* one guest instruction of such a block */

enum batdeck_qemu_cb_flags { BATDECK_QEMU_CB_NO_REGS = 0 };
enum batdeck_qemu_mem_rw { BATDECK_QEMU_MEM_R = 1, BATDECK_QEMU_MEM_W = 2, BATDECK_QEMU_MEM_RW = 3 };
enum batdeck_qemu_op { BATDECK_QEMU_INLINE_ADD_U64 = 0 };

typedef void (*batdeck_qemu_tb_trans_cb)(batdeck_qemu_plugin_id id, struct qemu_plugin_tb* tb);
typedef void (*batdeck_qemu_mem_cb)(unsigned int vcpu, batdeck_qemu_meminfo info, uint64_t vaddr,
                                    void* userdata);
typedef void (*batdeck_qemu_udata_cb)(batdeck_qemu_plugin_id id, void* userdata);

void qemu_plugin_register_vcpu_tb_trans_cb(batdeck_qemu_plugin_id id, batdeck_qemu_tb_trans_cb cb);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb* tb);
struct qemu_plugin_insn* qemu_plugin_tb_get_insn(const struct qemu_plugin_tb* tb, size_t idx);
void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn* insn, enum batdeck_qemu_op op,
                                                void* ptr, uint64_t imm);
void qemu_plugin_register_vcpu_mem_cb(struct qemu_plugin_insn* insn, batdeck_qemu_mem_cb cb,
                                      enum batdeck_qemu_cb_flags flags, enum batdeck_qemu_mem_rw rw,
                                      void* userdata);
void qemu_plugin_register_atexit_cb(batdeck_qemu_plugin_id id, batdeck_qemu_udata_cb cb,
                                    void* userdata);
void qemu_plugin_outs(const char* string);

#endif /* BATDECK_QEMU_PLUGIN_API_H */
