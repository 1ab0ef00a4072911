/* fuzz_zener.c: a random-input harness over every function of zener.h, built and
 * run under ASan + UBSan by `make fuzz`.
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
#include <float.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "zener.h"

#define DEFAULT_SECONDS 60.0
#define CALL_LIMIT_S 20           /* a call longer than this is a hang (under the sanitizers) */
#define MAX_POINTS 8              /* points of an ordinary sweep */
#define MANY_POINTS 300           /* "many": with a budget of a few steps each */
#define MAX_SAMPLES 64
#define POINT_STEPS 20000         /* step budget of one point, per point of a sweep divided by n */
#define PERIOD_STEPS 2000         /* step budget of one period map */
#define BRANCH_POINTS 6
#define BRANCH_SPECIAL 3
#define STATUS_LAST ZENER_UNRESOLVED

/* ---- random numbers (splitmix64) ---- */

typedef struct {
    uint64_t s;
    int tame;  /* a call with valid inputs only, for the invariants of real work */
} rng;

static uint64_t next(rng *r)
{
    uint64_t z = (r->s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static double uniform(rng *r)  /* [0, 1) */
{
    return (next(r) >> 11) * 0x1.0p-53;
}

static int below(rng *r, int n)  /* 0 .. n - 1 */
{
    return (int)(next(r) % (uint64_t)n);
}

static int chance(rng *r, double p)
{
    return uniform(r) < p;
}

/* The valid choice with probability p, always in a tame call. */
static int valid_choice(rng *r, double p)
{
    return r->tame || chance(r, p);
}

static double log_uniform(rng *r, double lo, double hi)
{
    return lo * pow(hi / lo, uniform(r));
}

static const double SPECIAL[] = {0.0, -0.0, 1.0, -1.0, NAN, INFINITY, -INFINITY, DBL_MIN,
                                 DBL_MAX, DBL_TRUE_MIN, 1e-300, 1e300, DBL_EPSILON, 0.5, 2.0,
                                 -1e-300, 1e8, 1e-2};
#define N_SPECIAL ((int)(sizeof SPECIAL / sizeof SPECIAL[0]))

/* Anything a double can be: special values, any magnitude and sign, small numbers. */
static double any_double(rng *r)
{
    switch (below(r, 3)) {
    case 0: return SPECIAL[below(r, N_SPECIAL)];
    case 1: return (chance(r, 0.5) ? -1.0 : 1.0) * log_uniform(r, 1e-320, 1e308);
    default: return 20.0 * uniform(r) - 10.0;
    }
}

/* Mostly the valid value given, sometimes anything. */
static double mostly(rng *r, double valid, double p_wild)
{
    return valid_choice(r, 1.0 - p_wild) ? valid : any_double(r);
}

static const int SPECIAL_INT[] = {0, -1, 1, INT_MAX, INT_MIN, 7, 8, 2};
static const long SPECIAL_LONG[] = {0, -1, 1, LONG_MAX, LONG_MIN};

static int any_int(rng *r)
{
    return chance(r, 0.5) ? SPECIAL_INT[below(r, 8)] : (int)(next(r) & 0xffffffffu);
}

/* ---- the harness's own state: counts, the call being run, the first failure ---- */

enum { F_CHECKS, F_NAMES, F_SOLVE, F_SWEEP, F_SEQUENTIAL, F_SIMULATE, F_SHOOT, F_SHOOT_MANY,
       F_CONTINUE, F_HB, F_HB_CONTINUE, F_HB_FOLD, N_FAMILIES };
static const char *const FAMILY[N_FAMILIES] = {
    "checks+defaults", "names", "zener_solve", "zener_sweep", "zener_sweep_sequential",
    "zener_simulate", "zener_shoot", "zener_shoot_many", "zener_continue",
    "zener_hb_residual+solve", "zener_hb_continue", "zener_hb_fold_continue"};

typedef struct {
    uint64_t seed;
    long call;                    /* number of the call running */
    long calls[N_FAMILIES];
    double worst[N_FAMILIES];     /* longest call, seconds */
    long worst_call[N_FAMILIES];
    long returned[N_FAMILIES][STATUS_LAST + 2];  /* return codes; the last: invalid */
    int rc;                       /* the return code of the call running (-1: none) */
    long failures;
    char inputs[1024];            /* what the call running was given, for the report */
} harness;

static harness H;                 /* read by the watchdog's signal handler */
static volatile sig_atomic_t running_family = -1;

static void watchdog(int sig)
{
    (void)sig;
    char msg[200];
    const int n = snprintf(msg, sizeof msg,
                           "fuzz_zener: HANG: call %ld (%s) ran over %d s; replay with seed %llu\n",
                           H.call, running_family >= 0 ? FAMILY[running_family] : "?",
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

#define EXPECT(cond)                                                                   \
    do {                                                                               \
        if (!(cond)) {                                                                 \
            H.failures++;                                                              \
            fprintf(stderr, "fuzz_zener: call %ld (%s), seed %llu: %s:%d: broken: %s\n", \
                    H.call, FAMILY[family], (unsigned long long)H.seed, __FILE__,       \
                    __LINE__, #cond);                                                  \
            fprintf(stderr, "  inputs: %s\n", H.inputs);                               \
        }                                                                              \
    } while (0)

static int status_valid(int s)
{
    return s >= ZENER_OK && s <= STATUS_LAST;
}

static int same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

/* ---- random inputs, and their description for a report ---- */

static void describe(const zener_params *p, const zener_settings *s, double W, const double *y0)
{
    int n = snprintf(H.inputs, sizeof H.inputs, "Omega %a", W);
    if (p != NULL)
        n += snprintf(H.inputs + n, sizeof H.inputs - n, "; params %a %a %a %a", p->N, p->xi0,
                      p->gamma, p->X0);
    if (s != NULL)
        n += snprintf(H.inputs + n, sizeof H.inputs - n,
                      "; t_end %a window %a method %d rtol %a atol %a h0 %a max_steps %ld "
                      "escape %a coordinates %d settle %a",
                      s->t_end, s->window, s->method, s->rtol, s->atol, s->h0, s->max_steps,
                      s->escape_factor, s->coordinates, s->settle_tol);
    if (y0 != NULL)
        snprintf(H.inputs + n, sizeof H.inputs - n, "; y0 %a %a %a", y0[0], y0[1], y0[2]);
}

static void describe_periodic(const zener_params *p, const zener_periodic_settings *s, double W,
                              const double *y0)
{
    describe(p, NULL, W, y0);
    const size_t n = strlen(H.inputs);
    snprintf(H.inputs + n, sizeof H.inputs - n,
             "; method %d rtol %a atol %a tol %a max_iter %d halvings %d steps_per_period %d "
             "max_steps %ld escape %a coordinates %d",
             s->method, s->rtol, s->atol, s->tol, s->max_iter, s->max_halvings,
             s->steps_per_period, s->max_steps, s->escape_factor, s->coordinates);
}

static zener_params random_params(rng *r)
{
    zener_params p = {log_uniform(r, 1e-2, 1e2), log_uniform(r, 1e-3, 10.0), 0.0,
                      log_uniform(r, 1e-2, 10.0)};
    switch (below(r, 4)) {
    case 0: p.gamma = 0.0; break;
    case 1: p.gamma = 2.0 * uniform(r) - 1.0; break;
    case 2: p.gamma = -log_uniform(r, 1e-6, 10.0); break;
    default: p.gamma = (chance(r, 0.5) ? -1 : 1) * log_uniform(r, 1e-300, 1e300); break;
    }
    p.N = mostly(r, p.N, 0.05);
    p.xi0 = mostly(r, p.xi0, 0.05);
    p.gamma = mostly(r, p.gamma, 0.03);
    p.X0 = mostly(r, p.X0, 0.05);
    return p;
}

static double random_omega(rng *r)
{
    const double W_max = zener_omega_max();
    switch (r->tame ? 2 + below(r, 6) : below(r, 8)) {
    case 0: return any_double(r);
    case 1: return chance(r, 0.5) ? W_max : nextafter(W_max, INFINITY);
    case 2: return log_uniform(r, 1e4, W_max);
    case 3: return log_uniform(r, 1e-300, 1e-2);
    default: return log_uniform(r, 0.05, 200.0);
    }
}

/* steps: the step budget when the settings are valid */
static zener_settings random_settings(rng *r, long steps)
{
    zener_settings s;
    zener_settings_default(&s);
    s.t_end = valid_choice(r, 0.9) ? log_uniform(r, 1e-3, 1e3) : any_double(r);
    switch (r->tame ? 3 + below(r, 3) : below(r, 6)) {
    case 0: s.window = 1.0; break;
    case 1: s.window = log_uniform(r, 1e-18, 1e-9); break;
    case 2: s.window = any_double(r); break;
    default: s.window = uniform(r); break;
    }
    s.method = valid_choice(r, 0.95) ? below(r, ZENER_AUTO + 1) : any_int(r);
    s.coordinates = valid_choice(r, 0.95) ? below(r, 2) : any_int(r);
    s.rtol = mostly(r, log_uniform(r, 1e-13, 0.02), 0.05);
    s.atol = mostly(r, log_uniform(r, 1e-15, 0.02), 0.05);
    s.h0 = chance(r, 0.5) ? 0.0 : mostly(r, log_uniform(r, 1e-300, 1e3), 0.1);
    s.max_steps = valid_choice(r, 0.97) ? 1 + (long)log_uniform(r, 1.0, (double)steps)
                                  : SPECIAL_LONG[below(r, 5)];
    if (s.max_steps > steps)
        s.max_steps = steps;  /* LONG_MAX: the budget is what keeps a call quick */
    s.escape_factor = mostly(r, chance(r, 0.7) ? 2.0 : log_uniform(r, 1.0, 100.0), 0.05);
    s.settle_tol = chance(r, 0.7) ? 0.0 : mostly(r, log_uniform(r, 1e-12, 1.0), 0.1);
    return s;
}

static zener_periodic_settings random_periodic(rng *r, long steps)
{
    zener_periodic_settings s;
    zener_periodic_settings_default(&s);
    /* mostly explicit (the periodic solvers refuse the others) */
    s.method = valid_choice(r, 0.95) ? below(r, chance(r, 0.9) ? ZENER_RK2 + 1 : ZENER_MSBDF + 1)
                                     : any_int(r);
    s.coordinates = valid_choice(r, 0.95) ? below(r, 2) : any_int(r);
    s.rtol = mostly(r, log_uniform(r, 1e-12, 0.02), 0.05);
    s.atol = mostly(r, log_uniform(r, 1e-13, 0.02), 0.05);
    s.tol = mostly(r, log_uniform(r, 1e-12, 1e-2), 0.05);
    s.max_iter = valid_choice(r, 0.95) ? 1 + below(r, 5) : SPECIAL_INT[below(r, 3)];  /* 0, -1, 1 */
    s.max_halvings = valid_choice(r, 0.9) ? below(r, 5) : SPECIAL_INT[below(r, 5)];
    s.steps_per_period = valid_choice(r, 0.9) ? 8 + below(r, 120) : any_int(r);
    s.max_steps = valid_choice(r, 0.97) ? 1 + (long)log_uniform(r, 1.0, (double)steps)
                                  : SPECIAL_LONG[below(r, 5)];
    if (s.max_steps > steps)
        s.max_steps = steps;
    s.escape_factor = mostly(r, 2.0, 0.05);
    return s;
}

static const double *random_y0(rng *r, double y[3])
{
    if (chance(r, 0.5))
        return NULL;
    for (int i = 0; i < 3; i++)
        y[i] = valid_choice(r, 0.9) ? 4.0 * uniform(r) - 2.0 : any_double(r);
    return y;
}

static zener_progress *random_progress(rng *r, zener_progress *pr)
{
    if (chance(r, 0.4))
        return NULL;
    pr->done = 0;
    pr->cancel = chance(r, 0.1);
    return pr;
}

/* A cancel raised from another thread while the call runs. */
typedef struct {
    pthread_t id;
    zener_progress *progress;
    long delay_ns;
    int started;
} canceller;

static void *cancel_later(void *arg)
{
    const canceller *c = arg;
    const struct timespec d = {0, c->delay_ns};
    nanosleep(&d, NULL);
    __atomic_store_n(&c->progress->cancel, 1, __ATOMIC_RELAXED);
    return NULL;
}

/* Sometimes starts a canceller on progress (when not NULL and not cancelled already). */
static void canceller_start(rng *r, canceller *c, zener_progress *progress)
{
    c->progress = progress;
    c->delay_ns = (long)(below(r, 2000) * 1000L);
    c->started = progress != NULL && !progress->cancel && chance(r, 0.2) &&
                 pthread_create(&c->id, NULL, cancel_later, c) == 0;
}

static void canceller_join(canceller *c)
{
    if (c->started)
        pthread_join(c->id, NULL);
}

static int random_threads(rng *r)
{
    return valid_choice(r, 0.9) ? below(r, 4) : SPECIAL_INT[below(r, 5)];
}

/* ---- invariants ---- */

static int integration_inputs_valid(const zener_params *p, const zener_settings *s)
{
    return zener_params_check(p) == ZENER_OK && zener_settings_check(s) == ZENER_OK;
}

/* One point's fields against its status. */
static void check_point(int family, const zener_point *o, const zener_settings *s, int valid)
{
    EXPECT(status_valid(o->status));
    if (o->status == ZENER_OK) {
        EXPECT(isfinite(o->X) && isfinite(o->Z) && o->Z >= 0.0);
        EXPECT(o->X >= 100.0 * s->atol);
        EXPECT(isfinite(o->periods) && o->periods >= 0.0);  /* 0: Omega ~ 1e-323 */
        EXPECT(!isnan(o->settling));
        EXPECT(isnan(o->X_h1) == isnan(o->beta_h1));
        EXPECT(o->steps >= 1 && o->steps <= s->max_steps);
        EXPECT(s->settle_tol > 0.0 || isnan(o->t_settled));
        EXPECT(isnan(o->t_settled) || (o->t_settled >= 0.0 && o->t_settled <= s->t_end));
    } else {
        EXPECT(isnan(o->X) && isnan(o->Z) && isnan(o->X_h1) && isnan(o->beta_h1) &&
               isnan(o->settling) && isnan(o->t_settled));
        EXPECT(o->steps >= 0);
        if (valid)
            EXPECT(o->steps <= s->max_steps);
    }
    if (o->status == ZENER_BAD_INPUT)
        EXPECT(o->steps == 0);
}

static void check_orbit(int family, const zener_orbit *o, const zener_periodic_settings *s)
{
    EXPECT(status_valid(o->status));
    EXPECT(o->iterations >= 0 && o->steps >= 0);
    if (o->status == ZENER_OK) {
        EXPECT(isfinite(o->X) && isfinite(o->Z) && o->X >= 0.0 && o->Z >= 0.0);
        EXPECT(o->iterations >= 1 && o->iterations <= s->max_iter);
        EXPECT(o->residual <= s->tol);
        EXPECT(o->stable == 0 || o->stable == 1);
        for (int i = 0; i < 3; i++)  /* y0 in length units: inf when X0 ~ 1e300 */
            EXPECT(!isnan(o->y0[i]) && isfinite(o->mu_re[i]) && isfinite(o->mu_im[i]));
    } else if (o->status != ZENER_NOT_CONVERGED) {
        EXPECT(isnan(o->X) && isnan(o->Z) && isnan(o->X_h[0]) && isnan(o->mu_re[0]));
        EXPECT(o->stable == 0);
    }
}

/* ---- one call of each family ---- */

static void fuzz_checks(rng *r)
{
    const int family = F_CHECKS;
    zener_settings s;
    zener_settings_default(&s);
    EXPECT(zener_settings_check(&s) == ZENER_OK);
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    EXPECT(zener_periodic_settings_check(&ps) == ZENER_OK);
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    EXPECT(zener_continuation_settings_check(&cs) == ZENER_OK);
    EXPECT(zener_params_check(NULL) == ZENER_BAD_INPUT &&
           zener_settings_check(NULL) == ZENER_BAD_INPUT &&
           zener_periodic_settings_check(NULL) == ZENER_BAD_INPUT &&
           zener_continuation_settings_check(NULL) == ZENER_BAD_INPUT);

    const zener_params p = random_params(r);
    const int params_ok = isfinite(p.N) && p.N > 0.0 && isfinite(p.xi0) && p.xi0 > 0.0 &&
                          isfinite(p.gamma) && isfinite(p.X0) && p.X0 > 0.0;
    EXPECT(zener_params_check(&p) == (params_ok ? ZENER_OK : ZENER_BAD_INPUT));

    const double W = random_omega(r), W_max = zener_omega_max();
    EXPECT(W_max == 1e8 && zener_tolerance_max() == 1e-2);
    EXPECT(zener_omega_check(W) == (isfinite(W) && W > 0.0 && W <= W_max));

    s = random_settings(r, POINT_STEPS);
    const int rc = zener_settings_check(&s);
    EXPECT(rc == ZENER_OK || rc == ZENER_BAD_INPUT);
    if (rc == ZENER_OK)
        EXPECT(zener_window_check(s.t_end, s.window) && s.rtol <= zener_tolerance_max() &&
               s.atol <= zener_tolerance_max() && zener_method_name(s.method) != NULL &&
               zener_coordinates_name(s.coordinates) != NULL && s.max_steps > 0);
    if (!zener_window_check(s.t_end, s.window))
        EXPECT(rc == ZENER_BAD_INPUT);
    const double t_end = any_double(r), window = any_double(r);
    if (zener_window_check(t_end, window))
        EXPECT(isfinite(t_end) && t_end > 0.0 && window > 0.0 && window <= 1.0);

    ps = random_periodic(r, PERIOD_STEPS);
    const int prc = zener_periodic_settings_check(&ps);
    EXPECT(prc == ZENER_OK || prc == ZENER_BAD_INPUT);
    if (prc == ZENER_OK)
        EXPECT(ps.steps_per_period >= 8 && ps.max_iter > 0 && ps.max_steps > 0 &&
               ps.rtol <= zener_tolerance_max() && zener_method_explicit(ps.method));

    cs.Omega_min = random_omega(r);
    cs.Omega_max = chance(r, 0.8) ? cs.Omega_min * log_uniform(r, 1.0, 1e3) : random_omega(r);
    cs.ds = mostly(r, cs.ds, 0.3);
    cs.ds_min = mostly(r, cs.ds_min, 0.3);
    cs.ds_max = mostly(r, cs.ds_max, 0.3);
    cs.max_turn = mostly(r, cs.max_turn, 0.2);
    cs.max_iter = chance(r, 0.8) ? cs.max_iter : any_int(r);
    cs.direction = chance(r, 0.8) ? cs.direction : any_int(r);
    const int crc = zener_continuation_settings_check(&cs);
    EXPECT(crc == ZENER_OK || crc == ZENER_BAD_INPUT);
    if (crc == ZENER_OK)
        EXPECT(zener_omega_check(cs.Omega_min) && zener_omega_check(cs.Omega_max) &&
               cs.Omega_min < cs.Omega_max && cs.ds_min > 0.0 && cs.ds_min <= cs.ds &&
               cs.ds <= cs.ds_max && cs.max_iter > 0 && cs.direction != 0);
}

static void fuzz_names(rng *r)
{
    const int family = F_NAMES;
    const int code = chance(r, 0.5) ? below(r, 12) - 1 : any_int(r);
    EXPECT(zener_status_name(code) != NULL && zener_special_name(code) != NULL);
    EXPECT((strcmp(zener_status_name(code), "unknown") != 0) == status_valid(code));
    const char *method = zener_method_name(code);
    EXPECT((method != NULL) == (code >= 0 && code <= ZENER_AUTO));
    EXPECT(zener_method_explicit(code) ==
           ((code >= 0 && code <= ZENER_RK2) || code == ZENER_DOP853));
    if (method != NULL)
        EXPECT(zener_method_from_name(method) == code);
    const char *coordinates = zener_coordinates_name(code);
    EXPECT((coordinates != NULL) == (code == ZENER_ABSOLUTE || code == ZENER_RELATIVE));
    char name[16];
    const size_t len = (size_t)below(r, (int)sizeof name);
    for (size_t i = 0; i < len; i++)
        name[i] = (char)(1 + below(r, 255));
    name[len] = '\0';
    const int m = zener_method_from_name(chance(r, 0.1) ? NULL : name);
    EXPECT(m == -1 || zener_method_name(m) != NULL);
}

/* What one frequency point is integrated from. */
typedef struct {
    zener_params p;
    zener_settings s;
    double W, y[3];
    const double *y0;       /* NULL or y */
    zener_progress pr;
    zener_progress *progress;  /* NULL or &pr */
} point_inputs;

static void random_point(rng *r, point_inputs *in)
{
    in->p = random_params(r);
    in->s = random_settings(r, POINT_STEPS);
    in->W = random_omega(r);
    in->y0 = random_y0(r, in->y);
    in->progress = random_progress(r, &in->pr);
}

static void fuzz_solve(rng *r)
{
    const int family = F_SOLVE;
    point_inputs in;
    random_point(r, &in);
    if (chance(r, 0.02)) {
        EXPECT(zener_solve(&in.p, &in.s, in.W, in.y0, NULL, in.progress) == ZENER_BAD_INPUT);
        return;
    }
    zener_point o;
    const zener_params *pp = chance(r, 0.02) ? NULL : &in.p;
    describe(pp, &in.s, in.W, in.y0);
    const int rc = zener_solve(pp, &in.s, in.W, in.y0, &o, in.progress);
    H.rc = rc;
    const int valid = integration_inputs_valid(pp, &in.s);
    EXPECT(rc == o.status);
    check_point(family, &o, &in.s, valid);
    if (valid && zener_omega_check(in.W) && in.y0 == NULL)
        EXPECT(rc != ZENER_BAD_INPUT);
    if (in.progress != NULL && in.progress->cancel && rc != ZENER_BAD_INPUT)
        EXPECT(rc == ZENER_CANCELLED);
}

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

static void fuzz_sweep(rng *r, int sequential)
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

static void fuzz_simulate(rng *r)
{
    const int family = F_SIMULATE;
    point_inputs in;
    random_point(r, &in);
    const size_t n = chance(r, 0.1) ? 0 : (size_t)(1 + below(r, MAX_SAMPLES));
    double t[MAX_SAMPLES], x[MAX_SAMPLES], z[MAX_SAMPLES], x1[MAX_SAMPLES];
    const double T = isfinite(in.s.t_end) ? fabs(in.s.t_end) : 1.0;
    for (size_t i = 0; i < n; i++)
        t[i] = T * i / (double)(n > 1 ? n - 1 : 1);
    int samples_valid = 1;
    if (n > 0 && chance(r, 0.1))  /* a bad time, likely: unsorted, NaN, negative, past t_end */
        t[below(r, (int)n)] = chance(r, 0.5) ? any_double(r) : T * (1.0 + DBL_EPSILON * 4);
    double *xs = x, *zs = z, *x1s = x1;
    const double *ts = t;
    switch (n > 0 ? below(r, 40) : 9) {
    case 0: ts = NULL; samples_valid = 0; break;
    case 1: xs = NULL; samples_valid = 0; break;
    case 2: x1s = NULL; samples_valid = 0; break;
    default: break;
    }
    if (samples_valid && ts != NULL)
        for (size_t i = 0; i < n; i++)
            samples_valid &= isfinite(t[i]) && t[i] >= 0.0 && t[i] <= in.s.t_end &&
                             (i == 0 || t[i] >= t[i - 1]);
    zener_point o;
    describe(&in.p, &in.s, in.W, in.y0);
    const int rc = zener_simulate(&in.p, &in.s, in.W, in.y0, n, ts, xs, zs, x1s, &o, in.progress);
    H.rc = rc;
    const int valid = integration_inputs_valid(&in.p, &in.s);
    EXPECT(rc == o.status);
    check_point(family, &o, &in.s, valid);
    if (valid && !samples_valid)
        EXPECT(rc == ZENER_BAD_INPUT && o.steps == 0);
    if (valid && samples_valid && zener_omega_check(in.W) && in.y0 == NULL)
        EXPECT(rc != ZENER_BAD_INPUT);
    if (rc == ZENER_OK || rc == ZENER_UNRESOLVED) {
        int filled = 1;  /* every sample: the contract of zener_simulate */
        for (size_t i = 0; i < n; i++)
            filled &= !isnan(x[i]) && !isnan(z[i]) && !isnan(x1[i]);
        EXPECT(filled);
    }
    if (rc != ZENER_BAD_INPUT && in.progress == NULL &&
        (in.s.settle_tol == 0.0 || rc == ZENER_OK) && chance(r, 0.2)) {
        /* the summary is zener_solve's (with settle_tol, once the samples after the
           settled window were reached within the budget) */
        zener_point alone;
        zener_solve(&in.p, &in.s, in.W, in.y0, &alone, NULL);
        EXPECT(alone.status == o.status && same_bits(alone.X, o.X) && same_bits(alone.Z, o.Z) &&
               same_bits(alone.t_settled, o.t_settled));
    }
}

static void random_guess(rng *r, double W, double y[3])
{
    /* near the linear orbit's size: z ~ 1, z' ~ Omega, z'' ~ Omega^2, or wild */
    const double a = 2.0 * uniform(r) - 1.0, w = isfinite(W) ? W : 1.0;
    y[0] = mostly(r, a, 0.05);
    y[1] = mostly(r, a * w * (2.0 * uniform(r) - 1.0), 0.05);
    y[2] = mostly(r, -a * w * w, 0.05);
}

static void fuzz_shoot(rng *r, int many)
{
    const int family = many ? F_SHOOT_MANY : F_SHOOT;
    const zener_params p = random_params(r);
    const zener_periodic_settings s = random_periodic(r, PERIOD_STEPS);
    const int valid = zener_params_check(&p) == ZENER_OK &&
                      zener_periodic_settings_check(&s) == ZENER_OK;
    if (!many) {
        const double W = random_omega(r);
        double y[3];
        random_guess(r, W, y);
        zener_orbit o;
        if (chance(r, 0.03)) {
            EXPECT(zener_shoot(&p, &s, W, y, NULL) == ZENER_BAD_INPUT);
            return;
        }
        describe_periodic(&p, &s, W, y);
        const int rc = zener_shoot(&p, &s, W, chance(r, 0.03) ? NULL : y, &o);
        H.rc = rc;
        EXPECT(rc == o.status);
        check_orbit(family, &o, &s);
        EXPECT(same_bits(o.Omega, W) || (isnan(o.Omega) && isnan(W)));
        if (!valid)
            EXPECT(rc == ZENER_BAD_INPUT);
        return;
    }
    enum { n_max = 4 };
    const size_t n = (size_t)below(r, n_max + 1);
    double W[n_max], y[3 * n_max];
    for (size_t i = 0; i < n; i++) {
        W[i] = random_omega(r);
        random_guess(r, W[i], &y[3 * i]);
    }
    zener_orbit out[n_max];
    zener_progress pr;
    zener_progress *progress = random_progress(r, &pr);
    const double *Wp = (n > 0 && chance(r, 0.03)) ? NULL : W;
    const double *yp = (n > 0 && chance(r, 0.03)) ? NULL : y;
    describe_periodic(&p, &s, n > 0 ? W[0] : NAN, n > 0 ? y : NULL);
    const int preset = (progress != NULL && progress->cancel);
    canceller c;
    canceller_start(r, &c, progress);
    const int rc = zener_shoot_many(&p, &s, n, Wp, yp, out, progress);
    canceller_join(&c);
    H.rc = rc;
    EXPECT(rc == ZENER_OK || rc == ZENER_BAD_INPUT || rc == ZENER_CANCELLED ||
           rc == ZENER_NO_MEMORY);
    if (valid && Wp != NULL && yp != NULL)
        EXPECT(rc != ZENER_BAD_INPUT);
    for (size_t i = 0; i < n; i++) {
        check_orbit(family, &out[i], &s);
        if (rc == ZENER_BAD_INPUT)
            EXPECT(out[i].status == ZENER_BAD_INPUT);
        if (preset && rc != ZENER_BAD_INPUT)
            EXPECT(out[i].status == ZENER_CANCELLED);
        if (out[i].status == ZENER_CANCELLED)
            EXPECT(rc == ZENER_CANCELLED);
    }
    if (progress != NULL)
        EXPECT(progress->done == (long)n);
    if (rc == ZENER_OK && n > 0 && chance(r, 0.2)) {
        const size_t i = (size_t)below(r, (int)n);
        zener_orbit alone;
        zener_shoot(&p, &s, W[i], &y[3 * i], &alone);
        EXPECT(alone.status == out[i].status && same_bits(alone.X, out[i].X) &&
               alone.steps == out[i].steps);
    }
}

/* What every trace's output must satisfy, whichever residual it continued:
 * a valid status, counts within the buffers, nothing on bad input, at least the
 * first point when ok, full buffers when full. */
static void expect_branch(int family, int rc, const zener_branch *b)
{
    EXPECT(status_valid(rc));
    EXPECT(b->n_points <= b->max_points && b->n_special <= b->max_special);
    if (rc == ZENER_BAD_INPUT)
        EXPECT(b->n_points == 0 && b->n_special == 0);
    if (rc == ZENER_FULL)
        EXPECT(b->n_points == b->max_points);
    if (rc == ZENER_OK)
        EXPECT(b->n_points >= 1);
}

/* Continuation settings over a range around the Fig. 18 frequencies, mostly valid
 * (the callers draw max_iter and direction, shooting's also max_turn). */
static zener_continuation_settings random_continuation(rng *r)
{
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    cs.Omega_min = valid_choice(r, 0.9) ? log_uniform(r, 0.05, 50.0) : random_omega(r);
    cs.Omega_max =
        valid_choice(r, 0.9) ? cs.Omega_min * log_uniform(r, 1.01, 100.0) : random_omega(r);
    cs.ds = mostly(r, log_uniform(r, 1e-3, 0.3), 0.03);
    cs.ds_min = mostly(r, cs.ds / log_uniform(r, 1.0, 64.0), 0.03);
    cs.ds_max = mostly(r, cs.ds * log_uniform(r, 1.0, 10.0), 0.03);
    return cs;
}

static void fuzz_continue(rng *r)
{
    const int family = F_CONTINUE;
    const zener_params p = random_params(r);
    zener_periodic_settings s = random_periodic(r, PERIOD_STEPS / 4);
    if (s.steps_per_period > 64 && chance(r, 0.9))
        s.steps_per_period = 64;
    zener_continuation_settings cs = random_continuation(r);
    cs.max_turn = mostly(r, log_uniform(r, 0.01, 1.0), 0.03);
    cs.max_iter = valid_choice(r, 0.95) ? 1 + below(r, 4) : any_int(r);
    cs.direction = valid_choice(r, 0.95) ? (chance(r, 0.5) ? 1 : -1) : any_int(r);
    if (cs.max_iter > 4)
        cs.max_iter = 4;  /* INT_MAX corrector iterations: a budget, not a bug */
    const double W = chance(r, 0.8) ? log_uniform(r, cs.Omega_min, cs.Omega_max) : random_omega(r);
    double y[3];
    random_guess(r, W, y);
    zener_branch_point points[BRANCH_POINTS];
    zener_special_point special[BRANCH_SPECIAL];
    zener_branch b = {(size_t)below(r, BRANCH_POINTS + 1), points, 99,
                      (size_t)below(r, BRANCH_SPECIAL + 1), special, 99, NULL, NULL};
    if (chance(r, 0.05))
        b.points = NULL;
    if (b.max_special == 0 && chance(r, 0.5))
        b.special = NULL;
    else if (chance(r, 0.03))
        b.special = NULL;  /* with max_special > 0: refused */
    zener_progress pr;
    zener_progress *progress = random_progress(r, &pr);
    if (chance(r, 0.02)) {
        EXPECT(zener_continue(&p, &s, &cs, W, y, NULL, progress) == ZENER_BAD_INPUT);
        return;
    }
    describe_periodic(&p, &s, W, y);
    {
        const size_t k = strlen(H.inputs);
        snprintf(H.inputs + k, sizeof H.inputs - k,
                 "; range %a %a ds %a %a %a turn %a iter %d direction %d points %zu special %zu",
                 cs.Omega_min, cs.Omega_max, cs.ds, cs.ds_min, cs.ds_max, cs.max_turn,
                 cs.max_iter, cs.direction, b.max_points, b.max_special);
    }
    const int preset = (progress != NULL && progress->cancel);
    canceller c;
    canceller_start(r, &c, progress);
    const int rc = zener_continue(&p, &s, &cs, W, chance(r, 0.02) ? NULL : y, &b, progress);
    canceller_join(&c);
    H.rc = rc;
    expect_branch(family, rc, &b);
    if (progress != NULL && rc != ZENER_BAD_INPUT)
        EXPECT(progress->done == (long)b.n_points);
    if (preset)
        EXPECT(rc == ZENER_CANCELLED || rc == ZENER_BAD_INPUT);
    for (size_t i = 0; i < b.n_points; i++) {
        const zener_orbit *o = &points[i].orbit;
        EXPECT(o->status == ZENER_OK && isfinite(o->X) && isfinite(points[i].s));
        EXPECT(o->Omega >= cs.Omega_min * (1.0 - 1e-9) && o->Omega <= cs.Omega_max * (1.0 + 1e-9));
    }
    for (size_t i = 0; i < b.n_special; i++) {
        EXPECT(special[i].kind >= ZENER_FOLD && special[i].kind <= ZENER_NEIMARK_SACKER);
        EXPECT(special[i].index >= 0 && special[i].index + 1 < (long)b.n_points);
        EXPECT(special[i].located == 0 || special[i].located == 1);
    }
}

/* ---- multi-harmonic balance ---- */

static zener_hb_settings random_hb(rng *r)
{
    zener_hb_settings s;
    zener_hb_settings_default(&s);
    s.H = valid_choice(r, 0.95) ? 1 + below(r, 40) : any_int(r);
    s.full_basis = valid_choice(r, 0.95) ? below(r, 2) : any_int(r);
    s.samples = valid_choice(r, 0.9) ? (chance(r, 0.5) ? 0 : 4 * (s.H % 64) + 1 + below(r, 50))
                                      : any_int(r);
    s.tol = mostly(r, log_uniform(r, 1e-13, 1e-3), 0.05);
    s.max_iter = valid_choice(r, 0.95) ? 1 + below(r, 12) : SPECIAL_INT[below(r, 3)];
    s.max_steps = valid_choice(r, 0.97) ? 1 + (long)log_uniform(r, 1.0, (double)PERIOD_STEPS)
                                        : SPECIAL_LONG[below(r, 5)];
    if (s.max_steps > PERIOD_STEPS)
        s.max_steps = PERIOD_STEPS;
    return s;
}

static void random_coefficients(rng *r, size_t n, double *v)
{
    for (size_t j = 0; j < n; j++)
        v[j] = valid_choice(r, 0.97) ? (4.0 * uniform(r) - 2.0) / (1.0 + (double)j)
                                     : any_double(r);
}

static void describe_hb(const zener_params *p, const zener_hb_settings *s, double W)
{
    snprintf(H.inputs, sizeof H.inputs,
             "params %a %a %a %a; hb H %d full %d samples %d tol %a iter %d steps %ld; W %a",
             p->N, p->xi0, p->gamma, p->X0, s->H, s->full_basis, s->samples, s->tol,
             s->max_iter, s->max_steps, W);
}

static void fuzz_hb(rng *r)
{
    const int family = F_HB;
    const zener_params p = random_params(r);
    const zener_hb_settings s = random_hb(r);
    const double W = chance(r, 0.8) ? log_uniform(r, 0.05, 50.0) : random_omega(r);
    const size_t dim = zener_hb_dim(&s);
    const int valid = zener_params_check(&p) == ZENER_OK && dim > 0 && zener_omega_check(W);
    EXPECT((dim > 0) == (zener_hb_settings_check(&s) == ZENER_OK));
    double v[64], F[64], J[64 * 65], out_v[64];
    random_coefficients(r, 64, v);
    describe_hb(&p, &s, W);
    if (chance(r, 0.5)) {
        const int rc = zener_hb_residual(&p, &s, W, v, F, chance(r, 0.5) ? J : NULL);
        H.rc = rc;
        EXPECT(rc == ZENER_OK || rc == ZENER_BAD_INPUT || rc == ZENER_NO_MEMORY);
        if (!valid)
            EXPECT(rc == ZENER_BAD_INPUT);
        return;
    }
    zener_orbit o;
    const int rc = zener_hb_solve(&p, &s, W, chance(r, 0.02) ? NULL : v, out_v, &o);
    H.rc = rc;
    EXPECT(status_valid(rc) && rc == o.status);
    EXPECT(o.iterations >= 0 && o.steps >= 0);
    if (!valid)
        EXPECT(rc == ZENER_BAD_INPUT);
    if (rc == ZENER_OK) {
        EXPECT(isfinite(o.X) && isfinite(o.Z) && o.X >= 0.0 && o.Z >= 0.0);
        EXPECT(o.iterations >= 1 && o.iterations <= s.max_iter && o.residual <= s.tol);
        EXPECT(o.stable == 0 || o.stable == 1);
        for (int i = 0; i < 3; i++)
            EXPECT(!isnan(o.y0[i]) && isfinite(o.mu_re[i]) && isfinite(o.mu_im[i]));
    } else if (rc != ZENER_NOT_CONVERGED) {
        EXPECT(isnan(o.X) && isnan(o.Z) && isnan(o.X_h[0]) && isnan(o.mu_re[0]) && o.stable == 0);
    }
}

/* Settings of a harmonic-balance trace, mostly valid: H mostly at most H_cap (the work
 * of a call bounded), corrector iterations up to iter_cap; returns the start's Omega. */
static double random_hb_trace(rng *r, int H_cap, int iter_cap, zener_hb_settings *s,
                              zener_continuation_settings *cs)
{
    *s = random_hb(r);
    if (s->H > H_cap && chance(r, 0.9))
        s->H = 1 + s->H % H_cap;
    *cs = random_continuation(r);
    cs->max_iter = valid_choice(r, 0.95) ? 1 + below(r, iter_cap)
                                         : SPECIAL_INT[below(r, 3)];
    cs->direction = valid_choice(r, 0.95) ? (chance(r, 0.5) ? 1 : -1) : any_int(r);
    return chance(r, 0.8) ? log_uniform(r, cs->Omega_min, cs->Omega_max) : random_omega(r);
}

static void fuzz_hb_continue(rng *r)
{
    const int family = F_HB_CONTINUE;
    const zener_params p = random_params(r);
    zener_hb_settings s;
    zener_continuation_settings cs;
    const double W = random_hb_trace(r, 15, 4, &s, &cs);
    double v[64];
    random_coefficients(r, 64, v);
    zener_branch_point points[BRANCH_POINTS];
    zener_special_point special[BRANCH_SPECIAL];
    static double unknowns[BRANCH_POINTS * 64];  /* each point's coefficients, sometimes */
    for (size_t i = 0; i < BRANCH_POINTS * 64; i++)
        unknowns[i] = NAN;
    zener_branch b = {(size_t)below(r, BRANCH_POINTS + 1), points, 99,
                      (size_t)below(r, BRANCH_SPECIAL + 1), special, 99,
                      chance(r, 0.5) ? unknowns : NULL, NULL};
    if (b.max_special == 0 && chance(r, 0.5))
        b.special = NULL;
    zener_progress pr;
    zener_progress *progress = random_progress(r, &pr);
    describe_hb(&p, &s, W);
    canceller c;
    canceller_start(r, &c, progress);
    const int rc = zener_hb_continue(&p, &s, &cs, W, chance(r, 0.02) ? NULL : v, &b, progress);
    canceller_join(&c);
    H.rc = rc;
    expect_branch(family, rc, &b);
    const size_t dim = zener_hb_dim(&s);
    for (size_t i = 0; i < b.n_points; i++) {
        EXPECT(points[i].orbit.status == ZENER_OK && isfinite(points[i].orbit.X));
        for (size_t j = 0; b.unknowns != NULL && j < dim; j++)  /* every point's row filled */
            EXPECT(isfinite(unknowns[i * dim + j]));
    }
    if (b.unknowns != NULL && dim > 0 && b.n_points < BRANCH_POINTS)  /* and no other */
        EXPECT(isnan(unknowns[b.n_points * dim]));
}

/* Fold curves: from random starts, mostly near a fold of Fig. 18 (a) (the jump-up
 * fold at Omega 0.7239, xi0 = 0.1, as one harmonic has it), in a random parameter. */
static void fuzz_hb_fold(rng *r)
{
    const int family = F_HB_FOLD;
    zener_params p = random_params(r);
    zener_hb_settings s;
    zener_continuation_settings cs;
    double W = random_hb_trace(r, 9, 6, &s, &cs);
    double v[64];
    random_coefficients(r, 64, v);
    if (chance(r, 0.5)) {  /* near the fold: the single-harmonic one of Fig. 18 (a) */
        p.N = 3.0;
        p.xi0 = 0.1 * log_uniform(r, 0.9, 1.1);
        p.gamma = -0.1;
        p.X0 = 1.0;
        W = 0.7239 * log_uniform(r, 0.99, 1.01);
        cs.Omega_min = 0.1;
        cs.Omega_max = 10.0;
        for (int j = 0; j < 64; j++)
            v[j] = (j == 0) ? -0.4 : (j == 1) ? -1.5 : 0.0;
    }
    const int parameter = valid_choice(r, 0.95) ? (int)below(r, 4) : any_int(r);
    double q = 1.0;
    switch (parameter) {
    case ZENER_PARAMETER_XI0: q = p.xi0; break;
    case ZENER_PARAMETER_X0: q = p.X0; break;
    case ZENER_PARAMETER_GAMMA: q = p.gamma; break;
    case ZENER_PARAMETER_N: q = p.N; break;
    default: break;
    }
    double q_min = mostly(r, q / log_uniform(r, 1.0, 10.0), 0.05);
    double q_max = mostly(r, q * log_uniform(r, 1.0, 10.0), 0.05);
    if (q < 0.0 && chance(r, 0.9)) {  /* of q's sign, ascending */
        const double t = q_min;
        q_min = q_max;
        q_max = t;
    }
    zener_branch_point points[BRANCH_POINTS];
    zener_special_point special[BRANCH_SPECIAL];
    static double unknowns[BRANCH_POINTS * 64], special_unknowns[BRANCH_SPECIAL * 64];
    for (size_t i = 0; i < BRANCH_POINTS * 64; i++)
        unknowns[i] = NAN;
    zener_branch b = {(size_t)below(r, BRANCH_POINTS + 1), points, 99,
                      (size_t)below(r, BRANCH_SPECIAL + 1), special, 99,
                      chance(r, 0.5) ? unknowns : NULL, chance(r, 0.5) ? special_unknowns : NULL};
    if (b.max_special == 0 && chance(r, 0.5))
        b.special = NULL;
    zener_progress pr;
    zener_progress *progress = random_progress(r, &pr);
    describe_hb(&p, &s, W);
    {
        const size_t k = strlen(H.inputs);
        snprintf(H.inputs + k, sizeof H.inputs - k, "; parameter %d range %a %a", parameter,
                 q_min, q_max);
    }
    canceller c;
    canceller_start(r, &c, progress);
    const int rc = zener_hb_fold_continue(&p, &s, &cs, parameter, q_min, q_max, W,
                                          chance(r, 0.02) ? NULL : v, &b, progress);
    canceller_join(&c);
    H.rc = rc;
    expect_branch(family, rc, &b);
    const size_t dim = zener_hb_dim(&s) + 1;
    const double lo = log(fabs(q_min)), hi = log(fabs(q_max));
    for (size_t i = 0; i < b.n_points; i++) {
        EXPECT(points[i].orbit.status == ZENER_OK && isfinite(points[i].orbit.X));
        if (b.unknowns != NULL) {  /* each point's ln |q| within the range */
            const double l = unknowns[i * dim + dim - 1];
            EXPECT(l >= fmin(lo, hi) - 1e-9 && l <= fmax(lo, hi) + 1e-9);
        }
    }
    for (size_t i = 0; i < b.n_special; i++)
        EXPECT(special[i].kind >= ZENER_FOLD && special[i].kind <= ZENER_CUSP);
}

static void run_one(rng *r, int family)
{
    switch (family) {
    case F_CHECKS: fuzz_checks(r); break;
    case F_NAMES: fuzz_names(r); break;
    case F_SOLVE: fuzz_solve(r); break;
    case F_SWEEP: fuzz_sweep(r, 0); break;
    case F_SEQUENTIAL: fuzz_sweep(r, 1); break;
    case F_SIMULATE: fuzz_simulate(r); break;
    case F_SHOOT: fuzz_shoot(r, 0); break;
    case F_SHOOT_MANY: fuzz_shoot(r, 1); break;
    case F_HB: fuzz_hb(r); break;
    case F_HB_CONTINUE: fuzz_hb_continue(r); break;
    case F_HB_FOLD: fuzz_hb_fold(r); break;
    default: fuzz_continue(r); break;
    }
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
        run_one(&call, family);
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
        printf("  %-24s %8ld calls, longest %.3f s (call %ld)", FAMILY[f], H.calls[f], H.worst[f],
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
