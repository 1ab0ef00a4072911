/* kernel.c: the native kernel (kernel.h): Dormand-Prince 8(5,3) for eq. 18's 3-component
 * state with the right-hand side inlined into its stages, and the stepping loop with
 * the PI controller that every native method shares.
 *
 * References: E. Hairer, S. P. Norsett, G. Wanner, Solving Ordinary Differential
 * Equations I, 2nd ed., Springer (1993), Sections II.4 (step size control) and II.10
 * (dop853). */
#include <math.h>

#include "dop853.h"
#include "kernel.h"

/* DOP853 attempts two at a time, one a lane, the lanes packed in one SSE/AVX register:
 * a sweep thread steps two points in lockstep (integrate.c), since one attempt's 12
 * stages are a chain, each waiting for the last, that leaves the core partly idle, and
 * two chains side by side as packed instructions cost little more than one.  A lone
 * attempt (zener_dop853_attempt) is lane 0 of the same code, its copy in lane 1: one
 * code for both, so that a point's bits do not depend on whether it had a neighbour
 * (two codes of the same operations need not contract a * b + c alike: they did at -O3,
 * not at -O2 with the sanitizers).
 * The tableau's loops are unrolled (dim 3, constant coefficients: the products with
 * Hairer's zeros vanish); each stage computes only the jerk, its first two derivative
 * components being the stage state's y' and y''.  The error is Hairer's: the 5th-order
 * estimate damped by the 3rd-order one in the scaled norm, err = e5^2 / sqrt(e5^2 + 0.01
 * e3^2), here with zener_kernel_norm's max-norm weights (dop853.f takes the RMS norm). */
typedef double lanes2 __attribute__((vector_size(16)));

/* zener_kernel_rhs lane by lane (the model's fields per lane), for a constant coordinate
 * choice (its branches fold). */
static inline __attribute__((always_inline)) void
kernel_rhs2(lanes2 a, lanes2 W, lanes2 N, lanes2 g, int absolute, const lanes2 y[3], lanes2 c,
            lanes2 s, lanes2 f[3])
{
    const lanes2 z = absolute ? y[0] - c : y[0], dz = absolute ? y[1] + W * s : y[1];
    const lanes2 F = absolute ? (lanes2){0.0, 0.0} : W * W * (a * c - W * s);
    const lanes2 linear = F - a * (y[2] + z) - (N + 1.0) * dz;
    f[0] = y[1];
    f[1] = y[2];
    f[2] = linear - g * z * z * (3.0 * dz + a * z);
}

static inline __attribute__((always_inline)) void
dop853_attempt2(const zener_model *const m[2], int coordinates, const double h[2],
                const double c0[2], const double s0[2], const double *const y[2],
                const double *const f0[2], double atol, double rtol, double *const y1[2],
                double err[2])
{
    const lanes2 a = {m[0]->alpha, m[1]->alpha}, W = {m[0]->Omega, m[1]->Omega};
    const lanes2 N = {m[0]->N, m[1]->N}, g = {m[0]->g, m[1]->g}, hv = {h[0], h[1]};
    /* the stages' forcing first, in loops of their own that the compiler vectorizes */
    double cs[2][DOP853_STAGES], sn[2][DOP853_STAGES];
    for (int l = 0; l < 2; l++) {
        const double Wh = m[l]->Omega * h[l];
        for (int s = 0; s < DOP853_STAGES; s++)
            zener_rotate(c0[l], s0[l], Wh * DOP853_C[s], &cs[l][s], &sn[l][s]);
    }
    lanes2 k[DOP853_STAGES][3], yv[3];
    for (int i = 0; i < 3; i++) {
        k[0][i] = (lanes2){f0[0][i], f0[1][i]};
        yv[i] = (lanes2){y[0][i], y[1][i]};
    }
#pragma GCC unroll 12
    for (int s = 1; s < DOP853_STAGES; s++) {
        lanes2 ys[3];
#pragma GCC unroll 3
        for (int i = 0; i < 3; i++) {
            lanes2 sum = {0.0, 0.0};
#pragma GCC unroll 12
            for (int j = 0; j < s; j++)
                if (DOP853_A[s][j] != 0.0)
                    sum += DOP853_A[s][j] * k[j][i];
            ys[i] = yv[i] + hv * sum;
        }
        kernel_rhs2(a, W, N, g, coordinates == ZENER_ABSOLUTE, ys,
                    (lanes2){cs[0][s], cs[1][s]}, (lanes2){sn[0][s], sn[1][s]}, k[s]);
    }
    double e3[2][3], e5[2][3];
#pragma GCC unroll 3
    for (int i = 0; i < 3; i++) {
        lanes2 dy = {0.0, 0.0}, d3 = {0.0, 0.0}, d5 = {0.0, 0.0};
#pragma GCC unroll 12
        for (int j = 0; j < DOP853_STAGES; j++) {
            if (DOP853_B[j] != 0.0)
                dy += DOP853_B[j] * k[j][i];
            if (DOP853_E3[j] != 0.0)
                d3 += DOP853_E3[j] * k[j][i];
            if (DOP853_E5[j] != 0.0)
                d5 += DOP853_E5[j] * k[j][i];
        }
        const lanes2 y1v = yv[i] + hv * dy, e3v = hv * d3, e5v = hv * d5;
        for (int l = 0; l < 2; l++) {
            y1[l][i] = y1v[l];
            e3[l][i] = e3v[l];
            e5[l][i] = e5v[l];
        }
    }
    for (int l = 0; l < 2; l++) {
        const double n5 = zener_kernel_norm(e5[l], y[l], y1[l], atol, rtol);
        const double n3 = zener_kernel_norm(e3[l], y[l], y1[l], atol, rtol);
        const double denom = n5 * n5 + 0.01 * n3 * n3;
        err[l] = (denom > 0.0) ? n5 * n5 / sqrt(denom) : 0.0;
        if (!isfinite(y1[l][0] + y1[l][1] + y1[l][2]))
            err[l] = NAN;
    }
}

/* Also compiled for AVX and for FMA, the clone chosen once at load time by the CPU: AVX's
 * three-operand instructions save register copies; the FMA clone contracts a * b + c
 * (gnu11's -ffp-contract=fast), 4-11 % less CPU a point (Omega 0.3 to 100, rtol 1e-6 to
 * 1e-10).  So the last bits of dop853's (and rodas5p's) results differ between CPUs with
 * and without FMA (the tests compare with tolerances); on one machine every thread runs
 * the same clone, so results stay bitwise the same for any thread count. */
__attribute__((target_clones("default", "avx", "fma"))) int
zener_dop853_attempt2(const zener_model *const m[2], const double h[2], const double c0[2],
                      const double s0[2], const double *const y[2], const double *const f0[2],
                      double atol, double rtol, double *const y1[2], double err[2])
{
    if (m[0]->coordinates != m[1]->coordinates)
        return ZENER_BAD_INPUT;
    if (m[0]->coordinates == ZENER_ABSOLUTE)
        dop853_attempt2(m, ZENER_ABSOLUTE, h, c0, s0, y, f0, atol, rtol, y1, err);
    else
        dop853_attempt2(m, ZENER_RELATIVE, h, c0, s0, y, f0, atol, rtol, y1, err);
    return ZENER_OK;
}

int zener_dop853_attempt(const zener_model *m, double t, double h, double c0, double s0,
                         const double y[3], const double f0[3], double atol, double rtol,
                         double y1[3], double *err)
{
    (void)t;  /* the forcing comes from (c0, s0) */
    const zener_model *mm[2] = {m, m};
    const double hh[2] = {h, h}, cc[2] = {c0, c0}, ss[2] = {s0, s0};
    const double *yy[2] = {y, y}, *ff[2] = {f0, f0};
    double copy[3], errs[2], *out[2] = {y1, copy};
    const int status = zener_dop853_attempt2(mm, hh, cc, ss, yy, ff, atol, rtol, out, errs);
    *err = errs[0];
    return status;
}

void zener_kernel_init(zener_kernel *k, const zener_kernel_method *method, double atol,
                       double rtol)
{
    k->method = method;
    k->atol = atol;
    k->rtol = rtol;
    zener_kernel_reset(k);
}

void zener_kernel_reset(zener_kernel *k)
{
    k->have_f = 0;
    k->err_prev = 1.0;
}

void zener_kernel_begin(zener_kernel *k, zener_model *m, double t, const double y[3])
{
    if (!(k->have_f && k->t == t)) {
        k->t = t;
        zener_forcing(m, t, &k->c, &k->s);  /* a function of t alone: see zener_forcing */
        zener_kernel_rhs(m, y, k->c, k->s, k->f);
        k->have_f = 1;
    }
}

int zener_kernel_propose(double t0, double t_stop, double h, double *step, int *last)
{
    *step = h;
    *last = (t_stop - t0 <= h * (1.0 + ZENER_KERNEL_STRETCH));
    if (*last)
        *step = t_stop - t0;
    /* the step underflowed, or no progress is left to make */
    return (t0 + *step > t0) ? ZENER_OK : ZENER_GSL_FAILED;
}

int zener_kernel_take(zener_kernel *k, zener_model *m, double step, int last, double err,
                      int *rejected, double *t, double t_stop, double *h, double y[3],
                      const double y1[3])
{
    const double factor = zener_kernel_factor(err, k->err_prev, k->method->error_order, *rejected);
    *h = step * factor;
    if (!(err <= 1.0)) {
        *rejected = 1;
        return 0;
    }
    k->err_prev = err;
    *t = last ? t_stop : *t + step;
    for (int i = 0; i < 3; i++)
        y[i] = y1[i];
    k->t = *t;
    /* zener_forcing, not the attempt's last rotation: the forcing at a step's start
       stays a function of t alone (no rounding carried from step to step) */
    zener_forcing(m, k->t, &k->c, &k->s);
    zener_kernel_rhs(m, y, k->c, k->s, k->f);
    return 1;
}

int zener_kernel_apply(zener_kernel *k, zener_model *m, double *t, double t_stop, double *h,
                       double y[3])
{
    zener_kernel_begin(k, m, *t, y);
    int rejected = 0;
    for (;;) {
        double step, y1[3], err;
        int last;
        if (zener_kernel_propose(*t, t_stop, *h, &step, &last) != ZENER_OK)
            return ZENER_GSL_FAILED;
        if (k->method->attempt(m, *t, step, k->c, k->s, y, k->f, k->atol, k->rtol, y1, &err) !=
            ZENER_OK)
            err = NAN;
        if (zener_kernel_take(k, m, step, last, err, &rejected, t, t_stop, h, y, y1))
            return ZENER_OK;
    }
}
