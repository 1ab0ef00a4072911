/* dop853.c: the Dormand-Prince 8(5,3) Runge-Kutta pair as a GSL step type, so that
 * GSL's evolve and control run it like their own steppers.
 *
 * Twelve stages per step (the thirteenth, f at the new point, is the derivative
 * GSL's evolve passes to the next step: first same as last).  The error estimate is
 * Hairer's: the 5th-order estimate e5 damped by the 3rd-order one e3, per component
 * yerr_i = h e5_i |e5| / sqrt(|e5|^2 + 0.01 |e3|^2) (Hairer combines them in the
 * scaled norm, which a GSL step type does not see; the 2-norms of e5 and e3 take its
 * place).  The coefficients are Hairer's (dop853.f, as tabulated in SciPy's
 * dop853_coefficients.py), written here to 17 digits.
 *
 * References: E. Hairer, S. P. Norsett, G. Wanner, Solving Ordinary Differential
 * Equations I, 2nd ed., Springer (1993), Section II.10. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "model.h"

#define DOP853_STAGES 12

static const double C[DOP853_STAGES] = {0.0, 0.05260015195876773, 0.0789002279381516, 0.1183503419072274, 0.2816496580927726, 0.3333333333333333, 0.25, 0.3076923076923077, 0.6512820512820513, 0.6, 0.8571428571428571, 1.0};
static const double A[DOP853_STAGES][DOP853_STAGES] = {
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
static const double B[DOP853_STAGES] = {0.054293734116568765, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003, -5.801203960010585, 0.3111643669578199, -0.1521609496625161, 0.20136540080403034, 0.04471061572777259};
static const double E3[DOP853_STAGES] = {-0.18980075407240762, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003, -5.801203960010585, -0.4226823213237919, -0.1521609496625161, 0.20136540080403034, 0.02265179219836082};
static const double E5[DOP853_STAGES] = {0.01312004499419488, 0.0, 0.0, 0.0, 0.0, -1.2251564463762044, -0.4957589496572502, 1.6643771824549864, -0.35032884874997366, 0.3341791187130175, 0.08192320648511571, -0.022355307863886294};

typedef struct {
    double *k;             /* the stages' derivatives, stage s at k + s dim (one block) */
    double *y_stage, *y0;  /* a stage's argument; y at the step's start (restored on failure) */
} dop853_state;

static void dop853_free(void *vstate)
{
    dop853_state *st = vstate;
    if (st == NULL)
        return;
    free(st->k);
    free(st->y_stage);
    free(st->y0);
    free(st);
}

static void *dop853_alloc(size_t dim)
{
    dop853_state *st = calloc(1, sizeof *st);
    if (st == NULL)
        return NULL;
    st->k = malloc(DOP853_STAGES * dim * sizeof(double));
    st->y_stage = malloc(dim * sizeof(double));
    st->y0 = malloc(dim * sizeof(double));
    if (st->k == NULL || st->y_stage == NULL || st->y0 == NULL) {
        dop853_free(st);
        return NULL;
    }
    return st;
}

/* One step, written once for any dim: dop853_apply calls it with dim a constant 3
 * (eq. 18's state), so that the compiler unrolls the loops, drops the products with
 * Hairer's zero coefficients and keeps the stages in registers (2,730 instructions a
 * step without the right-hand side, a fifth of that unrolled). */
static inline __attribute__((always_inline)) int
dop853_step(dop853_state *st, const size_t dim, double t, double h, double y[], double yerr[],
            const double dydt_in[], double dydt_out[], const gsl_odeiv2_system *sys)
{
    double *const k = st->k, *const y_stage = st->y_stage;
    memcpy(st->y0, y, dim * sizeof(double));
    int rc = GSL_SUCCESS;
    if (dydt_in != NULL)
        memcpy(k, dydt_in, dim * sizeof(double));
    else
        rc = GSL_ODEIV_FN_EVAL(sys, t, y, k);
#pragma GCC unroll 12
    for (int s = 1; s < DOP853_STAGES; s++) {
        if (rc != GSL_SUCCESS)
            return rc;
        for (size_t i = 0; i < dim; i++) {
            double sum = 0.0;
#pragma GCC unroll 12
            for (int j = 0; j < s; j++)
                if (A[s][j] != 0.0)
                    sum += A[s][j] * k[j * dim + i];
            y_stage[i] = y[i] + h * sum;
        }
        rc = GSL_ODEIV_FN_EVAL(sys, t + C[s] * h, y_stage, k + s * dim);
    }
    if (rc != GSL_SUCCESS)
        return rc;
    double e3_2 = 0.0, e5_2 = 0.0;
    for (size_t i = 0; i < dim; i++) {
        double dy = 0.0, e3 = 0.0, e5 = 0.0;
#pragma GCC unroll 12
        for (int j = 0; j < DOP853_STAGES; j++) {
            if (B[j] != 0.0)
                dy += B[j] * k[j * dim + i];
            if (E3[j] != 0.0)
                e3 += E3[j] * k[j * dim + i];
            if (E5[j] != 0.0)
                e5 += E5[j] * k[j * dim + i];
        }
        y[i] += h * dy;
        yerr[i] = h * e5;
        e3_2 += e3 * e3;
        e5_2 += e5 * e5;
    }
    const double denom = e5_2 + 0.01 * e3_2;
    const double damp = (denom > 0.0) ? sqrt(e5_2 / denom) : 1.0;
    for (size_t i = 0; i < dim; i++)
        yerr[i] *= damp;
    if (dydt_out != NULL) {
        rc = GSL_ODEIV_FN_EVAL(sys, t + h, y, dydt_out);
        if (rc != GSL_SUCCESS) {
            memcpy(y, st->y0, dim * sizeof(double));  /* the step did not happen */
            return rc;
        }
    }
    return GSL_SUCCESS;
}

static int dop853_apply(void *vstate, size_t dim, double t, double h, double y[], double yerr[],
                        const double dydt_in[], double dydt_out[], const gsl_odeiv2_system *sys)
{
    if (dim == 3)
        return dop853_step(vstate, 3, t, h, y, yerr, dydt_in, dydt_out, sys);
    return dop853_step(vstate, dim, t, h, y, yerr, dydt_in, dydt_out, sys);
}

static int dop853_set_driver(void *vstate, const gsl_odeiv2_driver *d)
{
    (void)vstate;
    (void)d;
    return GSL_SUCCESS;
}

static int dop853_reset(void *vstate, size_t dim)
{
    (void)vstate;
    (void)dim;
    return GSL_SUCCESS;
}

static unsigned int dop853_order(void *vstate)
{
    (void)vstate;
    return 8;
}

static const gsl_odeiv2_step_type dop853_type = {
    "dop853", 1, 1, dop853_alloc, dop853_apply, dop853_set_driver, dop853_reset, dop853_order,
    dop853_free};

const gsl_odeiv2_step_type *zener_step_dop853 = &dop853_type;
