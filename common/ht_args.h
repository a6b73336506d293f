/* Options of the small positional-argument tools (benchmark and test helpers): --help prints the
 * usage on stdout and exits 0; an argument that looks like an option (-x, --xyz; not a negative
 * number) exits 2 with a message naming it. Header only: no library needed. */
#ifndef HT_ARGS_H
#define HT_ARGS_H
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* usage: the text after "usage: PROG " */
static inline void ht_args_positional(int argc, char **argv, const char *usage)
{
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            printf("usage: %s %s\n", argv[0], usage);
            exit(0);
        }
        if (strcmp(a, "--") == 0)
            return;
        if (a[0] == '-' && a[1] && !(a[1] >= '0' && a[1] <= '9') && a[1] != '.') {
            fprintf(stderr, "%s: error: unknown option '%s'\nusage: %s %s\n", argv[0], a, argv[0], usage);
            exit(2);
        }
    }
}
#endif
