/* fuzz_hb.c: the fuzz families of multi-harmonic balance: zener_hb_residual and
 * zener_hb_solve, zener_hb_solve_many (random Newton budgets and a cancel flag; point i
 * the same as solved alone), zener_hb_continue, and the fold curves of
 * zener_hb_fold_continue. */
#include <math.h>

#include "fuzz.h"

static zener_hb_settings random_hb(rng *r)
{
    zener_hb_settings s;
    zener_hb_settings_default(&s);
    s.H = valid_choice(r, 0.95) ? (chance(r, 0.1) ? 63 : 1 + below(r, 40)) : any_int(r);
    s.full_basis = valid_choice(r, 0.95) ? below(r, 2) : any_int(r);
    /* period 2 (harmonics of Omega / 2) takes the full basis only */
    s.period = valid_choice(r, 0.95) ? 1 + (s.full_basis == 1 && chance(r, 0.2)) : any_int(r);
    s.samples = valid_choice(r, 0.9) ? (chance(r, 0.5) ? 0 : 4 * (s.H % 64) + 1 + below(r, 50))
                                      : any_int(r);
    /* Newton budgets: tol across the floor zener_newton_tol_min (below it BAD_INPUT),
     * max_iter sometimes up to zener_newton_max_iter (the stall test ends most early) */
    s.tol = mostly(r, log_uniform(r, chance(r, 0.2) ? 1e-17 : 1e-13, 1e-3), 0.05);
    s.max_iter = valid_choice(r, 0.95)
                     ? (chance(r, 0.9) ? 1 + below(r, 12) : 1 + below(r, zener_newton_max_iter()))
                     : (chance(r, 0.5) ? SPECIAL_INT[below(r, 3)] : zener_newton_max_iter() + 1);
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
             "params %a %a %a %a; hb H %d full %d period %d samples %d tol %a iter %d steps %ld; "
             "W %a",
             p->N, p->xi0, p->gamma, p->X0, s->H, s->full_basis, s->period, s->samples, s->tol,
             s->max_iter, s->max_steps, W);
}

/* One orbit against its status: never ok with a non-finite amplitude or multiplier,
 * the budgets kept (bounded work), amplitudes NaN unless ok or not_converged. */
static void check_hb_orbit(int family, const zener_orbit *o, const zener_hb_settings *s)
{
    EXPECT(status_valid(o->status));
    EXPECT(o->iterations >= 0 && o->steps >= 0);
    if (o->status != ZENER_BAD_INPUT)
        EXPECT(o->steps <= s->max_steps);
    if (o->status == ZENER_OK || o->status == ZENER_NOT_CONVERGED)
        EXPECT(o->iterations >= 1 && o->iterations <= s->max_iter);
    if (o->status == ZENER_OK) {
        EXPECT(isfinite(o->X) && isfinite(o->Z) && o->X >= 0.0 && o->Z >= 0.0);
        EXPECT(o->residual <= s->tol);
        EXPECT(o->stable == 0 || o->stable == 1);
        for (int i = 0; i < 3; i++)
            EXPECT(!isnan(o->y0[i]) && isfinite(o->mu_re[i]) && isfinite(o->mu_im[i]));
        for (size_t k = 0; k < sizeof o->X_h / sizeof o->X_h[0]; k++)
            EXPECT(isfinite(o->X_h[k]) && isfinite(o->Z_h[k]));
    } else if (o->status == ZENER_NOT_CONVERGED) {
        EXPECT(!(o->residual <= s->tol));
    } else {
        EXPECT(isnan(o->X) && isnan(o->Z) && isnan(o->X_h[0]) && isnan(o->mu_re[0]) &&
               o->stable == 0);
    }
}

void fuzz_hb(rng *r)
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
    EXPECT(status_valid(rc) && rc == o.status && rc != ZENER_CANCELLED);
    if (!valid)
        EXPECT(rc == ZENER_BAD_INPUT);
    check_hb_orbit(family, &o, &s);
}

void fuzz_hb_many(rng *r)
{
    const int family = F_HB_MANY;
    const zener_params p = random_params(r);
    zener_hb_settings s = random_hb(r);
    if (s.H > 15 && chance(r, 0.7))  /* a few points of H = 63 stay within CALL_LIMIT_S */
        s.H = 1 + s.H % 15;
    const size_t dim = zener_hb_dim(&s);
    const int valid = zener_params_check(&p) == ZENER_OK && dim > 0;
    enum { n_max = 4 };
    const size_t n = (size_t)below(r, n_max + 1);
    double W[n_max], v[64 * n_max], v_out[64 * n_max];
    for (size_t i = 0; i < n; i++)
        W[i] = chance(r, 0.8) ? log_uniform(r, 0.05, 50.0) : random_omega(r);
    random_coefficients(r, 64 * n_max, v);
    zener_orbit out[n_max];
    zener_progress pr;
    zener_progress *progress = random_progress(r, &pr);
    const double *Wp = (n > 0 && chance(r, 0.03)) ? NULL : W;
    const double *vp = (n > 0 && chance(r, 0.03)) ? NULL : v;
    describe_hb(&p, &s, n > 0 ? W[0] : NAN);
    const int preset = (progress != NULL && progress->cancel);
    canceller c;
    canceller_start(r, &c, progress);
    const int rc = zener_hb_solve_many(&p, &s, n, Wp, vp, chance(r, 0.2) ? NULL : v_out, out,
                                       progress);
    canceller_join(&c);
    H.rc = rc;
    expect_many(family, rc, valid && Wp != NULL && vp != NULL, preset, out, n, progress);
    for (size_t i = 0; i < n; i++)
        check_hb_orbit(family, &out[i], &s);
    if (rc == ZENER_OK && n > 0 && chance(r, 0.2)) {  /* the same as solved alone */
        const size_t i = (size_t)below(r, (int)n);
        zener_orbit alone;
        zener_hb_solve(&p, &s, W[i], &v[i * dim], NULL, &alone);
        EXPECT(alone.status == out[i].status && same_bits(alone.X, out[i].X) &&
               same_bits(alone.mu_re[0], out[i].mu_re[0]) && alone.steps == out[i].steps &&
               alone.iterations == out[i].iterations);
    }
}

/* Settings of a harmonic-balance trace, mostly valid: H mostly at most H_cap and the
 * balance's Newton at most 12 iterations (the work of a call bounded), corrector
 * iterations up to iter_cap; returns the start's Omega. */
static double random_hb_trace(rng *r, int H_cap, int iter_cap, zener_hb_settings *s,
                              zener_continuation_settings *cs)
{
    *s = random_hb(r);
    if (s->H > H_cap && chance(r, 0.9))
        s->H = 1 + s->H % H_cap;
    /* the balance's own Newton budget (fuzzed in full by zener_hb_solve_many) held to a few
     * tens here: a trace runs it at every point (H 30, 908 iterations: 6 s a call seen) */
    if (s->max_iter > 12 && s->max_iter <= zener_newton_max_iter())
        s->max_iter = 1 + s->max_iter % 12;
    *cs = random_continuation(r);
    cs->max_iter = valid_choice(r, 0.95) ? 1 + below(r, iter_cap)
                                         : SPECIAL_INT[below(r, 3)];
    cs->direction = valid_choice(r, 0.95) ? (chance(r, 0.5) ? 1 : -1) : any_int(r);
    return chance(r, 0.8) ? log_uniform(r, cs->Omega_min, cs->Omega_max) : random_omega(r);
}

/* Switching from the trace b at its first pitchfork or period doubling (its unknowns,
 * when kept), else from a random start and kind (no such point near: NOT_CONVERGED is an
 * answer); a bad side or kind refused; the output as every trace's, each point's row of
 * coefficients of the new basis (full; period 2 at a period doubling) filled. */
static void fuzz_hb_switch(rng *r, const zener_params *p, const zener_hb_settings *s,
                           const zener_continuation_settings *cs, const zener_branch *b,
                           zener_progress *progress)
{
    const int family = F_HB_CONTINUE;
    const size_t dim = zener_hb_dim(s);
    double v[64], W = chance(r, 0.8) ? log_uniform(r, 0.05, 50.0) : random_omega(r);
    random_coefficients(r, 64, v);
    int kind = valid_choice(r, 0.95) ? (chance(r, 0.5) ? ZENER_PITCHFORK : ZENER_PERIOD_DOUBLING)
                                     : any_int(r);
    for (size_t i = 0; i < b->n_special && b->unknowns != NULL && dim > 0; i++)
        if ((b->special[i].kind == ZENER_PITCHFORK ||
             b->special[i].kind == ZENER_PERIOD_DOUBLING) &&
            b->special[i].index < (long)b->n_points) {
            W = b->special[i].Omega;
            kind = b->special[i].kind;
            for (size_t j = 0; j < dim; j++)
                v[j] = b->unknowns[(size_t)b->special[i].index * dim + j];
            break;
        }
    const int bad_side = chance(r, 0.05);
    const int side = bad_side ? (chance(r, 0.5) ? 0 : any_int(r)) : (chance(r, 0.5) ? 1 : -1);
    zener_branch_point points[BRANCH_POINTS];
    zener_special_point special[BRANCH_SPECIAL];
    static double unknowns[BRANCH_POINTS * 64];
    for (size_t i = 0; i < BRANCH_POINTS * 64; i++)
        unknowns[i] = NAN;
    zener_branch out = {(size_t)below(r, BRANCH_POINTS) + 1, points, 99,
                        (size_t)below(r, BRANCH_SPECIAL + 1), special, 99,
                        chance(r, 0.5) ? unknowns : NULL, NULL, 0, 0, 0, 0};
    const int rc = zener_hb_continue_switch(p, s, cs, kind, W, chance(r, 0.02) ? NULL : v, side,
                                            &out, progress);
    H.rc = rc;
    expect_branch(family, rc, &out);
    const int doubled = (kind == ZENER_PERIOD_DOUBLING);
    if ((side != 1 && side != -1) || s->period != 1 || (kind != ZENER_PITCHFORK && !doubled))
        EXPECT(rc == ZENER_BAD_INPUT);
    zener_hb_settings full = *s;
    full.full_basis = 1;
    full.period = doubled ? 2 : 1;
    full.H = (doubled && s->H > -1000 && s->H < 1000) ? 2 * s->H : s->H;
    full.samples =
        (doubled && s->samples > -5000 && s->samples < 5000) ? 2 * s->samples : s->samples;
    const size_t full_dim = zener_hb_dim(&full);
    for (size_t i = 0; i < out.n_points; i++) {
        EXPECT(points[i].orbit.status == ZENER_OK && isfinite(points[i].orbit.X));
        for (size_t j = 0; out.unknowns != NULL && j < full_dim; j++)
            EXPECT(isfinite(unknowns[i * full_dim + j]));
    }
}

void fuzz_hb_continue(rng *r)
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
                      chance(r, 0.5) ? unknowns : NULL, NULL, 0, 0, 0, 0};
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
    if (chance(r, 0.3))
        fuzz_hb_switch(r, &p, &s, &cs, &b, progress);
}

/* Fold curves: from random starts, mostly near a fold of Fig. 18 (a) (the jump-up
 * fold at Omega 0.7239, xi0 = 0.1, as one harmonic has it), in a random parameter. */
void fuzz_hb_fold(rng *r)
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
                      chance(r, 0.5) ? unknowns : NULL, chance(r, 0.5) ? special_unknowns : NULL,
                      0, 0, 0, 0};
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
