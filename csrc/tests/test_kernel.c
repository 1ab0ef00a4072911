/* test_kernel.c: the native kernel (kernel.h): DOP853's order on eq. 18 where its
 * solution is known, and the stepping loop's ends (t_stop, no progress). */
#include <complex.h>
#include <float.h>
#include <math.h>
#include <string.h>

#include "dense.h"
#include "harness.h"
#include "kernel.h"

/* gamma = 0: eq. 4 is linear, and its steady state is x = Re(H e^{i Omega t}) with
 * H = (alpha + i (N+1) Omega) / (alpha (1 - Omega^2) + i ((N+1) Omega - Omega^3)) (eq. 6's
 * transfer function): the exact state (x, x', x'') at t, in the model's coordinates. */
static void linear_steady_state(const zener_model *m, double t, double y[3])
{
    const double W = m->Omega, a = m->alpha, N1 = m->N + 1.0;
    const double complex H = (a + I * N1 * W) / (a * (1.0 - W * W) + I * (N1 * W - W * W * W));
    const double complex e = H * cexp(I * W * t);
    y[0] = creal(e);
    y[1] = creal(I * W * e);
    y[2] = creal(-W * W * e);
    if (m->coordinates == ZENER_RELATIVE) {  /* z = x - cos(W t) */
        y[0] -= cos(W * t);
        y[1] += W * sin(W * t);
        y[2] += W * W * cos(W * t);
    }
}

/* Fixed steps of zener_dop853_attempt from the exact state over [0, 2]: the largest
 * component error, and the largest error estimate met. */
static double fixed_steps_error(zener_model *m, int n, double *err_max)
{
    const double h = 2.0 / n;
    double y[3], y1[3], f0[3];
    linear_steady_state(m, 0.0, y);
    *err_max = 0.0;
    for (int i = 0; i < n; i++) {
        const double t = i * h, c = cos(m->Omega * t), s = sin(m->Omega * t);
        zener_kernel_rhs(m, y, c, s, f0);
        double err = NAN;
        CHECK(zener_dop853_attempt(m, t, h, c, s, y, f0, 1e-12, 1e-12, y1, &err) == ZENER_OK);
        *err_max = fmax(*err_max, err);
        for (int k = 0; k < 3; k++)
            y[k] = y1[k];
    }
    double exact[3], error = 0.0;
    linear_steady_state(m, 2.0, exact);
    for (int k = 0; k < 3; k++)
        error = fmax(error, fabs(y[k] - exact[k]) / fmax(1.0, fabs(exact[k])));
    return error;
}

/* Halving the step divides the global error by 2^8 (DOP853's order 8), in both
 * coordinate choices; the error estimate falls as h^6 (its 5th-order part) to h^8 (the
 * damped limit, e3 dominating): 6.6-6.8 at these steps. */
static void test_native_dop853_has_order_8_on_the_linear_steady_state(void)
{
    const zener_params p = {3.0, 0.5, 0.0, 1.0};  /* alpha = 3: h alpha within stability */
    for (int coordinates = 0; coordinates < 2; coordinates++) {
        zener_model m;
        zener_model_init(&m, &p, 2.0, coordinates, 2.0);
        double est[2];
        const double e1 = fixed_steps_error(&m, 8, &est[0]);  /* h = 1/4: Omega h = 1/2 */
        const double e2 = fixed_steps_error(&m, 16, &est[1]);
        const double order = log2(e1 / e2), est_order = log2(est[0] / est[1]);
        CHECK(e1 > 1e-10 && e1 < 1e-5);  /* well above rounding, a converged error */
        CHECK(order > 7.5 && order < 8.7);
        CHECK(est_order > 5.5 && est_order < 9.0);
    }
}

/* The loop ends a run exactly on t_stop, stretches a step that would stop short of it
 * by rounding only, and its f is eq. 18's at the new state. */
static void test_kernel_loop_ends_exactly_on_t_stop(void)
{
    const zener_params p = {3.0, 0.5, 0.0, 1.0};
    zener_model m;
    zener_model_init(&m, &p, 2.0, ZENER_ABSOLUTE, 2.0);
    zener_kernel k;
    zener_kernel_init(&k, zener_stepper_native(ZENER_DOP853), 1e-10, 1e-8);
    double t = 0.0, h = 0.05, y[3];
    linear_steady_state(&m, 0.0, y);
    const double t_stop = 1.0 / 3.0;
    int steps = 0, rc = ZENER_OK;
    while (t < t_stop && rc == ZENER_OK && steps < 1000) {
        rc = zener_kernel_apply(&k, &m, &t, t_stop, &h, y);
        steps++;
    }
    CHECK(rc == ZENER_OK && t == t_stop && h > 0.0);
    CHECK(k.t == t && k.f[0] == y[1] && k.f[1] == y[2] &&
          fabs(k.f[2] - zener_model_jerk(&m, t, y)) <= 1e-14 * fabs(k.f[2]));
    /* a step 1e-12 of itself short of t_stop is stretched to it: no sliver after it */
    const double t_stop2 = t + 0.01 * (1.0 + 1e-12);
    h = 0.01;
    CHECK(zener_kernel_apply(&k, &m, &t, t_stop2, &h, y) == ZENER_OK && t == t_stop2);
}

/* A state no step can advance (not finite) is ZENER_GSL_FAILED after the step has
 * shrunk below what t can resolve, with the state left as it was: no endless loop. */
static void test_kernel_loop_fails_when_no_step_advances(void)
{
    const zener_params p = {3.0, 0.1, -0.1, 1.0};
    zener_model m;
    zener_model_init(&m, &p, 2.0, ZENER_ABSOLUTE, 2.0);
    zener_kernel k;
    zener_kernel_init(&k, zener_stepper_native(ZENER_DOP853), 1e-10, 1e-8);
    double t = 1.0, h = 0.05, y[3] = {NAN, 0.0, 0.0};
    CHECK(zener_kernel_apply(&k, &m, &t, 2.0, &h, y) == ZENER_GSL_FAILED);
    CHECK(t == 1.0 && isnan(y[0]) && y[1] == 0.0);
}

/* The stages' right-hand side is eq. 18 as zener_jerk writes it (regrouped: equal to
 * rounding) in both coordinate choices, on states of all sizes around the barrier. */
static void test_kernel_rhs_is_zener_jerk(void)
{
    const zener_params p = {3.0, 0.02, -0.7, 1.3};
    for (int coordinates = 0; coordinates < 2; coordinates++) {
        zener_model m;
        zener_model_init(&m, &p, 1.7, coordinates, 2.0);
        for (int i = 0; i < 200; i++) {
            const double t = 0.37 * i, c = cos(m.Omega * t), s = sin(m.Omega * t);
            const double y[3] = {3.0 * sin(1.1 * i), 5.0 * cos(0.7 * i), 9.0 * sin(0.3 * i + 1.0)};
            const double z = (coordinates == ZENER_ABSOLUTE) ? y[0] - c : y[0];
            const double jerk = zener_jerk(&m, y, c, s, m.g * z * z);
            double f[3];
            zener_kernel_rhs(&m, y, c, s, f);
            /* the terms' size bounds the rounding of their sum */
            const double size = m.alpha * (fabs(y[2]) + fabs(y[0]) + 1.0) + 4.0 * fabs(y[1]) +
                                fabs(m.g) * z * z * (3.0 * fabs(y[1]) + 3.0 + m.alpha * fabs(z)) +
                                m.Omega * m.Omega * (m.alpha + m.Omega);
            CHECK(f[0] == y[1] && f[1] == y[2] && fabs(f[2] - jerk) <= 1e-14 * size);
        }
    }
}

/* Only the rows with a native method have one; the others (and unknown codes) do not. */
static void test_native_methods_are_the_tables(void)
{
    CHECK(zener_stepper_native(ZENER_DOP853) != NULL && zener_method_native(ZENER_DOP853));
    CHECK(zener_stepper_native(ZENER_DOP853)->attempt == zener_dop853_attempt);
    CHECK(zener_stepper_native(ZENER_DOP853)->error_order == 7);
    CHECK(zener_stepper_native(ZENER_RODAS5P)->attempt == zener_rodas_attempt);
    CHECK(zener_stepper_native(ZENER_RODAS5P)->error_order == 4);
    CHECK(zener_stepper(ZENER_DOP853) == NULL && zener_stepper(ZENER_RODAS5P) == NULL);
    CHECK(zener_stepper_native(ZENER_RKF45) == NULL && !zener_method_native(ZENER_RKF45));
    CHECK(zener_stepper_native(ZENER_AUTO) == NULL && zener_stepper_native(-1) == NULL);
}

/* The window's forcing by rotation from the step start (the native steps) is libm's
 * cos and sin of Omega t to rounding over a whole step of a period / 8 (Omega h = pi/4,
 * stretched by 1e-8): the shifted signal's value, slope and curvature agree, to the
 * rounding of libm's argument Omega t. */
static void test_window_rotation_is_the_forcing_over_a_step(void)
{
    dense_hermite q = {0.0, 0.0, {0.3, -0.2, 0.1, 0.05, -0.04, 0.03, -0.02, 0.01}};
    const double Omega = 37.3;
    for (int i = 0; i < 50; i++) {
        q.t0 = 0.731 * i;
        q.h = M_PI / 4.0 / Omega * (1.0 + 1e-8);
        dense_signal libm = {&q, 1.0, Omega, 0, 1.0, 0.0};
        dense_signal rot = {&q, 1.0, Omega, 1, cos(Omega * q.t0), sin(Omega * q.t0)};
        const double wh = Omega * q.h, tol = 1e-15 + 2.0 * DBL_EPSILON * Omega * (q.t0 + q.h);
        int ok = 1;
        for (int j = 0; j <= 16; j++) {
            const double s = j / 16.0;
            ok &= fabs(dense_signal_value(&rot, s) - dense_signal_value(&libm, s)) <= tol;
            ok &= fabs(dense_signal_slope(&rot, s) - dense_signal_slope(&libm, s)) <= tol * wh;
            ok &= fabs(dense_signal_curvature(&rot, s) - dense_signal_curvature(&libm, s)) <=
                  tol * wh * wh;
        }
        CHECK(ok);
    }
}

/* The lanes' attempt (a sweep thread's points in lockstep) is, lane by lane, bitwise the
 * one-lane attempt: a lane's result does not depend on its position or on its
 * neighbours or on how many lanes are in use, in both coordinate choices, for lanes at
 * different frequencies, states and steps, and when a lane's stage overflows (its error
 * NaN, the others' their own). */
static void test_dop853_lanes_are_bitwise_the_one_lane_attempt(void)
{
    const zener_params p = {3.0, 0.1, -0.1, 1.0};
    for (int coordinates = 0; coordinates < 2; coordinates++) {
        int same = 1;
        for (int i = 0; i < 300; i++) {
            zener_model m[ZENER_LANES];
            double h[ZENER_LANES], c0[ZENER_LANES], s0[ZENER_LANES], y[ZENER_LANES][3];
            double f0[ZENER_LANES][3];
            for (int l = 0; l < ZENER_LANES; l++) {
                const double W = 0.3 * exp(0.023 * i + 1.7 * l), t = 0.37 * i + 0.11 * l;
                zener_model_init(&m[l], &p, W, coordinates, 2.0);
                h[l] = (0.05 + 0.7 * fabs(sin(1.3 * i + l))) * M_PI / 4.0 / W;
                c0[l] = cos(W * t);
                s0[l] = sin(W * t);
                y[l][0] = 1.5 * sin(1.1 * i + l);
                y[l][1] = 2.0 * cos(0.7 * i - l);
                y[l][2] = 4.0 * sin(0.3 * i + 1.0);
                if (i % 50 == 7 && l == i % ZENER_LANES)
                    y[l][0] = 1e150;  /* overflows a stage */
                zener_kernel_rhs(&m[l], y[l], c0[l], s0[l], f0[l]);
            }
            double y1[ZENER_LANES][3], err[ZENER_LANES], one[3], err1;
            const zener_model *mp[ZENER_LANES];
            const double *yp[ZENER_LANES], *fp[ZENER_LANES];
            double *y1p[ZENER_LANES];
            for (int l = 0; l < ZENER_LANES; l++) {
                mp[l] = &m[l];
                yp[l] = y[l];
                fp[l] = f0[l];
                y1p[l] = y1[l];
            }
            const int n = 1 + i % ZENER_LANES;  /* lanes in use */
            CHECK(zener_dop853_attempt_lanes(n, mp, h, c0, s0, yp, fp, 1e-12, 1e-8, y1p, err) ==
                  ZENER_OK);
            for (int l = 0; l < n; l++) {
                CHECK(zener_dop853_attempt(&m[l], 0.0, h[l], c0[l], s0[l], y[l], f0[l], 1e-12,
                                           1e-8, one, &err1) == ZENER_OK);
                same &= (memcmp(one, y1[l], sizeof one) == 0) &&
                        (memcmp(&err1, &err[l], sizeof err1) == 0 || (isnan(err1) && isnan(err[l])));
            }
        }
        CHECK(same);
    }
    /* lanes of two coordinate choices are refused */
    zener_model a, b;
    zener_model_init(&a, &p, 1.0, ZENER_ABSOLUTE, 2.0);
    zener_model_init(&b, &p, 1.0, ZENER_RELATIVE, 2.0);
    const zener_model *mp[ZENER_LANES];
    const double y[3] = {0.0}, *yp[ZENER_LANES];
    double h[ZENER_LANES], c0[ZENER_LANES], s0[ZENER_LANES], y1[ZENER_LANES][3];
    double err[ZENER_LANES], *y1p[ZENER_LANES];
    for (int l = 0; l < ZENER_LANES; l++) {
        mp[l] = (l == ZENER_LANES - 1) ? &b : &a;
        yp[l] = y;
        h[l] = 0.1;
        c0[l] = 1.0;
        s0[l] = 0.0;
        y1p[l] = y1[l];
    }
    CHECK(zener_dop853_attempt_lanes(ZENER_LANES, mp, h, c0, s0, yp, yp, 1e-12, 1e-8, y1p, err) ==
          ZENER_BAD_INPUT);
    /* and a lane count out of 1 .. ZENER_LANES */
    mp[ZENER_LANES - 1] = &a;
    CHECK(zener_dop853_attempt_lanes(0, mp, h, c0, s0, yp, yp, 1e-12, 1e-8, y1p, err) ==
          ZENER_BAD_INPUT);
    CHECK(zener_dop853_attempt_lanes(ZENER_LANES + 1, mp, h, c0, s0, yp, yp, 1e-12, 1e-8, y1p,
                                     err) == ZENER_BAD_INPUT);
}

int main(void)
{
    test_native_dop853_has_order_8_on_the_linear_steady_state();
    test_kernel_loop_ends_exactly_on_t_stop();
    test_kernel_loop_fails_when_no_step_advances();
    test_kernel_rhs_is_zener_jerk();
    test_native_methods_are_the_tables();
    test_window_rotation_is_the_forcing_over_a_step();
    test_dop853_lanes_are_bitwise_the_one_lane_attempt();
    return harness_report("kernel");
}
