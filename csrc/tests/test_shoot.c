/* test_shoot.c: periodic orbits by shooting: input checks, a linear orbit against eq.
 * 6, statuses. */
#include <float.h>
#include <math.h>

#include "../flow.h"
#include "harness.h"

static void test_periodic_inputs_are_checked(void)
{
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    CHECK(zener_periodic_settings_check(&ps) == ZENER_OK);
    CHECK(ps.method == ZENER_RK8PD);
    REJECTED(zener_periodic_settings, zener_periodic_settings_check, ps, tol, 0.0);
    REJECTED(zener_periodic_settings, zener_periodic_settings_check, ps, steps_per_period, 4);
    REJECTED(zener_periodic_settings, zener_periodic_settings_check, ps, max_halvings, -1);
    REJECTED(zener_periodic_settings, zener_periodic_settings_check, ps, segments, -1);
    REJECTED(zener_periodic_settings, zener_periodic_settings_check, ps, segments,
             zener_segments_max() + 1);
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    CHECK(zener_continuation_settings_check(&cs) == ZENER_OK && cs.direction == 1);
    REJECTED(zener_continuation_settings, zener_continuation_settings_check, cs, Omega_max, 0.1);
    REJECTED(zener_continuation_settings, zener_continuation_settings_check, cs, direction, 0);
    REJECTED(zener_continuation_settings, zener_continuation_settings_check, cs, ds_max, 1e-3);

    zener_orbit orbit;
    const double y0[3] = {0.0, 0.0, 1.0};
    zener_params p = PAPER;
    p.N = -1.0;
    CHECK(zener_shoot(&p, &ps, 2.0, y0, &orbit) == ZENER_BAD_INPUT);
    CHECK(zener_shoot(&PAPER, &ps, 0.0, y0, &orbit) == ZENER_BAD_INPUT);
    CHECK(zener_shoot(&PAPER, &ps, 2.0, NULL, &orbit) == ZENER_BAD_INPUT);
    zener_periodic_settings loose = ps;
    loose.tol = 0.0;
    CHECK(zener_shoot(&PAPER, &loose, 2.0, y0, &orbit) == ZENER_BAD_INPUT);
    CHECK(orbit.status == ZENER_BAD_INPUT && isnan(orbit.X));

    zener_branch_point points[4];
    zener_special_point special[2];
    zener_branch branch = {4, points, 7, 2, special, 7, NULL, NULL, 0, 0, 0, 0};
    cs.direction = 0;
    CHECK(zener_continue(&PAPER, &ps, &cs, 2.0, y0, &branch, NULL) == ZENER_BAD_INPUT);
    CHECK(branch.n_points == 0 && branch.n_special == 0);
    cs.direction = -1;
    CHECK(zener_continue(&PAPER, &ps, &cs, 200.0, y0, &branch, NULL) == ZENER_BAD_INPUT);
    branch.points = NULL;
    CHECK(zener_continue(&PAPER, &ps, &cs, 2.0, y0, &branch, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_continue(&PAPER, &ps, &cs, 2.0, y0, NULL, NULL) == ZENER_BAD_INPUT);
}

static void test_linear_orbit_is_found_from_a_poor_guess(void)
{
    /* gamma = 0: the orbit is unique; |x|/X0 peaks at |T| of eq. 6 */
    const zener_params p = {3.0, 0.2, 0.0, 1.0};
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    const double W = 1.7, a = p.N / (2.0 * p.xi0);
    const double T = sqrt((W * W * 16.0 + a * a) /
                          (a * a * pow(1.0 - W * W, 2) + W * W * pow(4.0 - W * W, 2)));
    const double guess[3] = {0.0, 0.0, 0.0};
    zener_orbit orbit;
    CHECK(zener_shoot(&p, &ps, W, guess, &orbit) == ZENER_OK);
    CHECK(fabs(orbit.X / T - 1.0) < 1e-8);
    CHECK(orbit.stable == 1 && orbit.iterations >= 1);
}

static void test_shooting_into_the_barrier_is_a_status(void)
{
    /* strong softening, a guess far beyond the barrier: escaped or not converged, no abort */
    const zener_params p = {3.0, 0.1, -0.5, 2.0};
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    const double guess[3] = {30.0, 0.0, 0.0};
    zener_orbit orbit;
    const int status = zener_shoot(&p, &ps, 1.0, guess, &orbit);
    CHECK(status == ZENER_ESCAPED || status == ZENER_NOT_CONVERGED);
    CHECK(orbit.status == status);
}

static void test_cancelled_shooting_sweep(void)
{
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    const double W[2] = {2.0, 3.0}, y0[6] = {0};
    zener_orbit out[2];
    zener_progress progress = {0, 1};
    CHECK(zener_shoot_many(&PAPER, &ps, 2, W, y0, out, &progress) == ZENER_CANCELLED);
    CHECK(out[0].status == ZENER_CANCELLED && out[1].status == ZENER_CANCELLED);
    CHECK(progress.done == 2);
}

static void test_period_step_budget_is_max_steps(void)
{
    /* a period takes at least steps_per_period steps: a budget of 10 runs out on the first guess */
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    ps.max_steps = 10;
    const double guess[3] = {0.0, 0.0, 0.0};
    zener_orbit orbit;
    CHECK(zener_shoot(&PAPER, &ps, 2.0, guess, &orbit) == ZENER_MAX_STEPS);
    CHECK(orbit.status == ZENER_MAX_STEPS && orbit.iterations == 1 && orbit.steps == 10);
    CHECK(isnan(orbit.X));
}

/* One period map of the flow of dim with method from the integrator state y at W
 * (rtol = atol = 1e-12). */
static int period_map(int method, size_t dim, double W, const double y[3], zener_period_map *pm)
{
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    ps.method = method;
    ps.rtol = ps.atol = 1e-12;
    zener_flow *f = zener_flow_alloc(&ps, dim);
    if (f == NULL)
        return ZENER_NO_MEMORY;
    zener_flow_model fm;
    zener_flow_model_init(&fm, &PAPER, &ps, W, dim);
    const int rc = zener_flow_period(f, &fm, &ps, y, pm);
    zener_flow_free(f);
    return rc;
}

static void test_monodromy_and_frequency_derivative_are_those_of_the_period_map(void)
{
    /* central differences of phi_T in y0 (monodromy M) and in Omega (dW, T = 2 pi / Omega
     * moving with it), for the native dop853 loop and for GSL's rk8pd */
    const int methods[2] = {ZENER_DOP853, ZENER_RK8PD};
    const double W = 1.2, y[3] = {1.3, 0.2, -1.1}, d = 1e-5;
    for (int k = 0; k < 2; k++) {
        zener_period_map pm, plus, minus;
        CHECK(period_map(methods[k], ZENER_DIM_SENSITIVITY, W, y, &pm) == ZENER_OK);
        double M_max = 0.0;
        for (int i = 0; i < 9; i++)
            M_max = fmax(M_max, fabs(pm.M[i]));
        double worst = 0.0;
        for (int j = 0; j < 3; j++) {
            double yp[3] = {y[0], y[1], y[2]}, ym[3] = {y[0], y[1], y[2]};
            yp[j] += d;
            ym[j] -= d;
            CHECK(period_map(methods[k], ZENER_DIM_MONODROMY, W, yp, &plus) == ZENER_OK);
            CHECK(period_map(methods[k], ZENER_DIM_MONODROMY, W, ym, &minus) == ZENER_OK);
            for (int i = 0; i < 3; i++)
                worst = fmax(worst, fabs((plus.y[i] - minus.y[i]) / (2.0 * d) - pm.M[3 * i + j]));
        }
        CHECK(M_max > 0.1 && worst < 1e-6 * M_max);
        CHECK(period_map(methods[k], ZENER_DIM_SENSITIVITY, W + d, y, &plus) == ZENER_OK);
        CHECK(period_map(methods[k], ZENER_DIM_SENSITIVITY, W - d, y, &minus) == ZENER_OK);
        double dW_max = 0.0;
        worst = 0.0;
        for (int i = 0; i < 3; i++) {
            dW_max = fmax(dW_max, fabs(pm.dW[i]));
            worst = fmax(worst, fabs((plus.y[i] - minus.y[i]) / (2.0 * d) - pm.dW[i]));
        }
        CHECK(dW_max > 0.1 && worst < 1e-6 * dW_max);
    }
}

static void test_symmetric_orbit_half_period_map_squares_to_the_monodromy(void)
{
    /* eq. 18's symmetry (z, tau) -> (-z, tau + T/2): a symmetric orbit from zener_shoot has
     * phi_{T/2}(y0) = -y0, and M_h = -dphi_{T/2}/dy0 squares to the monodromy; not so at a
     * start off the orbit; for the native dop853 loop and for GSL's rk8pd */
    const int methods[2] = {ZENER_DOP853, ZENER_RK8PD};
    const double W = 2.0, guess[3] = {0.0, 0.0, 0.0};
    for (int k = 0; k < 2; k++) {
        zener_periodic_settings ps;
        zener_periodic_settings_default(&ps);
        ps.method = methods[k];
        ps.rtol = ps.atol = 1e-12;
        ps.tol = 1e-11;
        zener_orbit orbit;
        CHECK(zener_shoot(&PAPER, &ps, W, guess, &orbit) == ZENER_OK);
        double residual, M_h[9], re[3], im[3];
        CHECK(zener_half_period(&PAPER, &ps, W, orbit.y0, &residual, M_h, re, im) == ZENER_OK);
        CHECK(residual < 1e-9);
        zener_model m;
        zener_model_init(&m, &PAPER, W, ps.coordinates, ps.escape_factor);
        double y[3];
        zener_initial_state(&m, orbit.y0, PAPER.X0, y);
        zener_period_map pm;
        CHECK(period_map(methods[k], ZENER_DIM_MONODROMY, W, y, &pm) == ZENER_OK);
        double M_max = 0.0, worst = 0.0;
        for (int i = 0; i < 9; i++)
            M_max = fmax(M_max, fabs(pm.M[i]));
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double sq = 0.0;
                for (int l = 0; l < 3; l++)
                    sq += M_h[3 * i + l] * M_h[3 * l + j];
                worst = fmax(worst, fabs(sq - pm.M[3 * i + j]));
            }
        CHECK(M_max > 0.01 && worst < 1e-8 * fmax(1.0, M_max));
        /* the multipliers are the squares of M_h's eigenvalues (|mu| descending both) */
        for (int i = 0; i < 3; i++)
            CHECK(fabs(hypot(re[i], im[i]) * hypot(re[i], im[i]) -
                       hypot(orbit.mu_re[i], orbit.mu_im[i])) < 1e-8);
        const double off[3] = {orbit.y0[0] + 0.1, orbit.y0[1], orbit.y0[2]};
        CHECK(zener_half_period(&PAPER, &ps, W, off, &residual, NULL, re, im) == ZENER_OK);
        CHECK(residual > 1e-3);
    }
    double residual, re[3], im[3];
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    CHECK(zener_half_period(&PAPER, &ps, 0.0, guess, &residual, NULL, re, im) ==
          ZENER_BAD_INPUT);
    CHECK(zener_half_period(&PAPER, &ps, W, NULL, &residual, NULL, re, im) == ZENER_BAD_INPUT);
}

static void test_native_dop853_period_map_is_rk8pds(void)
{
    /* state, monodromy and dphi/dOmega of one period map at rtol 1e-12, both flow dims */
    const double y[3] = {1.3, 0.2, -1.1};
    zener_period_map native, gsl, native14;
    CHECK(period_map(ZENER_DOP853, ZENER_DIM_SENSITIVITY, 0.7, y, &native) == ZENER_OK);
    CHECK(period_map(ZENER_RK8PD, ZENER_DIM_SENSITIVITY, 0.7, y, &gsl) == ZENER_OK);
    CHECK(period_map(ZENER_DOP853, ZENER_DIM_MONODROMY, 0.7, y, &native14) == ZENER_OK);
    double worst = 0.0;
    for (int i = 0; i < 3; i++) {
        worst = fmax(worst, fabs(native.y[i] - gsl.y[i]) / (1.0 + fabs(gsl.y[i])));
        worst = fmax(worst, fabs(native.dW[i] - gsl.dW[i]) / (1.0 + fabs(gsl.dW[i])));
    }
    for (int i = 0; i < 9; i++) {
        worst = fmax(worst, fabs(native.M[i] - gsl.M[i]) / (1.0 + fabs(gsl.M[i])));
        worst = fmax(worst, fabs(native14.M[i] - gsl.M[i]) / (1.0 + fabs(gsl.M[i])));
    }
    CHECK(worst < 1e-9);
    CHECK(native.steps >= 64 && native14.steps >= 64);  /* the cap T / steps_per_period */
}

static void test_native_dop853_period_overflowing_to_infinity_is_escaped(void)
{
    /* Omega = DBL_MIN: T = 2 pi / Omega overflows, every attempt is NaN; the native loop
     * used to shrink h = inf by 0.2 forever (found by fuzz_zener, seed 1797541312) */
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    ps.method = ZENER_DOP853;
    const double guess[3] = {0.1, 0.0, 0.0};
    zener_orbit orbit;
    CHECK(zener_shoot(&PAPER, &ps, DBL_MIN, guess, &orbit) == ZENER_ESCAPED);
    ps.method = ZENER_RK8PD;  /* as GSL's path says */
    CHECK(zener_shoot(&PAPER, &ps, DBL_MIN, guess, &orbit) == ZENER_ESCAPED);
}

/* Fig. 18 (a)'s curve over (0.3, 1) with segments of the period (rtol = atol = 1e-12,
 * tol = 1e-12); *out owns its buffers. */
static int paper_curve(int segments, zener_branch **out)
{
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    ps.rtol = ps.atol = ps.tol = 1e-12;
    ps.segments = segments;
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    cs.Omega_min = 0.3;
    cs.Omega_max = 1.0;
    *out = zener_branch_alloc(100000, 64, 1);
    const double y0[3] = {0.1, 0.0, 0.0};
    return (*out == NULL) ? ZENER_NO_MEMORY
                          : zener_continue(&PAPER, &ps, &cs, 0.3, y0, *out, NULL);
}

static void test_multiple_shooting_finds_single_shootings_orbits_folds_and_multipliers(void)
{
    /* the same branch as K = 4 segments of T / 4 and as one period: the folds' Omega and
     * multiplier, the end point's orbit (on the bound Omega = 1) and its multipliers (the
     * product of the segments' monodromies) agree to 1e-9 */
    zener_branch *one, *four;
    CHECK(paper_curve(1, &one) == ZENER_OK);
    CHECK(paper_curve(4, &four) == ZENER_OK);
    CHECK(one->n_special == 2 && four->n_special == 2);
    for (size_t i = 0; i < one->n_special && i < four->n_special; i++) {
        const zener_special_point *a = &one->special[i], *b = &four->special[i];
        CHECK(a->kind == ZENER_FOLD && b->kind == ZENER_FOLD && a->located && b->located);
        CHECK(fabs(a->Omega - b->Omega) <= 1e-9 && fabs(a->mu_re - b->mu_re) <= 1e-9);
    }
    const zener_orbit *a = &one->points[one->n_points - 1].orbit,
                      *b = &four->points[four->n_points - 1].orbit;
    CHECK(one->points[0].segments == 1 && four->points[four->n_points - 1].segments == 4);
    CHECK(a->Omega == 1.0 && b->Omega == 1.0);
    CHECK(fabs(a->X - b->X) <= 1e-9 * a->X && fabs(a->Z - b->Z) <= 1e-9 * a->Z);
    for (int i = 0; i < 3; i++) {
        CHECK(fabs(a->y0[i] - b->y0[i]) <= 1e-9);
        CHECK(hypot(a->mu_re[i] - b->mu_re[i], a->mu_im[i] - b->mu_im[i]) <= 1e-9);
    }
    for (int k = 0; k < 5; k++)
        CHECK(fabs(a->X_h[k] - b->X_h[k]) <= 1e-9 && fabs(a->Z_h[k] - b->Z_h[k]) <= 1e-9);
    /* the unknowns kept are single shooting's (3 a row: the start, scaled), for K = 4 too */
    CHECK(one->unknowns != NULL && four->unknowns != NULL);
    if (one->unknowns != NULL && four->unknowns != NULL)
        for (int j = 0; j < 3; j++)
            CHECK(fabs(one->unknowns[3 * (one->n_points - 1) + j] -
                       four->unknowns[3 * (four->n_points - 1) + j]) <= 1e-9);
    zener_branch_free(one);
    zener_branch_free(four);
}

int main(void)
{
    test_periodic_inputs_are_checked();
    test_linear_orbit_is_found_from_a_poor_guess();
    test_shooting_into_the_barrier_is_a_status();
    test_cancelled_shooting_sweep();
    test_period_step_budget_is_max_steps();
    test_monodromy_and_frequency_derivative_are_those_of_the_period_map();
    test_native_dop853_period_map_is_rk8pds();
    test_symmetric_orbit_half_period_map_squares_to_the_monodromy();
    test_native_dop853_period_overflowing_to_infinity_is_escaped();
    test_multiple_shooting_finds_single_shootings_orbits_folds_and_multipliers();
    return harness_report("shoot");
}
