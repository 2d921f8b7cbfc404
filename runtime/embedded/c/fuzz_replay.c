/*
 * fuzz_replay.c - the fuzz target's corpus replayed without libFuzzer: each file named on the
 * command line is read and given to LLVMFuzzerTestOneInput (fuzz_step.c) once, so that a build
 * with gcc's --coverage measures what the corpus exercises in the wrapper and the generated code.
 *
 * usage: fuzz_replay FILE...      Exit status: 0, or 2 when a file cannot be read.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* the largest input the fuzzer is run with (-max_len=1024) */
enum { MAX_INPUT = 1024 };

int main(int argc, char **argv) {
    static uint8_t buf[MAX_INPUT];
    int i;
    for (i = 1; i < argc; ++i) {
        FILE *f = fopen(argv[i], "rb");
        size_t n;
        if (f == NULL) {
            fprintf(stderr, "fuzz_replay: cannot read %s\n", argv[i]);
            return 2;
        }
        n = fread(buf, 1, sizeof buf, f);
        (void)fclose(f);
        (void)LLVMFuzzerTestOneInput(buf, n);
    }
    printf("%d inputs replayed\n", argc - 1);
    return 0;
}
