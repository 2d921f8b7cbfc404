/*
 * pil_libm_host.h - a target build whose elementary functions return the host's results.
 *
 * Force-included (-include pil_libm_host.h -DPIL_LIBM_TABLE=\"FILE\") into a target build of the
 * golden replay, with FILE the host's recording of every call in call order (pil_libm_log.h:
 * "NAME R X [Y]" per line). Each call of sin, cos, tan, exp, log, pow, atan2, sqrt, fmod, floor
 * reads the next line and returns the host's R, after checking that the name and the arguments
 * are the host's, bit for bit. With every libm result the host's, a bit-exact replay shows that
 * the rest of the arithmetic is identical on the target; pil_libm_host_mismatches() counts the
 * calls whose arguments differed (0 in such a replay). No flight build uses it.
 */
#ifndef PIL_LIBM_HOST_H
#define PIL_LIBM_HOST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static inline long *pil_libm_host_count(void) {
    static long mismatches = 0;
    return &mismatches;
}

static inline long pil_libm_host_mismatches(void) { return *pil_libm_host_count(); }

static inline double pil_host_value(const char *name, double local, double x, double y, int binary) {
    static FILE *f = NULL;
    char line[256], got[16], r[64], a[64], b[64];
    int n;
    if (f == NULL) f = fopen(PIL_LIBM_TABLE, "r");
    if (f == NULL || fgets(line, sizeof line, f) == NULL) {
        ++*pil_libm_host_count();
        return local;
    }
    n = sscanf(line, "%15s %63s %63s %63s", got, r, a, b);
    if (strcmp(got, name) != 0 || n != 3 + binary || strtod(a, NULL) != x || (binary && strtod(b, NULL) != y)) {
        ++*pil_libm_host_count();
        return local;
    }
    return strtod(r, NULL);
}

#define sin(x) pil_host_value("sin", (sin)(x), (x), 0.0, 0)
#define cos(x) pil_host_value("cos", (cos)(x), (x), 0.0, 0)
#define tan(x) pil_host_value("tan", (tan)(x), (x), 0.0, 0)
#define exp(x) pil_host_value("exp", (exp)(x), (x), 0.0, 0)
#define log(x) pil_host_value("log", (log)(x), (x), 0.0, 0)
#define sqrt(x) pil_host_value("sqrt", (sqrt)(x), (x), 0.0, 0)
#define floor(x) pil_host_value("floor", (floor)(x), (x), 0.0, 0)
#define pow(x, y) pil_host_value("pow", (pow)((x), (y)), (x), (y), 1)
#define atan2(x, y) pil_host_value("atan2", (atan2)((x), (y)), (x), (y), 1)
#define fmod(x, y) pil_host_value("fmod", (fmod)((x), (y)), (x), (y), 1)

#endif /* PIL_LIBM_HOST_H */
