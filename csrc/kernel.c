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

/* One DOP853 attempt, for a constant coordinate choice (the model's copy holds it, so
 * that the jerk's branch on it folds; the copy has only the fields eq. 18 reads).  The tableau's loops are unrolled (dim 3,
 * constant coefficients: the products with Hairer's zeros vanish); each stage computes
 * only the jerk, its first two derivative components being the stage state's y' and
 * y''.  The error is Hairer's: the 5th-order estimate damped by the 3rd-order one in the
 * scaled norm, err = e5^2 / sqrt(e5^2 + 0.01 e3^2), here with zener_kernel_norm's
 * max-norm weights (dop853.f takes the RMS norm). */
static inline __attribute__((always_inline)) void
dop853_attempt(const zener_model *model, int coordinates, double h, double c0, double s0,
               const double y[3], const double f0[3], double atol, double rtol, double y1[3],
               double *err)
{
    zener_model m;  /* what eq. 18 reads, as scalars the compiler keeps in registers */
    m.alpha = model->alpha;
    m.N = model->N;
    m.g = model->g;
    m.Omega = model->Omega;
    m.coordinates = coordinates;
    double k[DOP853_STAGES][3];
    k[0][0] = f0[0];
    k[0][1] = f0[1];
    k[0][2] = f0[2];
    /* the stages' forcing first, in a loop of its own that the compiler vectorizes */
    double cs[DOP853_STAGES], sn[DOP853_STAGES];
    const double Wh = m.Omega * h;
    for (int s = 0; s < DOP853_STAGES; s++)
        zener_rotate(c0, s0, Wh * DOP853_C[s], &cs[s], &sn[s]);
#pragma GCC unroll 12
    for (int s = 1; s < DOP853_STAGES; s++) {
        double ys[3];
#pragma GCC unroll 3
        for (int i = 0; i < 3; i++) {
            double sum = 0.0;
#pragma GCC unroll 12
            for (int j = 0; j < s; j++)
                if (DOP853_A[s][j] != 0.0)
                    sum += DOP853_A[s][j] * k[j][i];
            ys[i] = y[i] + h * sum;
        }
        zener_kernel_rhs(&m, ys, cs[s], sn[s], k[s]);
    }
    double e3[3], e5[3];
#pragma GCC unroll 3
    for (int i = 0; i < 3; i++) {
        double dy = 0.0, d3 = 0.0, d5 = 0.0;
#pragma GCC unroll 12
        for (int j = 0; j < DOP853_STAGES; j++) {
            if (DOP853_B[j] != 0.0)
                dy += DOP853_B[j] * k[j][i];
            if (DOP853_E3[j] != 0.0)
                d3 += DOP853_E3[j] * k[j][i];
            if (DOP853_E5[j] != 0.0)
                d5 += DOP853_E5[j] * k[j][i];
        }
        y1[i] = y[i] + h * dy;
        e3[i] = h * d3;
        e5[i] = h * d5;
    }
    const double n5 = zener_kernel_norm(e5, y, y1, atol, rtol);
    const double n3 = zener_kernel_norm(e3, y, y1, atol, rtol);
    const double denom = n5 * n5 + 0.01 * n3 * n3;
    *err = (denom > 0.0) ? n5 * n5 / sqrt(denom) : 0.0;
    if (!isfinite(y1[0] + y1[1] + y1[2]))  /* a stage overflowed: NaN, a rejection */
        *err = NAN;
}

/* Also compiled for AVX and for FMA, the clone chosen once at load time by the CPU: AVX's
 * three-operand instructions save the register copies of a third of the attempt's
 * instructions; the FMA clone contracts a * b + c (gnu11's -ffp-contract=fast), 1142 ->
 * 864 instructions an attempt, 4-11 % less CPU a point (Omega 0.3 to 100, rtol 1e-6 to
 * 1e-10).  So the last bits of dop853's (and rodas5p's) results differ between CPUs with
 * and without FMA (the tests compare with tolerances); on one machine every thread runs
 * the same clone, so results stay bitwise the same for any thread count. */
__attribute__((target_clones("default", "avx", "fma"))) int
zener_dop853_attempt(const zener_model *m, double t, double h, double c0, double s0,
                     const double y[3], const double f0[3], double atol, double rtol,
                     double y1[3], double *err)
{
    (void)t;  /* the forcing comes from (c0, s0) */
    if (m->coordinates == ZENER_ABSOLUTE)
        dop853_attempt(m, ZENER_ABSOLUTE, h, c0, s0, y, f0, atol, rtol, y1, err);
    else
        dop853_attempt(m, ZENER_RELATIVE, h, c0, s0, y, f0, atol, rtol, y1, err);
    return ZENER_OK;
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

int zener_kernel_apply(zener_kernel *k, zener_model *m, double *t, double t_stop, double *h,
                       double y[3])
{
    const double t0 = *t;
    if (!(k->have_f && k->t == t0)) {
        k->t = t0;
        zener_forcing(m, t0, &k->c, &k->s);  /* a function of t alone: see zener_forcing */
        zener_kernel_rhs(m, y, k->c, k->s, k->f);
        k->have_f = 1;
    }
    const double c0 = k->c, s0 = k->s;
    const int q = k->method->error_order;
    int rejected = 0;
    for (;;) {
        double step = *h;
        const int last = (t_stop - t0 <= step * (1.0 + ZENER_KERNEL_STRETCH));
        if (last)
            step = t_stop - t0;
        if (!(t0 + step > t0))  /* the step underflowed, or no progress is left to make */
            return ZENER_GSL_FAILED;
        double y1[3], err;
        if (k->method->attempt(m, t0, step, c0, s0, y, k->f, k->atol, k->rtol, y1, &err) !=
            ZENER_OK)
            err = NAN;
        const double factor = zener_kernel_factor(err, k->err_prev, q, rejected);
        if (!(err <= 1.0)) {
            *h = step * factor;
            rejected = 1;
            continue;
        }
        k->err_prev = err;
        *h = step * factor;
        *t = last ? t_stop : t0 + step;
        for (int i = 0; i < 3; i++)
            y[i] = y1[i];
        k->t = *t;
        /* zener_forcing, not the attempt's last rotation: the forcing at a step's start
           stays a function of t alone (no rounding carried from step to step) */
        zener_forcing(m, k->t, &k->c, &k->s);
        zener_kernel_rhs(m, y, k->c, k->s, k->f);
        return ZENER_OK;
    }
}
