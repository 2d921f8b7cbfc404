/*
 * sil.c - software in the loop, C only: the controller through the hgv_fsw API against the
 * generated plant (hgv_plant_step, HGV_PLANT_SUBSTEPS RK4 steps per period as the generated closed
 * loop takes, the deflection held).
 *
 * usage: sil INPUT OUTPUT.csv
 * INPUT holds whitespace-separated numbers (written by `python -m runtime sil-input`):
 *   N, x0[HGV_NX], param[HGV_NCP], p[HGV_NP], then N rows of command[3] Md[3].
 * OUTPUT gets one row per period start: t, the plant state, the deflections applied, the
 * wrapper's status code and consecutive-fault count, with 17 significant digits.
 * Built with -Dcasadi_real=float -fsingle-precision-constant it is the single-precision SIL.
 * Exit status: 0 ok, 1 bad usage or input, 2 init refused, 3 the plant left its model.
 */
#include <stdio.h>
#include <stdlib.h>

#include "harness_io.h"
#include "hgv_fsw.h"

int main(int argc, char **argv) {
    FILE *in, *out;
    casadi_real nd, x[HGV_NX], param[HGV_NCP], p[HGV_NP], cmd_md[6], delta[3], tel[HGV_NTELEMETRY];
    casadi_real flight[2], h, x_next[HGV_NX], ok;
    long n, k, i;
    int s;
    static hgv_fsw_ctrl ctrl;
    hgv_fsw_status st;
    const casadi_real *arg[hgv_plant_step_SZ_ARG];
    casadi_real *res[hgv_plant_step_SZ_RES];
    static casadi_int iw[hgv_plant_step_SZ_IW + 1];
    static casadi_real w[hgv_plant_step_SZ_W + 1];

    if (argc != 3) {
        fprintf(stderr, "usage: %s INPUT OUTPUT.csv\n", argv[0]);
        return 1;
    }
    in = fopen(argv[1], "r");
    if (in == NULL) {
        fprintf(stderr, "sil: cannot open %s\n", argv[1]);
        return 1;
    }
    if (!read_n(in, &nd, 1) || nd < 1 || !read_n(in, x, HGV_NX) || !read_n(in, param, HGV_NCP) ||
        !read_n(in, p, HGV_NP)) {
        fprintf(stderr, "sil: malformed header in %s\n", argv[1]);
        fclose(in);
        return 1;
    }
    n = (long)nd;
    if (hgv_fsw_init(&ctrl, param, &x[6], &x[9], &st) != HGV_FSW_OK) {
        fprintf(stderr, "sil: init refused the parameters: code %d, condition %d\n", st.code, st.param_code);
        fclose(in);
        return 2;
    }
    out = fopen(argv[2], "w");
    if (out == NULL) {
        fprintf(stderr, "sil: cannot write %s\n", argv[2]);
        fclose(in);
        return 1;
    }
    fprintf(out, "t_s");
    for (i = 0; i < HGV_NX; ++i) fprintf(out, ",x%ld", i);
    fprintf(out, ",delta_x,delta_y,delta_z,status,consecutive_faults\n");
    h = param[HGV_CP_PERIOD] / HGV_PLANT_SUBSTEPS;
    for (k = 0; k < n; ++k) {
        if (!read_n(in, cmd_md, 6)) {
            fprintf(stderr, "sil: input ends at period %ld of %ld\n", k, n);
            fclose(in);
            fclose(out);
            return 1;
        }
        flight[0] = x[0];
        flight[1] = x[1];
        hgv_fsw_step(&ctrl, &x[6], &x[9], flight, cmd_md, delta, tel, &st);
        fprintf(out, "%.17g", (double)k * (double)param[HGV_CP_PERIOD]);
        for (i = 0; i < HGV_NX; ++i) fprintf(out, ",%.17g", (double)x[i]);
        fprintf(out, ",%.17g,%.17g,%.17g,%d,%lu\n", (double)delta[0], (double)delta[1], (double)delta[2], st.code,
                st.consecutive_faults);
        for (s = 0; s < HGV_PLANT_SUBSTEPS; ++s) {
            arg[0] = x;
            arg[1] = delta;
            arg[2] = &cmd_md[3];
            arg[3] = p;
            arg[4] = &h;
            res[0] = x_next;
            res[1] = &ok;
            if (hgv_plant_step(arg, res, iw, w, 0) != 0 || ok != 1) {
                fprintf(stderr, "sil: the plant left its model at period %ld\n", k);
                fclose(in);
                fclose(out);
                return 3;
            }
            for (i = 0; i < HGV_NX; ++i) x[i] = x_next[i];
        }
    }
    fclose(in);
    fclose(out);
    return 0;
}
