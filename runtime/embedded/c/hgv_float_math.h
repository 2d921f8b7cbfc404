/*
 * hgv_float_math.h - single-precision elementary functions for the single-precision build.
 *
 * With -Dcasadi_real=float the generated code still calls the double functions (sin, exp, ...),
 * so a processor with a single-precision FPU runs them in software double arithmetic. Force-include
 * this header (-include hgv_float_math.h) beside -Dcasadi_real=float to call sinf, expf, ... instead:
 * the controller then computes in float throughout. Its accuracy is stated by the float-vs-double
 * comparison of the single-precision SIL (docs: embedding). Not for the double build.
 */
#ifndef HGV_FLOAT_MATH_H
#define HGV_FLOAT_MATH_H

#include <math.h>

#define sin(x) sinf(x)
#define cos(x) cosf(x)
#define tan(x) tanf(x)
#define exp(x) expf(x)
#define log(x) logf(x)
#define sqrt(x) sqrtf(x)
#define floor(x) floorf(x)
#define fabs(x) fabsf(x)
#define pow(x, y) powf((x), (y))
#define atan2(x, y) atan2f((x), (y))
#define fmod(x, y) fmodf((x), (y))
#define fmin(x, y) fminf((x), (y))
#define fmax(x, y) fmaxf((x), (y))

#endif /* HGV_FLOAT_MATH_H */
