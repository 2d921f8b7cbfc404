/*
 * harness_io.h - reading whitespace-separated numbers for the harness programs (not flight code).
 *
 * The case and golden files hold numbers in repr precision; each is read as double and rounded
 * to casadi_real (double, or float in the single-precision builds).
 */
#ifndef HGV_HARNESS_IO_H
#define HGV_HARNESS_IO_H

#include <stdio.h>

#include "hgv.h"

/* Reads n numbers into v; 0 when the file ends or holds something else first. */
static int read_n(FILE *f, casadi_real *v, long n) {
    long i;
    double d;
    for (i = 0; i < n; ++i) {
        if (fscanf(f, "%lf", &d) != 1) {
            return 0;
        }
        v[i] = (casadi_real)d;
    }
    return 1;
}

#endif /* HGV_HARNESS_IO_H */
