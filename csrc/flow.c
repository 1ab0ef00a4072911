/* flow.c: the period map of eq. 18, its monodromy and Floquet multipliers.
 *
 * The period map phi_T is integrated together with its variational equations:
 * the 3 x 3 monodromy dphi_T/dy0 (9 components, for Newton and the Floquet
 * multipliers) and, for continuation, dphi_T/dOmega (3 more), with the forcing
 * carried as a 2-component oscillator.  Orbit peaks and harmonics are read
 * off the dense output of the same integration. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>

#include "dense.h"
#include "dop853.h"
#include "flow.h"
#include "kernel.h"

_Static_assert(sizeof(((zener_orbit *)0)->X_h) == ZENER_N_HARMONICS * sizeof(double),
               "zener_orbit holds ZENER_N_HARMONICS harmonics");
#define MAX_DIM ZENER_DIM_SENSITIVITY
_Static_assert(DOP853_MAX_DIM >= MAX_DIM, "dop853_attempt takes the flow's dimensions");

void zener_flow_model_init(zener_flow_model *fm, const zener_params *p,
                           const zener_periodic_settings *s, double Omega, size_t dim)
{
    zener_model_init(&fm->m, p, Omega, s->coordinates, s->escape_factor);
    fm->dim = dim;
    /* Below resonance x, x', x'' are all O(1) in units of X0 (the free motion
     * has frequency ~1); above it x ~ Omega^-2, x' ~ Omega^-1, x'' ~ 1, while
     * z ~ 1, z' ~ Omega, z'' ~ Omega^2: k = 2 in absolute coordinates, 0 in relative. */
    const double base = fmax(1.0, Omega);
    const int k = (s->coordinates == ZENER_ABSOLUTE) ? 2 : 0;
    for (int i = 0; i < 3; i++)
        fm->scale[i] = pow(base, i - k);
}

/* State y[0..2]; monodromy Phi (row-major) y[3..11], Phi' = J Phi; with
 * ZENER_DIM_SENSITIVITY also v = dy/dOmega at fixed t, y[12..14], v' = J v + df/dOmega.
 * The last two components carry the forcing (cos, sin)(Omega t) as the
 * oscillator c' = -Omega s, s' = Omega c: the stepper's 13 stages then need no
 * sincos (which otherwise takes a third of the time) and the forcing is exact
 * to far below the tolerance (steps of at most 1/steps_per_period of a period).
 * J has rows (0 1 0), (0 0 1), (j0 j1 j2), see zener_jerk_gradient. */
static inline __attribute__((always_inline)) void
flow_rhs(const zener_flow_model *fm, const size_t dim, double t, const double y[], double f[])
{
    const zener_model *m = &fm->m;
    const double a = m->alpha, W = m->Omega, g = m->g;
    const size_t osc = dim - 2;
    const double c = y[osc], s = y[osc + 1];
    const int absolute = (m->coordinates == ZENER_ABSOLUTE);
    const double z = absolute ? y[0] - c : y[0], dz = absolute ? y[1] + W * s : y[1];
    const double z2 = z * z;
    double j[3];
    zener_jerk_gradient(m, z, dz, j);
    f[0] = y[1];
    f[1] = y[2];
    f[2] = zener_jerk(m, y, c, s, g * z2);
    for (int k = 0; k < 3; k++) {
        f[3 + k] = y[6 + k];
        f[6 + k] = y[9 + k];
        f[9 + k] = j[0] * y[3 + k] + j[1] * y[6 + k] + j[2] * y[9 + k];
    }
    if (dim == ZENER_DIM_SENSITIVITY) {
        double fW;
        if (absolute) {
            /* z = x - cos(W t), z' = x' + W sin(W t): dz/dW = t s, dz'/dW = s + W t c */
            const double zW = t * s, dzW = s + W * t * c;
            fW = -g * ((6.0 * z * dz + 3.0 * a * z2) * zW + 3.0 * z2 * dzW) - a * t * s -
                 (m->N + 1.0) * dzW;
        } else {
            /* forcing W^2 (alpha cos(W t) - W sin(W t)) */
            fW = 2.0 * a * W * c - 3.0 * W * W * s - a * W * W * t * s - W * W * W * t * c;
        }
        f[12] = y[13];
        f[13] = y[14];
        f[14] = j[0] * y[12] + j[1] * y[13] + j[2] * y[14] + fW;
    }
    f[osc] = -W * s;
    f[osc + 1] = W * c;
}

/* The GSL system's right-hand side (the steppers other than dop853). */
static int rhs_variational(double t, const double y[], double f[], void *data)
{
    const zener_flow_model *fm = data;
    flow_rhs(fm, fm->dim, t, y, f);
    return GSL_SUCCESS;
}

static void stats_add(zener_orbit_stats *st, const dense_hermite *q, const dense_signal *x,
                      const dense_signal *z, double period)
{
    const double W = x->Omega;
    st->X = fmax(st->X, dense_scan_peak(x, 0.0, 1.0, period));
    st->Z = fmax(st->Z, dense_scan_peak(z, 0.0, 1.0, period));
    const double half = 0.5 * q->h, mid = q->t0 + half;
    for (int i = 0; i < 5; i++) {
        const double t = mid + half * DENSE_GL_X[i], wt = half * DENSE_GL_W[i];
        const double c1 = cos(W * t), s1 = sin(W * t);
        const double xv = dense_signal_value(x, (t - q->t0) / q->h), zv = xv - c1;
        st->z_sum += wt * zv;
        double ck = c1, sk = s1;
        for (int k = 0; k < ZENER_N_HARMONICS; k++) {
            st->xa[k] += wt * xv * ck;
            st->xb[k] += wt * xv * sk;
            st->za[k] += wt * zv * ck;
            st->zb[k] += wt * zv * sk;
            const double c_next = ck * c1 - sk * s1;
            sk = sk * c1 + ck * s1;
            ck = c_next;
        }
    }
}

zener_flow *zener_flow_alloc(const zener_periodic_settings *s, size_t dim)
{
    zener_flow *f = calloc(1, sizeof *f);
    if (f == NULL)
        return NULL;
    f->control_Omega = NAN;
    f->native = (s->method == ZENER_DOP853);
    if (!f->native)
        f->ws = zener_workspace_alloc(s->method, dim, s->atol, s->rtol);
    f->eigen = zener_multipliers_alloc();
    if ((!f->native && f->ws == NULL) || f->eigen == NULL) {
        zener_flow_free(f);
        return NULL;
    }
    return f;
}

void zener_flow_free(zener_flow *f)
{
    if (f == NULL)
        return;
    gsl_eigen_nonsymm_free(f->eigen);  /* accepts NULL, as zener_workspace_free */
    zener_workspace_free(f->ws);
    free(f);
}

/* Step control with the absolute tolerance of each component scaled to its
 * size at this frequency (monodromy entry ij: scale_i / scale_j): a small x''
 * below resonance or a small x above it is held to its own size, not to X0. */
static int flow_set_control(zener_flow *f, const zener_flow_model *fm)
{
    if (f->control_Omega == fm->m.Omega)
        return ZENER_OK;
    double *scale = f->scale;
    for (int i = 0; i < 3; i++) {
        scale[i] = fm->scale[i];
        for (int j = 0; j < 3; j++)
            scale[3 + 3 * i + j] = fm->scale[i] / fm->scale[j];
        scale[12 + i] = fm->scale[i];
    }
    scale[fm->dim - 2] = scale[fm->dim - 1] = 1.0;
    if (!f->native && zener_workspace_scale(f->ws, scale) != ZENER_OK)
        return ZENER_NO_MEMORY;
    f->control_Omega = fm->m.Omega;
    return ZENER_OK;
}

/* After an accepted step from (t0, y0) to (t1, y1): the escape test, and the dense
 * output's peaks and harmonics added to st.  Returns ZENER_OK or ZENER_ESCAPED. */
static int flow_step_done(const zener_flow_model *fm, double T, double t0, const double y0[3],
                          double t1, const double y1[], zener_orbit_stats *st)
{
    const zener_model *m = &fm->m;
    if (zener_escaped(m, y1[fm->dim - 2], y1, fm->dim))  /* y1[dim - 2]: the forcing's cosine */
        return ZENER_ESCAPED;
    const int absolute = (m->coordinates == ZENER_ABSOLUTE);
    dense_hermite q;
    const dense_signal x = {&q, absolute ? 0.0 : 1.0, m->Omega, 0, 1.0, 0.0},
                       z = {&q, absolute ? -1.0 : 0.0, m->Omega, 0, 1.0, 0.0};
    dense_hermite_fit5(&q, t0, y0, t1, y1);
    if (!dense_hermite_finite(&q))
        return ZENER_ESCAPED;
    stats_add(st, &q, &x, &z, T);
    return ZENER_OK;
}

/* One span through GSL's evolve and control (every method but dop853): y from
 * its start at t = t0 to t = t_end (a period T, or a fraction of one). */
static int flow_period_gsl(zener_flow *f, zener_flow_model *fm, const zener_periodic_settings *s,
                           double T, double t0, double t_end, double y[], zener_period_map *pm)
{
    const zener_model *m = &fm->m;
    zener_workspace *ws = f->ws;
    const double h_max = T / s->steps_per_period;
    gsl_odeiv2_system sys = {rhs_variational, NULL, fm->dim, fm};
    gsl_odeiv2_step_reset(ws->step);
    gsl_odeiv2_evolve_reset(ws->evolve);
    double t = t0, h = h_max, y_prev[3];
    while (t < t_end) {
        if (pm->steps >= s->max_steps)
            return ZENER_MAX_STEPS;
        if (zener_cancelled(f->progress))
            return ZENER_CANCELLED;
        const double t_prev = t;
        memcpy(y_prev, y, sizeof y_prev);
        h = fmin(h, h_max);
        const int rc =
            gsl_odeiv2_evolve_apply(ws->evolve, ws->control, ws->step, &sys, &t, t_end, &h, y);
        if (rc != GSL_SUCCESS)
            return zener_escaped(m, y[fm->dim - 2], y, fm->dim) ? ZENER_ESCAPED
                                                                : ZENER_GSL_FAILED;
        pm->steps++;
        const int status = flow_step_done(fm, T, t_prev, y_prev, t, y, &pm->stats);
        if (status != ZENER_OK)
            return status;
    }
    return ZENER_OK;
}

/* flow_rhs for dop853_attempt, one per flow dimension (a constant: the loops unroll). */
static inline __attribute__((always_inline)) void flow_rhs_14(const void *ctx, double t,
                                                              const double y[], double f[])
{
    flow_rhs(ctx, ZENER_DIM_MONODROMY, t, y, f);
}

static inline __attribute__((always_inline)) void flow_rhs_17(const void *ctx, double t,
                                                              const double y[], double f[])
{
    flow_rhs(ctx, ZENER_DIM_SENSITIVITY, t, y, f);
}

/* One span by the native DOP853 loop: y from its start at t = t0 to t = t_end (a period
 * T, or a fraction of one), f0 left at f(t_end, y).  The PI controller of the native kernel
 * (zener_kernel_factor), steps of at most T / steps_per_period, the last one stretched
 * by up to 1 % to end exactly at t_end (no sliver, as in dop853.f); first same as last:
 * f at an accepted step's end is the next step's f0.  The checks of every step as in flow_period_gsl. */
static inline __attribute__((always_inline)) int
flow_period_dop853(zener_flow *f, const zener_flow_model *fm, const size_t dim,
                   const zener_periodic_settings *s, double T, double t0, double t_end,
                   double y[], double f0[], zener_period_map *pm)
{
    const zener_model *m = &fm->m;
    const double h_max = T / s->steps_per_period;
    double t = t0, t_new, y1[MAX_DIM];
    dop853_control c = {h_max, zener_kernel_memory(1.0)};
    flow_rhs(fm, dim, t, y, f0);
    while (t < t_end) {
        if (pm->steps >= s->max_steps)
            return ZENER_MAX_STEPS;
        if (zener_cancelled(f->progress))
            return ZENER_CANCELLED;
        if (dop853_advance(dim == ZENER_DIM_MONODROMY ? flow_rhs_14 : flow_rhs_17, fm, dim, t,
                           t_end, h_max, y, f0, f->scale, s->atol, s->rtol, &c, y1, &t_new))
            /* no step left (or T overflowed): the orbit blows up, or the tolerance is
               beyond reach */
            return zener_escaped(m, y1[dim - 2], y1, dim) ? ZENER_ESCAPED : ZENER_GSL_FAILED;
        const double t_prev = t, y_prev[3] = {y[0], y[1], y[2]};
        t = t_new;
        memcpy(y, y1, dim * sizeof(double));
        pm->steps++;
        const int status = flow_step_done(fm, T, t_prev, y_prev, t, y, &pm->stats);
        if (status != ZENER_OK)
            return status;
        flow_rhs(fm, dim, t, y, f0);
    }
    return ZENER_OK;
}

/* The native loop with its dimension a constant: one copy per flow dimension. */
static int flow_period_dop853_14(zener_flow *f, const zener_flow_model *fm,
                                 const zener_periodic_settings *s, double T, double t0,
                                 double t_end, double y[], double f0[], zener_period_map *pm)
{
    return flow_period_dop853(f, fm, ZENER_DIM_MONODROMY, s, T, t0, t_end, y, f0, pm);
}

static int flow_period_dop853_17(zener_flow *f, const zener_flow_model *fm,
                                 const zener_periodic_settings *s, double T, double t0,
                                 double t_end, double y[], double f0[], zener_period_map *pm)
{
    return flow_period_dop853(f, fm, ZENER_DIM_SENSITIVITY, s, T, t0, t_end, y, f0, pm);
}

int zener_flow_period(zener_flow *f, zener_flow_model *fm, const zener_periodic_settings *s,
                      const double y0[3], zener_period_map *pm)
{
    return zener_flow_span(f, fm, s, 0, 1, y0, pm);
}

int zener_flow_span(zener_flow *f, zener_flow_model *fm, const zener_periodic_settings *s, int k,
                    int K, const double y0[3], zener_period_map *pm)
{
    pm->steps = 0;
    if (flow_set_control(f, fm) != ZENER_OK)
        return ZENER_NO_MEMORY;
    /* the span [t0, t_end] = [k, k + 1] T / K in the forcing's own time: eq. 18 is not
     * autonomous, and the forcing (and dy/dOmega's t-terms) start at phase k / K */
    const double W = fm->m.Omega, T = 2.0 * M_PI / W, t_end = (k + 1) * T / K;
    const double t0 = (k == 0) ? 0.0 : k * T / K;  /* 0, not NaN, where T overflows */
    double y[MAX_DIM] = {0.0}, dy[MAX_DIM], f_start[MAX_DIM];
    memcpy(y, y0, 3 * sizeof y[0]);
    y[3] = y[7] = y[11] = 1.0;  /* Phi(t0) = I; v(t0) = 0 */
    if (k == 0) {
        y[fm->dim - 2] = 1.0;   /* forcing (cos, sin)(0) */
    } else {
        y[fm->dim - 2] = cos(2.0 * M_PI * k / K);
        y[fm->dim - 1] = sin(2.0 * M_PI * k / K);
        if (fm->dim == ZENER_DIM_SENSITIVITY)
            rhs_variational(t0, y, f_start, fm);  /* for t0's own dependence on Omega */
    }
    memset(&pm->stats, 0, sizeof pm->stats);
    int status;
    if (!f->native)
        status = flow_period_gsl(f, fm, s, T, t0, t_end, y, pm);
    else if (fm->dim == ZENER_DIM_SENSITIVITY)
        status = flow_period_dop853_17(f, fm, s, T, t0, t_end, y, dy, pm);
    else
        status = flow_period_dop853_14(f, fm, s, T, t0, t_end, y, dy, pm);
    if (status != ZENER_OK)
        return status;
    memcpy(pm->y, y, sizeof pm->y);
    memcpy(pm->M, y + 3, sizeof pm->M);
    if (fm->dim == ZENER_DIM_SENSITIVITY) {
        if (!f->native)  /* the native loop left f(t_end, y) in dy */
            rhs_variational(t_end, y, dy, fm);
        /* d/dOmega of y(t_end(Omega); t0(Omega), y0, Omega), t_end and t0 ~ 1 / Omega:
         * dy/dt_end = f(t_end), dy/dt0 = -M f(t0, y0) */
        for (int i = 0; i < 3; i++) {
            pm->dW[i] = y[12 + i] - (t_end / W) * dy[i];
            if (k != 0)
                for (int j = 0; j < 3; j++)
                    pm->dW[i] += (t0 / W) * pm->M[3 * i + j] * f_start[j];
        }
    }
    return ZENER_OK;
}

int zener_flow_half_map(zener_flow *f, zener_flow_model *fm, const zener_periodic_settings *s,
                        const double y[3], zener_period_map *pm, double *residual, double M_h[9],
                        double re[3], double im[3])
{
    const int rc = zener_flow_span(f, fm, s, 0, 2, y, pm);
    if (rc != ZENER_OK)
        return rc;
    double r[3];
    for (int i = 0; i < 3; i++)
        r[i] = pm->y[i] + y[i];
    *residual = zener_flow_residual(r, y, fm);
    for (int i = 0; i < 9; i++)
        M_h[i] = -pm->M[i];
    return zener_multipliers(f->eigen, M_h, re, im);
}

/* Absolute for orbits smaller than the component sizes, relative for larger ones. */
double zener_flow_residual(const double r[3], const double y[3], const zener_flow_model *fm)
{
    double norm = 0.0;
    for (int i = 0; i < 3; i++)
        norm = fmax(norm, fabs(r[i]) / (fm->scale[i] + fabs(y[i])));
    return norm;
}

gsl_eigen_nonsymm_workspace *zener_multipliers_alloc(void)
{
    gsl_eigen_nonsymm_workspace *w = gsl_eigen_nonsymm_alloc(3);
    if (w != NULL)
        gsl_eigen_nonsymm_params(0, 1, w);  /* balance: the multipliers span many decades */
    return w;
}

int zener_multipliers(gsl_eigen_nonsymm_workspace *eigen, const double M[9], double re[3],
                      double im[3])
{
    double A[9], ev[6];
    memcpy(A, M, sizeof A);
    gsl_matrix_view Av = gsl_matrix_view_array(A, 3, 3);
    gsl_vector_complex_view ev_v = gsl_vector_complex_view_array(ev, 3);
    if (gsl_eigen_nonsymm(&Av.matrix, &ev_v.vector, eigen) != GSL_SUCCESS)
        return ZENER_GSL_FAILED;
    int order[3] = {0, 1, 2};
    for (int i = 1; i < 3; i++)
        for (int j = i; j > 0 && hypot(ev[2 * order[j]], ev[2 * order[j] + 1]) >
                                     hypot(ev[2 * order[j - 1]], ev[2 * order[j - 1] + 1]); j--) {
            const int k = order[j];
            order[j] = order[j - 1];
            order[j - 1] = k;
        }
    for (int i = 0; i < 3; i++) {
        re[i] = ev[2 * order[i]];
        im[i] = ev[2 * order[i] + 1];
    }
    return ZENER_OK;
}

void zener_period_map_append(zener_period_map *first, const zener_period_map *second)
{
    double M[9], dW[3];
    for (int i = 0; i < 3; i++) {
        dW[i] = second->dW[i];
        for (int k = 0; k < 3; k++)
            dW[i] += second->M[3 * i + k] * first->dW[k];
        for (int j = 0; j < 3; j++)
            M[3 * i + j] = second->M[3 * i] * first->M[j] +
                           second->M[3 * i + 1] * first->M[3 + j] +
                           second->M[3 * i + 2] * first->M[6 + j];
    }
    memcpy(first->y, second->y, sizeof first->y);
    memcpy(first->M, M, sizeof M);
    memcpy(first->dW, dW, sizeof dW);
    first->steps += second->steps;
    zener_orbit_stats *a = &first->stats;
    const zener_orbit_stats *b = &second->stats;
    a->X = fmax(a->X, b->X);
    a->Z = fmax(a->Z, b->Z);
    a->z_sum += b->z_sum;
    for (int k = 0; k < ZENER_N_HARMONICS; k++) {
        a->xa[k] += b->xa[k];
        a->xb[k] += b->xb[k];
        a->za[k] += b->za[k];
        a->zb[k] += b->zb[k];
    }
}

void zener_orbit_clear(zener_orbit *out, double Omega, int status)
{
    out->Omega = Omega;
    out->X = out->Z = out->residual = out->z_mean = NAN;
    for (int i = 0; i < 3; i++)
        out->y0[i] = out->mu_re[i] = out->mu_im[i] = NAN;
    for (int k = 0; k < ZENER_N_HARMONICS; k++)
        out->X_h[k] = out->Z_h[k] = NAN;
    out->stable = 0;
    out->iterations = 0;
    out->steps = 0;
    out->status = status;
}

int zener_orbit_fill(zener_flow *f, const zener_flow_model *fm, double X0, const double y[3],
                     const zener_period_map *pm, zener_orbit *out)
{
    const zener_model *m = &fm->m;
    const double W = m->Omega, T = 2.0 * M_PI / W;
    out->Omega = W;
    zener_length_state(m, y, X0, out->y0);
    if (zener_multipliers(f->eigen, pm->M, out->mu_re, out->mu_im) != ZENER_OK)
        return ZENER_GSL_FAILED;  /* the amplitudes stay NaN */
    const zener_orbit_stats *st = &pm->stats;
    if (!(isfinite(out->mu_re[0]) && isfinite(out->mu_im[0]) && isfinite(out->mu_re[1]) &&
          isfinite(out->mu_im[1]) && isfinite(out->mu_re[2]) && isfinite(out->mu_im[2]) &&
          isfinite(st->X) && isfinite(st->Z))) {
        for (int i = 0; i < 3; i++)
            out->mu_re[i] = out->mu_im[i] = NAN;
        return ZENER_GSL_FAILED;  /* never an orbit with a non-finite multiplier or peak */
    }
    out->X = st->X;
    out->Z = st->Z;
    out->z_mean = st->z_sum / T;
    for (int k = 0; k < ZENER_N_HARMONICS; k++) {
        out->X_h[k] = 2.0 / T * hypot(st->xa[k], st->xb[k]);
        out->Z_h[k] = 2.0 / T * hypot(st->za[k], st->zb[k]);
    }
    out->stable = (hypot(out->mu_re[0], out->mu_im[0]) < 1.0);
    return ZENER_OK;
}
