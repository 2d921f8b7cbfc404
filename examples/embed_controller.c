/*
 * embed_controller.c - the generated controller in a program of your own, through the
 * flight-software wrapper (runtime/embedded/c/hgv_fsw.h): one static instance, the paper's parameter
 * table, fifty periods of the nominal case's first sample, then one faulty input.
 *
 * Build (what `python examples/build_embedded_example.py` runs through codegen/build.py):
 *   cc -std=c99 -O2 -fno-math-errno -Igenerated -Iruntime/embedded/c examples/embed_controller.c \
 *      runtime/embedded/c/hgv_fsw.c generated/hgv.c -lm -o embed_controller
 * Exit status 0 when every call returned what the comments say.
 */
#include <math.h>
#include <stdio.h>

#include "hgv_fsw.h"

static hgv_fsw_ctrl controller; /* static memory: no heap anywhere */

int main(void) {
    const double deg = 3.14159265358979323846 / 180.0;
    const casadi_real param[HGV_NCP] = HGV_CP_DEFAULTS;
    const casadi_real attitude[3] = {60.0 * deg, 0.0, 0.0}; /* gammaV, beta, alpha [rad] */
    const casadi_real rates[3] = {0.0, 0.0, 0.0};           /* wx1, wy1, wz1 [rad/s] */
    const casadi_real flight[2] = {50000.0, 5000.0};        /* altitude [m], speed [m/s] */
    const casadi_real command[3] = {-60.0 * deg, 0.0, 15.0 * deg};
    casadi_real delta[3], telemetry[HGV_NTELEMETRY], bad[3];
    hgv_fsw_status st;
    int k;

    if (hgv_fsw_init(&controller, param, attitude, rates, &st) != HGV_FSW_OK) {
        printf("init refused: code %d, condition %d\n", st.code, st.param_code);
        return 1;
    }
    for (k = 0; k < 50; ++k) { /* one call per period, param[HGV_CP_PERIOD] = 0.02 s apart */
        if (hgv_fsw_step(&controller, attitude, rates, flight, command, delta, telemetry, &st) != HGV_FSW_OK) {
            printf("step %d: code %d\n", k, st.code);
            return 1;
        }
    }
    printf("after 50 periods: delta = [%.6f, %.6f, %.6f] rad\n", delta[0], delta[1], delta[2]);
    bad[0] = attitude[0];
    bad[1] = NAN; /* a failed sensor */
    bad[2] = attitude[2];
    if (hgv_fsw_step(&controller, bad, rates, flight, command, delta, telemetry, &st) != HGV_FSW_FAULT_INPUT
        || st.input_mask != 2UL) {
        printf("a NaN sideslip was not refused\n");
        return 1;
    }
    printf("NaN sideslip: HGV_FSW_FAULT_INPUT, input mask %lu, last deflections held\n", st.input_mask);
    return 0;
}
