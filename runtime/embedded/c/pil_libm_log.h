/*
 * pil_libm_log.h - records every elementary-function call of the generated code on the host.
 *
 * Force-included (gcc -include pil_libm_log.h -DPIL_LIBM_LOG=\"FILE\") into a host build of the
 * golden replay: each call of sin, cos, tan, exp, log, pow, atan2, sqrt, fmod, floor appends one
 * line "NAME R X [Y]" (C99 %a, exact: the host libm's result R, then the arguments) to FILE and
 * returns R. pil_libm.c evaluates the recorded arguments on the target and on the host, which
 * names the functions whose results differ; pil_libm_host.h feeds the recorded results, in call
 * order, to a target build, which shows whether anything but libm differs. No flight build uses it.
 */
#ifndef PIL_LIBM_LOG_H
#define PIL_LIBM_LOG_H

#include <math.h>
#include <stdio.h>

static inline FILE *pil_libm_log_file(void) {
    static FILE *f = NULL;
    if (f == NULL) f = fopen(PIL_LIBM_LOG, "w");
    return f;
}

static inline double pil_log1(const char *name, double (*fn)(double), double x) {
    double r = fn(x);
    fprintf(pil_libm_log_file(), "%s %a %a\n", name, r, x);
    return r;
}

static inline double pil_log2(const char *name, double (*fn)(double, double), double x, double y) {
    double r = fn(x, y);
    fprintf(pil_libm_log_file(), "%s %a %a %a\n", name, r, x, y);
    return r;
}

#define sin(x) pil_log1("sin", (sin), (x))
#define cos(x) pil_log1("cos", (cos), (x))
#define tan(x) pil_log1("tan", (tan), (x))
#define exp(x) pil_log1("exp", (exp), (x))
#define log(x) pil_log1("log", (log), (x))
#define sqrt(x) pil_log1("sqrt", (sqrt), (x))
#define floor(x) pil_log1("floor", (floor), (x))
#define pow(x, y) pil_log2("pow", (pow), (x), (y))
#define atan2(x, y) pil_log2("atan2", (atan2), (x), (y))
#define fmod(x, y) pil_log2("fmod", (fmod), (x), (y))

#endif /* PIL_LIBM_LOG_H */
