/* test_ensemble.c: zener_ensemble: its settings, bad input, the rest start settling on
 * shooting's orbit, escape far out, the budgets, threads, the cancel flag. */
#include <math.h>
#include <string.h>

#include "harness.h"

static void test_ensemble_settings_default_valid_and_each_bound_rejected(void)
{
    zener_ensemble_settings s;
    zener_ensemble_settings_default(&s);
    CHECK(zener_ensemble_settings_check(&s) == ZENER_OK);
    CHECK(s.method == ZENER_DOP853 && zener_method_native(s.method));
    CHECK(zener_ensemble_settings_check(NULL) == ZENER_BAD_INPUT);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, method, ZENER_RKF45);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, method, ZENER_AUTO);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, rtol, 0.0);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, atol, NAN);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, max_periods, 0);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, max_period, 0);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, max_period,
             zener_ensemble_period_max() + 1);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, recurrence_tol, 0.0);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, recurrence_tol, 1.0);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, recurrence_tol, NAN);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, confirm, 0);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, max_steps, 0);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, escape_factor, 1.0);
    REJECTED(zener_ensemble_settings, zener_ensemble_settings_check, s, coordinates, 2);
    zener_ensemble_settings ok = s;
    ok.method = ZENER_RODAS5P;
    CHECK(zener_ensemble_settings_check(&ok) == ZENER_OK);
}

static void test_ensemble_rejects_bad_input_per_call_and_per_start(void)
{
    zener_ensemble_settings s;
    zener_ensemble_settings_default(&s);
    const double starts[6] = {0.0, 0.0, 0.25, 0.0, NAN, 0.0};
    zener_start out[2];
    double orbit[2 * 8 * 3];
    zener_params p = PAPER;
    p.N = -1.0;
    CHECK(zener_ensemble(&p, &s, 1.0, 0.0, 2, starts, 1, out, orbit, NULL) == ZENER_BAD_INPUT);
    CHECK(out[0].status == ZENER_BAD_INPUT && out[1].status == ZENER_BAD_INPUT &&
          isnan(orbit[0]) && isnan(out[0].section[0]));
    CHECK(zener_ensemble(&PAPER, &s, 0.0, 0.0, 2, starts, 1, out, orbit, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_ensemble(&PAPER, &s, 1.0, INFINITY, 2, starts, 1, out, NULL, NULL) ==
          ZENER_BAD_INPUT);
    CHECK(zener_ensemble(&PAPER, &s, 1.0, 0.0, 2, NULL, 1, out, NULL, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_ensemble(&PAPER, &s, 1.0, 0.0, 2, starts, -1, out, NULL, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_ensemble(&PAPER, &s, 1.0, 0.0, 2, starts, 1, NULL, NULL, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_ensemble(&PAPER, NULL, 1.0, 0.0, 2, starts, 1, out, orbit, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_ensemble(&PAPER, &s, 1.0, 0.0, 0, NULL, 1, out, NULL, NULL) == ZENER_OK);
    /* a start not finite is its own bad input */
    CHECK(zener_ensemble(&PAPER, &s, 2.0, 0.0, 2, starts, 2, out, orbit, NULL) == ZENER_OK);
    CHECK(out[1].status == ZENER_BAD_INPUT && out[1].steps == 0 && isnan(orbit[24]));
    CHECK(out[0].status != ZENER_BAD_INPUT);
}

/* The rest start (z = z' = 0, z'' = X0 Omega^2) at Omega = 2 (one orbit, above the
 * resonance) settles with period 1 on the orbit shooting finds, its section that orbit's
 * start y0. */
static void test_rest_start_settles_on_the_shooting_orbit(void)
{
    const double W = 2.0;
    zener_ensemble_settings s;
    zener_ensemble_settings_default(&s);
    s.recurrence_tol = 1e-9;
    const double start[3] = {0.0, 0.0, PAPER.X0 * W * W};
    zener_start out;
    double orbit[8 * 3];
    CHECK(zener_ensemble(&PAPER, &s, W, 0.0, 1, start, 1, &out, orbit, NULL) == ZENER_OK);
    CHECK(out.status == ZENER_OK && out.period == 1 && out.steps > 0);
    CHECK(out.t_settled > 0.0 && out.t_settled <= out.periods * 2.0 * M_PI / W + 1e-9);
    CHECK(isnan(out.t_escape) && isnan(orbit[3]) && memcmp(orbit, out.section, 3 * 8) == 0);
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    zener_orbit o;
    CHECK(zener_shoot(&PAPER, &ps, W, out.section, &o) == ZENER_OK && o.stable);
    double err = 0.0;
    const double scale[3] = {1.0, 1.0 / W, 1.0 / (W * W)};
    for (int i = 0; i < 3; i++)
        err = fmax(err, fabs(o.y0[i] - out.section[i]) * scale[i]);
    CHECK(err < 1e-7);
}

/* A start beyond the barrier |z| = 1 / sqrt(-gamma) runs away: escaped, in finite time. */
static void test_start_far_out_escapes_in_finite_time(void)
{
    zener_ensemble_settings s;
    zener_ensemble_settings_default(&s);
    const double start[3] = {10.0, 0.0, 0.0};
    zener_start out;
    CHECK(zener_ensemble(&PAPER, &s, 0.8, 0.0, 1, start, 1, &out, NULL, NULL) == ZENER_OK);
    CHECK(out.status == ZENER_ESCAPED && isfinite(out.t_escape) && out.t_escape > 0.0 &&
          out.t_escape < 2.0 * M_PI / 0.8 && isnan(out.section[0]) && out.period == 0);
}

/* The budgets end a start with a status: unsettled after max_periods, max_steps after its
 * steps. */
static void test_budgets_give_unsettled_and_max_steps(void)
{
    zener_ensemble_settings s;
    zener_ensemble_settings_default(&s);
    s.max_periods = 2;
    const double start[3] = {0.5, 0.0, 0.0};
    zener_start out;
    double orbit[8 * 3];
    CHECK(zener_ensemble(&PAPER, &s, 0.8, 0.0, 1, start, 1, &out, orbit, NULL) == ZENER_OK);
    CHECK(out.status == ZENER_UNSETTLED && out.periods == 2 && isfinite(out.section[0]) &&
          isnan(orbit[0]) && out.period == 0 && isnan(out.t_settled));
    zener_ensemble_settings_default(&s);
    s.max_steps = 5;
    CHECK(zener_ensemble(&PAPER, &s, 0.8, 0.0, 1, start, 1, &out, orbit, NULL) == ZENER_OK);
    CHECK(out.status == ZENER_MAX_STEPS && out.steps == 5 && isnan(out.section[0]));
}

static void test_ensemble_threads_give_identical_bits(void)
{
    zener_ensemble_settings s;
    zener_ensemble_settings_default(&s);
    enum { n = 12 };
    double starts[3 * n];
    for (int i = 0; i < n; i++) {
        starts[3 * i] = -3.0 + 0.5 * i;
        starts[3 * i + 1] = 0.3 * (i % 3) - 0.3;
        starts[3 * i + 2] = 0.0;
    }
    zener_start a[n], b[n];
    double oa[n * 24], ob[n * 24];
    CHECK(zener_ensemble(&PAPER, &s, 0.8, 0.7, n, starts, 1, a, oa, NULL) == ZENER_OK);
    CHECK(zener_ensemble(&PAPER, &s, 0.8, 0.7, n, starts, 2, b, ob, NULL) == ZENER_OK);
    int same = memcmp(oa, ob, sizeof oa) == 0, escaped = 0, settled = 0;
    for (int i = 0; i < n; i++) {
        same &= memcmp(a[i].section, b[i].section, sizeof a[i].section) == 0 &&
                a[i].steps == b[i].steps && a[i].status == b[i].status &&
                memcmp(&a[i].t_escape, &b[i].t_escape, sizeof(double)) == 0;
        escaped += a[i].status == ZENER_ESCAPED;
        settled += a[i].status == ZENER_OK;
    }
    CHECK(same);
    CHECK(escaped > 0 && settled > 0);  /* the starts cover both fates */
}

static void test_cancel_flag_stops_the_ensemble(void)
{
    zener_ensemble_settings s;
    zener_ensemble_settings_default(&s);
    const double starts[6] = {0.0, 0.0, 0.64, 0.5, 0.0, 0.0};
    zener_start out[2];
    zener_progress progress = {0, 1};
    CHECK(zener_ensemble(&PAPER, &s, 0.8, 0.0, 2, starts, 2, out, NULL, &progress) ==
          ZENER_CANCELLED);
    CHECK(out[0].status == ZENER_CANCELLED && out[1].status == ZENER_CANCELLED &&
          out[0].steps == 0 && progress.done == 2);
}

int main(void)
{
    test_ensemble_settings_default_valid_and_each_bound_rejected();
    test_ensemble_rejects_bad_input_per_call_and_per_start();
    test_rest_start_settles_on_the_shooting_orbit();
    test_start_far_out_escapes_in_finite_time();
    test_budgets_give_unsettled_and_max_steps();
    test_ensemble_threads_give_identical_bits();
    test_cancel_flag_stops_the_ensemble();
    return harness_report("ensemble");
}
