/* test_zener.c: C-level checks (run by ctest).
 * The physics is tested from Python; here: input checks, statuses, no abort
 * paths, and the continuation driver on a residual known in closed form. */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_errno.h>

#include "continue.h"  /* the driver and its residual interface (internal) */
#include "dense.h"     /* the peak scan (internal) */
#include "hb.h"        /* the harmonic-balance problem (internal); model.h with it */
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

/* A copy of base with one field changed to value must be rejected by check. */
#define REJECTED(type, check, base, field, value)      \
    do {                                                 \
        type bad_ = (base);                              \
        bad_.field = (value);                            \
        CHECK(check(&bad_) == ZENER_BAD_INPUT);          \
    } while (0)

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Raises progress->cancel after delay seconds and records when. */
typedef struct {
    zener_progress *progress;
    double delay, raised_at;
} canceller;

static void *cancel_later(void *arg)
{
    canceller *c = arg;
    const struct timespec d = {(time_t)c->delay, (long)((c->delay - (time_t)c->delay) * 1e9)};
    nanosleep(&d, NULL);
    c->raised_at = now();
    __atomic_store_n(&c->progress->cancel, 1, __ATOMIC_RELAXED);
    return NULL;
}

/* Issue 11's longest near-hang (Omega = 1e8, a first step of 0.42 = 7e6 periods, rk4):
 * on f537282 every accepted step was split into ceil(16 h / T) scan pieces, > 30 s. */
static const zener_params LONG_STEP_PARAMS = {1.35252, 0.230205, 0.0, 0.521055};
static const double LONG_STEP_Y0[3] = {-2.0527, -2.7060, 2.0666};
#define LONG_STEP_OMEGA 1e8

static zener_settings long_step_settings(void)
{
    zener_settings s;
    zener_settings_default(&s);
    s.t_end = 8.4665;
    s.window = 0.1696;
    s.method = ZENER_RK4;
    s.rtol = 1.23e-7;
    s.atol = 1.38e-12;
    s.h0 = 0.4224;
    s.max_steps = 20000;
    return s;
}

static void test_a_step_longer_than_the_forcing_period_is_not_taken(void)
{
    /* every step is at most T / 8: the 8.5 time units need 1e9 of them, beyond the budget */
    const zener_settings s = long_step_settings();
    zener_point out;
    const double start = now();
    CHECK(zener_solve(&LONG_STEP_PARAMS, &s, LONG_STEP_OMEGA, LONG_STEP_Y0, &out, NULL) ==
          ZENER_MAX_STEPS);
    CHECK(now() - start < 1.0);
    CHECK(out.steps == s.max_steps && isnan(out.X));
    /* Omega = 1e8 with a first step of 100 (UBSan on f537282: 2.5e10 scan pieces
     * converted to int); the loosest tolerances allowed */
    zener_settings loose = s;
    loose.rtol = loose.atol = zener_tolerance_max();
    loose.h0 = 100.0;
    loose.t_end = 200.0;
    loose.window = 1.0;
    loose.max_steps = 1000;
    CHECK(zener_solve(&PAPER, &loose, LONG_STEP_OMEGA, NULL, &out, NULL) == ZENER_MAX_STEPS);
    CHECK(out.steps == 1000);
}

static void test_peak_scan_work_is_bounded_whatever_the_step(void)
{
    /* a quintic over 1.6e11 periods, or a NaN step: a few pieces, a defined result */
    const double y0[3] = {0.0, 1.0, 0.0}, y1[3] = {1.0, 0.0, -1.0};
    dense_hermite q;
    dense_hermite_fit5(&q, 0.0, y0, 1e12, y1);
    const dense_signal g = {&q, 1.0, 1.0};
    const double start = now();
    const double peak = dense_scan_peak(&g, 0.0, 1.0, 2.0 * M_PI);
    CHECK(now() - start < 0.01 && !isnan(peak));
    q.h = NAN;
    (void)dense_scan_peak(&g, 0.0, 1.0, 2.0 * M_PI);  /* UBSan: no out-of-range conversion */
}

/* The time from raising cancel to the return of a call that would otherwise run on. */
typedef int (*cancellable_call)(zener_progress *progress, void *data);

static double cancel_latency(cancellable_call call, void *data, int *status)
{
    zener_progress progress = {0, 0};
    canceller c = {&progress, 0.2, NAN};
    pthread_t id;
    if (pthread_create(&id, NULL, cancel_later, &c) != 0)
        return INFINITY;
    *status = call(&progress, data);
    const double returned = now();
    pthread_join(id, NULL);
    return returned - c.raised_at;
}

static int long_sweep(zener_progress *progress, void *data)
{
    (void)data;
    zener_settings s = long_step_settings();
    s.max_steps = 1L << 40;
    const double W = LONG_STEP_OMEGA;
    zener_point out;
    return zener_sweep(&LONG_STEP_PARAMS, &s, 1, &W, LONG_STEP_Y0, 1, &out, progress);
}

/* A period map of 2^30 steps (each period map of f537282 ran to its end). */
static zener_periodic_settings long_period_settings(void)
{
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    ps.steps_per_period = 1 << 30;
    ps.max_steps = 1L << 40;
    return ps;
}

static int long_shooting(zener_progress *progress, void *data)
{
    (void)data;
    const zener_periodic_settings ps = long_period_settings();
    const double W = 2.0, y0[3] = {0.0, 0.0, 0.0};
    zener_orbit out;
    const int status = zener_shoot_many(&PAPER, &ps, 1, &W, y0, &out, progress);
    return (out.status == status) ? status : -1;
}

static int long_continuation(zener_progress *progress, void *data)
{
    (void)data;
    const zener_periodic_settings ps = long_period_settings();
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    const double y0[3] = {0.0, 0.0, 0.0};
    zener_branch_point points[2];
    zener_branch branch = {2, points, 0, 0, NULL, 0, NULL, NULL};
    return zener_continue(&PAPER, &ps, &cs, 2.0, y0, &branch, progress);
}

static void test_cancel_is_honoured_within_a_step(void)
{
    const cancellable_call calls[3] = {long_sweep, long_shooting, long_continuation};
    for (int i = 0; i < 3; i++) {
        int status = -1;
        const double latency = cancel_latency(calls[i], NULL, &status);
        CHECK(status == ZENER_CANCELLED);
        CHECK(latency >= 0.0 && latency < 0.05);
    }
}

static void test_omega_bound_is_one_for_every_entry_point(void)
{
    const double W_max = zener_omega_max();
    CHECK(W_max == 1e8);
    CHECK(zener_omega_check(W_max) && zener_omega_check(1e-300));
    CHECK(!zener_omega_check(nextafter(W_max, INFINITY)) && !zener_omega_check(0.0) &&
          !zener_omega_check(-1.0) && !zener_omega_check(NAN) && !zener_omega_check(INFINITY));
    zener_settings s = short_run();
    zener_point pt;
    CHECK(zener_solve(&PAPER, &s, 2.0 * W_max, NULL, &pt, NULL) == ZENER_BAD_INPUT);
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    zener_orbit o;
    const double y0[3] = {0.0, 0.0, 0.0};
    CHECK(zener_shoot(&PAPER, &ps, 2.0 * W_max, y0, &o) == ZENER_BAD_INPUT);
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    cs.Omega_max = 2.0 * W_max;
    CHECK(zener_continuation_settings_check(&cs) == ZENER_BAD_INPUT);
}

static void test_params_are_checked(void)
{
    CHECK(zener_params_check(&PAPER) == ZENER_OK);
    CHECK(zener_params_check(NULL) == ZENER_BAD_INPUT);
    REJECTED(zener_params, zener_params_check, PAPER, N, 0.0);
    REJECTED(zener_params, zener_params_check, PAPER, xi0, -1.0);
    REJECTED(zener_params, zener_params_check, PAPER, gamma, NAN);
    REJECTED(zener_params, zener_params_check, PAPER, X0, INFINITY);
}

static void test_settings_are_checked(void)
{
    zener_settings s;
    zener_settings_default(&s);
    CHECK(zener_settings_check(&s) == ZENER_OK);
    CHECK(s.t_end == 600.0 && s.window == 0.1 && s.method == ZENER_RKF45);
    CHECK(zener_settings_check(NULL) == ZENER_BAD_INPUT);
    REJECTED(zener_settings, zener_settings_check, s, t_end, 0.0);
    REJECTED(zener_settings, zener_settings_check, s, window, 1.5);
    REJECTED(zener_settings, zener_settings_check, s, window, 0.0);
    REJECTED(zener_settings, zener_settings_check, s, method, 42);
    REJECTED(zener_settings, zener_settings_check, s, rtol, 0.0);
    REJECTED(zener_settings, zener_settings_check, s, atol, -1.0);
    REJECTED(zener_settings, zener_settings_check, s, max_steps, 0);
    REJECTED(zener_settings, zener_settings_check, s, escape_factor, 0.5);
    REJECTED(zener_settings, zener_settings_check, s, coordinates, 7);
    REJECTED(zener_settings, zener_settings_check, s, settle_tol, -1.0);
}

static void test_tolerances_are_bounded(void)
{
    const double tol_max = zener_tolerance_max();
    CHECK(tol_max == 1e-2);
    zener_settings s = short_run();
    s.rtol = s.atol = tol_max;
    CHECK(zener_settings_check(&s) == ZENER_OK);
    REJECTED(zener_settings, zener_settings_check, s, rtol, nextafter(tol_max, 1.0));
    REJECTED(zener_settings, zener_settings_check, s, atol, 1e20);
    REJECTED(zener_settings, zener_settings_check, s, atol, INFINITY);
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    REJECTED(zener_periodic_settings, zener_periodic_settings_check, ps, rtol, 1e10);
    REJECTED(zener_periodic_settings, zener_periodic_settings_check, ps, atol, 0.5);
}

static void test_an_amplitude_below_the_absolute_tolerance_is_unresolved(void)
{
    /* gamma = 0, Omega = 1000: eq. 6 gives |x|/X0 = 4.0e-6, 0.04 atol; f537282 said
     * "ok" with X = 1.2e-3, 305 times that */
    const zener_params linear = {3.0, 0.1, 0.0, 1.0};
    zener_settings s;
    zener_settings_default(&s);
    s.rtol = s.atol = 1e-4;
    zener_point out;
    CHECK(zener_solve(&linear, &s, 1000.0, NULL, &out, NULL) == ZENER_UNRESOLVED);
    CHECK(out.status == ZENER_UNRESOLVED && isnan(out.X) && isnan(out.Z) && out.steps > 0);
    CHECK(strcmp(zener_status_name(ZENER_UNRESOLVED), "unresolved") == 0);
    /* the default tolerances resolve it (over 60 time units, with transient) */
    s = short_run();
    CHECK(zener_solve(&linear, &s, 1000.0, NULL, &out, NULL) == ZENER_OK);
    CHECK(out.X >= 100.0 * s.atol && isfinite(out.Z));
}

static void test_a_window_that_cannot_hold_a_measurement_is_refused(void)
{
    /* f537282: window 1e-17 of t_end 60 gave "ok" with X = Z = 0, 1e-16 settling inf */
    zener_settings s = short_run();
    const double W[2] = {2.0, 0.5};
    zener_point out[2];
    const double too_short[2] = {1e-17, 1e-16};
    for (int i = 0; i < 2; i++) {
        s.window = too_short[i];
        CHECK(!zener_window_check(s.t_end, s.window));
        CHECK(zener_settings_check(&s) == ZENER_BAD_INPUT);
        CHECK(zener_sweep(&PAPER, &s, 2, W, NULL, 1, out, NULL) == ZENER_BAD_INPUT);
        CHECK(out[0].status == ZENER_BAD_INPUT && isnan(out[1].X));
    }
    CHECK(!zener_window_check(NAN, 0.1) && !zener_window_check(60.0, 0.0) &&
          !zener_window_check(60.0, 1.5) && !zener_window_check(DBL_MAX, 1e-300));
    /* the shortest window taken is measured: both halves, peaks > 0 */
    s.window = 1e-12;
    CHECK(zener_window_check(s.t_end, s.window));
    CHECK(zener_sweep(&PAPER, &s, 2, W, NULL, 1, out, NULL) == ZENER_OK);
    CHECK(out[0].status == ZENER_OK && out[0].X > 0.0 && isfinite(out[0].settling));
    /* a slow sweep down to Omega = 1e-20 carries the time to psi / Omega ~ 1e20, where
     * t_end = 60 is below one unit in the last place: that point is refused */
    s = short_run();
    const double down[2] = {2.0, 1e-20};
    CHECK(zener_sweep_sequential(&PAPER, &s, 2, down, NULL, out, NULL) == ZENER_OK);
    CHECK(out[0].status == ZENER_OK && out[1].status == ZENER_BAD_INPUT && isnan(out[1].X));
}

static void test_names(void)
{
    CHECK(zener_method_from_name("rkf45") == ZENER_RKF45);
    CHECK(zener_method_from_name("rk8pd") == ZENER_RK8PD);
    CHECK(zener_method_from_name("euler") == -1);
    CHECK(zener_method_from_name(NULL) == -1);
    CHECK(strcmp(zener_method_name(ZENER_RK2), "rk2") == 0);
    CHECK(zener_method_name(-1) == NULL);
    CHECK(strcmp(zener_coordinates_name(ZENER_RELATIVE), "relative") == 0);
    CHECK(zener_coordinates_name(2) == NULL);
    CHECK(strcmp(zener_status_name(ZENER_ESCAPED), "escaped") == 0);
    CHECK(strcmp(zener_status_name(ZENER_GSL_FAILED), "failed") == 0);
    CHECK(strcmp(zener_status_name(ZENER_NOT_CONVERGED), "not_converged") == 0);
    CHECK(strcmp(zener_status_name(ZENER_FULL), "full") == 0);
    CHECK(strcmp(zener_status_name(ZENER_UNRESOLVED + 1), "unknown") == 0);
    CHECK(strcmp(zener_status_name(-1), "unknown") == 0);
    CHECK(strcmp(zener_special_name(ZENER_FOLD), "fold") == 0);
    CHECK(strcmp(zener_special_name(42), "unknown") == 0);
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
    CHECK(zener_sweep(&PAPER, &s, (size_t)-1, NULL, NULL, 1, NULL, NULL) == ZENER_BAD_INPUT);
    /* more threads than points (or than SWEEP_THREADS_MAX) are not started */
    CHECK(zener_sweep(&PAPER, &s, 3, W, NULL, 2147483647, out, NULL) == ZENER_OK);
    CHECK(out[1].status == ZENER_OK && out[2].status == ZENER_OK);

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

static void test_simulate_with_early_steady_state_fills_every_sample(void)
{
    /* f537282: 425 of 601 samples NaN from t = 176 on, under status ok */
    zener_settings s;
    zener_settings_default(&s);
    s.settle_tol = 1e-6;
    enum { n = 601 };
    static double t[n], x[n], z[n], x1[n];
    for (int i = 0; i < n; i++)
        t[i] = s.t_end * i / (n - 1);
    zener_point sim, solved;
    CHECK(zener_simulate(&PAPER, &s, 2.0, NULL, n, t, x, z, x1, &sim, NULL) == ZENER_OK);
    CHECK(sim.t_settled > 0.0 && sim.t_settled < 300.0);
    int finite = 1;
    for (int i = 0; i < n; i++)
        finite &= isfinite(x[i]) && isfinite(z[i]) && isfinite(x1[i]);
    CHECK(finite);
    /* the summary is the early one, as zener_solve reads it */
    CHECK(zener_solve(&PAPER, &s, 2.0, NULL, &solved, NULL) == ZENER_OK);
    CHECK(sim.X == solved.X && sim.Z == solved.Z && sim.X_h1 == solved.X_h1 &&
          sim.t_settled == solved.t_settled && fabs(sim.periods - 4.0) < 1e-9);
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
    zener_branch branch = {4, points, 7, 2, special, 7, NULL, NULL};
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

/* ---- the continuation driver on a residual known in closed form ----
 *
 * F(v, l) = (v_0^3 - 3 v_0 - l, v_1 - v_0, ..., v_{dim-1} - v_0) with l = ln Omega:
 * the branch l = v_0^3 - 3 v_0 is an S-curve with folds at v_0 = -1 (Omega = e^2)
 * and v_0 = 1 (Omega = e^-2).  Its "multiplier" mu = exp(3 - 3 v_0^2) is 1 at the
 * folds and above 1 between them, so the middle part is unstable, as shooting's is.
 * Nothing of a period map: the driver must trace this as it traces shooting. */
typedef struct {
    size_t dim;
    double u[ZENER_CONTINUE_MAX_DIM + 1];  /* the last evaluated point */
} s_curve;

static int s_curve_evaluate(void *state, const double *u, double *F, double *J, double *norm,
                            long *steps)
{
    s_curve *c = state;
    const size_t n = c->dim + 1;
    const double v = u[0];
    memcpy(c->u, u, n * sizeof u[0]);
    memset(J, 0, c->dim * n * sizeof J[0]);
    F[0] = v * v * v - 3.0 * v - u[c->dim];
    J[0] = 3.0 * v * v - 3.0;
    J[c->dim] = -1.0;
    *norm = fabs(F[0]);
    for (size_t i = 1; i < c->dim; i++) {
        F[i] = u[i] - v;
        J[i * n] = -1.0;
        J[i * n + i] = 1.0;
        *norm = fmax(*norm, fabs(F[i]));
    }
    (*steps)++;
    return ZENER_OK;
}

static int s_curve_orbit(void *state, zener_orbit *out)
{
    const s_curve *c = state;
    const double v = c->u[0];
    memset(out, 0, sizeof *out);
    out->Omega = exp(c->u[c->dim]);
    out->y0[0] = v;
    out->X = out->Z = fabs(v);
    out->mu_re[0] = exp(3.0 - 3.0 * v * v);
    out->mu_re[1] = out->mu_re[2] = 0.5;
    out->stable = out->mu_re[0] < 1.0;
    return ZENER_OK;
}

static const zener_residual_type S_CURVE = {"s_curve", s_curve_evaluate, s_curve_orbit};

#define S_POINTS 4000
static zener_branch_point s_points[S_POINTS];

/* Trace the S-curve with dim unknowns besides ln Omega over Omega in [e^-3, e^3],
 * from the end that direction starts at, into s_points and *b. */
static int s_curve_trace(size_t dim, int direction, size_t max_points, zener_branch *b,
                         zener_progress *progress)
{
    static zener_special_point special[8];
    static s_curve c;
    c.dim = dim;
    const zener_residual r = {&S_CURVE, &c, dim, 1e-13, 20, .has_parameter = 0};
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    cs.Omega_min = exp(-3.0);
    cs.Omega_max = exp(3.0);
    cs.direction = direction;
    double u0[ZENER_CONTINUE_MAX_DIM + 2];  /* room for the too-large dim that must be refused */
    for (size_t i = 0; i < dim; i++)
        u0[i] = (direction > 0) ? -2.0 : 2.0;  /* the roots are -+2.1038 */
    u0[dim] = (direction > 0) ? -3.0 : 3.0;
    const zener_branch out = {max_points, s_points, 0, 8, special, 0, NULL, NULL};
    *b = out;
    return zener_trace(&r, &cs, u0, b, progress);
}

static void test_driver_traces_a_closed_form_s_curve(size_t dim, int direction)
{
    zener_branch b;
    CHECK(s_curve_trace(dim, direction, S_POINTS, &b, NULL) == ZENER_OK);
    CHECK(b.n_points > 100 && b.n_points < S_POINTS);
    const double W_first = (direction > 0) ? exp(-3.0) : exp(3.0);
    CHECK(fabs(s_points[0].orbit.Omega / W_first - 1.0) < 1e-14);
    CHECK(fabs(s_points[b.n_points - 1].orbit.Omega / (1.0 / W_first) - 1.0) < 1e-14);
    int on_curve = 1, turns = 0;
    for (size_t k = 0; k < b.n_points; k++) {
        const double v = s_points[k].orbit.y0[0], l = log(s_points[k].orbit.Omega);
        on_curve &= fabs(v * v * v - 3.0 * v - l) <= 1e-12 && s_points[k].orbit.status == ZENER_OK;
        turns += (k > 0 && (s_points[k].dOmega_ds < 0.0) != (s_points[k - 1].dOmega_ds < 0.0));
    }
    CHECK(on_curve);
    CHECK(turns == 2);
    /* the folds, in the order met, located where the closed form has them */
    CHECK(b.n_special == 2);
    const double folds[2] = {exp(2.0), exp(-2.0)};
    for (size_t i = 0; i < b.n_special && i < 2; i++) {
        const zener_special_point *sp = &b.special[i];
        const double W = (direction > 0) ? folds[i] : folds[1 - i];
        CHECK(sp->kind == ZENER_FOLD && sp->located == 1);
        CHECK(fabs(sp->Omega / W - 1.0) < 1e-12);
        CHECK(fabs(sp->X - 1.0) < 1e-6 && fabs(sp->mu_re - 1.0) < 1e-9 && sp->mu_im == 0.0);
        const zener_branch_point *pa = &s_points[sp->index], *pb = &s_points[sp->index + 1];
        CHECK((pa->dOmega_ds < 0.0) != (pb->dOmega_ds < 0.0));
        CHECK(pa->orbit.stable != pb->orbit.stable);  /* stability changes at each fold */
    }
}

static void test_driver_stops_as_told(void)
{
    zener_branch b;
    CHECK(s_curve_trace(1, 1, 5, &b, NULL) == ZENER_FULL && b.n_points == 5);
    zener_progress progress = {0, 1};
    CHECK(s_curve_trace(2, 1, S_POINTS, &b, &progress) == ZENER_CANCELLED);
    CHECK(b.n_points == 1 && progress.done == 1);
    CHECK(s_curve_trace(0, 1, S_POINTS, &b, NULL) == ZENER_BAD_INPUT);
    CHECK(s_curve_trace(ZENER_CONTINUE_MAX_DIM + 1, 1, S_POINTS, &b, NULL) == ZENER_BAD_INPUT);
    CHECK(s_curve_trace(ZENER_CONTINUE_MAX_DIM, 1, S_POINTS, &b, NULL) == ZENER_OK);
}

/* The cusp's normal form as a fold curve with a parameter: u = (v, q, ln Omega),
 * F = (v^3 + q v - ln Omega, 3 v^2 + q), whose solutions (q, ln Omega) = (-3 v^2, -2 v^3)
 * have a cusp at v = 0: q turns, and Omega stops without turning. */
typedef struct {
    double u[3];
} cusp_form;

static int cusp_evaluate(void *state, const double *u, double *F, double *J, double *norm,
                         long *steps)
{
    cusp_form *c = state;
    memcpy(c->u, u, sizeof c->u);
    const double v = u[0], q = u[1];
    F[0] = v * v * v + q * v - u[2];
    F[1] = 3.0 * v * v + q;
    const double rows[6] = {3.0 * v * v + q, v, -1.0, 6.0 * v, 1.0, 0.0};
    memcpy(J, rows, sizeof rows);
    *norm = fmax(fabs(F[0]), fabs(F[1]));
    (void)steps;
    return ZENER_OK;
}

static int cusp_orbit(void *state, zener_orbit *out)
{
    const cusp_form *c = state;
    memset(out, 0, sizeof *out);
    out->Omega = exp(c->u[2]);
    out->X = out->Z = fabs(c->u[0]);
    out->mu_re[0] = out->mu_re[1] = out->mu_re[2] = 0.5;
    out->stable = 1;
    return ZENER_OK;
}

static const zener_residual_type CUSP_FORM = {"cusp_form", cusp_evaluate, cusp_orbit};

static void test_driver_finds_the_cusp_of_a_curve_in_two_parameters(void)
{
    static zener_branch_point points[4000];
    zener_special_point special[8];
    double unknowns[4000 * 2], special_unknowns[8 * 2];
    cusp_form c;
    const zener_residual r = {&CUSP_FORM, &c, 2, 1e-14, 20, .has_parameter = 1, .parameter = 1,
                              .lower = -3.5, .upper = 1.0};
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    cs.Omega_min = exp(-3.0);
    cs.Omega_max = exp(3.0);
    cs.direction = -1;
    zener_branch b = {4000, points, 0, 8, special, 0, unknowns, special_unknowns};
    const double u0[3] = {-1.0, -3.0, 2.0};  /* v = -1 on the curve */
    CHECK(zener_trace(&r, &cs, u0, &b, NULL) == ZENER_OK);
    /* it ends on the parameter's bound, past the cusp */
    CHECK(b.n_points > 20 && fabs(unknowns[2 * (b.n_points - 1) + 1] + 3.5) < 1e-14);
    int on_curve = 1;
    for (size_t k = 0; k < b.n_points; k++) {
        const double v = unknowns[2 * k], q = unknowns[2 * k + 1];
        on_curve &= fabs(q + 3.0 * v * v) < 1e-12 &&
                    fabs(log(points[k].orbit.Omega) + 2.0 * v * v * v) < 1e-12;
    }
    CHECK(on_curve);
    /* a fold in Omega and a turn in q, both located at the cusp v = 0, q = 0, Omega = 1 */
    /* one special point: q turns at the cusp v = 0, q = 0, Omega = 1, where Omega stops
       too (its tangent component has a double zero there, so no fold is flagged) */
    CHECK(b.n_special == 1 && special[0].kind == ZENER_CUSP && special[0].located == 1);
    CHECK(fabs(special[0].Omega - 1.0) < 1e-12);
    CHECK(fabs(special_unknowns[0]) < 1e-9 && fabs(special_unknowns[1]) < 1e-15);
    CHECK(strcmp(zener_special_name(ZENER_CUSP), "cusp") == 0);
    /* a start outside the parameter's range is refused */
    const double outside[3] = {-1.2, -4.32, 3.456};
    CHECK(zener_trace(&r, &cs, outside, &b, NULL) == ZENER_BAD_INPUT);
}

/* ---- multi-harmonic balance ---- */

/* A non-trivial point: the coefficients of a made-up orbit of every harmonic. */
static void hb_point(size_t dim, double *v)
{
    for (size_t j = 0; j < dim; j++)
        v[j] = 0.7 * cos(1.3 * (double)j + 0.4) / (1.0 + (double)j);
}

static void test_hb_jacobian_is_the_derivative_of_the_residual(int full_basis)
{
    zener_hb_settings s;
    zener_hb_settings_default(&s);
    s.H = 7;
    s.full_basis = full_basis;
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
    s.full_basis = 1;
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

/* zener_forcing against libm's cos and sin of Omega t along integrator-like times
 * (steps of up to a period / 8, stages going back within a step), at every
 * frequency scale: within 4 ulps of the size of Omega t, the rounding of Omega t
 * itself; fewer sincos than steps; and the same bits whatever was evaluated before. */
static void test_forcing_matches_cos_and_sin(void)
{
    const zener_params p = {3.0, 0.1, -0.1, 1.0};
    const double omegas[] = {1e-3, 0.1, 1.0, 37.3, 1e5, 1e8};
    for (size_t i = 0; i < sizeof omegas / sizeof omegas[0]; i++) {
        zener_model m, fresh;
        zener_model_init(&m, &p, omegas[i], ZENER_ABSOLUTE, 2.0);
        const double T = 2.0 * M_PI / omegas[i];
        double t = 0.0, worst = 0.0;
        int sincos_calls = 0, same_bits = 1;
        for (int k = 0; k < 20000; k++) {
            const double stages[5] = {0.0, 0.3, 0.8, 1.0, 0.5};
            const double h = T / 8.0 * (0.2 + 0.8 * (k % 7) / 6.0);
            for (int j = 0; j < 5; j++) {
                double c, s, c1, s1;
                const double tj = t + stages[j] * h, newer = m.cell[m.newer];
                zener_forcing(&m, tj, &c, &s);
                sincos_calls += (m.cell[m.newer] != newer);
                const double tol = 4.0 * DBL_EPSILON * (1.0 + fabs(omegas[i] * tj));
                worst = fmax(worst, fmax(fabs(c - cos(omegas[i] * tj)),
                                         fabs(s - sin(omegas[i] * tj))) / tol);
                if (k % 97 == 0) {  /* a model that saw nothing before */
                    zener_model_init(&fresh, &p, omegas[i], ZENER_ABSOLUTE, 2.0);
                    zener_forcing(&fresh, tj, &c1, &s1);
                    same_bits &= (c1 == c && s1 == s);
                }
            }
            t += h;
        }
        CHECK(worst <= 1.0);
        CHECK(sincos_calls < 20000);  /* fewer than steps: 5 stages a step */
        CHECK(same_bits);
    }
}

/* The analytic Jacobian and df/dt of eq. 18 (model.c, for the implicit steppers)
 * against central differences of the right-hand side, in both coordinates. */
static void test_jacobian_is_the_derivative_of_the_rhs(void)
{
    const zener_params p = {3.0, 0.1, -0.1, 1.3};
    const double states[3][3] = {{0.4, -1.1, 2.5}, {-1.7, 0.3, -0.8}, {2.2, 3.1, 0.05}};
    for (int coordinates = 0; coordinates < 2; coordinates++)
        for (int k = 0; k < 3; k++) {
            zener_model m;
            zener_model_init(&m, &p, 1.7, coordinates, 2.0);
            gsl_odeiv2_system sys = zener_model_system(&m);
            const double t = 0.37 + 2.9 * k;
            double dfdy[9], dfdt[3], fp[3], fm[3], y[3];
            CHECK(sys.jacobian(t, states[k], dfdy, dfdt, sys.params) == GSL_SUCCESS);
            double worst = 0.0;
            for (int j = 0; j < 4; j++) {  /* j < 3: d/dy_j; j = 3: d/dt */
                const double e = 1e-6;
                memcpy(y, states[k], sizeof y);
                if (j < 3)
                    y[j] += e;
                sys.function(j < 3 ? t : t + e, y, fp, sys.params);
                if (j < 3)
                    y[j] -= 2.0 * e;
                sys.function(j < 3 ? t : t - e, y, fm, sys.params);
                for (int i = 0; i < 3; i++) {
                    const double fd = (fp[i] - fm[i]) / (2.0 * e);
                    const double exact = (j < 3) ? dfdy[3 * i + j] : dfdt[i];
                    worst = fmax(worst, fabs(fd - exact) / (1.0 + fabs(exact)));
                }
            }
            CHECK(worst < 1e-8);
        }
}

static int oscillator(double t, const double y[], double f[], void *params)
{
    (void)t;
    (void)params;
    f[0] = y[1];
    f[1] = -y[0];
    return GSL_SUCCESS;
}

/* DOP853 on y'' = -y over one unit of time with fixed steps h and h/2: the global
 * error falls by 2^8 (its order), and the error estimate is of the step's size. */
static void test_dop853_has_order_8(void)
{
    gsl_odeiv2_system sys = {oscillator, NULL, 2, NULL};
    double error[2];
    for (int level = 0; level < 2; level++) {
        const int n = 2 << level;  /* h = 1/2, 1/4: above rounding (at 1/8 the error is 4e-15) */
        gsl_odeiv2_step *step = gsl_odeiv2_step_alloc(zener_stepper(ZENER_DOP853), 2);
        double y[2] = {1.0, 0.0}, yerr[2], dydt_out[2], t = 0.0;
        for (int i = 0; i < n; i++, t += 1.0 / n)
            CHECK(gsl_odeiv2_step_apply(step, t, 1.0 / n, y, yerr, NULL, dydt_out, &sys) ==
                  GSL_SUCCESS);
        error[level] = hypot(y[0] - cos(1.0), y[1] + sin(1.0));
        CHECK(fabs(dydt_out[0] - y[1]) < 1e-15 && fabs(dydt_out[1] + y[0]) < 1e-15);
        CHECK(fabs(yerr[0]) > 0.0 && fabs(yerr[0]) < 1e-8);
        gsl_odeiv2_step_free(step);
    }
    const double order = log2(error[0] / error[1]);
    CHECK(order > 7.5 && order < 8.7);
}

/* The septic Hermite dense output on q = cos(t) over one step: exact at the ends,
 * and between them its error falls by 2^8 when the step is halved (its order). */
static void test_septic_dense_output_has_order_8(void)
{
    double worst[2];
    for (int level = 0; level < 2; level++) {
        const double h = 0.4 / (1 << level), t0 = 0.3, t1 = t0 + h;
        const double y0[3] = {cos(t0), -sin(t0), -cos(t0)}, y1[3] = {cos(t1), -sin(t1), -cos(t1)};
        dense_hermite q;
        dense_hermite_fit7(&q, t0, y0, sin(t0), t1, y1, sin(t1));
        CHECK(fabs(dense_hermite_value(&q, 0.0) - y0[0]) < 1e-15);
        CHECK(fabs(dense_hermite_value(&q, 1.0) - y1[0]) < 1e-14);  /* rounding of the fit */
        worst[level] = 0.0;
        for (int i = 1; i < 100; i++)
            worst[level] = fmax(worst[level], fabs(dense_hermite_value(&q, i / 100.0) -
                                                   cos(t0 + h * i / 100.0)));
    }
    const double order = log2(worst[0] / worst[1]);
    CHECK(order > 7.6 && order < 8.4);
}

int main(void)
{
    test_forcing_matches_cos_and_sin();
    test_septic_dense_output_has_order_8();
    test_dop853_has_order_8();
    test_jacobian_is_the_derivative_of_the_rhs();
    test_hb_jacobian_is_the_derivative_of_the_residual(0);
    test_hb_jacobian_is_the_derivative_of_the_residual(1);
    test_hb_projection_is_exact_from_4H_plus_1_samples();
    test_hb_inputs_are_checked();
    test_omega_bound_is_one_for_every_entry_point();
    test_params_are_checked();
    test_settings_are_checked();
    test_tolerances_are_bounded();
    test_an_amplitude_below_the_absolute_tolerance_is_unresolved();
    test_a_window_that_cannot_hold_a_measurement_is_refused();
    test_a_step_longer_than_the_forcing_period_is_not_taken();
    test_peak_scan_work_is_bounded_whatever_the_step();
    test_cancel_is_honoured_within_a_step();
    test_names();
    test_sweep_rejects_bad_input_per_point();
    test_simulate_checks_sample_times();
    test_simulate_with_early_steady_state_fills_every_sample();
    test_escape_is_a_status();
    test_step_budget_is_a_status();
    test_threads_give_identical_bits();
    test_cancel_flag_stops_the_sweep();
    test_periodic_inputs_are_checked();
    test_linear_orbit_is_found_from_a_poor_guess();
    test_shooting_into_the_barrier_is_a_status();
    test_cancelled_shooting_sweep();
    test_period_step_budget_is_max_steps();
    test_driver_traces_a_closed_form_s_curve(1, 1);
    test_driver_traces_a_closed_form_s_curve(1, -1);
    test_driver_traces_a_closed_form_s_curve(4, 1);
    test_driver_stops_as_told();
    test_driver_finds_the_cusp_of_a_curve_in_two_parameters();
    printf("%d passed, %d failed\n", passed, failed);
    return failed != 0;
}
