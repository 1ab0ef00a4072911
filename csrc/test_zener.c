/* test_zener.c: C-level checks of the public surface (run by ctest).
 * The physics is tested from Python; here: input checks, statuses, no abort paths. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "zener.h"

static int passed = 0, failed = 0;

#define CHECK(cond)                                                          \
    do {                                                                     \
        if (cond) {                                                          \
            passed++;                                                        \
        } else {                                                             \
            failed++;                                                        \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
        }                                                                    \
    } while (0)

static const zener_params PAPER = {3.0, 0.1, -0.1, 1.0};

static zener_settings short_run(void)
{
    zener_settings s;
    zener_settings_default(&s);
    s.t_end = 60.0;
    s.window = 0.5;
    return s;
}

static void test_params_are_checked(void)
{
    zener_params p = PAPER;
    CHECK(zener_params_check(&p) == ZENER_OK);
    CHECK(zener_params_check(NULL) == ZENER_BAD_INPUT);
    p.N = 0.0;
    CHECK(zener_params_check(&p) == ZENER_BAD_INPUT);
    p = PAPER;
    p.xi0 = -1.0;
    CHECK(zener_params_check(&p) == ZENER_BAD_INPUT);
    p = PAPER;
    p.gamma = NAN;
    CHECK(zener_params_check(&p) == ZENER_BAD_INPUT);
    p = PAPER;
    p.X0 = INFINITY;
    CHECK(zener_params_check(&p) == ZENER_BAD_INPUT);
}

static void test_settings_are_checked(void)
{
    zener_settings s;
    zener_settings_default(&s);
    CHECK(zener_settings_check(&s) == ZENER_OK);
    CHECK(s.t_end == 600.0 && s.window == 0.1 && s.method == ZENER_RKF45);
    zener_settings b = s;
    b.t_end = 0.0;
    CHECK(zener_settings_check(&b) == ZENER_BAD_INPUT);
    b = s;
    b.window = 1.5;
    CHECK(zener_settings_check(&b) == ZENER_BAD_INPUT);
    b = s;
    b.window = 0.0;
    CHECK(zener_settings_check(&b) == ZENER_BAD_INPUT);
    b = s;
    b.method = 42;
    CHECK(zener_settings_check(&b) == ZENER_BAD_INPUT);
    b = s;
    b.rtol = 0.0;
    CHECK(zener_settings_check(&b) == ZENER_BAD_INPUT);
    b = s;
    b.atol = -1.0;
    CHECK(zener_settings_check(&b) == ZENER_BAD_INPUT);
    b = s;
    b.max_steps = 0;
    CHECK(zener_settings_check(&b) == ZENER_BAD_INPUT);
    b = s;
    b.escape_factor = 0.5;
    CHECK(zener_settings_check(&b) == ZENER_BAD_INPUT);
    b = s;
    b.coordinates = 7;
    CHECK(zener_settings_check(&b) == ZENER_BAD_INPUT);
}

static void test_names(void)
{
    CHECK(zener_method_from_name("rkf45") == ZENER_RKF45);
    CHECK(zener_method_from_name("rk8pd") == ZENER_RK8PD);
    CHECK(zener_method_from_name("euler") == -1);
    CHECK(zener_method_from_name(NULL) == -1);
    CHECK(strcmp(zener_method_name(ZENER_RK2), "rk2") == 0);
    CHECK(zener_method_name(-1) == NULL);
    CHECK(strcmp(zener_status_name(ZENER_ESCAPED), "escaped") == 0);
    CHECK(strcmp(zener_status_name(99), "unknown") == 0);
}

static void test_sweep_rejects_bad_input_per_point(void)
{
    zener_settings s = short_run();
    const double W[3] = {1.0, 2.0, 3.0};
    zener_point out[3];
    zener_params p = PAPER;
    p.xi0 = 0.0;
    CHECK(zener_sweep(&p, &s, 3, W, NULL, 1, out, NULL) == ZENER_BAD_INPUT);
    CHECK(out[0].status == ZENER_BAD_INPUT && out[2].status == ZENER_BAD_INPUT && isnan(out[1].X));
    CHECK(zener_sweep(&PAPER, &s, 3, W, NULL, -1, out, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_sweep(&PAPER, &s, 3, NULL, NULL, 1, out, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_sweep(&PAPER, &s, 3, W, NULL, 1, NULL, NULL) == ZENER_BAD_INPUT);

    /* one bad frequency is that point's status, not the sweep's */
    const double W2[3] = {2.0, -1.0, NAN};
    CHECK(zener_sweep(&PAPER, &s, 3, W2, NULL, 2, out, NULL) == ZENER_OK);
    CHECK(out[0].status == ZENER_OK && out[1].status == ZENER_BAD_INPUT &&
          out[2].status == ZENER_BAD_INPUT);
    CHECK(isfinite(out[0].X) && out[0].X > 0.0 && out[0].steps > 0);

    const double y0_bad[3] = {0.0, NAN, 0.0};
    CHECK(zener_solve(&PAPER, &s, 2.0, y0_bad, &out[0], NULL) == ZENER_BAD_INPUT);
    CHECK(zener_sweep(&PAPER, &s, 0, NULL, NULL, 0, out, NULL) == ZENER_OK);
}

static void test_simulate_checks_sample_times(void)
{
    zener_settings s = short_run();
    zener_point out;
    double t[3] = {0.0, 30.0, 10.0}, x[3], z[3], x1[3];
    CHECK(zener_simulate(&PAPER, &s, 2.0, NULL, 3, t, x, z, x1, &out, NULL) == ZENER_BAD_INPUT);
    t[2] = 61.0;
    CHECK(zener_simulate(&PAPER, &s, 2.0, NULL, 3, t, x, z, x1, &out, NULL) == ZENER_BAD_INPUT);
    t[2] = 60.0;
    CHECK(zener_simulate(&PAPER, &s, 2.0, NULL, 3, t, NULL, z, x1, &out, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_simulate(&PAPER, &s, 2.0, NULL, 3, t, x, z, x1, &out, NULL) == ZENER_OK);
    /* at rest at tau = 0: the mass moves with the base, x = x0 = X0, z = 0, x1 = x0 */
    CHECK(x[0] == 1.0 && z[0] == 0.0 && fabs(x1[0] - 1.0) < 1e-15);
    CHECK(isfinite(x[2]) && isfinite(z[2]) && isfinite(x1[2]));
}

static void test_escape_is_a_status(void)
{
    /* strong softening, large base motion near resonance: thrown over the barrier */
    const zener_params p = {3.0, 0.1, -0.5, 2.0};
    zener_settings s = short_run();
    zener_point out;
    CHECK(zener_solve(&p, &s, 1.0, NULL, &out, NULL) == ZENER_ESCAPED);
    CHECK(out.status == ZENER_ESCAPED && isnan(out.X) && out.steps > 0);
}

static void test_step_budget_is_a_status(void)
{
    zener_settings s = short_run();
    s.max_steps = 10;
    zener_point out;
    CHECK(zener_solve(&PAPER, &s, 5.0, NULL, &out, NULL) == ZENER_MAX_STEPS);
    CHECK(out.steps == 10 && isnan(out.Z));
}

static void test_threads_give_identical_bits(void)
{
    zener_settings s = short_run();
    double W[9];
    for (int i = 0; i < 9; i++)
        W[i] = 0.3 * (i + 1);
    zener_point a[9], b[9];
    CHECK(zener_sweep(&PAPER, &s, 9, W, NULL, 1, a, NULL) == ZENER_OK);
    CHECK(zener_sweep(&PAPER, &s, 9, W, NULL, 3, b, NULL) == ZENER_OK);
    int same = 1;
    for (int i = 0; i < 9; i++)
        same &= (memcmp(&a[i].X, &b[i].X, sizeof a[i].X) == 0 && a[i].steps == b[i].steps &&
                 memcmp(&a[i].Z, &b[i].Z, sizeof a[i].Z) == 0);
    CHECK(same);
}

static void test_cancel_flag_stops_the_sweep(void)
{
    zener_settings s = short_run();
    const double W[4] = {1.0, 2.0, 3.0, 4.0};
    zener_point out[4];
    zener_progress progress = {0, 1};
    CHECK(zener_sweep(&PAPER, &s, 4, W, NULL, 2, out, &progress) == ZENER_CANCELLED);
    CHECK(out[0].status == ZENER_CANCELLED && out[3].status == ZENER_CANCELLED);
    CHECK(progress.done == 4);
}

/* ---- periodic orbits ---- */

static void test_periodic_inputs_are_checked(void)
{
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    CHECK(zener_periodic_settings_check(&ps) == ZENER_PERIODIC_CONVERGED);
    CHECK(ps.method == ZENER_RK8PD);
    zener_periodic_settings b = ps;
    b.tol = 0.0;
    CHECK(zener_periodic_settings_check(&b) == ZENER_PERIODIC_BAD_INPUT);
    b = ps;
    b.steps_per_period = 4;
    CHECK(zener_periodic_settings_check(&b) == ZENER_PERIODIC_BAD_INPUT);
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    CHECK(zener_continuation_settings_check(&cs) == ZENER_PERIODIC_CONVERGED);
    zener_continuation_settings cb = cs;
    cb.Omega_max = cb.Omega_min;
    CHECK(zener_continuation_settings_check(&cb) == ZENER_PERIODIC_BAD_INPUT);

    zener_orbit orbit;
    const double y0[3] = {0.0, 0.0, 1.0};
    zener_params p = PAPER;
    p.N = -1.0;
    CHECK(zener_shoot(&p, &ps, 2.0, y0, &orbit) == ZENER_PERIODIC_BAD_INPUT);
    CHECK(zener_shoot(&PAPER, &ps, 0.0, y0, &orbit) == ZENER_PERIODIC_BAD_INPUT);
    CHECK(zener_shoot(&PAPER, &ps, 2.0, NULL, &orbit) == ZENER_PERIODIC_BAD_INPUT);
    CHECK(zener_shoot(&PAPER, &b, 2.0, y0, &orbit) == ZENER_PERIODIC_BAD_INPUT);
    CHECK(strcmp(zener_periodic_status_name(ZENER_PERIODIC_ESCAPED), "escaped") == 0);
    CHECK(strcmp(zener_special_name(ZENER_FOLD), "fold") == 0);
    CHECK(strcmp(zener_periodic_status_name(42), "unknown") == 0);

    zener_branch_point points[4];
    zener_special_point special[2];
    size_t np = 0, ns = 0;
    CHECK(zener_continue(&PAPER, &ps, &cb, 2.0, y0, 1, 4, points, &np, 2, special, &ns, NULL) ==
          ZENER_PERIODIC_BAD_INPUT);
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
    CHECK(zener_shoot(&p, &ps, W, guess, &orbit) == ZENER_PERIODIC_CONVERGED);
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
    CHECK(status == ZENER_PERIODIC_ESCAPED || status == ZENER_PERIODIC_NOT_CONVERGED);
    CHECK(orbit.status == status);
}

static void test_cancelled_shooting_sweep(void)
{
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    const double W[2] = {2.0, 3.0}, y0[6] = {0};
    zener_orbit out[2];
    zener_progress progress = {0, 1};
    CHECK(zener_shoot_many(&PAPER, &ps, 2, W, y0, out, &progress) == ZENER_PERIODIC_CANCELLED);
    CHECK(out[0].status == ZENER_PERIODIC_CANCELLED && out[1].status == ZENER_PERIODIC_CANCELLED);
}

int main(void)
{
    test_params_are_checked();
    test_settings_are_checked();
    test_names();
    test_sweep_rejects_bad_input_per_point();
    test_simulate_checks_sample_times();
    test_escape_is_a_status();
    test_step_budget_is_a_status();
    test_threads_give_identical_bits();
    test_cancel_flag_stops_the_sweep();
    test_periodic_inputs_are_checked();
    test_linear_orbit_is_found_from_a_poor_guess();
    test_shooting_into_the_barrier_is_a_status();
    test_cancelled_shooting_sweep();
    printf("%d passed, %d failed\n", passed, failed);
    return failed != 0;
}
