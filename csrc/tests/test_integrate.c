/* test_integrate.c: one point's integration: statuses, the window, sampling, the dense
 * output, and bounded work (a step never longer than the forcing allows, cancel within
 * a step). */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <string.h>
#include <time.h>

#include "harness.h"
#include "dense.h"  /* the peak scan and the septic fit (internal) */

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
    zener_branch branch = {2, points, 0, 0, NULL, 0, NULL, NULL, 0, 0, 0, 0};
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

/* [-1, 1), from a 64-bit LCG (Knuth's MMIX constants) */
static double uniform(unsigned long long *state)
{
    *state = *state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*state >> 11) * 0x1p-52 - 1.0;
}

/* The largest |signal| over 4001 points of the step, and the scan's own peak. */
static double sampled_peak(const dense_signal *g)
{
    double top = dense_scan_peak(g, 0.0, 1.0, 2.0 * M_PI / g->Omega);
    for (int i = 0; i <= 4000; i++)
        top = fmax(top, fabs(dense_signal_value(g, i / 4000.0)));
    return top;
}

/* The window skips a step's peak scan where dense_signal_bounds puts the signal
 * within the peak held, so the bound must be above every value the scan can
 * compute: random septic fits (wiggles up to 2 radians a step, magnitudes 1e-3 to
 * 1e3), signals with and without the forcing (by rotation and by libm, Omega h up
 * to 0.8).  And it is close: by the peak of a smooth signal within 1e-3 of it (a
 * twentieth of a radian a step) or 1e-2 (0.7 radians), so that the skip fires. */
static void test_signal_bound_is_above_every_value_of_the_step(void)
{
    unsigned long long seed = 2024;
    int under = 0;
    for (int trial = 0; trial < 3000; trial++) {
        const double scale = pow(10.0, 3.0 * uniform(&seed)), w = 5.0 + 4.9 * uniform(&seed);
        const double h = (1.0 + uniform(&seed)) / w, t0 = 500.0 * (1.0 + uniform(&seed));
        double y0[3], y1[3], j0 = scale * w * w * w * uniform(&seed);
        for (int k = 0; k < 3; k++) {
            y0[k] = scale * pow(w, k) * uniform(&seed);
            y1[k] = scale * pow(w, k) * uniform(&seed);
        }
        dense_hermite q;
        dense_hermite_fit7(&q, t0, y0, j0, t0 + h, y1, scale * w * w * w * uniform(&seed));
        const double Omega = 0.4 * (1.0 + uniform(&seed)) / h, c0 = cos(Omega * t0);
        const int rotate = trial % 2;
        const dense_signal x = {&q, (trial % 3) - 1.0, Omega, rotate, c0, sin(Omega * t0)};
        const dense_signal z = {&q, ((trial / 3) % 3) - 1.0, Omega, rotate, c0, sin(Omega * t0)};
        double bound_x, bound_z;
        dense_signal_bounds(&x, &z, &bound_x, &bound_z);
        under += !(bound_x >= sampled_peak(&x)) + !(bound_z >= sampled_peak(&z));
    }
    CHECK(under == 0);
    /* z = x - cos(Omega t) = |2 e^i - 1| cos(Omega t + arg(2 e^i - 1)), x = 2 cos(Omega t + 1),
       over a step centred on the peak of |z| */
    const double Omega = 3.0, theta = M_PI - atan2(2.0 * sin(1.0), 2.0 * cos(1.0) - 1.0);
    for (int wide = 0; wide < 2; wide++) {
        const double h = (wide ? 0.7 : 0.05) / Omega, t0 = theta / Omega - 0.5 * h;
        double y[2][3];
        for (int e = 0; e < 2; e++) {
            const double a = Omega * (t0 + e * h) + 1.0;
            y[e][0] = 2.0 * cos(a);
            y[e][1] = -2.0 * Omega * sin(a);
            y[e][2] = -Omega * Omega * y[e][0];
        }
        dense_hermite q;
        dense_hermite_fit7(&q, t0, y[0], -Omega * Omega * y[0][1], t0 + h, y[1],
                           -Omega * Omega * y[1][1]);
        for (int rotate = 0; rotate < 2; rotate++) {
            const dense_signal x = {&q, 0.0, Omega, rotate, cos(Omega * t0), sin(Omega * t0)};
            const dense_signal z = {&q, -1.0, Omega, rotate, cos(Omega * t0), sin(Omega * t0)};
            double bound_x, bound_z;
            dense_signal_bounds(&x, &z, &bound_x, &bound_z);
            const double top = sampled_peak(&z);
            CHECK(bound_z >= top && bound_z <= top * (1.0 + (wide ? 1e-2 : 1e-3)));
        }
    }
}

int main(void)
{
    test_septic_dense_output_has_order_8();
    test_signal_bound_is_above_every_value_of_the_step();
    test_an_amplitude_below_the_absolute_tolerance_is_unresolved();
    test_a_window_that_cannot_hold_a_measurement_is_refused();
    test_a_step_longer_than_the_forcing_period_is_not_taken();
    test_peak_scan_work_is_bounded_whatever_the_step();
    test_cancel_is_honoured_within_a_step();
    test_simulate_checks_sample_times();
    test_simulate_with_early_steady_state_fills_every_sample();
    test_escape_is_a_status();
    test_step_budget_is_a_status();
    return harness_report("integrate");
}
