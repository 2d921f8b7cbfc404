/* empty.c - the baseline of footprint.c: the C start-up code alone, built with the same flags. */
int main(void) {
    return 0;
}
