/* fuzz_sweep.c: the fuzz families of the sweeps, zener_sweep (bitwise the same for
 * any thread count and as one point alone) and zener_sweep_sequential. */
#include <math.h>

#include "fuzz.h"

/* The return code of a sweep against its points (n of them, all written); preset:
 * the cancel flag was raised before the call. */
static void check_sweep(int family, int rc, size_t n, const double *W, const zener_point *out,
                        const zener_settings *s, int valid, const zener_progress *progress,
                        int preset)
{
    EXPECT(rc == ZENER_OK || rc == ZENER_BAD_INPUT || rc == ZENER_CANCELLED ||
           rc == ZENER_NO_MEMORY);
    int cancelled = 0;
    for (size_t i = 0; i < n; i++) {
        check_point(family, &out[i], s, valid);
        cancelled |= (out[i].status == ZENER_CANCELLED);
        if (rc == ZENER_BAD_INPUT)
            EXPECT(out[i].status == ZENER_BAD_INPUT);
        if (rc == ZENER_OK)
            EXPECT(out[i].status != ZENER_CANCELLED && out[i].status != ZENER_NO_MEMORY);
        if (preset && rc != ZENER_BAD_INPUT)
            EXPECT(out[i].status == ZENER_CANCELLED);  /* not looked at */
        else if (W != NULL && !zener_omega_check(W[i]))
            EXPECT(out[i].status == ZENER_BAD_INPUT || out[i].status == ZENER_CANCELLED);
    }
    if (cancelled)
        EXPECT(rc == ZENER_CANCELLED || rc == ZENER_NO_MEMORY);
    if (progress != NULL && rc != ZENER_BAD_INPUT)
        EXPECT(progress->done == (long)n);
}

static size_t random_n(rng *r, zener_settings *s)
{
    if (chance(r, 0.05)) {
        s->max_steps = (s->max_steps > 0) ? 1 + s->max_steps % 8 : s->max_steps;
        return (size_t)(1 + below(r, MANY_POINTS));
    }
    const size_t n = (size_t)below(r, MAX_POINTS + 1);
    if (n > 1 && s->max_steps > 0)
        s->max_steps = 1 + s->max_steps / (long)n;
    return n;
}

static void sweep_call(rng *r, int sequential)
{
    const int family = sequential ? F_SEQUENTIAL : F_SWEEP;
    const zener_params p = random_params(r);
    zener_settings s = random_settings(r, POINT_STEPS);
    const size_t n = random_n(r, &s);
    static double W[MANY_POINTS];
    static zener_point out[MANY_POINTS], again[MANY_POINTS];
    for (size_t i = 0; i < n; i++)
        W[i] = (i > 0 && chance(r, 0.3)) ? W[i - 1] * log_uniform(r, 0.5, 2.0) : random_omega(r);
    double y[3];
    const double *y0 = random_y0(r, y);
    zener_progress pr;
    zener_progress *progress = random_progress(r, &pr);
    const int threads = random_threads(r);
    const double *Wp = (n > 0 && chance(r, 0.03)) ? NULL : W;
    if (chance(r, 0.02)) {  /* no output: refused, whatever n (also huge), nothing written */
        const size_t big = chance(r, 0.5) ? n : (size_t)-1;
        EXPECT((sequential ? zener_sweep_sequential(&p, &s, big, Wp, y0, NULL, progress)
                           : zener_sweep(&p, &s, big, Wp, y0, threads, NULL, progress)) ==
               ZENER_BAD_INPUT);
        return;
    }
    describe(&p, &s, n > 0 ? W[0] : NAN, y0);
    const int preset = (progress != NULL && progress->cancel);
    canceller c;
    canceller_start(r, &c, progress);
    const int rc = sequential ? zener_sweep_sequential(&p, &s, n, Wp, y0, out, progress)
                              : zener_sweep(&p, &s, n, Wp, y0, threads, out, progress);
    canceller_join(&c);
    H.rc = rc;
    const int valid = integration_inputs_valid(&p, &s) && (n == 0 || Wp != NULL) &&
                      (sequential || threads >= 0);
    check_sweep(family, rc, n, Wp, out, &s, valid, progress, preset);
    if (valid)
        EXPECT(rc != ZENER_BAD_INPUT);
    if (sequential || rc != ZENER_OK || progress != NULL || n == 0 || !chance(r, 0.2))
        return;
    /* bitwise the same on one thread, and point i the same as solved alone */
    EXPECT(zener_sweep(&p, &s, n, W, y0, 1, again, NULL) == ZENER_OK);
    int same = 1;
    for (size_t i = 0; i < n; i++)
        same &= same_bits(out[i].X, again[i].X) && same_bits(out[i].Z, again[i].Z) &&
                same_bits(out[i].X_h1, again[i].X_h1) && out[i].steps == again[i].steps &&
                out[i].status == again[i].status;
    EXPECT(same);
    const size_t i = (size_t)below(r, (int)n);
    zener_point alone;
    zener_solve(&p, &s, W[i], y0, &alone, NULL);
    EXPECT(same_bits(alone.X, out[i].X) && alone.steps == out[i].steps &&
           alone.status == out[i].status);
}

void fuzz_sweep(rng *r)
{
    sweep_call(r, 0);
}

void fuzz_sweep_sequential(rng *r)
{
    sweep_call(r, 1);
}
