/*
 * footprint.c - the smallest flight program: one controller instance, init with the default table,
 * one step. Linked with section garbage collection (-ffunction-sections -fdata-sections
 * -Wl,--gc-sections) it keeps only what flight software needs of generated/hgv.c: the controller's
 * init and step, the parameter and input checks, the wrapper. Its text + rodata, less that of an
 * empty program built the same way, is the embeddable footprint `make bench` reports.
 */
#include "hgv_fsw.h"

static hgv_fsw_ctrl controller;

int main(void) {
    const casadi_real param[HGV_NCP] = HGV_CP_DEFAULTS;
    const casadi_real attitude[3] = {1.0471975511965976, 0.0, 0.0}, rates[3] = {0.0, 0.0, 0.0};
    const casadi_real flight[2] = {50000.0, 5000.0}, command[3] = {-1.0471975511965976, 0.0, 0.2617993877991494};
    casadi_real delta[3], telemetry[HGV_NTELEMETRY];
    hgv_fsw_status st;
    if (hgv_fsw_init(&controller, param, attitude, rates, &st) != HGV_FSW_OK) {
        return 1;
    }
    return hgv_fsw_step(&controller, attitude, rates, flight, command, delta, telemetry, &st) == HGV_FSW_OK ? 0 : 1;
}
