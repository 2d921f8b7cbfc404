/*
 * pil_faults.c - the wrapper's fault handling as a fixed script, built for the host and for each
 * processor-in-the-loop target: the two outputs must be the same, line for line.
 *
 * usage: pil_faults            (no input; the script is compiled in)
 * Each case prints one line: its name, the return code, the status fields (code, param_code,
 * input_mask, consecutive_faults), and whether the deflections returned are the last valid ones
 * (held = 1) where the case holds them. Deflection values themselves are not printed: their last
 * bits may differ between two libm implementations, the statuses may not.
 * Cases: a valid init and step; NaN, +Inf, -Inf and out-of-range inputs (one and several at once);
 * consecutive faults and the resumption; a refused parameter table (out of range, NaN, a period
 * above h0); an initial state refused; NULL arguments; a step on memory never initialised; a step
 * after the parameter table changed behind the wrapper's back.
 * Exit status: 0.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hgv_fsw.h"

static hgv_fsw_ctrl ctrl, never_initialised;
static const casadi_real defaults[HGV_NCP] = HGV_CP_DEFAULTS;

static void report(const char *name, int rc, const hgv_fsw_status *st, int held) {
    printf("%s rc=%d code=%d param_code=%d mask=0x%lx faults=%lu held=%d\n", name, rc, st->code, st->param_code,
           st->input_mask, st->consecutive_faults, held);
}

static int same3(const casadi_real *a, const casadi_real *b) {
    return memcmp(a, b, 3 * sizeof(casadi_real)) == 0;
}

/* One step with input ``which`` (HGV_IN_*; -1 none) set to ``value``. */
static int step_with(int which, casadi_real value, casadi_real delta[3], hgv_fsw_status *st) {
    casadi_real in[HGV_NINPUT] = {1.0, 0.0, 0.1, 0.0, 0.0, 0.0, 50000.0, 5000.0, -1.0, 0.0, 0.26};
    casadi_real tel[HGV_NTELEMETRY];
    if (which >= 0) in[which] = value;
    return hgv_fsw_step(&ctrl, &in[0], &in[3], &in[6], &in[8], delta, tel, st);
}

int main(void) {
    casadi_real param[HGV_NCP], delta[3], valid[3], a0[3] = {1.0, 0.0, 0.1}, w0[3] = {0.0, 0.0, 0.0};
    casadi_real bad0[3] = {1.0, 0.0, 0.1};
    casadi_real tel[HGV_NTELEMETRY];
    hgv_fsw_status st;
    int rc, k;
    const casadi_real nan = (casadi_real)NAN, inf = (casadi_real)INFINITY;

    rc = hgv_fsw_init(&ctrl, defaults, a0, w0, &st);
    report("init_valid", rc, &st, 0);
    rc = step_with(-1, 0.0, valid, &st);
    report("step_valid", rc, &st, 0);

    rc = step_with(HGV_IN_ATTITUDE_BETA, nan, delta, &st);
    report("step_nan_beta", rc, &st, same3(delta, valid));
    rc = step_with(HGV_IN_RATES_WY1, inf, delta, &st);
    report("step_inf_wy1", rc, &st, same3(delta, valid));
    rc = step_with(HGV_IN_FLIGHT_SPEED, -inf, delta, &st);
    report("step_minus_inf_speed", rc, &st, same3(delta, valid));
    rc = step_with(HGV_IN_FLIGHT_ALTITUDE, 90000.0, delta, &st);
    report("step_altitude_above_range", rc, &st, same3(delta, valid));
    rc = step_with(HGV_IN_COMMAND_ALPHA, 2.0, delta, &st);
    report("step_command_alpha_above_range", rc, &st, same3(delta, valid));
    rc = step_with(HGV_IN_RATES_WX1, -25.0, delta, &st);
    report("step_wx1_below_range", rc, &st, same3(delta, valid));
    {
        casadi_real in[HGV_NINPUT] = {nan, inf, 0.1, 0.0, -inf, 0.0, -1.0, 5000.0, -1.0, nan, 0.26};
        rc = hgv_fsw_step(&ctrl, &in[0], &in[3], &in[6], &in[8], delta, tel, &st);
        report("step_several_invalid", rc, &st, same3(delta, valid));
    }
    rc = step_with(-1, 0.0, delta, &st);
    report("step_resumes", rc, &st, 0);

    memcpy(param, defaults, sizeof param);
    param[HGV_CP_PERIOD] = 0.0;
    rc = hgv_fsw_init(&ctrl, param, a0, w0, &st);
    report("init_period_zero", rc, &st, 0);
    memcpy(param, defaults, sizeof param);
    param[HGV_CP_PERIOD + 2] = nan;
    rc = hgv_fsw_init(&ctrl, param, a0, w0, &st);
    report("init_param_nan", rc, &st, 0);
    memcpy(param, defaults, sizeof param);
    param[HGV_CP_PERIOD] = 0.05; /* above the default h0 = 0.04 s */
    rc = hgv_fsw_init(&ctrl, param, a0, w0, &st);
    report("init_period_above_h0", rc, &st, 0);
    rc = step_with(-1, 0.0, delta, &st);
    report("step_after_refused_init", rc, &st, 0);

    bad0[2] = nan;
    rc = hgv_fsw_init(&ctrl, defaults, bad0, w0, &st);
    report("init_attitude_nan", rc, &st, 0);
    rc = hgv_fsw_init(&ctrl, NULL, a0, w0, &st);
    report("init_null_param", rc, &st, 0);
    rc = hgv_fsw_step(&never_initialised, a0, w0, a0, a0, delta, tel, &st);
    report("step_never_initialised", rc, &st, 0);

    rc = hgv_fsw_init(&ctrl, defaults, a0, w0, &st);
    report("init_again", rc, &st, 0);
    for (k = 0; k < 3; ++k) {
        rc = step_with(-1, 0.0, valid, &st);
    }
    report("three_valid_steps", rc, &st, 0);
    ctrl.param[HGV_CP_PERIOD] = 0.01; /* changed behind the wrapper's back */
    rc = step_with(-1, 0.0, delta, &st);
    report("step_after_param_changed", rc, &st, 0);
    rc = hgv_fsw_step(&ctrl, NULL, w0, a0, a0, delta, tel, &st);
    report("step_null_attitude", rc, &st, 0);
    return 0;
}
