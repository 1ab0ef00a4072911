/* test_rosenbrock.c: the native kernel's Rosenbrock method (zener_rodas_attempt, Rodas5P)
 * driven by fixed steps and by a small adaptive loop of this file's own: its order, its
 * error estimate's order, the stiff mode damped in one step, and a Fig. 18 point
 * against GSL's rk8pd at a tight tolerance. */
#include <complex.h>
#include <math.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include "harness.h"
#include "kernel.h"  /* zener_rodas_attempt, the PI controller (internal) */

#define RODAS_ERROR_ORDER 4  /* Rodas5P's embedded solution is of order 4 */

static zener_model model(double N, double xi0, double gamma, double Omega, int coordinates)
{
    const zener_params p = {N, xi0, gamma, 1.0};
    zener_model m;
    zener_model_init(&m, &p, Omega, coordinates, 2.0);
    return m;
}

/* The steady state of the linear isolator (gamma = 0) at time t, eq. 6's transmissibility
 * H = (alpha + i (N+1) W) / (alpha (1 - W^2) + i W (N+1 - W^2)) on x0 = cos(W t):
 * x = Re(H e^{i W t}), in the model's coordinates (z = x - x0). */
static void linear_steady_state(const zener_model *m, double t, double y[3])
{
    const double W = m->Omega;
    const double complex H = (m->alpha + I * (m->N + 1.0) * W) /
                             (m->alpha * (1.0 - W * W) + I * W * (m->N + 1.0 - W * W));
    const double complex a = (m->coordinates == ZENER_ABSOLUTE) ? H : H - 1.0;
    const double complex e = cexp(I * W * t);
    y[0] = creal(a * e);
    y[1] = creal(I * W * a * e);
    y[2] = creal(-W * W * a * e);
}

/* One attempt from (t, y), the forcing and f0 computed here. */
static int attempt(const zener_model *m, double t, double h, const double y[3], double atol,
                   double rtol, double y1[3], double *err)
{
    const double c0 = cos(m->Omega * t), s0 = sin(m->Omega * t);
    double f0[3];
    zener_kernel_rhs(m, y, c0, s0, f0);
    return zener_rodas_attempt(m, t, h, c0, s0, y, f0, atol, rtol, y1, err);
}

/* n fixed steps of h from (t, y); returns the number that were ZENER_OK. */
static int fixed_steps(const zener_model *m, double t, double h, int n, double y[3])
{
    int ok = 0;
    for (int i = 0; i < n; i++) {
        double y1[3], err;
        ok += attempt(m, t + i * h, h, y, 1.0, 0.0, y1, &err) == ZENER_OK;
        for (int k = 0; k < 3; k++)
            y[k] = y1[k];
    }
    return ok;
}

/* Adaptive steps from (t0, y) to t1 as the kernel takes them: accepted at err <= 1, the
 * PI controller's factor, steps within an eighth of a period.  Returns the accepted
 * steps, -1 if an attempt failed at the smallest step tried. */
static long adaptive(const zener_model *m, double t0, double t1, double rtol, double atol,
                     double y[3])
{
    const double h_max = M_PI / (4.0 * m->Omega);
    double t = t0, h = fmin(0.01, h_max), memory = zener_kernel_memory(1.0);
    int rejected = 0;
    long steps = 0;
    while (t < t1) {
        const int last = (t + h >= t1);
        if (last)
            h = t1 - t;
        double y1[3], err;
        if (attempt(m, t, h, y, atol, rtol, y1, &err) != ZENER_OK) {
            if (h < 1e-12)
                return -1;
            h *= ZENER_KERNEL_FACTOR_MIN;
            rejected = 1;
            continue;
        }
        double next;
        const double factor = zener_kernel_factor(err, memory, RODAS_ERROR_ORDER, rejected, &next);
        if (err <= 1.0) {
            t = last ? t1 : t + h;
            for (int k = 0; k < 3; k++)
                y[k] = y1[k];
            memory = next;
            rejected = 0;
            steps++;
        } else {
            rejected = 1;
        }
        h = fmin(h * factor, h_max);
    }
    return steps;
}

static double distance(const double a[3], const double b[3])
{
    return fmax(fabs(a[0] - b[0]), fmax(fabs(a[1] - b[1]), fabs(a[2] - b[2])));
}

/* On the linear isolator, started on its steady state (so that the exact solution is
 * the steady state), fixed steps of T/32 and T/64 over a period: the global error falls
 * by 2^5 (Rodas5P is of order 5), in either coordinate choice, the forcing's df/dt
 * term included (without it the order falls to 2). */
static void test_rodas_has_order_5_on_the_linear_isolator(void)
{
    for (int coordinates = 0; coordinates < 2; coordinates++) {
        const zener_model m = model(3.0, 1.0, 0.0, 2.0, coordinates);  /* alpha 1.5 */
        const double T = 2.0 * M_PI / m.Omega;
        double error[2];
        for (int level = 0; level < 2; level++) {
            const int n = 32 << level;
            double y[3], exact[3];
            linear_steady_state(&m, 0.0, y);
            CHECK(fixed_steps(&m, 0.0, T / n, n, y) == n);
            linear_steady_state(&m, T, exact);
            error[level] = distance(y, exact);
        }
        const double order = log2(error[0] / error[1]);
        CHECK(error[1] > 1e-14 && error[0] < 1e-6);
        CHECK(order > 4.6 && order < 5.6);
    }
}

/* The error estimate of one step (the last stage: the order-5 solution less the
 * embedded order-4 one) is a local error of order 4: it falls by 2^5 when h halves,
 * and it is of the size of the step's true error less that of the embedded solution
 * (here, on the steady state, the true local error is far below it). */
static void test_rodas_error_estimate_falls_as_h_to_the_fifth(void)
{
    const zener_model m = model(3.0, 0.1, -0.1, 2.0, ZENER_ABSOLUTE);  /* Fig. 18 (a) */
    const double T = 2.0 * M_PI / m.Omega;
    double estimate[2], local[2];
    const double y[3] = {0.3, -0.8, 1.1};  /* some state */
    for (int level = 0; level < 2; level++) {
        const double h = T / (64 << level);
        double y1[3], err, fine[3] = {y[0], y[1], y[2]};
        /* atol 1, rtol 0: err is max_i |estimate_i| */
        CHECK(attempt(&m, 0.3, h, y, 1.0, 0.0, y1, &err) == ZENER_OK);
        estimate[level] = err;
        CHECK(fixed_steps(&m, 0.3, h / 16, 16, fine) == 16);
        local[level] = distance(y1, fine);
    }
    const double q = log2(estimate[0] / estimate[1]);
    CHECK(q > 4.5 && q < 5.6);
    CHECK(local[0] < 0.1 * estimate[0]);  /* the order-5 solution is the better one */
}

/* The largest root of lambda^3 + alpha lambda^2 + (N+1) lambda + alpha (the linear
 * isolator's fast eigenvalue, near -alpha), by Newton from -alpha. */
static double fast_eigenvalue(const zener_model *m)
{
    double l = -m->alpha;
    for (int i = 0; i < 50; i++)
        l -= (((l + m->alpha) * l + m->N + 1.0) * l + m->alpha) /
             ((3.0 * l + 2.0 * m->alpha) * l + m->N + 1.0);
    return l;
}

/* alpha = 1.5e5 (xi0 = 1e-5), Omega = 3, steps of T/8 (h alpha ~ 4e4: an explicit method
 * is unstable by 10^4): the steady state plus a kick of 1 in x'' along the fast
 * eigenvector, whose exact solution is the steady state again after ~1e-4 time units.
 * L-stability and stiff accuracy remove the kick in the first step (a method with
 * R(inf) = -1, as the trapezoidal rule, keeps it at full size; here 3e-4 is left), and
 * after 40 steps (5 periods) the state is within 1e-4 of the exact solution (6e-6). */
static void test_rodas_damps_the_stiff_mode_in_one_step_of_an_eighth_period(void)
{
    const zener_model m = model(3.0, 1e-5, 0.0, 3.0, ZENER_ABSOLUTE);
    const double T = 2.0 * M_PI / m.Omega, h = T / 8.0, l = fast_eigenvalue(&m);
    CHECK(fabs(l + m.alpha) < 1e-3);
    double y[3], exact[3];
    linear_steady_state(&m, 0.0, y);
    y[0] += 1.0 / (l * l);
    y[1] += 1.0 / l;
    y[2] += 1.0;
    CHECK(fixed_steps(&m, 0.0, h, 1, y) == 1);
    linear_steady_state(&m, h, exact);
    CHECK(distance(y, exact) < 1e-3);
    CHECK(fixed_steps(&m, h, h, 39, y) == 39);
    linear_steady_state(&m, 40 * h, exact);
    CHECK(distance(y, exact) < 1e-4);
}

/* Fig. 18 (a)'s isolator (N = 3, xi0 = 0.1, gamma = -0.1) at Omega = 2 from rest over 5
 * periods, in either coordinate choice: the adaptive loop at rtol 1e-6 and 1e-9 (atol
 * 1e-3 rtol) ends within 100 rtol of GSL's rk8pd at 1e-13, in fewer steps at the looser
 * tolerance. */
static void test_rodas_agrees_with_rk8pd_on_a_fig18_point(void)
{
    for (int coordinates = 0; coordinates < 2; coordinates++) {
        zener_model m = model(3.0, 0.1, -0.1, 2.0, coordinates);
        const double t1 = 5.0 * 2.0 * M_PI / m.Omega;
        double ref[3];
        zener_initial_state(&m, NULL, 1.0, ref);
        gsl_odeiv2_system sys = zener_model_system(&m);
        gsl_odeiv2_driver *d =
            gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-3, 1e-15, 1e-13);
        double t = 0.0;
        CHECK(d != NULL && gsl_odeiv2_driver_apply(d, &t, t1, ref) == GSL_SUCCESS);
        gsl_odeiv2_driver_free(d);
        const double rtols[2] = {1e-6, 1e-9};
        long steps[2];
        for (int i = 0; i < 2; i++) {
            double y[3];
            zener_initial_state(&m, NULL, 1.0, y);
            steps[i] = adaptive(&m, 0.0, t1, rtols[i], 1e-3 * rtols[i], y);
            CHECK(steps[i] > 0);
            CHECK(distance(y, ref) < 100.0 * rtols[i] * fmax(1.0, fabs(ref[2])));
        }
        CHECK(steps[0] < steps[1]);
    }
}

/* A state that overflows the stages is an unusable attempt (ZENER_GSL_FAILED), never a
 * non-finite state accepted; so is a singular matrix (a NaN Jacobian). */
static void test_rodas_refuses_a_non_finite_attempt(void)
{
    const zener_model m = model(3.0, 0.1, -0.1, 2.0, ZENER_ABSOLUTE);
    double y1[3], err;
    const double huge[3] = {1e200, 1e200, 1e200}, nan_state[3] = {NAN, 0.0, 0.0};
    CHECK(attempt(&m, 0.0, 0.1, huge, 1e-12, 1e-8, y1, &err) == ZENER_GSL_FAILED);
    CHECK(attempt(&m, 0.0, 0.1, nan_state, 1e-12, 1e-8, y1, &err) == ZENER_GSL_FAILED);
}

int main(void)
{
    gsl_set_error_handler_off();
    test_rodas_has_order_5_on_the_linear_isolator();
    test_rodas_error_estimate_falls_as_h_to_the_fifth();
    test_rodas_damps_the_stiff_mode_in_one_step_of_an_eighth_period();
    test_rodas_agrees_with_rk8pd_on_a_fig18_point();
    test_rodas_refuses_a_non_finite_attempt();
    return harness_report("rosenbrock");
}
