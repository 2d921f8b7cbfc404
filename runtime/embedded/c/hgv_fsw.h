/*
 * hgv_fsw.h - embeddable calling convention of the generated HGV attitude controller.
 *
 * The control law lives in generated/hgv.c (hgv_controller_step, from model/controller.py);
 * this wrapper holds none of it, only the calling convention a flight-software scheduler needs:
 * caller-owned state, workspaces sized at compile time from the generated size macros, no heap,
 * no stdio, no globals (two instances never interfere), parameter validation at init and input
 * validation at every step.
 *
 * Units SI, angles rad. Frames (GB/T 14410): body x1 forward, y1 up, z1 right.
 *   attitude = [gammaV (velocity roll), beta (sideslip), alpha (angle of attack)]   [rad]
 *   rates    = [wx1, wy1, wz1] body rates                                          [rad/s]
 *   flight   = [altitude (geometric, m), speed (m/s)]
 *   command  = x1c, the commanded attitude [gammaV, beta, alpha]                    [rad]
 *   delta    = [aileron dx, rudder dy, elevator dz], saturated at the vehicle's limits [rad]
 * Valid input ranges: HGV_IN_* in generated/hgv_layout.h; parameter layout, ranges and defaults:
 * HGV_CP_*, HGV_CP_DEFAULTS; telemetry layout: HGV_TM_*.
 *
 * Call order, at the controller period param[HGV_CP_PERIOD] (default 0.02 s):
 *   hgv_fsw_ctrl c;                                       (static or on the caller's stack)
 *   hgv_fsw_init(&c, param, attitude0, rates0, &st);      once; refuses an invalid table
 *   every period: hgv_fsw_step(&c, attitude, rates, flight, command, delta, telemetry, &st);
 *
 * Realisation: the generated step adds no period of delay (docs/controller.md). At each call it
 * first brings the observers, the pseudo-control filter and gamma1 from the previous sample to
 * this one, using the previous measurement, the deflection applied since (saturated) and the modes
 * that held, all kept in the state (HGV_NCS = 61 numbers, HGV_CS_*), then runs the law on this
 * sample's estimates. The step must therefore be called once per period, every period, with
 * param[HGV_CP_PERIOD] equal to the true sample interval; the first step after init brings
 * nothing forward. Link with -ffunction-sections -fdata-sections -Wl,--gc-sections so that only
 * the controller's functions of hgv.c are kept (56.0 KB text + rodata at -Os on x86-64).
 *
 * A step whose inputs are not all finite and in range does not run the law: it raises
 * HGV_FSW_FAULT_INPUT with the offending inputs in st.input_mask (bit i = input i of HGV_IN_*),
 * returns the last valid deflections, leaves the controller state untouched and counts the
 * consecutive faults (st.consecutive_faults) so that a supervisor can act; the next valid step
 * resumes from the last valid state. That resumed step brings the continuous parts forward by one
 * period, not by the time since the last valid sample: the faulted periods are not integrated.
 *
 * Init checks the initial attitude and rates with the same ranges as a step (hgv_init_check):
 * an invalid one is refused with HGV_FSW_ERR_INIT_INPUT and its bits in st.input_mask, so no state
 * is ever built from a NaN. A step commits a new state only when every number of it is finite.
 * An instance counts as initialised only while a magic word, its complement and a checksum of the
 * parameter table (FNV-1a over 32-bit words, taken at init) all match: a step on memory that was
 * never initialised, or whose parameters changed since init, returns HGV_FSW_ERR_NOT_INIT and
 * writes nothing.
 * Every parameter has a finite range (HGV_CP_*), so no accepted table overflows the arithmetic.
 *
 * Build in IEEE mode: hgv_fsw.c refuses -ffast-math and -ffinite-math-only with #error, since they
 * would remove its NaN and infinity checks.
 */
#ifndef HGV_FSW_H
#define HGV_FSW_H

#include "hgv.h"
#include "hgv_layout.h"

#define HGV_FSW_MAX2(a, b) ((a) > (b) ? (a) : (b))
/* Workspace sizes: the largest of the generated functions the wrapper calls. */
#define HGV_FSW_SZ_ARG HGV_FSW_MAX2(HGV_FSW_MAX2(hgv_controller_step_SZ_ARG, hgv_param_check_SZ_ARG), \
                                     HGV_FSW_MAX2(hgv_input_check_SZ_ARG, \
                                     HGV_FSW_MAX2(hgv_controller_init_SZ_ARG, hgv_init_check_SZ_ARG)))
#define HGV_FSW_SZ_RES HGV_FSW_MAX2(HGV_FSW_MAX2(hgv_controller_step_SZ_RES, hgv_param_check_SZ_RES), \
                                     HGV_FSW_MAX2(hgv_input_check_SZ_RES, \
                                     HGV_FSW_MAX2(hgv_controller_init_SZ_RES, hgv_init_check_SZ_RES)))
#define HGV_FSW_SZ_IW HGV_FSW_MAX2(HGV_FSW_MAX2(hgv_controller_step_SZ_IW, hgv_param_check_SZ_IW), \
                                    HGV_FSW_MAX2(hgv_input_check_SZ_IW, \
                                     HGV_FSW_MAX2(hgv_controller_init_SZ_IW, hgv_init_check_SZ_IW)))
#define HGV_FSW_SZ_W HGV_FSW_MAX2(HGV_FSW_MAX2(hgv_controller_step_SZ_W, hgv_param_check_SZ_W), \
                                   HGV_FSW_MAX2(hgv_input_check_SZ_W, \
                                     HGV_FSW_MAX2(hgv_controller_init_SZ_W, hgv_init_check_SZ_W)))

/* Status codes. */
#define HGV_FSW_OK 0
#define HGV_FSW_ERR_NULL 1        /* a NULL pointer argument */
#define HGV_FSW_ERR_PARAM 2       /* init: the parameter table violates condition st.param_code */
#define HGV_FSW_ERR_NOT_INIT 3    /* step before a successful init, or the parameter table changed since */
#define HGV_FSW_FAULT_INPUT 4     /* step: invalid inputs (st.input_mask); outputs held */
#define HGV_FSW_FAULT_OUTPUT 5    /* step: the law produced a non-finite value; outputs held */
#define HGV_FSW_ERR_INTERNAL 6    /* a generated function returned nonzero */
#define HGV_FSW_ERR_INIT_INPUT 7  /* init: the initial attitude or rates are invalid (st.input_mask) */

typedef struct {
    int code;                        /* HGV_FSW_* */
    int param_code;                  /* ERR_PARAM: 1-based code of the first violated condition */
    unsigned long input_mask;        /* FAULT_INPUT: bit i = input i of HGV_IN_* */
    unsigned long consecutive_faults;
} hgv_fsw_status;

typedef struct {
    casadi_real param[HGV_NCP];
    casadi_real state[HGV_NCS];
    casadi_real next[HGV_NCS];
    casadi_real delta[3];            /* the last valid deflections */
    casadi_real telemetry[HGV_NTELEMETRY];
    unsigned long consecutive_faults;
    unsigned long magic;             /* HGV_FSW_MAGIC while initialised (never set by hand) */
    unsigned long magic_inv;         /* its complement */
    unsigned long checksum;          /* of param, taken at init and verified at every step */
    const casadi_real *arg[HGV_FSW_SZ_ARG];
    casadi_real *res[HGV_FSW_SZ_RES];
    casadi_int iw[HGV_FSW_SZ_IW + 1];
    casadi_real w[HGV_FSW_SZ_W + 1];
} hgv_fsw_ctrl;

int hgv_fsw_init(hgv_fsw_ctrl *c, const casadi_real param[HGV_NCP], const casadi_real attitude[3],
                 const casadi_real rates[3], hgv_fsw_status *st);

int hgv_fsw_step(hgv_fsw_ctrl *c, const casadi_real attitude[3], const casadi_real rates[3],
                 const casadi_real flight[2], const casadi_real command[3], casadi_real delta[3],
                 casadi_real telemetry[HGV_NTELEMETRY], hgv_fsw_status *st);

/* sizeof(hgv_fsw_ctrl), for callers that allocate the instance without the header's types. */
unsigned long hgv_fsw_size(void);

#endif /* HGV_FSW_H */
