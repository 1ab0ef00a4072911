/* dop853.h: the Dormand-Prince 8(5,3) tableau (internal): Hairer's coefficients
 * (dop853.f, as tabulated in SciPy's dop853_coefficients.py) to 17 digits, for every
 * implementation of the pair (the native kernel for eq. 18, kernel.c; the flow, flow.c).
 *
 * References: E. Hairer, S. P. Norsett, G. Wanner, Solving Ordinary Differential
 * Equations I, 2nd ed., Springer (1993), Section II.10. */
#ifndef ZENER_DOP853_H
#define ZENER_DOP853_H

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "kernel.h"

#define DOP853_STAGES 12
/* The step's error estimate is of order 7: h scales by err^(-1/8), as in dop853.f. */
#define DOP853_ERROR_ORDER 7
/* The largest system dop853_attempt takes (the flow's with sensitivities). */
#define DOP853_MAX_DIM 17

static const double DOP853_C[DOP853_STAGES] = {0.0, 0.05260015195876773, 0.0789002279381516, 0.1183503419072274, 0.2816496580927726, 0.3333333333333333, 0.25, 0.3076923076923077, 0.6512820512820513, 0.6, 0.8571428571428571, 1.0};
static const double DOP853_A[DOP853_STAGES][DOP853_STAGES] = {
    {0.0},
    {0.05260015195876773},
    {0.0197250569845379, 0.0591751709536137},
    {0.02958758547680685, 0.0, 0.08876275643042054},
    {0.2413651341592667, 0.0, -0.8845494793282861, 0.924834003261792},
    {0.037037037037037035, 0.0, 0.0, 0.17082860872947386, 0.12546768756682242},
    {0.037109375, 0.0, 0.0, 0.17025221101954405, 0.06021653898045596, -0.017578125},
    {0.03709200011850479, 0.0, 0.0, 0.17038392571223998, 0.10726203044637328, -0.015319437748624402, 0.008273789163814023},
    {0.6241109587160757, 0.0, 0.0, -3.3608926294469414, -0.868219346841726, 27.59209969944671, 20.154067550477894, -43.48988418106996},
    {0.47766253643826434, 0.0, 0.0, -2.4881146199716677, -0.590290826836843, 21.230051448181193, 15.279233632882423, -33.28821096898486, -0.020331201708508627},
    {-0.9371424300859873, 0.0, 0.0, 5.186372428844064, 1.0914373489967295, -8.149787010746927, -18.52006565999696, 22.739487099350505, 2.4936055526796523, -3.0467644718982196},
    {2.273310147516538, 0.0, 0.0, -10.53449546673725, -2.0008720582248625, -17.9589318631188, 27.94888452941996, -2.8589982771350235, -8.87285693353063, 12.360567175794303, 0.6433927460157636},
};
static const double DOP853_B[DOP853_STAGES] = {0.054293734116568765, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003, -5.801203960010585, 0.3111643669578199, -0.1521609496625161, 0.20136540080403034, 0.04471061572777259};
static const double DOP853_E3[DOP853_STAGES] = {-0.18980075407240762, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003, -5.801203960010585, -0.4226823213237919, -0.1521609496625161, 0.20136540080403034, 0.02265179219836082};
static const double DOP853_E5[DOP853_STAGES] = {0.01312004499419488, 0.0, 0.0, 0.0, 0.0, -1.2251564463762044, -0.4957589496572502, 1.6643771824549864, -0.35032884874997366, 0.3341791187130175, 0.08192320648511571, -0.022355307863886294};

/* f = the right-hand side at (t, y) of the system ctx. */
typedef void dop853_rhs(const void *ctx, double t, const double y[], double f[]);

/* One DOP853 attempt of step h from (t, y), f0 = f(t, y): y1, and the weighted error,
 * accepted at <= 1 (NaN if a stage was not finite).  Hairer's estimate, the 5th-order
 * one e5 damped by the 3rd-order e3 as the sweep kernel's (kernel.c):
 * |h| n5^2 / sqrt(n5^2 + 0.01 n3^2) with n the weighted max norms, the weights
 * w_i = atol scale_i + rtol max(|y_i|, |y1_i|) (zener_kernel_norm's, with a per-component
 * scale as GSL's scaled control's).  Written once for any system; callers pass a constant rhs and dim, so
 * that after inlining the loops unroll, the zero coefficients drop out and rhs is a
 * direct call (as dop853.c's dop853_step). */
static inline __attribute__((always_inline)) double
dop853_attempt(dop853_rhs *rhs, const void *ctx, const size_t dim, double t, double h,
               const double y[], const double f0[], const double scale[], double atol,
               double rtol, double y1[])
{
    double k[DOP853_STAGES][DOP853_MAX_DIM], y_stage[DOP853_MAX_DIM];
    memcpy(k[0], f0, dim * sizeof(double));
#pragma GCC unroll 12
    for (int s = 1; s < DOP853_STAGES; s++) {
        for (size_t i = 0; i < dim; i++) {
            double sum = 0.0;
#pragma GCC unroll 12
            for (int j = 0; j < s; j++)
                if (DOP853_A[s][j] != 0.0)
                    sum += DOP853_A[s][j] * k[j][i];
            y_stage[i] = y[i] + h * sum;
        }
        rhs(ctx, t + DOP853_C[s] * h, y_stage, k[s]);
    }
    double n5 = 0.0, n3 = 0.0, sum = 0.0;  /* the weighted max norms, as the kernel's */
    for (size_t i = 0; i < dim; i++) {
        double dy = 0.0, e3 = 0.0, e5 = 0.0;
#pragma GCC unroll 12
        for (int j = 0; j < DOP853_STAGES; j++) {
            if (DOP853_B[j] != 0.0)
                dy += DOP853_B[j] * k[j][i];
            if (DOP853_E3[j] != 0.0)
                e3 += DOP853_E3[j] * k[j][i];
            if (DOP853_E5[j] != 0.0)
                e5 += DOP853_E5[j] * k[j][i];
        }
        y1[i] = y[i] + h * dy;
        const double a0 = fabs(y[i]), a1 = fabs(y1[i]);  /* no fmax: a libm call here */
        const double w = 1.0 / (atol * scale[i] + rtol * ((a0 > a1) ? a0 : a1));
        e3 = fabs(e3 * w);
        e5 = fabs(e5 * w);
        n5 = (e5 > n5) ? e5 : n5;
        n3 = (e3 > n3) ? e3 : n3;
        sum += e3 + e5;  /* a NaN of a non-finite stage stays here */
    }
    /* Hairer's e5 damped by e3, as zener_dop853_attempt combines them */
    const double denom = n5 * n5 + 0.01 * n3 * n3;
    return (sum == sum) ? fabs(h) * ((denom > 0.0) ? n5 * n5 / sqrt(denom) : 0.0) : NAN;
}

/* The step controller's state from step to step: the next step's size and the memory
 * of the last accepted error (start: the largest step, zener_kernel_memory(1.0)). */
typedef struct {
    double h, memory;
} dop853_control;

/* One accepted step from (t, y), f0 = f(t, y), towards t_end, of at most h_max: attempts
 * from c->h on, each rejected one shrunk by the native kernel's PI controller
 * (zener_kernel_factor), the last one stretched by up to 1 % to end exactly at t_end (no
 * sliver, as in dop853.f).  y1 and *t_new the new point, c the next step's.  Returns 0, or
 * -1 when no step is left (the step underflowed or is not finite: y1 the last attempt's). */
static inline __attribute__((always_inline)) int
dop853_advance(dop853_rhs *rhs, const void *ctx, const size_t dim, double t, double t_end,
               double h_max, const double y[], const double f0[], const double scale[],
               double atol, double rtol, dop853_control *c, double y1[], double *t_new)
{
    double h = fmin(c->h, h_max);
    int rejected = 0;
    for (;;) {
        const int last = (t_end - t <= 1.01 * h);
        if (last)
            h = t_end - t;
        const double err = dop853_attempt(rhs, ctx, dim, t, h, y, f0, scale, atol, rtol, y1);
        double next;
        const double factor =
            zener_kernel_factor(err, c->memory, DOP853_ERROR_ORDER, rejected, &next);
        if (err <= 1.0) {
            *t_new = last ? t_end : t + h;
            c->h = h * factor;
            c->memory = next;
            return 0;
        }
        rejected = 1;
        h *= factor;
        if (!(t + h > t && h < INFINITY))
            return -1;
    }
}

#endif
