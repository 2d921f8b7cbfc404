/*
 * hgv_controller_fmi2.c - the attitude controller as an FMI 2.0 co-simulation FMU.
 *
 * The FMU holds no control law and no validation of its own: each instance owns one flight-software
 * wrapper instance (hgv_fsw_ctrl, runtime/embedded/c/hgv_fsw.h) and maps FMI's calls onto it:
 *   fmi2ExitInitializationMode  hgv_fsw_init with the parameter table and the inputs' attitude and
 *                               rates (a refused table or initial measurement: fmi2Error, logged);
 *   fmi2DoStep(t, h)            one hgv_fsw_step with the inputs as set for the communication point t;
 *                               its deflections are the outputs from t + h on (sampled at t, held
 *                               over the step, as the flight software applies them). h must be the
 *                               controller period controller_params.period_s (relative tolerance
 *                               1e-9), else fmi2Error and a logged message;
 *   a faulted step              (an input NaN, infinite or out of range, or a non-finite law output)
 *                               returns fmi2Warning with the wrapper's status in the Integer outputs,
 *                               the offending inputs in the Boolean fault outputs and a logged
 *                               message; the deflections of the last valid step are held.
 * Value references and start values: hgv_fmu_config.h, written with the model description by
 * runtime/embedded/fmu_build.py from the project's layout and parameter tables.
 */
#include <limits.h>
#include <string.h>

#include "hgv_fmi2_common.h"
#include "hgv_fmu_config.h"
#include "hgv_fsw.h"

/* The wrapper's numbers are the FMU's Reals: the FMU is built with casadi_real = double only. */
typedef char hgv_fmu_casadi_real_is_fmi2Real[sizeof(casadi_real) == sizeof(fmi2Real) ? 1 : -1];

#define NSTATUS 4 /* Integer outputs: code, param_code, input_mask, consecutive_faults */

typedef struct {
    hgv_fmi2_base base; /* first: the shared functions take the instance as its base */
    hgv_fsw_ctrl ctrl;
    hgv_fsw_status st;
    fmi2Real input[HGV_NINPUT]; /* attitude[3], rates[3], flight[2], command[3]: the order of HGV_IN_* */
    fmi2Real param[HGV_NCP];
    fmi2Real delta[HGV_NU];
    fmi2Real telemetry[HGV_NTELEMETRY];
} controller_fmu;

static const fmi2Real start_input[HGV_NINPUT] = HGV_FMU_C_START_INPUT;
static const fmi2Real start_param[HGV_NCP] = HGV_FMU_C_START_PARAM;
static const fmi2Real input_lo[HGV_NINPUT] = HGV_FMU_INPUT_LO;
static const fmi2Real input_hi[HGV_NINPUT] = HGV_FMU_INPUT_HI;
static const char *const input_names[HGV_NINPUT] = HGV_FMU_INPUT_NAMES;

static void set_start(controller_fmu *f) {
    memset(&f->ctrl, 0, sizeof f->ctrl); /* uninitialised: its magic word cleared */
    memcpy(f->input, start_input, sizeof f->input);
    memcpy(f->param, start_param, sizeof f->param);
    memset(f->delta, 0, sizeof f->delta);
    memset(f->telemetry, 0, sizeof f->telemetry);
    f->st.code = HGV_FSW_ERR_NOT_INIT;
    f->st.param_code = 0;
    f->st.input_mask = 0UL;
    f->st.consecutive_faults = 0UL;
    f->base.time = 0.0;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    controller_fmu *f;
    (void)fmuResourceLocation;
    (void)visible;
    f = (controller_fmu *)hgv_fmi2_instantiate(instanceName, fmuType, fmuGUID, HGV_FMU_CONTROLLER_GUID, functions,
                                               loggingOn, sizeof(controller_fmu));
    if (f != 0) {
        set_start(f);
    }
    return f;
}

fmi2Status fmi2Reset(fmi2Component c) {
    controller_fmu *f = (controller_fmu *)c;
    if (f == 0) {
        return fmi2Error;
    }
    set_start(f);
    f->base.mode = HGV_FMI2_INSTANTIATED;
    return fmi2OK;
}

/* Logs each input flagged in mask: its name, value and valid range. */
static void log_inputs(controller_fmu *f, fmi2Status status, int category, const char *what, fmi2Real t,
                       unsigned long mask) {
    int i;
    for (i = 0; i < HGV_NINPUT; ++i) {
        if ((mask >> i) & 1UL) {
            HGV_FMI2_LOG(&f->base, status, category,
                         "%s at t = %.6f s: input %s = %.17g is NaN, infinite or outside [%g, %g]", what, t,
                         input_names[i], f->input[i], input_lo[i], input_hi[i]);
        }
    }
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    controller_fmu *f = (controller_fmu *)c;
    int code;
    if (f == 0 || !hgv_fmi2_allowed(&f->base, "fmi2ExitInitializationMode", HGV_FMI2_INIT)) {
        return fmi2Error;
    }
    code = hgv_fsw_init(&f->ctrl, f->param, &f->input[0], &f->input[3], &f->st);
    if (code == HGV_FSW_ERR_PARAM) {
        HGV_FMI2_LOG(&f->base, fmi2Error, HGV_FMI2_LOG_ERROR,
                     "fmi2ExitInitializationMode: the parameter table violates condition %d of hgv_param_check "
                     "(its list: hgv_layout.h); the instance is not initialised", f->st.param_code);
    } else if (code == HGV_FSW_ERR_INIT_INPUT) {
        log_inputs(f, fmi2Error, HGV_FMI2_LOG_ERROR, "fmi2ExitInitializationMode", f->base.time, f->st.input_mask);
    } else if (code != HGV_FSW_OK) {
        HGV_FMI2_LOG(&f->base, fmi2Error, HGV_FMI2_LOG_ERROR, "fmi2ExitInitializationMode: hgv_fsw_init returned %d",
                     code);
    }
    if (code != HGV_FSW_OK) {
        f->base.mode = HGV_FMI2_ERROR;
        return fmi2Error;
    }
    memcpy(f->delta, f->ctrl.delta, sizeof f->delta);
    HGV_FMI2_LOG(&f->base, fmi2OK, HGV_FMI2_LOG_EVENTS, "initialised: period %.17g s", f->param[HGV_CP_PERIOD]);
    f->base.mode = HGV_FMI2_STEP;
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    controller_fmu *f = (controller_fmu *)c;
    fmi2Real period, tol;
    int code;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (f == 0 || !hgv_fmi2_allowed(&f->base, "fmi2DoStep", HGV_FMI2_STEP)) {
        return fmi2Error;
    }
    period = f->param[HGV_CP_PERIOD];
    tol = 1e-9 * period;
    if (!(communicationStepSize - period <= tol && period - communicationStepSize <= tol)) {
        HGV_FMI2_LOG(&f->base, fmi2Error, HGV_FMI2_LOG_ERROR,
                     "fmi2DoStep at t = %.6f s: the communication step %.17g s is not the controller period "
                     "%.17g s (controller_params.period_s): the controller steps at its period only",
                     currentCommunicationPoint, communicationStepSize, period);
        f->base.mode = HGV_FMI2_ERROR;
        return fmi2Error;
    }
    code = hgv_fsw_step(&f->ctrl, &f->input[0], &f->input[3], &f->input[6], &f->input[8], f->delta, f->telemetry,
                        &f->st);
    f->base.time = currentCommunicationPoint + communicationStepSize;
    if (code == HGV_FSW_OK) {
        return fmi2OK;
    }
    if (code == HGV_FSW_FAULT_INPUT) {
        log_inputs(f, fmi2Warning, HGV_FMI2_LOG_WARNING, "fmi2DoStep: input fault", currentCommunicationPoint,
                   f->st.input_mask);
        HGV_FMI2_LOG(&f->base, fmi2Warning, HGV_FMI2_LOG_WARNING,
                     "fmi2DoStep at t = %.6f s: the law did not run; the last valid deflections are held "
                     "(consecutive faults: %lu)", currentCommunicationPoint, f->st.consecutive_faults);
        return fmi2Warning;
    }
    if (code == HGV_FSW_FAULT_OUTPUT) {
        HGV_FMI2_LOG(&f->base, fmi2Warning, HGV_FMI2_LOG_WARNING,
                     "fmi2DoStep at t = %.6f s: the law produced a non-finite value; the last valid deflections "
                     "are held (consecutive faults: %lu)", currentCommunicationPoint, f->st.consecutive_faults);
        return fmi2Warning;
    }
    HGV_FMI2_LOG(&f->base, fmi2Error, HGV_FMI2_LOG_ERROR, "fmi2DoStep at t = %.6f s: hgv_fsw_step returned %d",
                 currentCommunicationPoint, code);
    f->base.mode = HGV_FMI2_ERROR;
    return fmi2Error;
}

/* The Real behind a value reference, NULL for none; *settable: 1 an input, 2 a parameter, 0 an output. */
static fmi2Real *real_at(void *instance, fmi2ValueReference vr, int *settable) {
    controller_fmu *f = (controller_fmu *)instance;
    if (hgv_fmi2_in_block(vr, HGV_FMU_C_VR_INPUT, HGV_NINPUT)) {
        *settable = 1;
        return &f->input[vr - HGV_FMU_C_VR_INPUT];
    }
    if (hgv_fmi2_in_block(vr, HGV_FMU_C_VR_PARAM, HGV_NCP)) {
        *settable = 2;
        return &f->param[vr - HGV_FMU_C_VR_PARAM];
    }
    *settable = 0;
    if (hgv_fmi2_in_block(vr, HGV_FMU_C_VR_DELTA, HGV_NU)) {
        return &f->delta[vr - HGV_FMU_C_VR_DELTA];
    }
    if (hgv_fmi2_in_block(vr, HGV_FMU_C_VR_TELEMETRY, HGV_NTELEMETRY)) {
        return &f->telemetry[vr - HGV_FMU_C_VR_TELEMETRY];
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
    controller_fmu *f = (controller_fmu *)c;
    size_t i;
    if (f == 0 || (nvr > 0U && (vr == 0 || value == 0))) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; ++i) {
        switch ((long)vr[i] - (long)HGV_FMU_C_VR_STATUS) {
        case 0:
            value[i] = f->st.code;
            break;
        case 1:
            value[i] = f->st.param_code;
            break;
        case 2:
            value[i] = (fmi2Integer)(f->st.input_mask & 0x7FFFFFFFUL);
            break;
        case 3:
            value[i] = f->st.consecutive_faults > (unsigned long)INT_MAX ? INT_MAX
                                                                         : (fmi2Integer)f->st.consecutive_faults;
            break;
        default:
            return hgv_fmi2_unknown(&f->base, "fmi2GetInteger", vr[i]);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    controller_fmu *f = (controller_fmu *)c;
    size_t i;
    fmi2ValueReference k;
    if (f == 0 || (nvr > 0U && (vr == 0 || value == 0))) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; ++i) {
        if (!hgv_fmi2_in_block(vr[i], HGV_FMU_C_VR_FAULT, HGV_NINPUT)) {
            return hgv_fmi2_unknown(&f->base, "fmi2GetBoolean", vr[i]);
        }
        k = vr[i] - HGV_FMU_C_VR_FAULT;
        value[i] = ((f->st.input_mask >> k) & 1UL) != 0UL ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    controller_fmu *f = (controller_fmu *)c;
    (void)value;
    if (f == 0) {
        return fmi2Error;
    }
    return nvr == 0U ? fmi2OK : hgv_fmi2_unknown(&f->base, "fmi2SetInteger (the Integer variables are outputs)", vr[0]);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    controller_fmu *f = (controller_fmu *)c;
    (void)value;
    if (f == 0) {
        return fmi2Error;
    }
    return nvr == 0U ? fmi2OK : hgv_fmi2_unknown(&f->base, "fmi2SetBoolean (the Boolean variables are outputs)", vr[0]);
}
