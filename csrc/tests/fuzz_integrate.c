/* fuzz_integrate.c: the fuzz families of one frequency point, zener_solve and
 * zener_simulate, and the invariants of a point that the sweeps share. */
#include <float.h>
#include <math.h>

#include "fuzz.h"

int integration_inputs_valid(const zener_params *p, const zener_settings *s)
{
    return zener_params_check(p) == ZENER_OK && zener_settings_check(s) == ZENER_OK;
}

/* One point's fields against its status. */
void check_point(int family, const zener_point *o, const zener_settings *s, int valid)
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

void fuzz_solve(rng *r)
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

void fuzz_simulate(rng *r)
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
