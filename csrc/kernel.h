/* kernel.h: the native kernel (internal): eq. 18's 3-component state stepped by the
 * project's own loop (kernel.c) instead of GSL's evolve and control: the right-hand
 * side inlined into the stages, the forcing in a step by rotation from its start
 * (zener_rotate, no libm in the stages), a PI step-size controller.  A native method
 * is one attempt function and its error order; the stepper table (model.c) names it. */
#ifndef ZENER_KERNEL_H
#define ZENER_KERNEL_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "model.h"

/* The weighted size of an error estimate: max_i |err_i| / (atol + rtol max(|y0_i|, |y1_i|)),
 * the step is accepted at <= 1 (GSL's standard control holds the same bound on |y1|). */
static inline double zener_kernel_norm(const double err[3], const double y0[3],
                                       const double y1[3], double atol, double rtol)
{
    /* comparisons, not fmax (a libm call), and NaN if a component is (fmax drops it) */
    double norm = 0.0, sum = 0.0;
    for (int i = 0; i < 3; i++) {
        const double a = fabs(y0[i]), b = fabs(y1[i]);
        const double v = fabs(err[i]) / (atol + rtol * ((a > b) ? a : b));
        norm = (v > norm) ? v : norm;
        sum += v;
    }
    return (sum == sum) ? norm : sum;
}

/* The state derivative (y', y'', jerk) of eq. 18 at y, the forcing there being (c, s):
 * the inlined right-hand side of the native stages.  zener_jerk's eq. 18 regrouped in
 * the relative displacement z and velocity dz of either coordinate choice,
 *   jerk = F - alpha (y'' + z) - (N+1) dz - g z^2 (3 dz + alpha z),
 * F = Omega^2 (alpha c - Omega s) in relative coordinates (0 in absolute ones): fewer
 * operations than zener_jerk and a shorter chain of them from the stage state (the
 * stages are a chain, so their latency is the step's); equal to it to rounding. */
static inline void zener_kernel_rhs(const zener_model *m, const double y[3], double c, double s,
                                    double f[3])
{
    const double a = m->alpha, W = m->Omega;
    const int absolute = (m->coordinates == ZENER_ABSOLUTE);
    const double z = absolute ? y[0] - c : y[0], dz = absolute ? y[1] + W * s : y[1];
    const double F = absolute ? 0.0 : W * W * (a * c - W * s);
    const double linear = F - a * (y[2] + z) - (m->N + 1.0) * dz;
    f[0] = y[1];
    f[1] = y[2];
    f[2] = linear - m->g * z * z * (3.0 * dz + a * z);
}

/* One attempt of a native method: from (t, y), f0 = f(t, y) and the forcing
 * (c0, s0) = (cos, sin)(Omega t), a step of h with Omega h <= pi/4 (so every stage's
 * forcing is zener_rotate(c0, s0, Omega c_i h)): the new state y1 and the weighted
 * error norm *err (zener_kernel_norm or the method's own combination; <= 1 accepts).
 * Returns ZENER_OK, or ZENER_GSL_FAILED if the attempt cannot be used (a singular
 * matrix, a non-finite stage): the kernel then retries with a smaller step. */
typedef int zener_kernel_attempt(const zener_model *m, double t, double h, double c0, double s0,
                                 const double y[3], const double f0[3], double atol, double rtol,
                                 double y1[3], double *err);

/* A native method: its attempt and the order q of its error estimate (the step
 * scales by err^(-1/(q+1))). */
typedef struct {
    zener_kernel_attempt *attempt;
    int error_order;
} zener_kernel_method;

/* The PI step-size controller of Hairer's codes (Gustafsson's, as in dopri5.f and
 * radau5.f): the factor on h after an attempt with weighted error err, the last
 * accepted step's being err_prev (1 at the start; passed as zener_kernel_memory), for an estimate of order q, k = q + 1:
 * (TARGET / err)^(0.3/k) (err_prev / err)^(0.4/k), within [FACTOR_MIN, FACTOR_MAX], and
 * at most 1 after a rejected attempt (rejected: err > 1, or the step before was).
 * On a smooth solution err settles at TARGET.  (The usual safety factor in front,
 * 0.9 err^(-0.7/k) err_prev^(0.4/k), settles at 0.9^(k/0.3): 0.06 for DOP853's k = 8,
 * 1.4x the steps of GSL's standard control; with TARGET 0.5 dop853 takes up to 15 %
 * fewer steps than that at rtol 1e-6 to 1e-10, Omega 0.3 to 100, 1 % more at worst.) */
#define ZENER_KERNEL_TARGET 0.5
#define ZENER_KERNEL_FACTOR_MIN 0.2
#define ZENER_KERNEL_FACTOR_MAX 6.0

/* ln x for a normal x > 0 to about 1e-6, and exp y for |y| <= 2 to about 1e-7: the
 * controller's powers, which need no more (libm's pow was a tenth of a dop853 step, and
 * the next step waits for its result: short chains of operations here).
 * ln: x = m 2^E, m in [sqrt(1/2), sqrt(2)), ln m = 2 atanh((m - 1) / (m + 1));
 * exp: Taylor's polynomial at y / 4 (Estrin's scheme), squared twice. */
static inline double zener_kernel_log(double x)
{
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    int E = (int)(b >> 52) - 1023;
    b = (b & 0xfffffffffffffULL) | 0x3ff0000000000000ULL;
    double m;
    memcpy(&m, &b, sizeof m);
    if (m > 1.4142135623730951) {
        m *= 0.5;
        E++;
    }
    const double u = (m - 1.0) / (m + 1.0), u2 = u * u;
    return E * 0.6931471805599453 + 2.0 * u * ((1.0 + u2 * (1.0 / 3.0)) + (u2 * u2) * (1.0 / 5.0));
}

static inline double zener_kernel_exp(double y)
{
    const double v = 0.25 * y, v2 = v * v;
    const double r = ((1.0 + v) + v2 * (0.5 + v * (1.0 / 6.0))) +
                     (v2 * v2) * ((1.0 / 24.0 + v * (1.0 / 120.0)) +
                                  v2 * (1.0 / 720.0 + v * (1.0 / 5040.0)));
    const double r2 = r * r;
    return r2 * r2;
}

/* The controller's memory of the last accepted step's error err_prev: 0.4 ln err_prev,
 * err_prev held to a range beyond which the bounds decide anyway; carried from step to
 * step (zener_kernel_memory(1.0) at the start). */
static inline double zener_kernel_memory(double err_prev)
{
    const double p = (err_prev < 1e-4) ? 1e-4 : (err_prev > 1e4) ? 1e4 : err_prev;
    return 0.4 * zener_kernel_log(p);
}

/* The factor, and in *next the memory to carry if the attempt is accepted: the
 * logarithm of err it took, so that an attempt takes one logarithm (bitwise
 * zener_kernel_memory(err)). */
static inline double zener_kernel_factor(double err, double memory, int q, int after_reject,
                                         double *next)
{
    if (!(err == err)) {  /* NaN: a failed attempt */
        *next = memory;
        return ZENER_KERNEL_FACTOR_MIN;
    }
    /* ln f = (0.3 ln TARGET + 0.4 ln err_prev - 0.7 ln err) / k, err held to a range
       beyond which the bounds decide anyway */
    const double e = (err < 1e-10) ? 1e-10 : (err > 1e10) ? 1e10 : err;
    const double log_e = zener_kernel_log(e);
    *next = (err >= 1e-4 && err <= 1e4) ? 0.4 * log_e : zener_kernel_memory(err);
    const double y = (0.3 * log(ZENER_KERNEL_TARGET) /* folded */ + memory - 0.7 * log_e) /
                     (q + 1);
    double f = zener_kernel_exp((y < -2.0) ? -2.0 : (y > 2.0) ? 2.0 : y);  /* e^2 > FACTOR_MAX */
    f = (f < ZENER_KERNEL_FACTOR_MIN)   ? ZENER_KERNEL_FACTOR_MIN
        : (f > ZENER_KERNEL_FACTOR_MAX) ? ZENER_KERNEL_FACTOR_MAX
                                        : f;
    return ((after_reject || err > 1.0) && f > 1.0) ? 1.0 : f;
}

/* Dormand-Prince 8(5,3) (kernel.c). */
zener_kernel_attempt zener_dop853_attempt;
/* The DOP853 attempts of the n points (1 <= n <= ZENER_LANES) a sweep thread steps in
 * lockstep, one a lane, each bitwise zener_dop853_attempt's (which is n = 1); all models
 * of one coordinate choice (else ZENER_BAD_INPUT).  Four lanes fill an AVX register. */
#define ZENER_LANES 4
int zener_dop853_attempt_lanes(int n, const zener_model *const m[], const double h[],
                               const double c0[], const double s0[], const double *const y[],
                               const double *const f0[], double atol, double rtol,
                               double *const y1[], double err[]);

/* A Rosenbrock method with eq. 18's analytic Jacobian, for stiff points (rosenbrock.c). */
zener_kernel_attempt zener_rodas_attempt;

/* The native method of a stepper (its row in model.c), NULL if GSL steps it or for
 * unknown codes. */
const zener_kernel_method *zener_stepper_native(int method);

/* The native stepping of one integration: the method, the tolerances, f at the current
 * state (the next step's first stage, and the jerk the window's septic fit reads) and
 * the PI controller's memory.  zener_kernel_reset before each integration. */
typedef struct zener_kernel {
    const zener_kernel_method *method;
    double atol, rtol;
    double t, c, s;   /* the time of the last accepted step, the forcing there */
    double f[3];      /* f(t, y) there (the state's derivative); valid if have_f */
    int have_f;
    double memory;    /* zener_kernel_memory of the last accepted step's weighted error */
} zener_kernel;

/* Steps this close to t_stop (as a fraction of the step) are stretched to end on it:
 * no sliver of a step after one that rounding left just short. */
#define ZENER_KERNEL_STRETCH 1e-8

void zener_kernel_init(zener_kernel *k, const zener_kernel_method *method, double atol,
                       double rtol);
/* Forget the state: the next apply starts a new integration. */
void zener_kernel_reset(zener_kernel *k);
/* One accepted step from (*t, y) towards t_stop, first tried with *h (> 0, with
 * Omega *h <= pi/4): rejected attempts are retried with the controller's smaller step;
 * a step reaching t_stop (or within ZENER_KERNEL_STRETCH of a step short of it) ends on
 * it exactly.  On return *t, y are the new state, k->f is f there and *h the proposed
 * next step.  Returns ZENER_OK, or ZENER_GSL_FAILED when the step no longer advances t
 * (then *t and y are unchanged). */
int zener_kernel_apply(zener_kernel *k, zener_model *m, double *t, double t_stop, double *h,
                       double y[3]);
/* zener_kernel_apply in parts, for a caller that makes the attempts itself (points in
 * lockstep, integrate.c): begin (f at (t, y)); then per attempt propose (the step from
 * t0 with *h, ZENER_GSL_FAILED if it no longer advances t), the method's attempt with
 * k->f and the forcing (k->c, k->s), and take its result (1: accepted, *t, y, k->f
 * and *h as apply leaves them; 0: rejected, *h the retry's step; *rejected starts 0). */
void zener_kernel_begin(zener_kernel *k, zener_model *m, double t, const double y[3]);
int zener_kernel_propose(double t0, double t_stop, double h, double *step, int *last);
int zener_kernel_take(zener_kernel *k, zener_model *m, double step, int last, double err,
                      int *rejected, double *t, double t_stop, double *h, double y[3],
                      const double y1[3]);

#endif
