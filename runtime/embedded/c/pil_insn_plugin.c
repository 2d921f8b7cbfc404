/*
 * pil_insn_plugin.c - a QEMU TCG plugin (host code) that counts the guest instructions executed
 * inside marked windows: the exact instruction counts of processor-in-the-loop.
 *
 * QEMU's Debian packages enable plugins but ship neither plugins nor qemu-plugin.h, so the few
 * functions of plugin API version 1 (QEMU 7.x) used here are declared below. Build:
 *   gcc -shared -fPIC -O2 pil_insn_plugin.c -o libpilinsn.so
 * Run:
 *   qemu-system-arm ... -plugin ./libpilinsn.so,w=BEGIN:END,w=BEGIN:END -d plugin -D LOG
 * with BEGIN and END the addresses of two marker functions (arm-none-eabi-nm; the Thumb bit is
 * cleared here). Every instruction executed adds 1 to a counter (an inline add, no callback);
 * when the guest executes the first instruction of BEGIN the counter is noted, at END the
 * difference is one sample of that window. At exit each window prints one line
 *   pil window I n=N sum=S min=A max=B
 * The count includes the markers' own instructions; the guest calibrates that constant with an
 * empty window and the runner subtracts it.
 */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Plugin API version 1 (QEMU 7.2 include/qemu/qemu-plugin.h), the part used here. */
typedef uint64_t qemu_plugin_id_t;
struct qemu_info_t;
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS, QEMU_PLUGIN_CB_R_REGS, QEMU_PLUGIN_CB_RW_REGS };
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
typedef void (*qemu_plugin_vcpu_udata_cb_t)(unsigned int vcpu_index, void *userdata);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);
void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn *insn, qemu_plugin_vcpu_udata_cb_t cb,
                                            enum qemu_plugin_cb_flags flags, void *userdata);
void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn *insn, enum qemu_plugin_op op, void *ptr,
                                                uint64_t imm);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb, void *userdata);
void qemu_plugin_outs(const char *string);

__attribute__((visibility("default"))) int qemu_plugin_version = 1;

#define MAX_WINDOWS 8

typedef struct {
    uint64_t begin, end;     /* marker addresses */
    uint64_t start;          /* the counter at the last BEGIN */
    int open;
    uint64_t n, sum, min, max;
} window;

static uint64_t executed;    /* instructions executed (one vCPU: the M-profile boards have one) */
static window windows[MAX_WINDOWS];
static int n_windows;

static void at_begin(unsigned int vcpu, void *udata) {
    window *w = udata;
    (void)vcpu;
    w->start = executed;
    w->open = 1;
}

static void at_end(unsigned int vcpu, void *udata) {
    window *w = udata;
    uint64_t d;
    (void)vcpu;
    if (!w->open) {
        return;
    }
    d = executed - w->start;
    w->open = 0;
    if (w->n == 0 || d < w->min) w->min = d;
    if (d > w->max) w->max = d;
    w->sum += d;
    w->n += 1;
}

static void tb_trans(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
    size_t i, n = qemu_plugin_tb_n_insns(tb);
    int k;
    (void)id;
    for (i = 0; i < n; ++i) {
        struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
        uint64_t pc = qemu_plugin_insn_vaddr(insn);
        for (k = 0; k < n_windows; ++k) {  /* before the count of this instruction: BEGIN's own is inside */
            if (pc == windows[k].begin) qemu_plugin_register_vcpu_insn_exec_cb(insn, at_begin, QEMU_PLUGIN_CB_NO_REGS,
                                                                               &windows[k]);
            if (pc == windows[k].end) qemu_plugin_register_vcpu_insn_exec_cb(insn, at_end, QEMU_PLUGIN_CB_NO_REGS,
                                                                             &windows[k]);
        }
        qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &executed, 1);
    }
}

static void at_exit(qemu_plugin_id_t id, void *udata) {
    char line[160];
    int k;
    (void)id;
    (void)udata;
    for (k = 0; k < n_windows; ++k) {
        window *w = &windows[k];
        snprintf(line, sizeof line, "pil window %d n=%" PRIu64 " sum=%" PRIu64 " min=%" PRIu64 " max=%" PRIu64 "\n",
                 k, w->n, w->sum, w->n ? w->min : 0, w->max);
        qemu_plugin_outs(line);
    }
    snprintf(line, sizeof line, "pil executed %" PRIu64 "\n", executed);
    qemu_plugin_outs(line);
}

__attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t id, const struct qemu_info_t *info,
                                                               int argc, char **argv) {
    int i;
    (void)info;
    for (i = 0; i < argc; ++i) {
        unsigned long long b, e;
        if (strncmp(argv[i], "w=", 2) != 0 || sscanf(argv[i] + 2, "%llx:%llx", &b, &e) != 2 || n_windows == MAX_WINDOWS) {
            fprintf(stderr, "pil_insn_plugin: bad argument '%s' (expected w=BEGIN:END in hex, at most %d)\n", argv[i],
                    MAX_WINDOWS);
            return -1;
        }
        windows[n_windows].begin = b & ~1ULL;  /* a Thumb function's symbol carries bit 0 */
        windows[n_windows].end = e & ~1ULL;
        n_windows += 1;
    }
    qemu_plugin_register_vcpu_tb_trans_cb(id, tb_trans);
    qemu_plugin_register_atexit_cb(id, at_exit, NULL);
    return 0;
}
