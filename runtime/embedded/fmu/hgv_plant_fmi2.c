/*
 * hgv_plant_fmi2.c - the vehicle's plant as an FMI 2.0 co-simulation FMU.
 *
 * The plant's equations and its integrator are the generated hgv_plant_step (generated/hgv.c: one
 * classical RK4 step of the 12-state dynamics, with its "ok" flag for a state that left the model's
 * validity); this file only keeps the state between calls. fmi2DoStep(t, h) integrates over h with
 * the inputs (deflections and disturbance moment) held, in the fewest equal RK4 steps of at most
 * max_step seconds: a communication step of one controller period with max_step = that period is one
 * RK4 step of exactly that length, the step the C software-in-the-loop run and the generated closed
 * loop take (HGV_PLANT_SUBSTEPS = 1). A step whose inputs are not finite, or after which the state
 * left the model, returns fmi2Error with a logged message; the state stays at t.
 * The parameters (the plant's dispersions, the initial state, max_step) are fixed: checked against
 * their ranges at fmi2ExitInitializationMode. Value references and start values: hgv_fmu_config.h.
 */
#include <string.h>

#include "hgv.h"
#include "hgv_fmi2_common.h"
#include "hgv_fmu_config.h"
#include "hgv_layout.h"

typedef char hgv_fmu_casadi_real_is_fmi2Real[sizeof(casadi_real) == sizeof(fmi2Real) ? 1 : -1];

#define NIN (HGV_NU + HGV_ND) /* deflections [rad], then the disturbance moment [N*m] */
/* The most RK4 steps one communication step may take (h / max_step above it is refused). */
#define MAX_SUBSTEPS 100000L

typedef struct {
    hgv_fmi2_base base; /* first: the shared functions take the instance as its base */
    fmi2Real input[NIN];
    fmi2Real param[HGV_NP];
    fmi2Real x0[HGV_NX];
    fmi2Real max_step;
    fmi2Real x[HGV_NX];      /* the state at base.time */
    fmi2Real work[HGV_NX];   /* the state during a communication step */
    fmi2Real x_next[HGV_NX]; /* one RK4 step's result */
    const casadi_real *arg[hgv_plant_step_SZ_ARG];
    casadi_real *res[hgv_plant_step_SZ_RES];
    casadi_int iw[hgv_plant_step_SZ_IW + 1];
    casadi_real w[hgv_plant_step_SZ_W + 1];
} plant_fmu;

static const fmi2Real start_input[NIN] = HGV_FMU_P_START_INPUT;
static const fmi2Real start_param[HGV_NP] = HGV_FMU_P_START_PARAM;
static const fmi2Real param_lo[HGV_NP] = HGV_FMU_P_PARAM_LO;
static const fmi2Real param_hi[HGV_NP] = HGV_FMU_P_PARAM_HI;
static const char *const param_names[HGV_NP] = HGV_FMU_P_PARAM_NAMES;
static const fmi2Real start_x0[HGV_NX] = HGV_FMU_P_START_X0;
static const char *const state_names[HGV_NX] = HGV_FMU_P_STATE_NAMES;
static const char *const input_names[NIN] = HGV_FMU_P_INPUT_NAMES;

static int is_finite(fmi2Real v) {
    return (v - v) == (v - v); /* 0 == 0 for every finite v; NaN for NaN and +-inf */
}

static void set_start(plant_fmu *f) {
    memcpy(f->input, start_input, sizeof f->input);
    memcpy(f->param, start_param, sizeof f->param);
    memcpy(f->x0, start_x0, sizeof f->x0);
    memcpy(f->x, start_x0, sizeof f->x);
    f->max_step = HGV_FMU_P_START_MAX_STEP;
    f->base.time = 0.0;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    plant_fmu *f;
    (void)fmuResourceLocation;
    (void)visible;
    f = (plant_fmu *)hgv_fmi2_instantiate(instanceName, fmuType, fmuGUID, HGV_FMU_PLANT_GUID, functions, loggingOn,
                                          sizeof(plant_fmu));
    if (f != 0) {
        set_start(f);
    }
    return f;
}

fmi2Status fmi2Reset(fmi2Component c) {
    plant_fmu *f = (plant_fmu *)c;
    if (f == 0) {
        return fmi2Error;
    }
    set_start(f);
    f->base.mode = HGV_FMI2_INSTANTIATED;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    plant_fmu *f = (plant_fmu *)c;
    int i, bad = 0;
    if (f == 0 || !hgv_fmi2_allowed(&f->base, "fmi2ExitInitializationMode", HGV_FMI2_INIT)) {
        return fmi2Error;
    }
    for (i = 0; i < HGV_NP; ++i) {
        if (!(f->param[i] >= param_lo[i] && f->param[i] <= param_hi[i])) { /* false for NaN */
            HGV_FMI2_LOG(&f->base, fmi2Error, HGV_FMI2_LOG_ERROR,
                         "fmi2ExitInitializationMode: parameter %s = %.17g is outside [%g, %g]", param_names[i],
                         f->param[i], param_lo[i], param_hi[i]);
            bad = 1;
        }
    }
    for (i = 0; i < HGV_NX; ++i) {
        if (!is_finite(f->x0[i])) {
            HGV_FMI2_LOG(&f->base, fmi2Error, HGV_FMI2_LOG_ERROR,
                         "fmi2ExitInitializationMode: the initial state x0.%s is not finite", state_names[i]);
            bad = 1;
        }
    }
    if (!(f->max_step > 0.0 && is_finite(f->max_step))) {
        HGV_FMI2_LOG(&f->base, fmi2Error, HGV_FMI2_LOG_ERROR,
                     "fmi2ExitInitializationMode: max_step = %.17g must be positive and finite", f->max_step);
        bad = 1;
    }
    if (bad) {
        f->base.mode = HGV_FMI2_ERROR;
        return fmi2Error;
    }
    memcpy(f->x, f->x0, sizeof f->x);
    f->base.mode = HGV_FMI2_STEP;
    return fmi2OK;
}

static fmi2Status step_error(plant_fmu *f) {
    f->base.mode = HGV_FMI2_ERROR;
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    plant_fmu *f = (plant_fmu *)c;
    fmi2Real h = communicationStepSize, hs, ok = 0.0;
    long n = 1, k;
    int i;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (f == 0 || !hgv_fmi2_allowed(&f->base, "fmi2DoStep", HGV_FMI2_STEP)) {
        return fmi2Error;
    }
    if (!(h > 0.0 && is_finite(h))) {
        HGV_FMI2_LOG(&f->base, fmi2Error, HGV_FMI2_LOG_ERROR,
                     "fmi2DoStep at t = %.6f s: the communication step %.17g s must be positive and finite",
                     currentCommunicationPoint, h);
        return step_error(f);
    }
    for (i = 0; i < NIN; ++i) {
        if (!is_finite(f->input[i])) {
            HGV_FMI2_LOG(&f->base, fmi2Error, HGV_FMI2_LOG_ERROR,
                         "fmi2DoStep at t = %.6f s: input %s = %.17g is not finite", currentCommunicationPoint,
                         input_names[i], f->input[i]);
            return step_error(f);
        }
    }
    while (h / (fmi2Real)n > f->max_step * (1.0 + 1e-12)) {
        if (++n > MAX_SUBSTEPS) {
            HGV_FMI2_LOG(&f->base, fmi2Error, HGV_FMI2_LOG_ERROR,
                         "fmi2DoStep at t = %.6f s: the step %.17g s needs more than %ld RK4 steps of max_step = "
                         "%.17g s", currentCommunicationPoint, h, MAX_SUBSTEPS, f->max_step);
            return step_error(f);
        }
    }
    hs = h / (fmi2Real)n;
    memcpy(f->work, f->x, sizeof f->work);
    for (k = 0; k < n; ++k) {
        f->arg[0] = f->work;
        f->arg[1] = &f->input[0];
        f->arg[2] = &f->input[HGV_NU];
        f->arg[3] = f->param;
        f->arg[4] = &hs;
        f->res[0] = f->x_next;
        f->res[1] = &ok;
        if (hgv_plant_step(f->arg, f->res, f->iw, f->w, 0) != 0 || ok != 1.0) {
            HGV_FMI2_LOG(&f->base, fmi2Error, HGV_FMI2_LOG_ERROR,
                         "fmi2DoStep at t = %.6f s: the plant left its model (altitude %.17g m, speed %.17g m/s at "
                         "the step's start); the state stays at t", currentCommunicationPoint, f->x[HGV_X_H],
                         f->x[HGV_X_V]);
            return step_error(f);
        }
        memcpy(f->work, f->x_next, sizeof f->work);
    }
    memcpy(f->x, f->work, sizeof f->x);
    f->base.time = currentCommunicationPoint + h;
    return fmi2OK;
}

/* The Real behind a value reference, NULL for none; *kind: 1 an input, 2 a parameter, 0 an output. */
static fmi2Real *real_at(void *instance, fmi2ValueReference vr, int *kind) {
    plant_fmu *f = (plant_fmu *)instance;
    *kind = 1;
    if (hgv_fmi2_in_block(vr, HGV_FMU_P_VR_INPUT, NIN)) {
        return &f->input[vr - HGV_FMU_P_VR_INPUT];
    }
    *kind = 2;
    if (hgv_fmi2_in_block(vr, HGV_FMU_P_VR_PARAM, HGV_NP)) {
        return &f->param[vr - HGV_FMU_P_VR_PARAM];
    }
    if (vr >= HGV_FMU_P_VR_X0 && vr < HGV_FMU_P_VR_X0 + HGV_NX) {
        return &f->x0[vr - HGV_FMU_P_VR_X0];
    }
    if (vr == HGV_FMU_P_VR_MAX_STEP) {
        return &f->max_step;
    }
    *kind = 0;
    if (hgv_fmi2_in_block(vr, HGV_FMU_P_VR_STATE, HGV_NX)) {
        /* before initialisation the state is the initial state as set so far */
        return f->base.mode & (HGV_FMI2_INSTANTIATED | HGV_FMI2_INIT) ? &f->x0[vr - HGV_FMU_P_VR_STATE]
                                                                      : &f->x[vr - HGV_FMU_P_VR_STATE];
    }
    return 0;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    return hgv_fmi2_get_real(c, real_at, vr, nvr, value);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    return hgv_fmi2_set_real(c, real_at, vr, nvr, value);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    plant_fmu *f = (plant_fmu *)c;
    (void)value;
    if (f == 0) {
        return fmi2Error;
    }
    return nvr == 0U ? fmi2OK : hgv_fmi2_unknown(&f->base, "fmi2GetInteger (the plant has no Integer variables)", vr[0]);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    plant_fmu *f = (plant_fmu *)c;
    (void)value;
    if (f == 0) {
        return fmi2Error;
    }
    return nvr == 0U ? fmi2OK : hgv_fmi2_unknown(&f->base, "fmi2GetBoolean (the plant has no Boolean variables)", vr[0]);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    plant_fmu *f = (plant_fmu *)c;
    (void)value;
    if (f == 0) {
        return fmi2Error;
    }
    return nvr == 0U ? fmi2OK : hgv_fmi2_unknown(&f->base, "fmi2SetInteger (the plant has no Integer variables)", vr[0]);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    plant_fmu *f = (plant_fmu *)c;
    (void)value;
    if (f == 0) {
        return fmi2Error;
    }
    return nvr == 0U ? fmi2OK : hgv_fmi2_unknown(&f->base, "fmi2SetBoolean (the plant has no Boolean variables)", vr[0]);
}
