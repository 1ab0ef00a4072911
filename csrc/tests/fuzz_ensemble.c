/* fuzz_ensemble.c: the fuzz family of zener_ensemble: its checks (settings, frequency,
 * phase, starts, NULLs), each start's fields against its status and the budgets, the
 * return code against the starts, and bitwise the same results on one thread. */
#include <math.h>

#include "fuzz.h"

#define MAX_STARTS 8
#define START_PERIODS 60  /* the periods of a start when valid: keeps a call quick */

/* A native stepper, any of the table's (zener_method_native). */
static int random_native(rng *r)
{
    int native[ZENER_AUTO], n = 0;
    for (int m = 0; m < ZENER_AUTO; m++)
        if (zener_method_native(m))
            native[n++] = m;
    return native[below(r, n)];
}

static zener_ensemble_settings random_ensemble(rng *r)
{
    zener_ensemble_settings s;
    zener_ensemble_settings_default(&s);
    if (chance(r, 0.5))  /* else the default's */
        s.method = valid_choice(r, 0.9) ? random_native(r)
                                        : (chance(r, 0.5) ? below(r, ZENER_AUTO + 1) : any_int(r));
    s.coordinates = valid_choice(r, 0.95) ? below(r, 2) : any_int(r);
    s.rtol = mostly(r, log_uniform(r, 1e-12, 0.01), 0.05);
    s.atol = mostly(r, log_uniform(r, 1e-14, 0.01), 0.05);
    s.max_periods = valid_choice(r, 0.95) ? 1 + below(r, START_PERIODS) : SPECIAL_LONG[below(r, 5)];
    if (s.max_periods > START_PERIODS)
        s.max_periods = START_PERIODS;
    s.max_period = valid_choice(r, 0.95) ? 1 + below(r, zener_ensemble_period_max())
                                         : SPECIAL_INT[below(r, 8)];
    s.recurrence_tol = mostly(r, log_uniform(r, 1e-14, 0.5), 0.05);
    s.confirm = valid_choice(r, 0.95) ? 1 + below(r, 5) : SPECIAL_INT[below(r, 8)];
    s.max_steps = valid_choice(r, 0.97) ? 1 + (long)log_uniform(r, 1.0, (double)POINT_STEPS)
                                        : SPECIAL_LONG[below(r, 5)];
    if (s.max_steps > POINT_STEPS)
        s.max_steps = POINT_STEPS;
    s.escape_factor = mostly(r, chance(r, 0.7) ? 2.0 : log_uniform(r, 1.0, 100.0), 0.05);
    return s;
}

static int ensemble_settings_valid(const zener_ensemble_settings *s)
{
    return zener_method_native(s->method) && s->coordinates >= 0 && s->coordinates <= 1 &&
           s->rtol > 0.0 && s->rtol <= zener_tolerance_max() && s->atol > 0.0 &&
           s->atol <= zener_tolerance_max() && s->max_periods >= 1 && s->max_period >= 1 &&
           s->max_period <= zener_ensemble_period_max() && s->recurrence_tol > 0.0 &&
           s->recurrence_tol < 1.0 && s->confirm >= 1 && s->max_steps >= 1 &&
           isfinite(s->escape_factor) && s->escape_factor > 1.0;
}

/* One start's fields against its status; orbit its max_period rows (NULL: not asked). */
static void check_start(int family, const zener_start *o, const double *orbit,
                        const zener_ensemble_settings *s)
{
    EXPECT(status_valid(o->status));
    EXPECT(o->steps >= 0 && o->periods >= 0);
    if (o->status == ZENER_BAD_INPUT || o->status == ZENER_CANCELLED)
        return;
    EXPECT(o->steps <= s->max_steps && o->periods <= s->max_periods);
    const int kept = (o->status == ZENER_OK || o->status == ZENER_UNSETTLED);
    EXPECT(kept == (isfinite(o->section[0]) && isfinite(o->section[1]) && isfinite(o->section[2])));
    EXPECT((o->status == ZENER_ESCAPED) == (isfinite(o->t_escape) && o->t_escape >= 0.0));
    EXPECT((o->status == ZENER_OK) == (o->period >= 1 && o->period <= s->max_period));
    EXPECT((o->status == ZENER_OK) == isfinite(o->t_settled));
    if (o->status == ZENER_OK)
        EXPECT(o->t_settled > 0.0 && o->periods >= o->period + s->confirm - 1);
    if (o->status == ZENER_UNSETTLED)
        EXPECT(o->periods == s->max_periods);
    if (o->status == ZENER_MAX_STEPS)
        EXPECT(o->steps == s->max_steps);
    EXPECT(o->status == ZENER_OK || o->status == ZENER_ESCAPED || o->status == ZENER_UNSETTLED ||
           o->status == ZENER_MAX_STEPS || o->status == ZENER_GSL_FAILED);
    for (int j = 0; orbit != NULL && j < s->max_period; j++)
        for (int i = 0; i < 3; i++)
            EXPECT(isfinite(orbit[3 * j + i]) == (o->status == ZENER_OK && j < o->period));
}

void fuzz_ensemble(rng *r)
{
    const int family = F_ENSEMBLE;
    const zener_params p = random_params(r);
    const zener_ensemble_settings s = random_ensemble(r);
    const double W = random_omega(r);
    const double phase = valid_choice(r, 0.95) ? 2.0 * M_PI * (uniform(r) - 0.5) * 4.0
                                               : any_double(r);
    const size_t n = (size_t)below(r, MAX_STARTS + 1);
    static double starts[3 * MAX_STARTS], orbit[3 * 32 * MAX_STARTS], again_orbit[3 * 32 * MAX_STARTS];
    static zener_start out[MAX_STARTS], again[MAX_STARTS];
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++)
            starts[3 * i + c] = valid_choice(r, 0.97)
                                    ? p.X0 * 4.0 * (uniform(r) - 0.5) * pow(fmin(W, 1e3), c)
                                    : any_double(r);
    zener_progress pr;
    zener_progress *progress = random_progress(r, &pr);
    const int threads = random_threads(r);
    double *orb = chance(r, 0.8) ? orbit : NULL;
    const double *st = (n > 0 && chance(r, 0.03)) ? NULL : starts;
    snprintf(H.inputs, sizeof H.inputs,
             "N=%.17g xi0=%.17g gamma=%.17g X0=%.17g W=%.17g phase=%.17g n=%zu method=%d "
             "rtol=%.3g atol=%.3g periods=%ld P=%d tol=%.3g confirm=%d steps=%ld",
             p.N, p.xi0, p.gamma, p.X0, W, phase, n, s.method, s.rtol, s.atol, s.max_periods,
             s.max_period, s.recurrence_tol, s.confirm, s.max_steps);
    if (chance(r, 0.02)) {  /* no output: refused, nothing written */
        EXPECT(zener_ensemble(&p, &s, W, phase, n, st, threads, NULL, orb, progress) ==
               ZENER_BAD_INPUT);
        return;
    }
    const int preset = (progress != NULL && progress->cancel);
    canceller c;
    canceller_start(r, &c, progress);
    const int rc = zener_ensemble(&p, &s, W, phase, n, st, threads, out, orb, progress);
    canceller_join(&c);
    H.rc = rc;
    const int valid = zener_params_check(&p) == ZENER_OK && ensemble_settings_valid(&s) &&
                      zener_omega_check(W) && isfinite(phase) && isfinite(phase / W) &&
                      (n == 0 || st != NULL) && threads >= 0;
    EXPECT(rc == ZENER_OK || rc == ZENER_BAD_INPUT || rc == ZENER_CANCELLED);
    EXPECT((rc == ZENER_BAD_INPUT) == !valid);
    EXPECT(zener_ensemble_settings_check(&s) == (ensemble_settings_valid(&s) ? ZENER_OK
                                                                             : ZENER_BAD_INPUT));
    int cancelled = 0;
    for (size_t i = 0; i < n; i++) {
        if (rc == ZENER_BAD_INPUT) {
            EXPECT(out[i].status == ZENER_BAD_INPUT);
            continue;
        }
        check_start(family, &out[i], orb != NULL ? &orb[3 * (size_t)s.max_period * i] : NULL, &s);
        cancelled |= out[i].status == ZENER_CANCELLED;
        const int finite = isfinite(st[3 * i]) && isfinite(st[3 * i + 1]) && isfinite(st[3 * i + 2]);
        if (preset)
            EXPECT(out[i].status == ZENER_CANCELLED);
        else if (!finite)
            EXPECT(out[i].status == ZENER_BAD_INPUT || out[i].status == ZENER_CANCELLED);
        else
            EXPECT(out[i].status != ZENER_BAD_INPUT);
    }
    EXPECT(cancelled == (rc == ZENER_CANCELLED));
    if (progress != NULL && rc != ZENER_BAD_INPUT)
        EXPECT(progress->done == (long)n);
    if (rc != ZENER_OK || progress != NULL || n == 0 || !chance(r, 0.3))
        return;
    /* bitwise the same on one thread */
    EXPECT(zener_ensemble(&p, &s, W, phase, n, st, 1, again, orb ? again_orbit : NULL, NULL) ==
           ZENER_OK);
    int same = 1;
    for (size_t i = 0; i < n; i++) {
        same &= out[i].status == again[i].status && out[i].steps == again[i].steps &&
                out[i].period == again[i].period && out[i].periods == again[i].periods &&
                same_bits(out[i].t_escape, again[i].t_escape) &&
                same_bits(out[i].t_settled, again[i].t_settled);
        for (int c2 = 0; c2 < 3; c2++)
            same &= same_bits(out[i].section[c2], again[i].section[c2]);
    }
    for (size_t i = 0; orb != NULL && i < 3 * (size_t)s.max_period * n; i++)
        same &= same_bits(orbit[i], again_orbit[i]);
    EXPECT(same);
    /* and start i the same run alone */
    const size_t i = (size_t)below(r, (int)n);
    zener_start alone;
    EXPECT(zener_ensemble(&p, &s, W, phase, 1, &st[3 * i], 1, &alone, NULL, NULL) == ZENER_OK);
    EXPECT(alone.status == out[i].status && alone.steps == out[i].steps &&
           same_bits(alone.section[0], out[i].section[0]) &&
           same_bits(alone.t_escape, out[i].t_escape));
}
