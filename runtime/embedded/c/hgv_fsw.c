/* hgv_fsw.c - the calling convention of hgv_fsw.h (no control law here; see that header). */
#include "hgv_fsw.h"

#include <stdint.h>
#include <string.h>

/* The finiteness tests below (v - v == v - v) and the generated range checks rely on IEEE NaN and
 * infinity; -ffast-math (or -ffinite-math-only) lets the compiler assume neither exists and removes
 * them, so such a build would let a NaN through unflagged. Refuse it. */
#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error "hgv_fsw.c must not be compiled with -ffast-math or -ffinite-math-only: its NaN/Inf checks would be removed"
#endif

/* "HGV1": the value of c->magic while an instance is initialised; c->magic_inv holds its complement,
 * so that no memory filled with one repeated byte passes as initialised. */
#define HGV_FSW_MAGIC 0x48475631UL

#if defined(__GNUC__)
#define HGV_FSW_API __attribute__((visibility("default")))
#else
#define HGV_FSW_API
#endif

static int is_finite(casadi_real v) {
    /* v - v is 0 for every finite v and NaN for NaN and ±inf; no libm needed */
    return (v - v) == (v - v);
}

static void copy(casadi_real *dst, const casadi_real *src, int n) {
    int i;
    for (i = 0; i < n; ++i) {
        dst[i] = src[i];
    }
}

/* FNV-1a over the parameter table in 32-bit words (memcpy: no aliasing of the doubles; a 4-byte
 * memcpy compiles to one load). A word at a time costs a quarter of the byte-wise form and still
 * changes with every bit of the table. */
static unsigned long param_checksum(const casadi_real *param) {
    const unsigned char *b = (const unsigned char *)param;
    unsigned long h = 2166136261UL;
    unsigned long i;
    uint32_t w;
    for (i = 0UL; (i + 4UL) <= ((unsigned long)sizeof(casadi_real) * (unsigned long)HGV_NCP); i += 4UL) {
        (void)memcpy(&w, &b[i], sizeof w);
        h = ((h ^ (unsigned long)w) * 16777619UL) & 0xFFFFFFFFUL;
    }
    return h;
}

static int is_initialised(const hgv_fsw_ctrl *c) {
    return (c->magic == HGV_FSW_MAGIC) && (c->magic_inv == (~HGV_FSW_MAGIC & 0xFFFFFFFFUL)) &&
           (c->checksum == param_checksum(c->param));
}

static void clear_status(hgv_fsw_status *st, int code) {
    st->code = code;
    st->param_code = 0;
    st->input_mask = 0UL;
    st->consecutive_faults = 0UL;
}

HGV_FSW_API unsigned long hgv_fsw_size(void) {
    return (unsigned long)sizeof(hgv_fsw_ctrl);
}

HGV_FSW_API int hgv_fsw_init(hgv_fsw_ctrl *c, const casadi_real param[HGV_NCP], const casadi_real attitude[3],
                             const casadi_real rates[3], hgv_fsw_status *st) {
    casadi_real code = 0.0;
    casadi_real mask = 0.0;
    casadi_real met[HGV_NPC];
    if (c != NULL) { /* any refused init, a NULL argument's included, leaves the instance uninitialised */
        c->magic = 0UL;
        c->magic_inv = 0UL;
    }
    if (st == NULL) {
        return HGV_FSW_ERR_NULL;
    }
    if ((c == NULL) || (param == NULL) || (attitude == NULL) || (rates == NULL)) {
        clear_status(st, HGV_FSW_ERR_NULL);
        return st->code;
    }
    clear_status(st, HGV_FSW_OK);
    c->arg[0] = attitude;
    c->arg[1] = rates;
    c->res[0] = &mask;
    if (hgv_init_check(c->arg, c->res, c->iw, c->w, 0) != 0) {
        st->code = HGV_FSW_ERR_INTERNAL;
        return st->code;
    }
    if (mask != 0.0) {
        st->code = HGV_FSW_ERR_INIT_INPUT;
        st->input_mask = (unsigned long)mask;
        return st->code;
    }
    c->arg[0] = param;
    c->res[0] = &code;
    c->res[1] = met;
    if (hgv_param_check(c->arg, c->res, c->iw, c->w, 0) != 0) {
        st->code = HGV_FSW_ERR_INTERNAL;
        return st->code;
    }
    if (code != 0.0) {
        st->code = HGV_FSW_ERR_PARAM;
        st->param_code = (int)code;
        return st->code;
    }
    copy(c->param, param, HGV_NCP);
    c->arg[0] = attitude;
    c->arg[1] = rates;
    c->res[0] = c->state;
    if (hgv_controller_init(c->arg, c->res, c->iw, c->w, 0) != 0) {
        st->code = HGV_FSW_ERR_INTERNAL;
        return st->code;
    }
    c->delta[0] = 0;
    c->delta[1] = 0;
    c->delta[2] = 0;
    c->consecutive_faults = 0UL;
    c->checksum = param_checksum(c->param);
    c->magic_inv = ~HGV_FSW_MAGIC & 0xFFFFFFFFUL;
    c->magic = HGV_FSW_MAGIC;
    return st->code;
}

static int hold(hgv_fsw_ctrl *c, casadi_real delta[3], hgv_fsw_status *st, int code) {
    copy(delta, c->delta, 3);
    c->consecutive_faults += 1UL;
    st->code = code;
    st->consecutive_faults = c->consecutive_faults;
    return code;
}

HGV_FSW_API int hgv_fsw_step(hgv_fsw_ctrl *c, const casadi_real attitude[3], const casadi_real rates[3],
                             const casadi_real flight[2], const casadi_real command[3], casadi_real delta[3],
                             casadi_real telemetry[HGV_NTELEMETRY], hgv_fsw_status *st) {
    casadi_real mask = 0.0;
    casadi_real out[3];
    int i;
    if (st == NULL) {
        return HGV_FSW_ERR_NULL;
    }
    clear_status(st, HGV_FSW_OK);
    if ((c == NULL) || (attitude == NULL) || (rates == NULL) || (flight == NULL) || (command == NULL) ||
        (delta == NULL)) {
        st->code = HGV_FSW_ERR_NULL;
        return st->code;
    }
    if (!is_initialised(c)) {
        st->code = HGV_FSW_ERR_NOT_INIT;
        return st->code;
    }
    c->arg[0] = attitude;
    c->arg[1] = rates;
    c->arg[2] = flight;
    c->arg[3] = command;
    c->res[0] = &mask;
    if (hgv_input_check(c->arg, c->res, c->iw, c->w, 0) != 0) {
        return hold(c, delta, st, HGV_FSW_ERR_INTERNAL);
    }
    if (mask != 0.0) {
        st->input_mask = (unsigned long)mask;
        return hold(c, delta, st, HGV_FSW_FAULT_INPUT);
    }
    c->arg[4] = c->state;
    c->arg[5] = c->param;
    c->res[0] = out;
    c->res[1] = c->next;
    c->res[2] = c->telemetry;
    if (hgv_controller_step(c->arg, c->res, c->iw, c->w, 0) != 0) {
        return hold(c, delta, st, HGV_FSW_ERR_INTERNAL);
    }
    for (i = 0; i < 3; ++i) {
        if (!is_finite(out[i])) {
            return hold(c, delta, st, HGV_FSW_FAULT_OUTPUT);
        }
    }
    for (i = 0; i < HGV_NCS; ++i) {
        if (!is_finite(c->next[i])) {
            return hold(c, delta, st, HGV_FSW_FAULT_OUTPUT);
        }
    }
    copy(c->state, c->next, HGV_NCS);
    copy(c->delta, out, 3);
    copy(delta, out, 3);
    if (telemetry != NULL) {
        copy(telemetry, c->telemetry, HGV_NTELEMETRY);
    }
    c->consecutive_faults = 0UL;
    return st->code;
}
