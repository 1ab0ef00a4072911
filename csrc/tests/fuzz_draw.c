/* fuzz_draw.c: the fuzz harness's random draws: numbers (splitmix64), values
 * mixing sane ones with extremes, and the inputs of zener.h's functions. */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <time.h>

#include "fuzz.h"

uint64_t next(rng *r)
{
    uint64_t z = (r->s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

double uniform(rng *r)  /* [0, 1) */
{
    return (next(r) >> 11) * 0x1.0p-53;
}

int below(rng *r, int n)  /* 0 .. n - 1 */
{
    return (int)(next(r) % (uint64_t)n);
}

int chance(rng *r, double p)
{
    return uniform(r) < p;
}

/* The valid choice with probability p, always in a tame call. */
int valid_choice(rng *r, double p)
{
    return r->tame || chance(r, p);
}

double log_uniform(rng *r, double lo, double hi)
{
    return lo * pow(hi / lo, uniform(r));
}

static const double SPECIAL[] = {0.0, -0.0, 1.0, -1.0, NAN, INFINITY, -INFINITY, DBL_MIN,
                                 DBL_MAX, DBL_TRUE_MIN, 1e-300, 1e300, DBL_EPSILON, 0.5, 2.0,
                                 -1e-300, 1e8, 1e-2};
#define N_SPECIAL ((int)(sizeof SPECIAL / sizeof SPECIAL[0]))

/* Anything a double can be: special values, any magnitude and sign, small numbers. */
double any_double(rng *r)
{
    switch (below(r, 3)) {
    case 0: return SPECIAL[below(r, N_SPECIAL)];
    case 1: return (chance(r, 0.5) ? -1.0 : 1.0) * log_uniform(r, 1e-320, 1e308);
    default: return 20.0 * uniform(r) - 10.0;
    }
}

/* Mostly the valid value given, sometimes anything. */
double mostly(rng *r, double valid, double p_wild)
{
    return valid_choice(r, 1.0 - p_wild) ? valid : any_double(r);
}

const int SPECIAL_INT[8] = {0, -1, 1, INT_MAX, INT_MIN, 7, 8, 2};
const long SPECIAL_LONG[5] = {0, -1, 1, LONG_MAX, LONG_MIN};

int any_int(rng *r)
{
    return chance(r, 0.5) ? SPECIAL_INT[below(r, 8)] : (int)(next(r) & 0xffffffffu);
}

void describe(const zener_params *p, const zener_settings *s, double W, const double *y0)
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

void describe_periodic(const zener_params *p, const zener_periodic_settings *s, double W,
                              const double *y0)
{
    describe(p, NULL, W, y0);
    const size_t n = strlen(H.inputs);
    snprintf(H.inputs + n, sizeof H.inputs - n,
             "; method %d rtol %a atol %a tol %a max_iter %d halvings %d steps_per_period %d "
             "max_steps %ld escape %a coordinates %d segments %d",
             s->method, s->rtol, s->atol, s->tol, s->max_iter, s->max_halvings,
             s->steps_per_period, s->max_steps, s->escape_factor, s->coordinates, s->segments);
}

zener_params random_params(rng *r)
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

double random_omega(rng *r)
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
zener_settings random_settings(rng *r, long steps)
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

/* An explicit stepper, any of the table's (zener_method_explicit). */
static int random_explicit(rng *r)
{
    int explicit[ZENER_AUTO], n = 0;
    for (int m = 0; m < ZENER_AUTO; m++)
        if (zener_method_explicit(m))
            explicit[n++] = m;
    return explicit[below(r, n)];
}

zener_periodic_settings random_periodic(rng *r, long steps)
{
    zener_periodic_settings s;
    zener_periodic_settings_default(&s);
    /* mostly explicit (the periodic solvers refuse the others), read from the table */
    s.method = valid_choice(r, 0.95) ? (chance(r, 0.9) ? random_explicit(r) : below(r, ZENER_AUTO + 1))
                                     : any_int(r);
    s.coordinates = valid_choice(r, 0.95) ? below(r, 2) : any_int(r);
    s.rtol = mostly(r, log_uniform(r, 1e-12, 0.02), 0.05);
    s.atol = mostly(r, log_uniform(r, 1e-13, 0.02), 0.05);
    /* Newton budgets across their bounds (zener_newton_tol_min, zener_newton_max_iter) */
    s.tol = mostly(r, log_uniform(r, chance(r, 0.2) ? 1e-17 : 1e-12, 1e-2), 0.05);
    s.max_iter = valid_choice(r, 0.95)
                     ? (chance(r, 0.95) ? 1 + below(r, 5) : 1 + below(r, zener_newton_max_iter()))
                     : (chance(r, 0.5) ? SPECIAL_INT[below(r, 3)] : zener_newton_max_iter() + 1);
    s.max_halvings = valid_choice(r, 0.9) ? below(r, 5) : SPECIAL_INT[below(r, 5)];
    s.steps_per_period = valid_choice(r, 0.9) ? 8 + below(r, 120) : any_int(r);
    s.max_steps = valid_choice(r, 0.97) ? 1 + (long)log_uniform(r, 1.0, (double)steps)
                                  : SPECIAL_LONG[below(r, 5)];
    if (s.max_steps > steps)
        s.max_steps = steps;
    s.escape_factor = mostly(r, 2.0, 0.05);
    /* continuation's segments: chosen (0) or fixed, across their bound */
    s.segments = valid_choice(r, 0.95) ? (chance(r, 0.5) ? 0 : below(r, zener_segments_max() + 1))
                                       : any_int(r);
    return s;
}

const double *random_y0(rng *r, double y[3])
{
    if (chance(r, 0.5))
        return NULL;
    for (int i = 0; i < 3; i++)
        y[i] = valid_choice(r, 0.9) ? 4.0 * uniform(r) - 2.0 : any_double(r);
    return y;
}

zener_progress *random_progress(rng *r, zener_progress *pr)
{
    if (chance(r, 0.4))
        return NULL;
    pr->done = 0;
    pr->cancel = chance(r, 0.1);
    return pr;
}

void random_guess(rng *r, double W, double y[3])
{
    /* near the linear orbit's size: z ~ 1, z' ~ Omega, z'' ~ Omega^2, or wild */
    const double a = 2.0 * uniform(r) - 1.0, w = isfinite(W) ? W : 1.0;
    y[0] = mostly(r, a, 0.05);
    y[1] = mostly(r, a * w * (2.0 * uniform(r) - 1.0), 0.05);
    y[2] = mostly(r, -a * w * w, 0.05);
}

static void *cancel_later(void *arg)
{
    const canceller *c = arg;
    const struct timespec d = {0, c->delay_ns};
    nanosleep(&d, NULL);
    __atomic_store_n(&c->progress->cancel, 1, __ATOMIC_RELAXED);
    return NULL;
}

/* Sometimes starts a canceller on progress (when not NULL and not cancelled already). */
void canceller_start(rng *r, canceller *c, zener_progress *progress)
{
    c->progress = progress;
    c->delay_ns = (long)(below(r, 2000) * 1000L);
    c->started = progress != NULL && !progress->cancel && chance(r, 0.2) &&
                 pthread_create(&c->id, NULL, cancel_later, c) == 0;
}

void canceller_join(canceller *c)
{
    if (c->started)
        pthread_join(c->id, NULL);
}

int random_threads(rng *r)
{
    return valid_choice(r, 0.9) ? below(r, 4) : SPECIAL_INT[below(r, 5)];
}
