/* yardstick.c: the cost of one RKF45 step of eq. 18 at the limit.
 *
 * A hand-written, fully inlined Runge-Kutta-Fehlberg 4(5) loop for the same
 * ODE, state and initial state as the zener engine's default (absolute
 * coordinates, state (x, x', x'')/X0, from the rest state x = 1, x' = 0,
 * x'' = 0), with the same error control as GSL's gsl_odeiv2_control_y_new
 * (standard control, a_y = 1, a_dydt = 0: D_i = atol + rtol |y_i|, shrink by
 * max(0.2, 0.9 rmax^(-1/5)) when rmax > 1.1 and retry, grow by
 * min(5, max(1, 0.9 rmax^(-1/6))) when rmax < 0.5) and the same step
 * bookkeeping as gsl_odeiv2_evolve_apply (the last step is cut to land on
 * t_end, and its length is not carried over).  The stages are written out as
 * in GSL's rkf45.c, so the accepted steps are the engine's.
 *
 * What GSL does and this loop does not: calls through function pointers
 * (evolve -> step -> system), copies of the state in and out of its
 * workspaces, loops over the dimension instead of straight-line code, and the
 * derivative at the end of every attempted step (dydt_out), which the y-only
 * control never reads but which GSL 2.7 reuses as the next step's first stage.
 * Both evaluate the right-hand side about 6 times per step: here once per
 * accepted step for the first stage and 5 times per attempt.
 *
 * The right-hand side is the engine's own (zener_forcing and zener_jerk of
 * csrc/model.h, compiled in with csrc/model.c), and so is the steady-state peak
 * of x: the septic Hermite interpolant of csrc/dense.h over each accepted step in
 * the window, from (x, x', x'') and eq. 18 at its ends; unlike the engine it
 * skips the peak of z and the first harmonic.  The escape test is the engine's.
 *
 * Not part of the library: bench/bench_sweep.py compiles and runs it.
 *
 * usage: yardstick N xi0 gamma X0 t_end window rtol atol repeats Omega...
 * prints one line per Omega: Omega steps X status wall_ns cpu_ns min_wall_ns
 * (status as the engine's: 0 ok, 1 escaped, 2 max_steps, 3 failed; wall and
 * CPU time in ns of one whole point, medians over the repeats).
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dense.h"
#include "model.h"

#define MAX_STEPS 20000000L
#define ESCAPE_FACTOR 2.0
#define MAX_REPEATS 1000
#define ARGS_BEFORE_OMEGA 10

enum { OK = 0, ESCAPED = 1, MAX_STEPS_HIT = 2, FAILED = 3 };  /* the engine's codes */

typedef zener_model model;  /* the engine's, with its forcing cache */

typedef struct {
    double t_end, window, rtol, atol;
} settings;

typedef struct {
    double X;
    long steps;
    int status;
} point;

/* Right-hand side of eq. 18 in absolute coordinates, as the engine's rhs. */
static inline void rhs(model *m, double t, const double y[3], double f[3])
{
    double c, s;
    zener_forcing(m, t, &c, &s);
    const double z = y[0] - c;
    f[0] = y[1];
    f[1] = y[2];
    f[2] = zener_jerk(m, y, c, s, m->g * z * z);
}

/* One RKF45 step from (t, y) of length h, k1 = f(t, y) given: the 5th-order
 * solution and the error estimate, GSL's coefficients in GSL's order of operations. */
static inline void rkf45_step(model *m, double t, double h, const double y[3],
                              const double k1[3], double y1[3], double err[3])
{
    static const double ah[] = {1.0 / 4.0, 3.0 / 8.0, 12.0 / 13.0, 1.0, 1.0 / 2.0};
    static const double b3[] = {3.0 / 32.0, 9.0 / 32.0};
    static const double b4[] = {1932.0 / 2197.0, -7200.0 / 2197.0, 7296.0 / 2197.0};
    static const double b5[] = {8341.0 / 4104.0, -32832.0 / 4104.0, 29440.0 / 4104.0,
                                -845.0 / 4104.0};
    static const double b6[] = {-6080.0 / 20520.0, 41040.0 / 20520.0, -28352.0 / 20520.0,
                                9295.0 / 20520.0, -5643.0 / 20520.0};
    static const double c1 = 902880.0 / 7618050.0, c3 = 3953664.0 / 7618050.0,
                        c4 = 3855735.0 / 7618050.0, c5 = -1371249.0 / 7618050.0,
                        c6 = 277020.0 / 7618050.0;
    static const double ec1 = 1.0 / 360.0, ec3 = -128.0 / 4275.0, ec4 = -2197.0 / 75240.0,
                        ec5 = 1.0 / 50.0, ec6 = 2.0 / 55.0;
    double k2[3], k3[3], k4[3], k5[3], k6[3], yt[3];
    int i;
    for (i = 0; i < 3; i++)
        yt[i] = y[i] + ah[0] * h * k1[i];
    rhs(m, t + ah[0] * h, yt, k2);
    for (i = 0; i < 3; i++)
        yt[i] = y[i] + h * (b3[0] * k1[i] + b3[1] * k2[i]);
    rhs(m, t + ah[1] * h, yt, k3);
    for (i = 0; i < 3; i++)
        yt[i] = y[i] + h * (b4[0] * k1[i] + b4[1] * k2[i] + b4[2] * k3[i]);
    rhs(m, t + ah[2] * h, yt, k4);
    for (i = 0; i < 3; i++)
        yt[i] = y[i] + h * (b5[0] * k1[i] + b5[1] * k2[i] + b5[2] * k3[i] + b5[3] * k4[i]);
    rhs(m, t + ah[3] * h, yt, k5);
    for (i = 0; i < 3; i++)
        yt[i] = y[i] + h * (b6[0] * k1[i] + b6[1] * k2[i] + b6[2] * k3[i] + b6[3] * k4[i] +
                            b6[4] * k5[i]);
    rhs(m, t + ah[4] * h, yt, k6);
    for (i = 0; i < 3; i++) {
        y1[i] = y[i] + h * (c1 * k1[i] + c3 * k3[i] + c4 * k4[i] + c5 * k5[i] + c6 * k6[i]);
        err[i] = h * (ec1 * k1[i] + ec3 * k3[i] + ec4 * k4[i] + ec5 * k5[i] + ec6 * k6[i]);
    }
}

/* GSL's standard control with a_y = 1, a_dydt = 0 for a 5th-order stepper:
 * -1 shrink (h updated), 0 keep, +1 grow (h updated). */
static inline int hadjust(const settings *s, const double y[3], const double err[3], double *h)
{
    double rmax = 2.2250738585072014e-308;  /* DBL_MIN, as GSL */
    for (int i = 0; i < 3; i++)
        rmax = fmax(rmax, fabs(err[i]) / fabs(s->rtol * fabs(y[i]) + s->atol));
    if (rmax > 1.1) {
        *h *= fmax(0.2, 0.9 / pow(rmax, 1.0 / 5.0));
        return -1;
    }
    if (rmax < 0.5) {
        *h *= fmax(1.0, fmin(5.0, 0.9 / pow(rmax, 1.0 / 6.0)));
        return 1;
    }
    return 0;
}

static inline int escaped(model *m, double t, const double y[3])
{
    double c, s;
    zener_forcing(m, t, &c, &s);
    return zener_escaped(m, c, y, 3);
}

/* One frequency point from rest to t_end, stepping as gsl_odeiv2_evolve_apply does. */
static point solve(model *m, const settings *s)
{
    const double period = 2.0 * M_PI / m->Omega, t_window = s->t_end * (1.0 - s->window);
    double y[3] = {1.0, 0.0, 0.0}, k1[3], y1[3], err[3];
    double t = 0.0, h = fmin(1e-2, 1e-2 * period), peak = 0.0, jerk0 = NAN;
    dense_hermite q;
    const dense_signal x = {&q, 0.0, m->Omega, 0, 1.0, 0.0};
    point out = {NAN, 0, OK};
    while (t < s->t_end) {
        if (out.steps >= MAX_STEPS) {
            out.status = MAX_STEPS_HIT;
            return out;
        }
        const double t0 = t, dt = s->t_end - t0;
        double h0 = h, t1;
        int final_step;
        rhs(m, t0, y, k1);
        for (;;) {
            final_step = (h0 > dt);
            if (final_step)
                h0 = dt;
            rkf45_step(m, t0, h0, y, k1, y1, err);
            t1 = final_step ? s->t_end : t0 + h0;
            const double h_old = h0;
            if (hadjust(s, y1, err, &h0) >= 0)
                break;
            if (!(fabs(h0) < fabs(h_old) && t1 + h0 != t1)) {
                /* GSL_FAILURE: the tolerance cannot be met at any representable step */
                out.status = escaped(m, t1, y1) ? ESCAPED : FAILED;
                return out;
            }
        }
        if (!final_step)
            h = h0;
        out.steps++;
        if (escaped(m, t1, y1)) {
            out.status = ESCAPED;
            return out;
        }
        if (t1 > t_window) {
            if (isnan(jerk0))
                jerk0 = zener_model_jerk(m, t0, y);
            const double jerk1 = zener_model_jerk(m, t1, y1);
            dense_hermite_fit7(&q, t0, y, jerk0, t1, y1, jerk1);
            jerk0 = jerk1;
            const double sa = (fmax(t0, t_window) - t0) / (t1 - t0);
            peak = fmax(peak, dense_scan_peak(&x, sa, 1.0, period));
        }
        memcpy(y, y1, sizeof y);
        t = t1;
    }
    out.X = peak;
    return out;
}

static double now_ns(clockid_t clock)
{
    struct timespec ts;
    clock_gettime(clock, &ts);
    return 1e9 * (double)ts.tv_sec + (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Sorts v[0..n-1] and returns its median. */
static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof v[0], cmp_double);
    return (n % 2) ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int main(int argc, char **argv)
{
    if (argc <= ARGS_BEFORE_OMEGA) {
        fprintf(stderr, "usage: %s N xi0 gamma X0 t_end window rtol atol repeats Omega...\n",
                argv[0]);
        return 2;
    }
    const double N = atof(argv[1]), xi0 = atof(argv[2]), gamma = atof(argv[3]),
                 X0 = atof(argv[4]);
    const settings s = {atof(argv[5]), atof(argv[6]), atof(argv[7]), atof(argv[8])};
    const int repeats = atoi(argv[9]);
    if (!(N > 0.0 && xi0 > 0.0 && X0 > 0.0 && s.t_end > 0.0 && s.window > 0.0 &&
          s.window <= 1.0 && s.rtol > 0.0 && s.atol > 0.0 && repeats >= 1 &&
          repeats <= MAX_REPEATS)) {
        fprintf(stderr, "%s: bad arguments\n", argv[0]);
        return 2;
    }
    static double wall[MAX_REPEATS], cpu[MAX_REPEATS];
    for (int k = ARGS_BEFORE_OMEGA; k < argc; k++) {
        const zener_params params = {N, xi0, gamma, X0};
        const double Omega = atof(argv[k]);
        if (!(Omega > 0.0)) {
            fprintf(stderr, "%s: bad Omega %s\n", argv[0], argv[k]);
            return 2;
        }
        model m;
        point p = {NAN, 0, OK};
        for (int r = 0; r < repeats; r++) {
            const double w0 = now_ns(CLOCK_MONOTONIC), c0 = now_ns(CLOCK_PROCESS_CPUTIME_ID);
            zener_model_init(&m, &params, Omega, ZENER_ABSOLUTE, ESCAPE_FACTOR);
            p = solve(&m, &s);
            cpu[r] = now_ns(CLOCK_PROCESS_CPUTIME_ID) - c0;
            wall[r] = now_ns(CLOCK_MONOTONIC) - w0;
        }
        const double cpu_median = median(cpu, repeats), wall_median = median(wall, repeats);
        printf("%.17g %ld %.17g %d %.0f %.0f %.0f\n", m.Omega, p.steps, p.X, p.status,
               wall_median, cpu_median, wall[0]);
    }
    return 0;
}
