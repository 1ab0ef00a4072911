/* harness.h: what the C tests share: CHECK and its counters, the paper's isolator,
 * a short run.  Each family (test_<family>.c) is an executable and a ctest test of
 * its own, so the counters are per family. */
#ifndef ZENER_TESTS_HARNESS_H
#define ZENER_TESTS_HARNESS_H

#include <stdio.h>

#include "zener.h"

static int passed = 0, failed = 0;

#define CHECK(cond)                                                          \
    do {                                                                     \
        if (cond) {                                                          \
            passed++;                                                        \
        } else {                                                             \
            failed++;                                                        \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
        }                                                                    \
    } while (0)

/* A copy of base with one field changed to value must be rejected by check. */
#define REJECTED(type, check, base, field, value)      \
    do {                                                 \
        type bad_ = (base);                              \
        bad_.field = (value);                            \
        CHECK(check(&bad_) == ZENER_BAD_INPUT);          \
    } while (0)

/* Fig. 18 (a)'s isolator (unused in some families) */
static const zener_params PAPER __attribute__((unused)) = {3.0, 0.1, -0.1, 1.0};

static inline zener_settings short_run(void)
{
    zener_settings s;
    zener_settings_default(&s);
    s.t_end = 60.0;
    s.window = 0.5;
    return s;
}

/* The family's summary line; main's return value (0 when every check passed). */
static inline int harness_report(const char *family)
{
    printf("%s: %d passed, %d failed\n", family, passed, failed);
    return failed != 0;
}

#endif
