/*
 * fuzz_step.c - libFuzzer target: arbitrary bytes as the parameter table, the initial measurement
 * and the inputs of the hgv_fsw API.
 *
 * Layout of the data: byte 0 holds flags: bits 0-2 the number of parameter entries overwritten by
 * raw doubles, bit 3 "scale every real-valued entry of the default table by 2^((b - 128) / 64), one
 * byte b each" (factors in [1/4, 4), the window, the mode switch and the fal exponents kept: about
 * half of such tables pass the parameter check, so that the step itself is searched),
 * bit 4 "the initial attitude and rates are six raw doubles". Then those bytes, then
 * measurement/command entries (an index byte and a double each) for as many steps as the data
 * lasts.
 * The properties (a trap otherwise): no crash, no sanitizer report; an init that was refused makes
 * every step say NOT_INIT; after an accepted init a step returns OK or FAULT_INPUT only (an
 * accepted table with valid inputs never drives the law to a non-finite value: no FAULT_OUTPUT),
 * and every OK step's deflections are finite.
 * Build: clang -fsanitize=fuzzer,address,undefined (see `make fuzz`).
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "hgv_fsw.h"

static int finite(double v) { return (v - v) == (v - v); }

static double scale_of(uint8_t b) {
    /* 2^((b - 128) / 64) without libm: repeated multiplication by 2^(1/64) */
    static const double root = 1.0108892860517005; /* 2^(1/64) */
    double f = 1.0;
    int e = (int)b - 128, i;
    for (i = 0; i < (e < 0 ? -e : e); ++i) {
        f = e < 0 ? f / root : f * root;
    }
    return f;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static const double defaults[HGV_NCP] = HGV_CP_DEFAULTS;
    double param[HGV_NCP], in[11], delta[3], tel[HGV_NTELEMETRY];
    hgv_fsw_ctrl c;
    hgv_fsw_status st;
    size_t pos = 0, np;
    int init, code, i;
    uint8_t flags;
    if (size == 0) {
        return 0;
    }
    memcpy(param, defaults, sizeof param);
    flags = data[0];
    pos = 1;
    if ((flags & 8U) != 0U) {
        for (i = 0; i < HGV_NCP && pos < size; ++i, ++pos) {
            if (i != HGV_CP_WINDOW && i != HGV_CP_USE_NESO && i != HGV_CP_NESO1 + 2 && i != HGV_CP_NESO2 + 2) {
                param[i] = defaults[i] * scale_of(data[pos]);
            }
        }
    }
    np = (size_t)(flags % 8U);
    for (i = 0; i < (int)np && pos + 1 + sizeof(double) <= size; ++i, pos += 1 + sizeof(double)) {
        memcpy(&param[(size_t)data[pos] % HGV_NCP], data + pos + 1, sizeof(double));
    }
    in[0] = 1.0; in[1] = 0.0; in[2] = 0.2; in[3] = 0.0; in[4] = 0.0; in[5] = 0.0;
    in[6] = 50e3; in[7] = 5000.0; in[8] = -1.0; in[9] = 0.0; in[10] = 0.26;
    if ((flags & 16U) != 0U) {
        for (i = 0; i < 6 && pos + sizeof(double) <= size; ++i, pos += sizeof(double)) {
            memcpy(&in[i], data + pos, sizeof(double));
        }
    }
    init = hgv_fsw_init(&c, param, &in[0], &in[3], &st);
    while (pos + 1 + sizeof(double) <= size) {
        memcpy(&in[(size_t)data[pos] % 11], data + pos + 1, sizeof(double));
        pos += 1 + sizeof(double);
        delta[0] = delta[1] = delta[2] = 0.0;
        code = hgv_fsw_step(&c, &in[0], &in[3], &in[6], &in[8], delta, tel, &st);
        if (init != HGV_FSW_OK && code != HGV_FSW_ERR_NOT_INIT) {
            __builtin_trap();
        }
        if (init == HGV_FSW_OK && code != HGV_FSW_OK && code != HGV_FSW_FAULT_INPUT) {
            __builtin_trap();
        }
        if (code == HGV_FSW_OK) {
            for (i = 0; i < 3; ++i) {
                if (!finite(delta[i])) {
                    __builtin_trap();
                }
            }
        }
    }
    return 0;
}
