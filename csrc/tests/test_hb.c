/* test_hb.c: multi-harmonic balance: the analytic Jacobian against differences, the
 * AFT projection's aliasing bound, input checks. */
#include <math.h>
#include <string.h>

#include "harness.h"
#include "hb.h"  /* the balance problem, for its projection (internal) */

/* A non-trivial point: the coefficients of a made-up orbit of every harmonic. */
static void hb_point(size_t dim, double *v)
{
    for (size_t j = 0; j < dim; j++)
        v[j] = 0.7 * cos(1.3 * (double)j + 0.4) / (1.0 + (double)j);
}

/* period 2 (full basis): harmonics of Omega / 2, the forcing at harmonic 2 */
static void test_hb_jacobian_is_the_derivative_of_the_residual(int full_basis, int period)
{
    zener_hb_settings s;
    zener_hb_settings_default(&s);
    s.H = 7;
    s.full_basis = full_basis;
    s.period = period;
    const size_t dim = zener_hb_dim(&s), cols = dim + 1;
    CHECK(dim == (full_basis ? 15u : 8u));
    double v[ZENER_CONTINUE_MAX_DIM], F[ZENER_CONTINUE_MAX_DIM], Fp[ZENER_CONTINUE_MAX_DIM],
        Fm[ZENER_CONTINUE_MAX_DIM], J[ZENER_CONTINUE_MAX_DIM * (ZENER_CONTINUE_MAX_DIM + 1)],
        Jd[ZENER_CONTINUE_MAX_DIM * (ZENER_CONTINUE_MAX_DIM + 1)];
    const double Omega = 0.68;
    hb_point(dim, v);
    CHECK(zener_hb_residual(&PAPER, &s, Omega, v, F, J) == ZENER_OK);
    /* central differences, in v_l and in ln Omega */
    double worst = 0.0, size = 0.0;
    for (size_t l = 0; l <= dim; l++) {
        const double h = 1e-6;
        double vp[ZENER_CONTINUE_MAX_DIM], vm[ZENER_CONTINUE_MAX_DIM];
        memcpy(vp, v, sizeof vp);
        memcpy(vm, v, sizeof vm);
        double Wp = Omega, Wm = Omega;
        if (l < dim) {
            vp[l] += h;
            vm[l] -= h;
        } else {
            Wp = Omega * exp(h);
            Wm = Omega * exp(-h);
        }
        CHECK(zener_hb_residual(&PAPER, &s, Wp, vp, Fp, NULL) == ZENER_OK);
        CHECK(zener_hb_residual(&PAPER, &s, Wm, vm, Fm, NULL) == ZENER_OK);
        for (size_t i = 0; i < dim; i++) {
            Jd[i * cols + l] = (Fp[i] - Fm[i]) / (2.0 * h);
            worst = fmax(worst, fabs(Jd[i * cols + l] - J[i * cols + l]));
            size = fmax(size, fabs(J[i * cols + l]));
        }
    }
    CHECK(size > 0.1);
    CHECK(worst <= 1e-7 * size);
}

/* An orbit of period T in harmonics of Omega / 2 (harmonic k of Omega at 2 k) balances as
 * in harmonics of Omega: the even rows are the period-1 residual, the odd ones zero. */
static void test_hb_period2_residual_of_a_period1_orbit_is_its_own(void)
{
    zener_hb_settings s1, s2;
    zener_hb_settings_default(&s1);
    s1.H = 7;
    s1.full_basis = 1;
    s2 = s1;
    s2.H = 14;
    s2.period = 2;
    const size_t dim = zener_hb_dim(&s1);
    double v1[ZENER_CONTINUE_MAX_DIM], v2[ZENER_CONTINUE_MAX_DIM] = {0.0};
    double F1[ZENER_CONTINUE_MAX_DIM], F2[ZENER_CONTINUE_MAX_DIM];
    hb_point(dim, v1);
    v2[0] = v1[0];
    for (size_t j = 1; j < dim; j++)  /* a_k, b_k of Omega to a_2k, b_2k of Omega / 2 */
        v2[2 * j + j % 2] = v1[j];
    CHECK(zener_hb_residual(&PAPER, &s1, 0.68, v1, F1, NULL) == ZENER_OK);
    CHECK(zener_hb_residual(&PAPER, &s2, 0.68, v2, F2, NULL) == ZENER_OK);
    double worst = 0.0, size = 0.0;
    for (size_t j = 0; j < zener_hb_dim(&s2); j++) {
        const int k = (int)((j + 1) / 2);  /* the harmonic of Omega / 2 */
        const double ref = (k % 2) ? 0.0 : F1[j == 0 ? 0 : 2 * (size_t)(k / 2) - 1 + (j + 1) % 2];
        worst = fmax(worst, fabs(F2[j] - ref));
        size = fmax(size, fabs(ref));
    }
    CHECK(size > 0.1 && worst <= 1e-13 * size);
}

/* z^3 of a series of highest harmonic H has harmonics up to 3 H: M samples fold
 * harmonic 3 H onto M - 3 H, which lands on a balanced harmonic unless M >= 4 H + 1. */
static void test_hb_projection_is_exact_from_4H_plus_1_samples(void)
{
    const int H = 5;
    double v[ZENER_CONTINUE_MAX_DIM], F_exact[ZENER_CONTINUE_MAX_DIM],
        F[ZENER_CONTINUE_MAX_DIM];
    const int M[4] = {4 * H + 1, 4 * H + 2, 8 * H + 3, 4 * H};
    for (int full = 0; full <= 1; full++) {
        for (int c = 0; c < 4; c++) {
            zener_hb *h = zener_hb_alloc(&PAPER, H, full, M[c], 1000000);
            CHECK(h != NULL);
            if (h == NULL)
                return;
            hb_point(h->dim, v);
            zener_hb_evaluate(h, 0.68, v, c == 0 ? F_exact : F, NULL);
            double diff = 0.0;
            for (size_t i = 0; c > 0 && i < h->dim; i++)
                diff = fmax(diff, fabs(F[i] - F_exact[i]));
            if (c == 1 || c == 2)
                CHECK(diff <= 1e-14);
            if (c == 3)
                CHECK(diff >= 1e-8);  /* aliased (the exact ones agree to rounding, 1e-14) */
            zener_hb_free(h);
        }
    }
}

static void test_hb_inputs_are_checked(void)
{
    zener_hb_settings s;
    zener_hb_settings_default(&s);
    CHECK(zener_hb_settings_check(&s) == ZENER_OK && zener_hb_dim(&s) == 10);
    REJECTED(zener_hb_settings, zener_hb_settings_check, s, H, 0);
    REJECTED(zener_hb_settings, zener_hb_settings_check, s, H, 65);   /* odd basis: H = 64 is 64 unknowns, 65 is 66 */
    REJECTED(zener_hb_settings, zener_hb_settings_check, s, samples, 4 * 9);
    REJECTED(zener_hb_settings, zener_hb_settings_check, s, samples, 5000);
    REJECTED(zener_hb_settings, zener_hb_settings_check, s, tol, 0.0);
    REJECTED(zener_hb_settings, zener_hb_settings_check, s, tol, NAN);
    REJECTED(zener_hb_settings, zener_hb_settings_check, s, max_iter, 0);
    REJECTED(zener_hb_settings, zener_hb_settings_check, s, max_steps, 0);
    REJECTED(zener_hb_settings, zener_hb_settings_check, s, full_basis, 2);
    REJECTED(zener_hb_settings, zener_hb_settings_check, s, period, 0);
    REJECTED(zener_hb_settings, zener_hb_settings_check, s, period, 3);
    REJECTED(zener_hb_settings, zener_hb_settings_check, s, period, 2);  /* odd basis */
    s.full_basis = 1;
    s.period = 2;  /* harmonics of Omega / 2: the full basis only */
    CHECK(zener_hb_settings_check(&s) == ZENER_OK && zener_hb_dim(&s) == 19);
    s.period = 1;
    s.H = 32;
    CHECK(zener_hb_settings_check(&s) == ZENER_BAD_INPUT && zener_hb_dim(&s) == 0);
    s.H = 31;
    CHECK(zener_hb_settings_check(&s) == ZENER_OK && zener_hb_dim(&s) == 63);
    zener_hb_settings_default(&s);
    double v[10] = {0.5}, F[10], out_v[10];
    zener_orbit o;
    CHECK(zener_hb_residual(&PAPER, &s, 0.0, v, F, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_hb_residual(&PAPER, &s, 1.0, NULL, F, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_hb_residual(&PAPER, &s, 1.0, v, NULL, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_hb_solve(&PAPER, &s, 1.0, v, out_v, NULL) == ZENER_BAD_INPUT);
    v[3] = NAN;
    CHECK(zener_hb_solve(&PAPER, &s, 1.0, v, out_v, &o) == ZENER_BAD_INPUT &&
          o.status == ZENER_BAD_INPUT && isnan(o.X));
    v[3] = 0.0;
    CHECK(zener_hb_solve(&PAPER, &s, 2.0, v, out_v, &o) == ZENER_OK && o.status == ZENER_OK &&
          o.residual <= s.tol && isfinite(o.X) && isfinite(o.mu_re[0]));
    zener_branch b = {0};
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    CHECK(zener_hb_continue(&PAPER, &s, &cs, 1.0, v, &b, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_hb_continue(&PAPER, &s, &cs, 1.0, v, NULL, NULL) == ZENER_BAD_INPUT);
}

static void test_hb_solve_many_is_each_point_solved_alone_and_cancels(void)
{
    zener_hb_settings s;
    zener_hb_settings_default(&s);
    const size_t dim = zener_hb_dim(&s);
    double v[2 * ZENER_CONTINUE_MAX_DIM] = {0.0}, v_out[2 * ZENER_CONTINUE_MAX_DIM];
    double alone_v[ZENER_CONTINUE_MAX_DIM];
    v[0] = v[dim] = -0.4;  /* the first harmonic's cosine, both points */
    const double W[2] = {0.5, 2.0};
    zener_orbit out[2], alone;
    zener_progress pr = {0, 0};
    CHECK(zener_hb_solve_many(&PAPER, &s, 2, W, v, v_out, out, &pr) == ZENER_OK && pr.done == 2);
    for (size_t i = 0; i < 2; i++) {
        CHECK(zener_hb_solve(&PAPER, &s, W[i], &v[i * dim], alone_v, &alone) == ZENER_OK);
        CHECK(out[i].status == ZENER_OK && memcmp(&alone.X, &out[i].X, sizeof alone.X) == 0 &&
              memcmp(alone_v, &v_out[i * dim], dim * sizeof alone_v[0]) == 0);
    }
    pr.done = 0;
    pr.cancel = 1;
    CHECK(zener_hb_solve_many(&PAPER, &s, 2, W, v, NULL, out, &pr) == ZENER_CANCELLED);
    CHECK(out[0].status == ZENER_CANCELLED && out[1].status == ZENER_CANCELLED &&
          isnan(out[1].X) && pr.done == 2);
    /* Newton budgets: below the double precision floor, beyond the iteration bound */
    s.tol = zener_newton_tol_min() / 2.0;
    CHECK(zener_hb_settings_check(&s) == ZENER_BAD_INPUT);
    s.tol = zener_newton_tol_min();
    s.max_iter = zener_newton_max_iter() + 1;
    CHECK(zener_hb_settings_check(&s) == ZENER_BAD_INPUT);
}

/* X0 = 1.5 (issue 22): the symmetric branch's pitchforks near 0.48846 and 0.92637
 * (shooting: 0.48846202525, 0.92637452039); between them the asymmetric pair. */
static const zener_params PAIR = {3.0, 0.1, -0.1, 1.5};

/* The last special point of b of kind, or NULL. */
static const zener_special_point *last_of(const zener_branch *b, int kind)
{
    const zener_special_point *found = NULL;
    for (size_t i = 0; i < b->n_special; i++)
        if (b->special[i].kind == kind)
            found = &b->special[i];
    return found;
}

/* From the pair (switched at the pitchfork pf from start) at its period doubling near
 * 0.48920 onto the period-2 branch (2 H harmonics of Omega / 2): it ends at the pair's
 * other period doubling, located on the period-1 map (-1), the halves' means apart on the
 * way; bad kinds, a period-2 parent and a doubled basis beyond 64 unknowns refused. */
static void test_hb_switch_at_a_period_doubling_reaches_the_other_on_the_period2_branch(
    const zener_hb_settings *s, const zener_continuation_settings *cs,
    const zener_special_point *pf, const double *start)
{
    zener_branch *pair = zener_branch_alloc(4000, 64, 1);
    zener_hb_settings full = *s;
    full.full_basis = 1;
    CHECK(pair != NULL && zener_hb_continue_switch(&PAIR, s, cs, ZENER_PITCHFORK, pf->Omega,
                                                   start, 1, pair, NULL) == ZENER_OK);
    const zener_special_point *pd = NULL;
    for (size_t i = 0; pair != NULL && i < pair->n_special && pd == NULL; i++)
        if (pair->special[i].kind == ZENER_PERIOD_DOUBLING)
            pd = &pair->special[i];
    CHECK(pd != NULL && fabs(pd->Omega - 0.48920031) < 1e-7);
    if (pd == NULL) {
        zener_branch_free(pair);
        return;
    }
    const double *at = &pair->special_unknowns[(size_t)(pd - pair->special) * zener_hb_dim(&full)];
    zener_branch *p2 = zener_branch_alloc(4000, 64, 1);
    CHECK(p2 != NULL && zener_hb_continue_switch(&PAIR, &full, cs, ZENER_PERIOD_DOUBLING,
                                                 pd->Omega, at, 1, p2, NULL) == ZENER_OK);
    const zener_special_point *end = last_of(p2, ZENER_PERIOD_DOUBLING);
    CHECK(end != NULL && end->located && fabs(end->Omega - 0.87183027) < 1e-7 &&
          fabs(end->mu_re + 1.0) < 1e-6);
    CHECK(p2->n_points > 10 && fabs(p2->points[p2->n_points / 2].orbit.z_mean) > 1e-3);
    zener_branch *out = zener_branch_alloc(16, 4, 0);
    CHECK(zener_hb_continue_switch(&PAIR, &full, cs, ZENER_FOLD, pd->Omega, at, 1, out, NULL) ==
          ZENER_BAD_INPUT);
    zener_hb_settings big = full;
    big.H = 16;  /* its period-2 basis: 65 unknowns */
    double v[ZENER_CONTINUE_MAX_DIM] = {0.0};
    for (size_t j = 0; j < zener_hb_dim(&full); j++)
        v[j] = at[j];
    CHECK(zener_hb_continue_switch(&PAIR, &big, cs, ZENER_PERIOD_DOUBLING, pd->Omega, v, 1, out,
                                   NULL) == ZENER_BAD_INPUT);
    big.H = 15;
    big.period = 2;
    CHECK(zener_hb_continue_switch(&PAIR, &big, cs, ZENER_PERIOD_DOUBLING, pd->Omega, v, 1, out,
                                   NULL) == ZENER_BAD_INPUT);
    zener_branch_free(out);
    zener_branch_free(p2);
    zener_branch_free(pair);
}

static void test_hb_switch_at_a_pitchfork_reaches_the_other_pitchfork_on_the_pair(void)
{
    zener_hb_settings s;
    zener_hb_settings_default(&s);
    s.H = 15;
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    cs.Omega_min = 0.2;
    cs.Omega_max = 5.0;
    zener_branch *sym = zener_branch_alloc(4000, 64, 1);
    double v[ZENER_CONTINUE_MAX_DIM] = {0.0};
    v[0] = 0.05;
    CHECK(sym != NULL && zener_hb_continue(&PAIR, &s, &cs, 0.2, v, sym, NULL) == ZENER_OK);
    const zener_special_point *pf = NULL;
    for (size_t i = 0; i < sym->n_special && pf == NULL; i++)
        if (sym->special[i].kind == ZENER_PITCHFORK)
            pf = &sym->special[i];
    CHECK(pf != NULL && fabs(pf->Omega - 0.48846202525) < 1e-8);
    if (pf == NULL) {
        zener_branch_free(sym);
        return;
    }
    const double *start = &sym->special_unknowns[(size_t)(pf - sym->special) * zener_hb_dim(&s)];
    double c0_sign[2] = {0.0, 0.0};
    for (int side = -1; side <= 1; side += 2) {
        zener_branch *pair = zener_branch_alloc(4000, 64, 1);
        CHECK(pair != NULL &&
              zener_hb_continue_switch(&PAIR, &s, &cs, ZENER_PITCHFORK, pf->Omega, start, side,
                                       pair, NULL) ==
                  ZENER_OK);
        const zener_special_point *end = last_of(pair, ZENER_PITCHFORK);
        /* it ends at the other pitchfork, located, its half-period multiplier -1 */
        CHECK(end != NULL && end->located && fabs(end->Omega - 0.92637452039) < 1e-8 &&
              fabs(end->mu_re + 1.0) < 1e-6);
        CHECK(last_of(pair, ZENER_PERIOD_DOUBLING) != NULL);
        /* asymmetric on the way: the mean of z (c_0) nonzero, of the side's sign */
        const zener_orbit *mid = &pair->points[pair->n_points / 2].orbit;
        CHECK(fabs(mid->z_mean) > 1e-3);
        c0_sign[(side + 1) / 2] = mid->z_mean;
        zener_branch_free(pair);
    }
    CHECK(c0_sign[0] * c0_sign[1] < 0.0 && c0_sign[1] > 0.0);  /* mirror images */
    test_hb_switch_at_a_period_doubling_reaches_the_other_on_the_period2_branch(&s, &cs, pf, start);
    zener_branch b = {0};
    zener_branch *out = zener_branch_alloc(16, 4, 0);
    CHECK(zener_hb_continue_switch(&PAIR, &s, &cs, ZENER_PITCHFORK, pf->Omega, start, 0, out,
                                   NULL) == ZENER_BAD_INPUT);
    CHECK(zener_hb_continue_switch(&PAIR, &s, &cs, ZENER_PITCHFORK, pf->Omega, NULL, 1, out,
                                   NULL) == ZENER_BAD_INPUT);
    CHECK(zener_hb_continue_switch(&PAIR, &s, &cs, ZENER_PITCHFORK, 10.0, start, 1, out,
                                   NULL) == ZENER_BAD_INPUT);
    CHECK(zener_hb_continue_switch(&PAIR, &s, &cs, ZENER_PITCHFORK, pf->Omega, start, 1, &b,
                                   NULL) == ZENER_BAD_INPUT);
    /* far from either pitchfork (Omega = 2): none found within 0.05 in ln Omega */
    CHECK(zener_hb_continue_switch(&PAIR, &s, &cs, ZENER_PITCHFORK, 2.0, &sym->unknowns[0], 1,
                                   out, NULL) == ZENER_NOT_CONVERGED);
    zener_branch_free(out);
    zener_branch_free(sym);
}

/* The variational equations' own stepper keeps their step budget: an orbit that needs
 * more steps than max_steps ends MAX_STEPS with no amplitudes, having taken at most the
 * budget; with the budget it needs, the same orbit is OK. */
static void test_hb_multipliers_keep_their_step_budget(void)
{
    zener_hb_settings s;
    zener_hb_settings_default(&s);
    double v[10] = {-0.4}, out_v[10];
    zener_orbit o;
    CHECK(zener_hb_solve(&PAPER, &s, 0.5, v, out_v, &o) == ZENER_OK && o.steps > 8);
    const long needed = o.steps;
    s.max_steps = needed - 1;
    CHECK(zener_hb_solve(&PAPER, &s, 0.5, v, out_v, &o) == ZENER_MAX_STEPS &&
          o.status == ZENER_MAX_STEPS && isnan(o.X) && o.steps <= s.max_steps);
    s.max_steps = needed;
    CHECK(zener_hb_solve(&PAPER, &s, 0.5, v, out_v, &o) == ZENER_OK && o.steps == needed);
}

int main(void)
{
    test_hb_jacobian_is_the_derivative_of_the_residual(0, 1);
    test_hb_jacobian_is_the_derivative_of_the_residual(1, 1);
    test_hb_jacobian_is_the_derivative_of_the_residual(1, 2);
    test_hb_period2_residual_of_a_period1_orbit_is_its_own();
    test_hb_projection_is_exact_from_4H_plus_1_samples();
    test_hb_inputs_are_checked();
    test_hb_solve_many_is_each_point_solved_alone_and_cancels();
    test_hb_multipliers_keep_their_step_budget();
    test_hb_switch_at_a_pitchfork_reaches_the_other_pitchfork_on_the_pair();
    return harness_report("hb");
}
