/*
 * hgv_fmi2_common.c - the FMI 2.0 functions both FMUs of the project implement alike: version and
 * platform, debug logging, the experiment set-up, the mode changes that touch no model, freeing an
 * instance, and the optional capabilities neither FMU offers (String variables, FMU states,
 * directional derivatives, input and output derivatives, asynchronous steps), each refused with a
 * logged error. See hgv_fmi2_common.h.
 */
#include "hgv_fmi2_common.h"

static const char *const category_names[HGV_FMI2_NCATEGORIES] = {"logEvents", "logStatusWarning", "logStatusError"};

static int same_text(const char *a, const char *b) {
    while (*a != '\0' && *a == *b) {
        ++a;
        ++b;
    }
    return *a == *b;
}

void *hgv_fmi2_instantiate(fmi2String instance_name, fmi2Type fmu_type, fmi2String guid, const char *expected_guid,
                           const fmi2CallbackFunctions *functions, fmi2Boolean logging_on, size_t size) {
    hgv_fmi2_base *b;
    const char *name = instance_name != 0 ? instance_name : "";
    int i = 0;
    if (functions == 0 || functions->logger == 0) {
        return 0;
    }
    if (functions->allocateMemory == 0 || functions->freeMemory == 0) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: allocateMemory and freeMemory are required");
        return 0;
    }
    if (fmu_type != fmi2CoSimulation) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: this FMU supports co-simulation only");
        return 0;
    }
    if (guid == 0 || !same_text(guid, expected_guid)) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: GUID %s is not this FMU's %s", guid != 0 ? guid : "(null)",
                          expected_guid);
        return 0;
    }
    b = (hgv_fmi2_base *)functions->allocateMemory(1U, size);
    if (b == 0) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: allocateMemory refused %lu bytes", (unsigned long)size);
        return 0;
    }
    b->logger = functions->logger;
    b->free_memory = functions->freeMemory;
    b->env = functions->componentEnvironment;
    if (instance_name != 0) {
        for (; i < HGV_FMI2_NAME_MAX - 1 && instance_name[i] != '\0'; ++i) {
            b->name[i] = instance_name[i];
        }
    }
    b->name[i] = '\0';
    b->logging_on = logging_on;
    b->categories = (1U << HGV_FMI2_NCATEGORIES) - 1U;
    b->mode = HGV_FMI2_INSTANTIATED;
    b->time = 0.0;
    return b;
}

int hgv_fmi2_logs(const hgv_fmi2_base *b, int category) {
    if (category == HGV_FMI2_LOG_ERROR) {
        return 1;
    }
    return b->logging_on && (b->categories & (1U << (unsigned)category)) != 0U;
}

const char *hgv_fmi2_category_name(int category) {
    return category_names[category];
}

int hgv_fmi2_allowed(hgv_fmi2_base *b, const char *function, int modes) {
    if ((b->mode & modes) != 0) {
        return 1;
    }
    HGV_FMI2_LOG(b, fmi2Error, HGV_FMI2_LOG_ERROR, "%s: not allowed in the instance's current mode (%d)",
                 function, b->mode);
    return 0;
}

int hgv_fmi2_in_block(fmi2ValueReference vr, fmi2ValueReference base, int n) {
    return vr >= base && vr - base < (fmi2ValueReference)n;
}

fmi2Status hgv_fmi2_unknown(hgv_fmi2_base *b, const char *function, fmi2ValueReference vr) {
    HGV_FMI2_LOG(b, fmi2Error, HGV_FMI2_LOG_ERROR, "%s: no variable of this type has value reference %u",
                 function, (unsigned)vr);
    return fmi2Error;
}

fmi2Status hgv_fmi2_get_real(void *instance, hgv_fmi2_real_at at, const fmi2ValueReference vr[], size_t nvr,
                             fmi2Real value[]) {
    hgv_fmi2_base *b = (hgv_fmi2_base *)instance;
    size_t i;
    int kind;
    fmi2Real *v;
    if (b == 0 || (nvr > 0U && (vr == 0 || value == 0))) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; ++i) {
        v = at(instance, vr[i], &kind);
        if (v == 0) {
            return hgv_fmi2_unknown(b, "fmi2GetReal", vr[i]);
        }
        value[i] = *v;
    }
    return fmi2OK;
}

fmi2Status hgv_fmi2_set_real(void *instance, hgv_fmi2_real_at at, const fmi2ValueReference vr[], size_t nvr,
                             const fmi2Real value[]) {
    hgv_fmi2_base *b = (hgv_fmi2_base *)instance;
    size_t i;
    int kind;
    fmi2Real *v;
    if (b == 0 || (nvr > 0U && (vr == 0 || value == 0)) ||
        !hgv_fmi2_allowed(b, "fmi2SetReal", HGV_FMI2_INSTANTIATED | HGV_FMI2_INIT | HGV_FMI2_STEP)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; ++i) {
        v = at(instance, vr[i], &kind);
        if (v == 0) {
            return hgv_fmi2_unknown(b, "fmi2SetReal", vr[i]);
        }
        if (kind == 0) {
            HGV_FMI2_LOG(b, fmi2Error, HGV_FMI2_LOG_ERROR, "fmi2SetReal: value reference %u is an output",
                         (unsigned)vr[i]);
            return fmi2Error;
        }
        if (kind == 2 && b->mode == HGV_FMI2_STEP) {
            HGV_FMI2_LOG(b, fmi2Error, HGV_FMI2_LOG_ERROR,
                         "fmi2SetReal: parameter %u is fixed: set it before fmi2ExitInitializationMode (or after "
                         "fmi2Reset)", (unsigned)vr[i]);
            return fmi2Error;
        }
        *v = value[i];
    }
    return fmi2OK;
}

static fmi2Status refuse(fmi2Component c, const char *function, const char *why) {
    hgv_fmi2_base *b = (hgv_fmi2_base *)c;
    if (b == 0) {
        return fmi2Error;
    }
    HGV_FMI2_LOG(b, fmi2Error, HGV_FMI2_LOG_ERROR, "%s: %s", function, why);
    return fmi2Error;
}

const char *fmi2GetTypesPlatform(void) {
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void) {
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    hgv_fmi2_base *b = (hgv_fmi2_base *)c;
    size_t i;
    int k, found;
    unsigned chosen = 0U;
    if (b == 0) {
        return fmi2Error;
    }
    if (nCategories > 0U && categories == 0) {
        return refuse(c, "fmi2SetDebugLogging", "categories is NULL");
    }
    for (i = 0; i < nCategories; ++i) {
        found = 0;
        for (k = 0; k < HGV_FMI2_NCATEGORIES; ++k) {
            if (categories[i] != 0 && same_text(categories[i], category_names[k])) {
                chosen |= 1U << (unsigned)k;
                found = 1;
            }
        }
        if (!found) {
            HGV_FMI2_LOG(b, fmi2Error, HGV_FMI2_LOG_ERROR, "fmi2SetDebugLogging: unknown log category \"%s\"",
                         categories[i] != 0 ? categories[i] : "(null)");
            return fmi2Error;
        }
    }
    b->logging_on = loggingOn;
    b->categories = nCategories == 0U ? (1U << HGV_FMI2_NCATEGORIES) - 1U : chosen;
    return fmi2OK;
}

void fmi2FreeInstance(fmi2Component c) {
    hgv_fmi2_base *b = (hgv_fmi2_base *)c;
    if (b != 0) {
        b->free_memory(c);
    }
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    hgv_fmi2_base *b = (hgv_fmi2_base *)c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (b == 0 || !hgv_fmi2_allowed(b, "fmi2SetupExperiment", HGV_FMI2_INSTANTIATED)) {
        return fmi2Error;
    }
    b->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    hgv_fmi2_base *b = (hgv_fmi2_base *)c;
    if (b == 0 || !hgv_fmi2_allowed(b, "fmi2EnterInitializationMode", HGV_FMI2_INSTANTIATED)) {
        return fmi2Error;
    }
    b->mode = HGV_FMI2_INIT;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    hgv_fmi2_base *b = (hgv_fmi2_base *)c;
    if (b == 0 || !hgv_fmi2_allowed(b, "fmi2Terminate", HGV_FMI2_STEP)) {
        return fmi2Error;
    }
    b->mode = HGV_FMI2_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    (void)vr;
    (void)value;
    return nvr == 0U && c != 0 ? fmi2OK : refuse(c, "fmi2GetString", "the FMU has no String variables");
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    (void)vr;
    (void)value;
    return nvr == 0U && c != 0 ? fmi2OK : refuse(c, "fmi2SetString", "the FMU has no String variables");
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    (void)FMUstate;
    return refuse(c, "fmi2GetFMUstate", "not supported (canGetAndSetFMUstate=\"false\")");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    (void)FMUstate;
    return refuse(c, "fmi2SetFMUstate", "not supported (canGetAndSetFMUstate=\"false\")");
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    (void)FMUstate;
    return refuse(c, "fmi2FreeFMUstate", "not supported (canGetAndSetFMUstate=\"false\")");
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    (void)FMUstate;
    (void)size;
    return refuse(c, "fmi2SerializedFMUstateSize", "not supported (canSerializeFMUstate=\"false\")");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    (void)FMUstate;
    (void)serializedState;
    (void)size;
    return refuse(c, "fmi2SerializeFMUstate", "not supported (canSerializeFMUstate=\"false\")");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    (void)serializedState;
    (void)size;
    (void)FMUstate;
    return refuse(c, "fmi2DeSerializeFMUstate", "not supported (canSerializeFMUstate=\"false\")");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return refuse(c, "fmi2GetDirectionalDerivative", "not supported (providesDirectionalDerivative=\"false\")");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return refuse(c, "fmi2SetRealInputDerivatives", "not supported (canInterpolateInputs=\"false\")");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return refuse(c, "fmi2GetRealOutputDerivatives", "not supported (maxOutputDerivativeOrder=\"0\")");
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    return refuse(c, "fmi2CancelStep", "not supported: fmi2DoStep always completes before it returns");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s;
    (void)value;
    return c == 0 ? fmi2Error : fmi2Discard; /* only meaningful for asynchronous steps */
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    hgv_fmi2_base *b = (hgv_fmi2_base *)c;
    if (b == 0 || value == 0) {
        return fmi2Error;
    }
    if (s != fmi2LastSuccessfulTime) {
        return fmi2Discard;
    }
    *value = b->time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s;
    (void)value;
    return c == 0 ? fmi2Error : fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    if (c == 0 || value == 0) {
        return fmi2Error;
    }
    if (s != fmi2Terminated) {
        return fmi2Discard;
    }
    *value = fmi2False; /* the FMU never asks the master to end the simulation */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s;
    (void)value;
    return c == 0 ? fmi2Error : fmi2Discard;
}
