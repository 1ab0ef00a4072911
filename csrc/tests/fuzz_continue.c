/* fuzz_continue.c: the fuzz family of zener_continue (shooting's branches), and
 * what every trace must satisfy, which the harmonic-balance ones share. */
#include <math.h>

#include "fuzz.h"

/* What every trace's output must satisfy, whichever residual it continued:
 * a valid status, counts within the buffers, nothing on bad input, at least the
 * first point when ok, full buffers when full. */
void expect_branch(int family, int rc, const zener_branch *b)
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
zener_continuation_settings random_continuation(rng *r)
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

/* Branch switching from the trace b (or from a random place): the kinds and sides it
 * takes, its output as every trace's. */
static void fuzz_switch(rng *r, const zener_params *p, const zener_periodic_settings *s,
                        const zener_continuation_settings *cs, const zener_branch *b,
                        zener_progress *progress)
{
    const int family = F_CONTINUE;
    int kind = chance(r, 0.5) ? ZENER_PITCHFORK : ZENER_PERIOD_DOUBLING;
    double W = b->points[0].orbit.Omega;
    const double *y0 = b->points[0].orbit.y0;
    for (size_t i = 0; i < b->n_special; i++)
        if (b->special[i].kind == ZENER_PITCHFORK || b->special[i].kind == ZENER_PERIOD_DOUBLING) {
            kind = b->special[i].kind;
            W = b->special[i].Omega;
            y0 = b->points[b->special[i].index].orbit.y0;
            break;
        }
    const int bad_kind = chance(r, 0.05), bad_side = chance(r, 0.05);
    if (bad_kind)
        kind = chance(r, 0.5) ? ZENER_FOLD : any_int(r);
    const int side = bad_side ? (chance(r, 0.5) ? 0 : any_int(r)) : (chance(r, 0.5) ? 1 : -1);
    if ((bad_side && (side == 1 || side == -1)) ||
        (bad_kind && (kind == ZENER_PITCHFORK || kind == ZENER_PERIOD_DOUBLING)))
        return;
    zener_branch_point points[BRANCH_POINTS];
    zener_special_point special[BRANCH_SPECIAL];
    zener_branch out = {(size_t)below(r, BRANCH_POINTS) + 1, points, 99,
                        (size_t)below(r, BRANCH_SPECIAL + 1), special, 99, NULL, NULL,
                        0, 0, 0, 0};
    const int rc = zener_continue_switch(p, s, cs, kind, W, y0, side, &out, progress);
    H.rc = rc;
    expect_branch(family, rc, &out);
    if (bad_kind || bad_side)
        EXPECT(rc == ZENER_BAD_INPUT);
    for (size_t i = 0; i < out.n_points; i++)
        EXPECT(points[i].orbit.status == ZENER_OK && isfinite(points[i].orbit.X));
}

void fuzz_continue(rng *r)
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
    zener_branch caller = {(size_t)below(r, BRANCH_POINTS + 1), points, 99,
                           (size_t)below(r, BRANCH_SPECIAL + 1), special, 99, NULL, NULL,
                           0, 0, 0, 0};
    /* sometimes the core's own buffers, grown as the trace goes (from 256 points and
     * 16 special points: BRANCH_POINTS and BRANCH_SPECIAL bound the caller's) */
    zener_branch *owned = chance(r, 0.3) ? zener_branch_alloc(caller.max_points * 64 + 1,
                                                              caller.max_special * 4, 1)
                                         : NULL;
    zener_branch b = (owned != NULL) ? *owned : caller;
    if (owned == NULL && chance(r, 0.05))
        b.points = NULL;
    if (owned == NULL && b.max_special == 0 && chance(r, 0.5))
        b.special = NULL;
    else if (owned == NULL && chance(r, 0.03))
        b.special = NULL;  /* with max_special > 0: refused */
    zener_progress pr;
    zener_progress *progress = random_progress(r, &pr);
    if (chance(r, 0.02)) {
        EXPECT(zener_continue(&p, &s, &cs, W, y, NULL, progress) == ZENER_BAD_INPUT);
        zener_branch_free(owned);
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
    zener_branch *out = (owned != NULL) ? owned : &b;
    const int rc = zener_continue(&p, &s, &cs, W, chance(r, 0.02) ? NULL : y, out, progress);
    canceller_join(&c);
    H.rc = rc;
    expect_branch(family, rc, out);
    for (size_t i = 0; i < out->n_points; i++) {  /* fixed segments, or chosen: never fewer */
        const int k = out->points[i].segments;
        EXPECT(k >= 1 && k <= zener_segments_max() && (s.segments == 0 || k == s.segments));
        EXPECT(i == 0 || k >= out->points[i - 1].segments);
    }
    if (owned != NULL) {
        EXPECT(owned->capacity >= owned->n_points && owned->capacity <= owned->max_points);
        EXPECT(owned->special_capacity >= owned->n_special);
        EXPECT(owned->n_points == 0 || owned->unknowns != NULL);
        for (size_t i = 0; i < 3 * owned->n_points; i++)
            EXPECT(isfinite(owned->unknowns[i]));
        b = *owned;
    }
    if (progress != NULL && rc != ZENER_BAD_INPUT)
        EXPECT(progress->done == (long)b.n_points);
    if (preset)
        EXPECT(rc == ZENER_CANCELLED || rc == ZENER_BAD_INPUT);
    const zener_branch_point *pts = b.points;
    const zener_special_point *special_out = b.special;
    for (size_t i = 0; i < b.n_points; i++) {
        const zener_orbit *o = &pts[i].orbit;
        EXPECT(o->status == ZENER_OK && isfinite(o->X) && isfinite(pts[i].s));
        EXPECT(o->Omega >= cs.Omega_min * (1.0 - 1e-9) && o->Omega <= cs.Omega_max * (1.0 + 1e-9));
    }
    for (size_t i = 0; i < b.n_special; i++) {
        const zener_special_point *sp = &special_out[i];
        EXPECT(sp->kind == ZENER_FOLD || sp->kind == ZENER_PERIOD_DOUBLING ||
               sp->kind == ZENER_NEIMARK_SACKER || sp->kind == ZENER_PITCHFORK ||
               sp->kind == ZENER_BRANCH_POINT);  /* never a fold curve's turn or cusp */
        EXPECT(sp->index >= 0 && sp->index + 1 < (long)b.n_points);
        EXPECT(sp->located == 0 || sp->located == 1);
        EXPECT(!isnan(sp->Omega) && !isnan(sp->mu_re));
    }
    if (rc != ZENER_BAD_INPUT && b.n_points > 0 && chance(r, 0.25))
        fuzz_switch(r, &p, &s, &cs, &b, progress);
    zener_branch_free(owned);
}
