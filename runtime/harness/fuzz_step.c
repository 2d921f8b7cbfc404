/*
 * fuzz_step.c - libFuzzer target: arbitrary bytes as parameters and inputs of the hgv_fsw API.
 *
 * The bytes are read as doubles: a parameter table (the defaults, with the leading entries
 * replaced by fuzz data) and then measurement/command vectors for as many steps as the data
 * lasts. The property: no crash, no sanitizer report, and every step's output is either finite
 * or flagged by a non-OK status (an init refused is fine; a step after it must say NOT_INIT).
 * Build: clang -fsanitize=fuzzer,address,undefined (see `make fuzz`).
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "hgv_fsw.h"

static int finite(double v) { return (v - v) == (v - v); }

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static const double defaults[HGV_NCP] = HGV_CP_DEFAULTS;
    double param[HGV_NCP], in[11], delta[3], tel[HGV_NTELEMETRY];
    hgv_fsw_ctrl c;
    hgv_fsw_status st;
    size_t pos = 0, np;
    int init, code, i;
    memcpy(param, defaults, sizeof param);
    /* the first byte says how many parameter entries the data overrides */
    np = size > 0 ? (size_t)(data[0] % 8) : 0;
    pos = size > 0 ? 1 : 0;
    for (i = 0; i < (int)np && pos + sizeof(double) <= size; ++i, pos += sizeof(double)) {
        size_t at = (size_t)data[pos % size] % HGV_NCP;
        memcpy(&param[at], data + pos, sizeof(double));
    }
    in[0] = 1.0; in[1] = 0.0; in[2] = 0.2; in[3] = 0.0; in[4] = 0.0; in[5] = 0.0;
    in[6] = 50e3; in[7] = 5000.0; in[8] = -1.0; in[9] = 0.0; in[10] = 0.26;
    init = hgv_fsw_init(&c, param, &in[0], &in[3], &st);
    while (pos + sizeof(double) <= size) {
        size_t at = (size_t)data[pos] % 11;
        memcpy(&in[at], data + pos, sizeof(double));
        pos += sizeof(double);
        delta[0] = delta[1] = delta[2] = 0.0;
        code = hgv_fsw_step(&c, &in[0], &in[3], &in[6], &in[8], delta, tel, &st);
        if (init != HGV_FSW_OK && code != HGV_FSW_ERR_NOT_INIT) {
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
