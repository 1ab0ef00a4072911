/* dop853.c: the Dormand-Prince 8(5,3) Runge-Kutta pair as a GSL step type, so that
 * GSL's evolve and control run it like their own steppers.
 *
 * Twelve stages per step (the thirteenth, f at the new point, is the derivative
 * GSL's evolve passes to the next step: first same as last).  The error estimate is
 * Hairer's: the 5th-order estimate e5 damped by the 3rd-order one e3, per component
 * yerr_i = h e5_i |e5| / sqrt(|e5|^2 + 0.01 |e3|^2) (Hairer combines them in the
 * scaled norm, which a GSL step type does not see; the 2-norms of e5 and e3 take its
 * place).  The coefficients are in dop853.h.
 *
 * References: E. Hairer, S. P. Norsett, G. Wanner, Solving Ordinary Differential
 * Equations I, 2nd ed., Springer (1993), Section II.10. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "dop853.h"
#include "model.h"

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
                if (DOP853_A[s][j] != 0.0)
                    sum += DOP853_A[s][j] * k[j * dim + i];
            y_stage[i] = y[i] + h * sum;
        }
        rc = GSL_ODEIV_FN_EVAL(sys, t + DOP853_C[s] * h, y_stage, k + s * dim);
    }
    if (rc != GSL_SUCCESS)
        return rc;
    double e3_2 = 0.0, e5_2 = 0.0;
    for (size_t i = 0; i < dim; i++) {
        double dy = 0.0, e3 = 0.0, e5 = 0.0;
#pragma GCC unroll 12
        for (int j = 0; j < DOP853_STAGES; j++) {
            if (DOP853_B[j] != 0.0)
                dy += DOP853_B[j] * k[j * dim + i];
            if (DOP853_E3[j] != 0.0)
                e3 += DOP853_E3[j] * k[j * dim + i];
            if (DOP853_E5[j] != 0.0)
                e5 += DOP853_E5[j] * k[j * dim + i];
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
