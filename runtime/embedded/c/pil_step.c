/*
 * pil_step.c - processor in the loop: the golden vectors through the controller on the target,
 * with marker calls around every step for the instruction-counting plugin and the stack painted.
 *
 * usage (under qemu-system-arm with semihosting): pil_step GOLDEN_FILE
 * The golden file is the one golden_replay.c reads (generated/golden_nominal.txt). It is read
 * whole before any step, so that no stdio call lies inside a measured window or the stack scan.
 * Three passes, each over the N steps:
 *   1. calibration: the empty window (the markers alone), 16 times;
 *   2. hgv_fsw_step between pil_fsw_begin and pil_fsw_end, the stack below main's frame painted
 *      before and scanned after: the high-water mark of a step, from main's frame down;
 *   3. hgv_controller_step alone (the generated function, the wrapper's checks left out) between
 *      pil_ctl_begin and pil_ctl_end, stack painted and scanned the same way.
 * Standard output (one line each; numbers in C99 %a hexadecimal, exact in either precision):
 *   "step K d0 d1 d2 STATUS" for pass 2, then "final I VALUE" for the final state,
 *   "stack fsw BYTES", "stack ctl BYTES", "steps N".
 * Exit status: 0 done, 1 init refused, 2 a malformed file, 3 stack paint overrun.
 * Built for double (Cortex-M7) or with -Dcasadi_real=float (Cortex-M4F): the golden numbers are
 * read as double and rounded to casadi_real.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "harness_io.h"
#include "hgv_fsw.h"

#define MAX_STEPS 1500
#define PAINT_BYTES (32 * 1024)
#define PAINT_WORD 0xA5C3F00DUL

/* The markers: empty, never inlined, so each is a call the plugin sees at its first instruction. */
__attribute__((noipa)) void pil_cal_begin(void) { __asm__ volatile(""); }
__attribute__((noipa)) void pil_cal_end(void) { __asm__ volatile(""); }
__attribute__((noipa)) void pil_fsw_begin(void) { __asm__ volatile(""); }
__attribute__((noipa)) void pil_fsw_end(void) { __asm__ volatile(""); }
__attribute__((noipa)) void pil_ctl_begin(void) { __asm__ volatile(""); }
__attribute__((noipa)) void pil_ctl_end(void) { __asm__ volatile(""); }

static casadi_real param[HGV_NCP], a0[3], w0[3];
static casadi_real rows[MAX_STEPS][15];
static casadi_real out_delta[MAX_STEPS][3];
static int out_status[MAX_STEPS];
static hgv_fsw_ctrl ctrl;
static casadi_real state[HGV_NCS], next[HGV_NCS], tel[HGV_NTELEMETRY];
static const casadi_real *carg[hgv_controller_step_SZ_ARG];
static casadi_real *cres[hgv_controller_step_SZ_RES];
static casadi_int ciw[hgv_controller_step_SZ_IW + 1];
static casadi_real cw[hgv_controller_step_SZ_W + 1];

/* Paints PAINT_BYTES below this function's frame; returns the lowest painted address. On the mps2
 * boards the stack starts at the top of the 4 MiB data memory and the heap (a few KiB of stdio
 * buffers here) begins after .bss, megabytes below: the region is free. */
__attribute__((noinline)) static volatile unsigned long *paint(void) {
    volatile unsigned long *top = (volatile unsigned long *)__builtin_frame_address(0) - 16; /* leave this frame */
    volatile unsigned long *p = top - PAINT_BYTES / sizeof(unsigned long);
    volatile unsigned long *q;
    for (q = p; q < top; ++q) *q = PAINT_WORD;
    return p;
}

/* The lowest address of the painted region written since paint() (its top when none was). */
__attribute__((noinline)) static uintptr_t lowest_written(volatile unsigned long *low) {
    volatile unsigned long *q = low;
    while (q < low + PAINT_BYTES / sizeof(unsigned long) && *q == PAINT_WORD) ++q;
    return (uintptr_t)q;
}

static void run_fsw(long n) {
    long k;
    casadi_real delta[3];
    hgv_fsw_status st;
    for (k = 0; k < n; ++k) {
        pil_fsw_begin();
        hgv_fsw_step(&ctrl, &rows[k][0], &rows[k][3], &rows[k][6], &rows[k][8], delta, tel, &st);
        pil_fsw_end();
        out_delta[k][0] = delta[0];
        out_delta[k][1] = delta[1];
        out_delta[k][2] = delta[2];
        out_status[k] = st.code;
    }
}

static void run_ctl(long n) {
    long k, i;
    casadi_real delta[3];
    for (k = 0; k < n; ++k) {
        carg[0] = &rows[k][0];
        carg[1] = &rows[k][3];
        carg[2] = &rows[k][6];
        carg[3] = &rows[k][8];
        carg[4] = state;
        carg[5] = param;
        cres[0] = delta;
        cres[1] = next;
        cres[2] = tel;
        pil_ctl_begin();
        hgv_controller_step(carg, cres, ciw, cw, 0);
        pil_ctl_end();
        for (i = 0; i < HGV_NCS; ++i) state[i] = next[i];
    }
}

int main(int argc, char **argv) {
    FILE *f;
    char header[256];
    casadi_real nd;
    long n, k, i, stack_fsw, stack_ctl;
    hgv_fsw_status st;
    volatile unsigned long *low;

    if (argc != 2) {
        fprintf(stderr, "usage: pil_step GOLDEN_FILE\n");
        return 2;
    }
    f = fopen(argv[1], "r");
    if (f == NULL || fgets(header, sizeof header, f) == NULL || strncmp(header, "# hgv golden ", 13) != 0) {
        fprintf(stderr, "pil_step: %s is not a golden file\n", argv[1]);
        return 2;
    }
    if (!read_n(f, &nd, 1) || !read_n(f, param, HGV_NCP) || !read_n(f, a0, 3) || !read_n(f, w0, 3)) {
        fprintf(stderr, "pil_step: malformed header\n");
        return 2;
    }
    n = (long)nd;
    if (n < 1 || n > MAX_STEPS) {
        fprintf(stderr, "pil_step: %ld steps, at most %d\n", n, MAX_STEPS);
        return 2;
    }
    for (k = 0; k < n; ++k) {
        if (!read_n(f, rows[k], 15)) {
            fprintf(stderr, "pil_step: file ends at step %ld of %ld\n", k, n);
            return 2;
        }
    }
    fclose(f);

    for (k = 0; k < 16; ++k) {
        pil_cal_begin();
        pil_cal_end();
    }

    if (hgv_fsw_init(&ctrl, param, a0, w0, &st) != HGV_FSW_OK) {
        fprintf(stderr, "pil_step: init refused the parameters (condition %d)\n", st.param_code);
        return 1;
    }
    /* the stack one step needs, from main's frame: painted below it, the deepest write found after */
    low = paint();
    run_fsw(n);
    stack_fsw = (long)((uintptr_t)&nd - lowest_written(low));

    carg[0] = a0;
    carg[1] = w0;
    cres[0] = state;
    if (hgv_controller_init(carg, cres, ciw, cw, 0) != 0) {
        fprintf(stderr, "pil_step: hgv_controller_init failed\n");
        return 1;
    }
    low = paint();
    run_ctl(n);
    stack_ctl = (long)((uintptr_t)&nd - lowest_written(low));

    for (k = 0; k < n; ++k) {
        printf("step %ld %a %a %a %d\n", k, (double)out_delta[k][0], (double)out_delta[k][1], (double)out_delta[k][2],
               out_status[k]);
    }
    for (i = 0; i < HGV_NCS; ++i) {
        printf("final %ld %a\n", i, (double)ctrl.state[i]);
    }
    printf("stack fsw %ld\nstack ctl %ld\nsteps %ld\n", stack_fsw, stack_ctl, n);
    /* a write at the paint's lowest word means the step may have gone deeper than was painted */
    return (lowest_written(low) == (uintptr_t)low || stack_fsw >= PAINT_BYTES) ? 3 : 0;
}
