/* fuzz_shoot.c: the fuzz families of shooting, zener_shoot and zener_shoot_many
 * (point i the same as shot alone). */
#include <math.h>

#include "fuzz.h"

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

/* The shooting settings and parameters of a call, and whether both are valid. */
static int random_shooting(rng *r, zener_params *p, zener_periodic_settings *s)
{
    *p = random_params(r);
    *s = random_periodic(r, PERIOD_STEPS);
    return zener_params_check(p) == ZENER_OK && zener_periodic_settings_check(s) == ZENER_OK;
}

void fuzz_shoot(rng *r)
{
    const int family = F_SHOOT;
    zener_params p;
    zener_periodic_settings s;
    const int valid = random_shooting(r, &p, &s);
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
}

void expect_many(int family, int rc, int inputs_valid, int preset, const zener_orbit *out,
                 size_t n, const zener_progress *progress)
{
    EXPECT(rc == ZENER_OK || rc == ZENER_BAD_INPUT || rc == ZENER_CANCELLED ||
           rc == ZENER_NO_MEMORY);
    if (inputs_valid)
        EXPECT(rc != ZENER_BAD_INPUT);
    for (size_t i = 0; i < n; i++) {
        if (rc == ZENER_BAD_INPUT)
            EXPECT(out[i].status == ZENER_BAD_INPUT);
        if (preset && rc != ZENER_BAD_INPUT)
            EXPECT(out[i].status == ZENER_CANCELLED);
        if (out[i].status == ZENER_CANCELLED)
            EXPECT(rc == ZENER_CANCELLED);
    }
    if (progress != NULL)
        EXPECT(progress->done == (long)n);
}

void fuzz_shoot_many(rng *r)
{
    const int family = F_SHOOT_MANY;
    zener_params p;
    zener_periodic_settings s;
    const int valid = random_shooting(r, &p, &s);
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
    expect_many(family, rc, valid && Wp != NULL && yp != NULL, preset, out, n, progress);
    for (size_t i = 0; i < n; i++)
        check_orbit(family, &out[i], &s);
    if (rc == ZENER_OK && n > 0 && chance(r, 0.2)) {
        const size_t i = (size_t)below(r, (int)n);
        zener_orbit alone;
        zener_shoot(&p, &s, W[i], &y[3 * i], &alone);
        EXPECT(alone.status == out[i].status && same_bits(alone.X, out[i].X) &&
               alone.steps == out[i].steps);
    }
}
