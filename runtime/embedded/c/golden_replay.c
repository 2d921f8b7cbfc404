/*
 * golden_replay.c - replays golden vectors through the hgv_fsw API and requires equality.
 *
 * usage: golden_replay GOLDEN_FILE
 * The file (written by `make golden`, generated/golden_nominal.txt) holds, whitespace-separated:
 *   a header line "# hgv golden <sha256 of hgv.c>", N, param[HGV_NCP], attitude0[3], rates0[3],
 *   then N rows of attitude[3] rates[3] flight[2] command[3] delta[3] status, then the final
 *   controller state[HGV_NCS].
 * Exit status: 0 every deflection, status and the final state equal (bit for bit); 1 a mismatch
 * (the first one is printed); 2 a malformed file.
 */
#include <stdio.h>
#include <string.h>

#include "hgv_fsw.h"

static int read_n(FILE *f, double *v, long n) {
    long i;
    for (i = 0; i < n; ++i) {
        if (fscanf(f, "%lf", &v[i]) != 1) {
            return 0;
        }
    }
    return 1;
}

int main(int argc, char **argv) {
    FILE *f;
    char header[256];
    double nd, param[HGV_NCP], a0[3], w0[3], row[15], delta[3], tel[HGV_NTELEMETRY], fin[HGV_NCS];
    long n, k, i;
    static hgv_fsw_ctrl ctrl;
    hgv_fsw_status st;

    if (argc != 2) {
        fprintf(stderr, "usage: %s GOLDEN_FILE\n", argv[0]);
        return 2;
    }
    f = fopen(argv[1], "r");
    if (f == NULL || fgets(header, sizeof header, f) == NULL || strncmp(header, "# hgv golden ", 13) != 0) {
        fprintf(stderr, "golden_replay: %s is not a golden file\n", argv[1]);
        return 2;
    }
    if (!read_n(f, &nd, 1) || !read_n(f, param, HGV_NCP) || !read_n(f, a0, 3) || !read_n(f, w0, 3)) {
        fprintf(stderr, "golden_replay: malformed header\n");
        return 2;
    }
    n = (long)nd;
    if (hgv_fsw_init(&ctrl, param, a0, w0, &st) != HGV_FSW_OK) {
        fprintf(stderr, "golden_replay: init refused the parameters (condition %d)\n", st.param_code);
        return 1;
    }
    for (k = 0; k < n; ++k) {
        if (!read_n(f, row, 15)) {
            fprintf(stderr, "golden_replay: file ends at step %ld of %ld\n", k, n);
            return 2;
        }
        hgv_fsw_step(&ctrl, &row[0], &row[3], &row[6], &row[8], delta, tel, &st);
        for (i = 0; i < 3; ++i) {
            if (delta[i] != row[11 + i]) {
                printf("mismatch at step %ld, delta[%ld]: %.17g, golden %.17g\n", k, i, delta[i], row[11 + i]);
                return 1;
            }
        }
        if ((double)st.code != row[14]) {
            printf("mismatch at step %ld: status %d, golden %.0f\n", k, st.code, row[14]);
            return 1;
        }
    }
    if (!read_n(f, fin, HGV_NCS)) {
        fprintf(stderr, "golden_replay: final state missing\n");
        return 2;
    }
    for (i = 0; i < HGV_NCS; ++i) {
        if (ctrl.state[i] != fin[i]) {
            printf("mismatch in the final state[%ld]: %.17g, golden %.17g\n", i, ctrl.state[i], fin[i]);
            return 1;
        }
    }
    fclose(f);
    printf("golden replay: %ld steps equal, final state equal\n", n);
    return 0;
}
