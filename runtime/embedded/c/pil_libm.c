/*
 * pil_libm.c - the elementary functions on recorded arguments: built for the host and for a
 * target, the two outputs compared line by line tell which function's results differ, and by how
 * much (pil_libm_log.h records the arguments the generated code passes).
 *
 * usage: pil_libm ARGUMENTS_FILE
 * Each input line is "NAME R0 X [Y]" (C99 %a; R0, the recording host's result, is skipped); each
 * output line "NAME R" with R = NAME(X [, Y]) in %a.
 * Exit status: 0 done, 1 a malformed line or an unknown name, 2 bad usage.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv) {
    FILE *f;
    char line[256], name[16], r0[64], a[64], b[64];
    double x, y, r;
    int n;
    long k = 0;

    if (argc != 2 || (f = fopen(argv[1], "r")) == NULL) {
        fprintf(stderr, "usage: pil_libm ARGUMENTS_FILE\n");
        return 2;
    }
    while (fgets(line, sizeof line, f) != NULL) {
        ++k;
        n = sscanf(line, "%15s %63s %63s %63s", name, r0, a, b) - 1;
        if (n < 2) {
            fprintf(stderr, "pil_libm: malformed line %ld\n", k);
            return 1;
        }
        x = strtod(a, NULL);
        y = n == 3 ? strtod(b, NULL) : 0.0;
        if (strcmp(name, "sin") == 0) r = sin(x);
        else if (strcmp(name, "cos") == 0) r = cos(x);
        else if (strcmp(name, "tan") == 0) r = tan(x);
        else if (strcmp(name, "exp") == 0) r = exp(x);
        else if (strcmp(name, "log") == 0) r = log(x);
        else if (strcmp(name, "sqrt") == 0) r = sqrt(x);
        else if (strcmp(name, "floor") == 0) r = floor(x);
        else if (strcmp(name, "pow") == 0 && n == 3) r = pow(x, y);
        else if (strcmp(name, "atan2") == 0 && n == 3) r = atan2(x, y);
        else if (strcmp(name, "fmod") == 0 && n == 3) r = fmod(x, y);
        else {
            fprintf(stderr, "pil_libm: unknown function '%s' on line %ld\n", name, k);
            return 1;
        }
        printf("%s %a\n", name, r);
    }
    fclose(f);
    return 0;
}
