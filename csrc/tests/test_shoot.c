/* test_shoot.c: periodic orbits by shooting: input checks, a linear orbit against eq.
 * 6, statuses. */
#include <math.h>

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

int main(void)
{
    test_periodic_inputs_are_checked();
    test_linear_orbit_is_found_from_a_poor_guess();
    test_shooting_into_the_barrier_is_a_status();
    test_cancelled_shooting_sweep();
    test_period_step_budget_is_max_steps();
    return harness_report("shoot");
}
