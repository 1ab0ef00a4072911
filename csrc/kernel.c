/* kernel.c: the native kernel (kernel.h): Dormand-Prince 8(5,3) for eq. 18's 3-component
 * state with the right-hand side inlined into its stages, and the stepping loop with
 * the PI controller that every native method shares.
 *
 * References: E. Hairer, S. P. Norsett, G. Wanner, Solving Ordinary Differential
 * Equations I, 2nd ed., Springer (1993), Sections II.4 (step size control) and II.10
 * (dop853). */
#include <math.h>
#include <string.h>

#include "dop853.h"
#include "kernel.h"

/* DOP853 attempts ZENER_LANES at a time, one a lane, the lanes packed in one AVX register
 * (two SSE ones without AVX): a sweep thread steps that many points in lockstep
 * (integrate.c), since one attempt's 12 stages are a chain, each waiting for the last,
 * that leaves the core partly idle, and chains side by side as packed instructions cost
 * little more than one.  A lone attempt (zener_dop853_attempt) is lane 0 of the same
 * code, the free lanes copying its inputs: one code for all, so that a point's bits do
 * not depend on whether it had neighbours (two codes of the same operations need not
 * contract a * b + c alike: they did at -O3, not at -O2 with the sanitizers).
 * The tableau's loops are unrolled (dim 3, constant coefficients: the products with
 * Hairer's zeros vanish); each stage computes only the jerk, its first two derivative
 * components being the stage state's y' and y''.  The error is Hairer's: the 5th-order
 * estimate damped by the 3rd-order one in the scaled norm, err = e5^2 / sqrt(e5^2 + 0.01
 * e3^2), here with zener_kernel_norm's max-norm weights (dop853.f takes the RMS norm). */
typedef double lanes __attribute__((vector_size(8 * ZENER_LANES)));

/* zener_kernel_rhs lane by lane (the model's fields per lane), for a constant coordinate
 * choice (its branches fold). */
static inline __attribute__((always_inline)) void
kernel_rhs_lanes(lanes a, lanes W, lanes N, lanes g, int absolute, const lanes y[3], lanes c,
                 lanes s, lanes f[3])
{
    const lanes z = absolute ? y[0] - c : y[0], dz = absolute ? y[1] + W * s : y[1];
    const lanes F = absolute ? (lanes){0.0} : W * W * (a * c - W * s);
    const lanes linear = F - a * (y[2] + z) - (N + 1.0) * dz;
    f[0] = y[1];
    f[1] = y[2];
    f[2] = linear - g * z * z * (3.0 * dz + a * z);
}

static inline __attribute__((always_inline)) void
dop853_attempt_lanes(int n, const zener_model *const m[], int coordinates, const double h[],
                     const double c0[], const double s0[], const double *const y[],
                     const double *const f0[], double atol, double rtol, double *const y1[],
                     double err[])
{
    /* the free lanes (n and up) copy lane 0's inputs; their results are dropped, and
       their lane-by-lane work (the forcing, the norms) is not done */
    int src[ZENER_LANES];
    for (int l = 0; l < ZENER_LANES; l++)
        src[l] = (l < n) ? l : 0;
    lanes a, W, N, g, hv;
    for (int l = 0; l < ZENER_LANES; l++) {
        a[l] = m[src[l]]->alpha;
        W[l] = m[src[l]]->Omega;
        N[l] = m[src[l]]->N;
        g[l] = m[src[l]]->g;
        hv[l] = h[src[l]];
    }
    /* the stages' forcing first, in loops of their own that the compiler vectorizes */
    double cs[ZENER_LANES][DOP853_STAGES], sn[ZENER_LANES][DOP853_STAGES];
    for (int l = 0; l < n; l++) {
        const double Wh = m[l]->Omega * h[l];
        for (int s = 0; s < DOP853_STAGES; s++)
            zener_rotate(c0[l], s0[l], Wh * DOP853_C[s], &cs[l][s], &sn[l][s]);
    }
    for (int l = n; l < ZENER_LANES; l++) {
        memcpy(cs[l], cs[0], sizeof cs[l]);
        memcpy(sn[l], sn[0], sizeof sn[l]);
    }
    lanes k[DOP853_STAGES][3], yv[3];
    for (int i = 0; i < 3; i++)
        for (int l = 0; l < ZENER_LANES; l++) {
            k[0][i][l] = f0[src[l]][i];
            yv[i][l] = y[src[l]][i];
        }
#pragma GCC unroll 12
    for (int s = 1; s < DOP853_STAGES; s++) {
        lanes ys[3], cv, sv;
#pragma GCC unroll 3
        for (int i = 0; i < 3; i++) {
            lanes sum = {0.0};
#pragma GCC unroll 12
            for (int j = 0; j < s; j++)
                if (DOP853_A[s][j] != 0.0)
                    sum += DOP853_A[s][j] * k[j][i];
            ys[i] = yv[i] + hv * sum;
        }
        for (int l = 0; l < ZENER_LANES; l++) {
            cv[l] = cs[l][s];
            sv[l] = sn[l][s];
        }
        kernel_rhs_lanes(a, W, N, g, coordinates == ZENER_ABSOLUTE, ys, cv, sv, k[s]);
    }
    double e3[ZENER_LANES][3], e5[ZENER_LANES][3];
#pragma GCC unroll 3
    for (int i = 0; i < 3; i++) {
        lanes dy = {0.0}, d3 = {0.0}, d5 = {0.0};
#pragma GCC unroll 12
        for (int j = 0; j < DOP853_STAGES; j++) {
            if (DOP853_B[j] != 0.0)
                dy += DOP853_B[j] * k[j][i];
            if (DOP853_E3[j] != 0.0)
                d3 += DOP853_E3[j] * k[j][i];
            if (DOP853_E5[j] != 0.0)
                d5 += DOP853_E5[j] * k[j][i];
        }
        const lanes y1v = yv[i] + hv * dy, e3v = hv * d3, e5v = hv * d5;
        for (int l = 0; l < n; l++) {
            y1[l][i] = y1v[l];
            e3[l][i] = e3v[l];
            e5[l][i] = e5v[l];
        }
    }
    for (int l = 0; l < n; l++) {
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
zener_dop853_attempt_lanes(int n, const zener_model *const m[], const double h[],
                           const double c0[], const double s0[], const double *const y[],
                           const double *const f0[], double atol, double rtol,
                           double *const y1[], double err[])
{
    if (n < 1 || n > ZENER_LANES)
        return ZENER_BAD_INPUT;
    for (int l = 1; l < n; l++)
        if (m[l]->coordinates != m[0]->coordinates)
            return ZENER_BAD_INPUT;
    if (m[0]->coordinates == ZENER_ABSOLUTE)
        dop853_attempt_lanes(n, m, ZENER_ABSOLUTE, h, c0, s0, y, f0, atol, rtol, y1, err);
    else
        dop853_attempt_lanes(n, m, ZENER_RELATIVE, h, c0, s0, y, f0, atol, rtol, y1, err);
    return ZENER_OK;
}

int zener_dop853_attempt(const zener_model *m, double t, double h, double c0, double s0,
                         const double y[3], const double f0[3], double atol, double rtol,
                         double y1[3], double *err)
{
    (void)t;  /* the forcing comes from (c0, s0) */
    return zener_dop853_attempt_lanes(1, &m, &h, &c0, &s0, &y, &f0, atol, rtol, &y1, err);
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
    k->memory = zener_kernel_memory(1.0);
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
    double next;
    const double factor =
        zener_kernel_factor(err, k->memory, k->method->error_order, *rejected, &next);
    *h = step * factor;
    if (!(err <= 1.0)) {
        *rejected = 1;
        return 0;
    }
    k->memory = next;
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
