/*
 * fmi2_drive.c - a minimal FMI 2.0 master in C for one FMU's glue linked in (a test program, not
 * part of an FMU): built with -DHGV_DRIVE_CONTROLLER against hgv_controller_fmi2.c, or with
 * -DHGV_DRIVE_PLANT against hgv_plant_fmi2.c, both with hgv_fmi2_common.c and the generated C, and
 * run under AddressSanitizer and UndefinedBehaviorSanitizer by the tests.
 *
 * It walks the life cycle the FMUs promise (instantiate, initialise, steps, a refused call, a fault,
 * reset, a second initialisation, terminate, free, a second instance) and checks every status.
 * usage: fmi2_drive STEPS; exit status 0 when every call returned what it should, 1 otherwise (the
 * first surprise printed), the FMU's messages on stdout.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "hgv_fmi2_common.h"
#include "hgv_fmu_config.h"
#include "hgv_layout.h"

static long allocations, frees;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    va_list ap;
    (void)env;
    printf("[%s %d %s] ", name, (int)status, category);
    va_start(ap, message);
    vprintf(message, ap);
    va_end(ap);
    printf("\n");
}

static void *allocate(size_t n, size_t size) {
    ++allocations;
    return calloc(n, size);
}

static void release(void *p) {
    ++frees;
    free(p);
}

static int expect(const char *what, fmi2Status got, fmi2Status want) {
    if (got != want) {
        printf("FAIL: %s returned %d, expected %d\n", what, (int)got, (int)want);
        return 0;
    }
    return 1;
}

#if defined(HGV_DRIVE_CONTROLLER)
#define GUID HGV_FMU_CONTROLLER_GUID
#define NSET HGV_NINPUT
#define VR_SET HGV_FMU_C_VR_INPUT
#define VR_OUT HGV_FMU_C_VR_DELTA
#define STEP 0.02
static const fmi2Real start[HGV_NINPUT] = HGV_FMU_C_START_INPUT;
#elif defined(HGV_DRIVE_PLANT)
#define GUID HGV_FMU_PLANT_GUID
#define NSET (HGV_NU + HGV_ND)
#define VR_SET HGV_FMU_P_VR_INPUT
#define VR_OUT HGV_FMU_P_VR_STATE
#define STEP 0.02
static const fmi2Real start[HGV_NU + HGV_ND] = HGV_FMU_P_START_INPUT;
#else
#error "build with -DHGV_DRIVE_CONTROLLER or -DHGV_DRIVE_PLANT"
#endif

/* One instance from instantiation to its second initialisation's steps; 1 when all went as promised. */
static int life(const fmi2CallbackFunctions *cb, long steps, fmi2Real out[3]) {
    fmi2ValueReference vr[NSET], vout[3];
    fmi2Real in[NSET], bad;
    fmi2Component c;
    long k;
    int i, ok = 1;
    for (i = 0; i < NSET; ++i) {
        vr[i] = VR_SET + (fmi2ValueReference)i;
        in[i] = start[i];
    }
    for (i = 0; i < 3; ++i) {
        vout[i] = VR_OUT + (fmi2ValueReference)i;
    }
    if (fmi2Instantiate("x", fmi2CoSimulation, "{not this one}", "", cb, fmi2False, fmi2False) != 0) {
        printf("FAIL: a wrong GUID was accepted\n");
        return 0;
    }
    c = fmi2Instantiate("drive", fmi2CoSimulation, GUID, "", cb, fmi2False, fmi2True);
    if (c == 0) {
        printf("FAIL: fmi2Instantiate returned NULL\n");
        return 0;
    }
    ok &= expect("fmi2DoStep before initialisation", fmi2DoStep(c, 0.0, STEP, fmi2True), fmi2Error);
    ok &= expect("fmi2SetupExperiment", fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
    ok &= expect("fmi2EnterInitializationMode", fmi2EnterInitializationMode(c), fmi2OK);
    ok &= expect("fmi2ExitInitializationMode", fmi2ExitInitializationMode(c), fmi2OK);
    for (k = 0; k < steps; ++k) {
        ok &= expect("fmi2SetReal", fmi2SetReal(c, vr, NSET, in), fmi2OK);
        ok &= expect("fmi2DoStep", fmi2DoStep(c, (fmi2Real)k * STEP, STEP, fmi2True), fmi2OK);
    }
    bad = in[1];
    in[1] = strtod("nan", 0);
#if defined(HGV_DRIVE_CONTROLLER)
    ok &= expect("fmi2SetReal (NaN)", fmi2SetReal(c, vr, NSET, in), fmi2OK);
    ok &= expect("fmi2DoStep (NaN input)", fmi2DoStep(c, (fmi2Real)steps * STEP, STEP, fmi2True), fmi2Warning);
    in[1] = bad;
    ok &= expect("fmi2DoStep (wrong step)", fmi2DoStep(c, (fmi2Real)steps * STEP, STEP / 3, fmi2True), fmi2Error);
#else
    ok &= expect("fmi2SetReal (NaN)", fmi2SetReal(c, vr, NSET, in), fmi2OK);
    ok &= expect("fmi2DoStep (NaN input)", fmi2DoStep(c, (fmi2Real)steps * STEP, STEP, fmi2True), fmi2Error);
    in[1] = bad;
#endif
    ok &= expect("fmi2GetFMUstate", fmi2GetFMUstate(c, 0), fmi2Error);
    ok &= expect("fmi2Reset", fmi2Reset(c), fmi2OK);
    ok &= expect("fmi2EnterInitializationMode", fmi2EnterInitializationMode(c), fmi2OK);
    ok &= expect("fmi2ExitInitializationMode", fmi2ExitInitializationMode(c), fmi2OK);
    for (k = 0; k < steps; ++k) {
        ok &= expect("fmi2SetReal", fmi2SetReal(c, vr, NSET, in), fmi2OK);
        ok &= expect("fmi2DoStep", fmi2DoStep(c, (fmi2Real)k * STEP, STEP, fmi2True), fmi2OK);
    }
    ok &= expect("fmi2GetReal", fmi2GetReal(c, vout, 3, out), fmi2OK);
    ok &= expect("fmi2Terminate", fmi2Terminate(c), fmi2OK);
    ok &= expect("fmi2SetReal after terminate", fmi2SetReal(c, vr, NSET, in), fmi2Error);
    fmi2FreeInstance(c);
    return ok;
}

int main(int argc, char **argv) {
    fmi2CallbackFunctions cb = {logger, allocate, release, 0, 0};
    fmi2Real first[3], second[3];
    long steps = argc > 1 ? atol(argv[1]) : 100;
    int ok, i;
    ok = life(&cb, steps, first);
    ok &= life(&cb, steps, second); /* a second instance after the first was freed */
    for (i = 0; i < 3; ++i) {
        if (first[i] != second[i]) {
            printf("FAIL: the second instance's output %d differs: %.17g, %.17g\n", i, first[i], second[i]);
            ok = 0;
        }
    }
    if (allocations != 2 || frees != 2) {
        printf("FAIL: %ld allocations and %ld frees, expected 2 and 2\n", allocations, frees);
        ok = 0;
    }
    printf(ok ? "fmi2_drive: all calls as expected\n" : "fmi2_drive: FAILED\n");
    return ok ? 0 : 1;
}
