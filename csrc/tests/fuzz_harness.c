/* fuzz_harness.c: the fuzz harness (the executable fuzz_zener): a random-input harness
 * over every function of zener.h, one file per family of functions (fuzz_*.c),
 * built and run under ASan + UBSan by `make fuzz`.
 *
 *   fuzz_zener [seconds [seed [call]]]   (else FUZZ_SECONDS, FUZZ_SEED, FUZZ_CALL;
 *                                         60 s, a seed from the clock, every call)
 *
 * Inputs mix sane values with extremes (0, -0, +-inf, NaN, subnormals, 1e+-300, both
 * sides of every bound the checks have), every method and coordinate choice and
 * invalid ones, NULLs where they are allowed and where they are not, sizes 0, 1, a
 * few and many.  Step budgets are kept small so that every call is quick; a call
 * running longer than CALL_LIMIT_S is a hang.  After each call the contract of
 * zener.h is checked: statuses valid and consistent with the return code, amplitudes
 * NaN unless ok, counts within their budgets, sweeps bitwise the same for any thread
 * count and the same as one point solved alone.  The seed and call number of the
 * first broken invariant are printed with its inputs; the same seed replays the same
 * calls, and the call number runs that call alone (each call draws from a stream of
 * its own). */
#include <unistd.h>
#include <math.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include "fuzz.h"

#define DEFAULT_SECONDS 60.0
#define CALL_LIMIT_S 20           /* a call longer than this is a hang (under the sanitizers) */

/* The families, one row each (its enum value in fuzz.h): name, one call. */
static const struct {
    const char *name;
    void (*run)(rng *r);
} FAMILIES[N_FAMILIES] = {
    [F_CHECKS] = {"checks+defaults", fuzz_checks},
    [F_NAMES] = {"names", fuzz_names},
    [F_SOLVE] = {"zener_solve", fuzz_solve},
    [F_SWEEP] = {"zener_sweep", fuzz_sweep},
    [F_SEQUENTIAL] = {"zener_sweep_sequential", fuzz_sweep_sequential},
    [F_SIMULATE] = {"zener_simulate", fuzz_simulate},
    [F_SHOOT] = {"zener_shoot", fuzz_shoot},
    [F_SHOOT_MANY] = {"zener_shoot_many", fuzz_shoot_many},
    [F_CONTINUE] = {"zener_continue", fuzz_continue},
    [F_HB] = {"zener_hb_residual+solve", fuzz_hb},
    [F_HB_MANY] = {"zener_hb_solve_many", fuzz_hb_many},
    [F_HB_CONTINUE] = {"zener_hb_continue", fuzz_hb_continue},
    [F_HB_FOLD] = {"zener_hb_fold_continue", fuzz_hb_fold},
    [F_ENSEMBLE] = {"zener_ensemble", fuzz_ensemble},
};

const char *fuzz_family_name(int family)
{
    return (family >= 0 && family < N_FAMILIES) ? FAMILIES[family].name : "?";
}

harness H;
static volatile sig_atomic_t running_family = -1;

static void watchdog(int sig)
{
    (void)sig;
    char msg[200];
    const int n = snprintf(msg, sizeof msg,
                           "fuzz_zener: HANG: call %ld (%s) ran over %d s; replay with seed %llu\n",
                           H.call, fuzz_family_name(running_family),
                           CALL_LIMIT_S, (unsigned long long)H.seed);
    if (n > 0)
        (void)!write(2, msg, (size_t)n);
    _exit(2);
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv)
{
    const char *sec = (argc > 1) ? argv[1] : getenv("FUZZ_SECONDS");
    const char *seed = (argc > 2) ? argv[2] : getenv("FUZZ_SEED");
    const char *only = (argc > 3) ? argv[3] : getenv("FUZZ_CALL");
    const long only_call = (only != NULL && *only) ? atol(only) : 0;
    const double seconds = (sec != NULL && *sec) ? atof(sec) : DEFAULT_SECONDS;
    H.seed = (seed != NULL && *seed) ? strtoull(seed, NULL, 0) : (uint64_t)time(NULL);
    printf("fuzz_zener: seed %llu, %.0f s\n", (unsigned long long)H.seed, seconds);
    fflush(stdout);
    signal(SIGALRM, watchdog);
    rng r = {H.seed, 0};
    const double start = now();
    while (now() - start < seconds && H.failures == 0) {
        const int family = below(&r, N_FAMILIES);
        rng call = {next(&r), 0};  /* each call its own stream, half of them tame */
        call.tame = chance(&call, 0.5);
        H.call++;
        if (only_call > 0 && H.call != only_call) {
            if (H.call > only_call)
                break;
            continue;
        }
        running_family = family;
        H.inputs[0] = '\0';
        H.rc = -1;
        alarm(CALL_LIMIT_S);
        const double t0 = now();
        FAMILIES[family].run(&call);
        const double dt = now() - t0;
        alarm(0);
        H.calls[family]++;
        if (dt > H.worst[family]) {
            H.worst[family] = dt;
            H.worst_call[family] = H.call;
        }
        if (H.rc >= 0)
            H.returned[family][status_valid(H.rc) ? H.rc : STATUS_LAST + 1]++;
    }
    long total = 0;
    double worst = 0.0;
    for (int f = 0; f < N_FAMILIES; f++) {
        printf("  %-24s %8ld calls, longest %.3f s (call %ld)", fuzz_family_name(f), H.calls[f], H.worst[f],
               H.worst_call[f]);
        for (int k = 0; k <= STATUS_LAST + 1; k++)
            if (H.returned[f][k] > 0)
                printf(", %s %ld", k <= STATUS_LAST ? zener_status_name(k) : "INVALID",
                       H.returned[f][k]);
        printf("\n");
        total += H.calls[f];
        worst = fmax(worst, H.worst[f]);
    }
    printf("fuzz_zener: %ld calls in %.0f s, longest %.3f s, %ld broken invariants\n", total,
           now() - start, worst, H.failures);
    return H.failures != 0;
}
