/*
 * hgv_fmi2_common.h - what the two FMI 2.0 co-simulation FMUs of the project share (the controller,
 * hgv_controller_fmi2.c, and the plant, hgv_plant_fmi2.c): the instance's header, the mode machine,
 * the logger and the FMI functions neither FMU supports (hgv_fmi2_common.c).
 *
 * Every instance is one struct allocated with the importer's allocateMemory at fmi2Instantiate and
 * released with its freeMemory at fmi2FreeInstance; this header's hgv_fmi2_base is its first member,
 * so that the shared functions can take any instance. No other allocation, no stdio, no globals: two
 * instances share nothing.
 */
#ifndef HGV_FMI2_COMMON_H
#define HGV_FMI2_COMMON_H

#include "fmi2Functions.h"

/* The modes of FMI 2.0's co-simulation state machine, as bits so that a function can name the set
 * of modes it may be called in. */
#define HGV_FMI2_INSTANTIATED 1
#define HGV_FMI2_INIT 2
#define HGV_FMI2_STEP 4
#define HGV_FMI2_TERMINATED 8
#define HGV_FMI2_ERROR 16
#define HGV_FMI2_ANY (HGV_FMI2_INSTANTIATED | HGV_FMI2_INIT | HGV_FMI2_STEP | HGV_FMI2_TERMINATED | HGV_FMI2_ERROR)

/* The log categories of both model descriptions, in this order (bit i of hgv_fmi2_base.categories). */
#define HGV_FMI2_LOG_EVENTS 0  /* "logEvents": a fault the FMU reports and rides through (held outputs) */
#define HGV_FMI2_LOG_WARNING 1 /* "logStatusWarning": a call that returns fmi2Warning */
#define HGV_FMI2_LOG_ERROR 2   /* "logStatusError": a call that returns fmi2Error (always logged) */
#define HGV_FMI2_NCATEGORIES 3

#define HGV_FMI2_NAME_MAX 64

typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackFreeMemory free_memory;
    fmi2ComponentEnvironment env;
    char name[HGV_FMI2_NAME_MAX]; /* the instance name, truncated */
    fmi2Boolean logging_on;
    unsigned categories; /* bit i: category i enabled while logging_on */
    int mode;            /* HGV_FMI2_* */
    fmi2Real time;       /* the current communication point [s] */
} hgv_fmi2_base;

/* fmi2Instantiate's shared part: checks the callbacks, the FMU type (co-simulation only) and the
 * GUID against expected_guid, allocates one zeroed instance of size bytes with allocateMemory and
 * fills its base (the first member); NULL, with the reason logged, when any check fails. */
void *hgv_fmi2_instantiate(fmi2String instance_name, fmi2Type fmu_type, fmi2String guid, const char *expected_guid,
                           const fmi2CallbackFunctions *functions, fmi2Boolean logging_on, size_t size);

/* 1 when category is enabled (errors: always). */
int hgv_fmi2_logs(const hgv_fmi2_base *b, int category);

/* Logs through the importer's logger when the category is enabled; the message is a printf format
 * the importer expands (the FMU formats nothing itself). */
#define HGV_FMI2_LOG(b, status, category, ...)                                                          \
    do {                                                                                                \
        if (hgv_fmi2_logs((b), (category))) {                                                           \
            (b)->logger((b)->env, (b)->name, (status), hgv_fmi2_category_name(category), __VA_ARGS__);  \
        }                                                                                               \
    } while (0)

const char *hgv_fmi2_category_name(int category);

/* 1 when the instance may take a call in its mode (mask of HGV_FMI2_* modes); else logs an error
 * naming the function and returns 0. */
int hgv_fmi2_allowed(hgv_fmi2_base *b, const char *function, int modes);

/* 1 when value reference vr is one of the n starting at base. */
int hgv_fmi2_in_block(fmi2ValueReference vr, fmi2ValueReference base, int n);

/* An FMU's Real behind a value reference of its instance, NULL for none; *kind: 1 an input, 2 a
 * parameter (fixed once the instance steps), 0 an output. */
typedef fmi2Real *(*hgv_fmi2_real_at)(void *instance, fmi2ValueReference vr, int *kind);

/* Logs that no variable of the function's type has value reference vr; returns fmi2Error. */
fmi2Status hgv_fmi2_unknown(hgv_fmi2_base *b, const char *function, fmi2ValueReference vr);

/* fmi2GetReal and fmi2SetReal of an instance whose first member is its hgv_fmi2_base, through its
 * real_at: a setter refuses an output, and a parameter once the instance steps, naming it. */
fmi2Status hgv_fmi2_get_real(void *instance, hgv_fmi2_real_at at, const fmi2ValueReference vr[], size_t nvr,
                             fmi2Real value[]);
fmi2Status hgv_fmi2_set_real(void *instance, hgv_fmi2_real_at at, const fmi2ValueReference vr[], size_t nvr,
                             const fmi2Real value[]);

#endif /* HGV_FMI2_COMMON_H */
