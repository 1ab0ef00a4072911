/* periodic.c: periodic orbits of eq. 18 by shooting, their Floquet multipliers,
 * and pseudo-arclength continuation in Omega through folds.
 *
 * The period map phi_T is integrated together with its variational equations:
 * the 3 x 3 monodromy dphi_T/dy0 (9 components, for Newton and the Floquet
 * multipliers) and, for continuation, dphi_T/dOmega (3 more), with the forcing
 * carried as a 2-component oscillator.  Orbit peaks and harmonics are read
 * off the dense output of the same integration. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_permutation.h>

#include "dense.h"
#include "model.h"

#define N_HARMONICS 5
_Static_assert(sizeof(((zener_orbit *)0)->X_h) == N_HARMONICS * sizeof(double),
               "zener_orbit holds N_HARMONICS harmonics");
#define DIM_MONODROMY 14    /* state, monodromy, forcing */
#define DIM_SENSITIVITY 17  /* state, monodromy, dy/dOmega, forcing */
#define MAX_DIM DIM_SENSITIVITY
/* Continuation step control: grow after an easy corrector, shrink after a hard one. */
#define EASY_ITER 3
#define HARD_ITER 6
#define STEP_GROW 1.5
#define STEP_SHRINK 0.5
/* Fold refinement (Illinois on the Omega component of the tangent). */
#define FOLD_ITER 60
#define FOLD_TANGENT_TOL 1e-11

static const char *const STATUS_NAMES[] = {"converged", "not_converged", "escaped", "bad_input",
                                           "failed",    "no_memory",     "cancelled", "full"};
#define N_STATUSES ((int)(sizeof STATUS_NAMES / sizeof STATUS_NAMES[0]))

static const char *const SPECIAL_NAMES[] = {"fold", "period_doubling", "neimark_sacker"};
#define N_SPECIALS ((int)(sizeof SPECIAL_NAMES / sizeof SPECIAL_NAMES[0]))

void zener_periodic_settings_default(zener_periodic_settings *s)
{
    s->method = ZENER_RK8PD;
    s->rtol = 1e-10;
    s->atol = 1e-10;
    s->tol = 1e-10;
    s->max_iter = 20;
    s->max_halvings = 10;
    s->steps_per_period = 64;
    s->max_steps = 1000000;
    s->escape_factor = 2.0;
    s->coordinates = ZENER_ABSOLUTE;
}

int zener_periodic_settings_check(const zener_periodic_settings *s)
{
    if (s == NULL)
        return ZENER_PERIODIC_BAD_INPUT;
    if (zener_method_name(s->method) == NULL || !(isfinite(s->rtol) && s->rtol > 0.0) ||
        !(isfinite(s->atol) && s->atol > 0.0) || !(isfinite(s->tol) && s->tol > 0.0) ||
        s->max_iter <= 0 || s->max_halvings < 0 || s->steps_per_period < 8 ||
        s->max_steps <= 0 || !(isfinite(s->escape_factor) && s->escape_factor > 1.0) ||
        (s->coordinates != ZENER_ABSOLUTE && s->coordinates != ZENER_RELATIVE))
        return ZENER_PERIODIC_BAD_INPUT;
    return ZENER_PERIODIC_CONVERGED;
}

void zener_continuation_settings_default(zener_continuation_settings *c)
{
    c->Omega_min = 0.1;
    c->Omega_max = 100.0;
    c->ds = 0.01;
    c->ds_min = 1e-7;
    c->ds_max = 0.05;
    c->max_turn = 0.2;
    c->max_iter = 8;
}

int zener_continuation_settings_check(const zener_continuation_settings *c)
{
    if (c == NULL)
        return ZENER_PERIODIC_BAD_INPUT;
    if (!(isfinite(c->Omega_min) && c->Omega_min > 0.0) ||
        !(isfinite(c->Omega_max) && c->Omega_max > c->Omega_min) ||
        !(isfinite(c->ds_min) && c->ds_min > 0.0) ||
        !(isfinite(c->ds) && c->ds >= c->ds_min) || !(isfinite(c->ds_max) && c->ds_max >= c->ds) ||
        !(isfinite(c->max_turn) && c->max_turn > 0.0) || c->max_iter <= 0)
        return ZENER_PERIODIC_BAD_INPUT;
    return ZENER_PERIODIC_CONVERGED;
}

const char *zener_periodic_status_name(int status)
{
    return (status >= 0 && status < N_STATUSES) ? STATUS_NAMES[status] : "unknown";
}

const char *zener_special_name(int kind)
{
    return (kind >= 0 && kind < N_SPECIALS) ? SPECIAL_NAMES[kind] : "unknown";
}

/* ---- the flow: eq. 18 with its variational equations ---- */

typedef struct {
    zener_model m;
    size_t dim;              /* DIM_MONODROMY or DIM_SENSITIVITY */
    double scale[3];         /* sizes of the state components, see flow_model_init */
} flow_model;

static void flow_model_init(flow_model *fm, const zener_params *p, const zener_periodic_settings *s,
                            double Omega, size_t dim)
{
    zener_settings ms;
    zener_settings_default(&ms);
    ms.escape_factor = s->escape_factor;
    ms.coordinates = s->coordinates;
    zener_model_init(&fm->m, p, &ms, Omega);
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
 * DIM_SENSITIVITY also v = dy/dOmega at fixed t, y[12..14], v' = J v + df/dOmega.
 * The last two components carry the forcing (cos, sin)(Omega t) as the
 * oscillator c' = -Omega s, s' = Omega c: the stepper's 13 stages then need no
 * sincos (which otherwise takes a third of the time) and the forcing is exact
 * to far below the tolerance (steps of at most 1/steps_per_period of a period).
 * J has rows (0 1 0), (0 0 1), (j0 j1 j2): in either coordinate choice
 * j0 = -alpha (1 + 3 g z^2) - 6 g z z', j1 = -(N + 1 + 3 g z^2), j2 = -alpha. */
static int rhs_variational(double t, const double y[], double f[], void *data)
{
    const flow_model *fm = data;
    const zener_model *m = &fm->m;
    const double a = m->alpha, W = m->Omega, g = m->g;
    const size_t osc = fm->dim - 2;
    const double c = y[osc], s = y[osc + 1];
    const int absolute = (m->coordinates == ZENER_ABSOLUTE);
    const double z = absolute ? y[0] - c : y[0], dz = absolute ? y[1] + W * s : y[1];
    const double z2 = z * z;
    /* eq. 18 itself, as rhs_absolute / rhs_relative of model.c */
    f[0] = y[1];
    f[1] = y[2];
    f[2] = absolute ? -a * y[2] - (m->N + 1.0) * y[1] - a * y[0] - g * z2 * (3.0 * dz + a * z) +
                          a * c - (m->N + 1.0) * W * s
                    : -a * y[2] - (m->N + 1.0 + 3.0 * g * z2) * y[1] - a * (1.0 + g * z2) * z +
                          W * W * (a * c - W * s);
    const double j0 = -a * (1.0 + 3.0 * g * z2) - 6.0 * g * z * dz;
    const double j1 = -(m->N + 1.0 + 3.0 * g * z2), j2 = -a;
    for (int j = 0; j < 3; j++) {
        f[3 + j] = y[6 + j];
        f[6 + j] = y[9 + j];
        f[9 + j] = j0 * y[3 + j] + j1 * y[6 + j] + j2 * y[9 + j];
    }
    if (fm->dim == DIM_SENSITIVITY) {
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
        f[14] = j0 * y[12] + j1 * y[13] + j2 * y[14] + fW;
    }
    f[osc] = -W * s;
    f[osc + 1] = W * c;
    return GSL_SUCCESS;
}

/* Peak and Fourier sums over one period, from the dense output of each step. */
typedef struct {
    double X, Z;
    double xa[N_HARMONICS], xb[N_HARMONICS], za[N_HARMONICS], zb[N_HARMONICS];
} orbit_stats;

static void stats_add(orbit_stats *st, const dense_quintic *q, const dense_signal *x,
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
        double ck = c1, sk = s1;
        for (int k = 0; k < N_HARMONICS; k++) {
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

/* One period map from y0 (the integrator's coordinates). */
typedef struct {
    double y[3];        /* phi_T(y0) */
    double M[9];        /* monodromy dphi_T/dy0, row-major */
    double dW[3];       /* dphi_T/dOmega, T = 2 pi / Omega included (DIM_SENSITIVITY only) */
    orbit_stats stats;
    long steps;
} period_map;

/* GSL objects, reused from period map to period map. */
typedef struct {
    size_t dim;
    double atol, rtol;
    gsl_odeiv2_step *step;
    gsl_odeiv2_control *control;  /* scaled to the frequency control_Omega */
    double control_Omega;
    gsl_odeiv2_evolve *evolve;
    gsl_eigen_nonsymm_workspace *eigen;
} shooter;

static void shooter_free(shooter *w)
{
    if (w == NULL)
        return;
    if (w->eigen)
        gsl_eigen_nonsymm_free(w->eigen);
    if (w->evolve)
        gsl_odeiv2_evolve_free(w->evolve);
    if (w->control)
        gsl_odeiv2_control_free(w->control);
    if (w->step)
        gsl_odeiv2_step_free(w->step);
    free(w);
}

static shooter *shooter_alloc(const zener_periodic_settings *s, size_t dim)
{
    shooter *w = calloc(1, sizeof *w);
    if (w == NULL)
        return NULL;
    w->dim = dim;
    w->atol = s->atol;
    w->rtol = s->rtol;
    w->control_Omega = NAN;
    w->step = gsl_odeiv2_step_alloc(zener_stepper(s->method), dim);
    w->evolve = gsl_odeiv2_evolve_alloc(dim);
    w->eigen = gsl_eigen_nonsymm_alloc(3);
    if (w->step == NULL || w->evolve == NULL || w->eigen == NULL) {
        shooter_free(w);
        return NULL;
    }
    gsl_eigen_nonsymm_params(0, 1, w->eigen);  /* balance: the multipliers span many decades */
    return w;
}

static int escaped(const flow_model *fm, double t, const double y[])
{
    for (size_t i = 0; i < fm->dim; i++)
        if (!isfinite(y[i]))
            return 1;
    const zener_model *m = &fm->m;
    const double z = (m->coordinates == ZENER_ABSOLUTE) ? y[0] - cos(m->Omega * t) : y[0];
    return fabs(z) > m->escape_bound;
}

/* Step control with the absolute tolerance of each component scaled to its
 * size at this frequency (monodromy entry ij: scale_i / scale_j): a small x''
 * below resonance or a small x above it is held to its own size, not to X0. */
static int shooter_set_control(shooter *w, const flow_model *fm)
{
    if (w->control != NULL && w->control_Omega == fm->m.Omega)
        return ZENER_PERIODIC_CONVERGED;
    double scale[MAX_DIM];
    for (int i = 0; i < 3; i++) {
        scale[i] = fm->scale[i];
        for (int j = 0; j < 3; j++)
            scale[3 + 3 * i + j] = fm->scale[i] / fm->scale[j];
        scale[12 + i] = fm->scale[i];
    }
    scale[w->dim - 2] = scale[w->dim - 1] = 1.0;
    if (w->control != NULL)
        gsl_odeiv2_control_free(w->control);
    w->control = gsl_odeiv2_control_scaled_new(w->atol, w->rtol, 1.0, 0.0, scale, w->dim);
    w->control_Omega = fm->m.Omega;
    return (w->control != NULL) ? ZENER_PERIODIC_CONVERGED : ZENER_PERIODIC_NO_MEMORY;
}

static int flow_period(shooter *w, flow_model *fm, const zener_periodic_settings *s,
                       const double y0[3], period_map *pm)
{
    if (shooter_set_control(w, fm) != ZENER_PERIODIC_CONVERGED)
        return ZENER_PERIODIC_NO_MEMORY;
    const zener_model *m = &fm->m;
    const double W = m->Omega, T = 2.0 * M_PI / W, h_max = T / s->steps_per_period;
    const int absolute = (m->coordinates == ZENER_ABSOLUTE);
    double y[MAX_DIM] = {0.0}, y_prev[3];
    memcpy(y, y0, 3 * sizeof y[0]);
    y[3] = y[7] = y[11] = 1.0;  /* Phi(0) = I; v(0) = 0 */
    y[fm->dim - 2] = 1.0;       /* forcing (cos, sin)(0) */
    gsl_odeiv2_system sys = {rhs_variational, NULL, fm->dim, fm};
    gsl_odeiv2_step_reset(w->step);
    gsl_odeiv2_evolve_reset(w->evolve);

    dense_quintic q;
    const dense_signal x = {&q, absolute ? 0.0 : 1.0, W}, z = {&q, absolute ? -1.0 : 0.0, W};
    memset(&pm->stats, 0, sizeof pm->stats);
    pm->steps = 0;
    double t = 0.0, h = h_max;
    while (t < T) {
        if (pm->steps >= s->max_steps)
            return ZENER_PERIODIC_FAILED;
        const double t_prev = t;
        memcpy(y_prev, y, sizeof y_prev);
        h = fmin(h, h_max);
        const int rc = gsl_odeiv2_evolve_apply(w->evolve, w->control, w->step, &sys, &t, T, &h, y);
        if (rc != GSL_SUCCESS)
            return escaped(fm, t, y) ? ZENER_PERIODIC_ESCAPED : ZENER_PERIODIC_FAILED;
        pm->steps++;
        if (escaped(fm, t, y))
            return ZENER_PERIODIC_ESCAPED;
        dense_quintic_fit(&q, t_prev, y_prev, t, y);
        stats_add(&pm->stats, &q, &x, &z, T);
    }
    memcpy(pm->y, y, sizeof pm->y);
    memcpy(pm->M, y + 3, sizeof pm->M);
    if (fm->dim == DIM_SENSITIVITY) {
        double f[MAX_DIM];
        rhs_variational(T, y, f, fm);
        for (int i = 0; i < 3; i++)  /* d/dOmega of y(T(Omega); Omega), dT/dOmega = -T / Omega */
            pm->dW[i] = y[12 + i] - (T / W) * f[i];
    }
    return ZENER_PERIODIC_CONVERGED;
}

/* The Newton residual max_i |r_i| / (scale_i + |y_i|): absolute for orbits
 * smaller than the component sizes, relative for larger ones. */
static double residual_norm(const double r[3], const double y[3], const flow_model *fm)
{
    double norm = 0.0;
    for (int i = 0; i < 3; i++)
        norm = fmax(norm, fabs(r[i]) / (fm->scale[i] + fabs(y[i])));
    return norm;
}

/* Solve the n x n system A x = b (row-major, both overwritten; x in b). */
static int solve_small(size_t n, double *A, double *b)
{
    gsl_matrix_view Av = gsl_matrix_view_array(A, n, n);
    gsl_vector_view bv = gsl_vector_view_array(b, n);
    size_t perm_data[4];
    gsl_permutation perm = {n, perm_data};
    int sign;
    if (gsl_linalg_LU_decomp(&Av.matrix, &perm, &sign) != GSL_SUCCESS ||
        gsl_linalg_LU_svx(&Av.matrix, &perm, &bv.vector) != GSL_SUCCESS)
        return ZENER_PERIODIC_FAILED;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(b[i]))
            return ZENER_PERIODIC_FAILED;
    return ZENER_PERIODIC_CONVERGED;
}

/* Floquet multipliers of the monodromy M, sorted by modulus, descending. */
static int multipliers(shooter *w, const double M[9], double re[3], double im[3])
{
    double A[9], ev[6];
    memcpy(A, M, sizeof A);
    gsl_matrix_view Av = gsl_matrix_view_array(A, 3, 3);
    gsl_vector_complex_view ev_v = gsl_vector_complex_view_array(ev, 3);
    if (gsl_eigen_nonsymm(&Av.matrix, &ev_v.vector, w->eigen) != GSL_SUCCESS)
        return ZENER_PERIODIC_FAILED;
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
    return ZENER_PERIODIC_CONVERGED;
}

static void orbit_clear(zener_orbit *out, double Omega, int status)
{
    out->Omega = Omega;
    out->X = out->Z = out->residual = NAN;
    for (int i = 0; i < 3; i++)
        out->y0[i] = out->mu_re[i] = out->mu_im[i] = NAN;
    for (int k = 0; k < N_HARMONICS; k++)
        out->X_h[k] = out->Z_h[k] = NAN;
    out->stable = 0;
    out->iterations = 0;
    out->steps = 0;
    out->status = status;
}

/* The orbit through y (integrator coordinates) from its period map. */
static int orbit_fill(shooter *w, const flow_model *fm, double X0, const double y[3],
                      const period_map *pm, zener_orbit *out)
{
    const zener_model *m = &fm->m;
    const double W = m->Omega, T = 2.0 * M_PI / W;
    out->Omega = W;
    if (m->coordinates == ZENER_ABSOLUTE) {  /* z = x - x0, x0 = cos(W t) at t = 0 */
        out->y0[0] = X0 * (y[0] - 1.0);
        out->y0[1] = X0 * y[1];
        out->y0[2] = X0 * (y[2] + W * W);
    } else {
        for (int i = 0; i < 3; i++)
            out->y0[i] = X0 * y[i];
    }
    const orbit_stats *st = &pm->stats;
    out->X = st->X;
    out->Z = st->Z;
    for (int k = 0; k < N_HARMONICS; k++) {
        out->X_h[k] = 2.0 / T * hypot(st->xa[k], st->xb[k]);
        out->Z_h[k] = 2.0 / T * hypot(st->za[k], st->zb[k]);
    }
    const int rc = multipliers(w, pm->M, out->mu_re, out->mu_im);
    out->stable = (rc == ZENER_PERIODIC_CONVERGED && hypot(out->mu_re[0], out->mu_im[0]) < 1.0);
    return rc;
}

/* ---- shooting ---- */

static int shoot(shooter *w, const zener_params *p, const zener_periodic_settings *s, double Omega,
                 const double *y0, zener_orbit *out)
{
    orbit_clear(out, Omega, ZENER_PERIODIC_BAD_INPUT);
    if (!(isfinite(Omega) && Omega > 0.0) || y0 == NULL ||
        !(isfinite(y0[0]) && isfinite(y0[1]) && isfinite(y0[2])))
        return ZENER_PERIODIC_BAD_INPUT;
    flow_model fm;
    flow_model_init(&fm, p, s, Omega, DIM_MONODROMY);
    double y[3], y_base[3], dy[3] = {0.0, 0.0, 0.0};
    zener_initial_state(&fm.m, y0, p->X0, y);
    memcpy(y_base, y, sizeof y);

    /* Newton with backtracking: a step whose trial orbit escapes, fails or
     * raises the residual is halved (up to max_halvings times running) */
    period_map pm;
    int status = ZENER_PERIODIC_NOT_CONVERGED, mapped = 0, halvings = 0;
    double base_residual = INFINITY;  /* at y_base, the last accepted iterate */
    while (out->iterations < s->max_iter) {
        out->iterations++;
        const int rc = flow_period(w, &fm, s, y, &pm);
        out->steps += pm.steps;
        mapped = (rc == ZENER_PERIODIC_CONVERGED);
        double r[3], A[9], residual = INFINITY;
        if (mapped) {
            for (int i = 0; i < 3; i++)
                r[i] = pm.y[i] - y[i];
            residual = residual_norm(r, y, &fm);
            out->residual = residual;
        }
        if (mapped && residual <= s->tol) {
            status = ZENER_PERIODIC_CONVERGED;
            break;
        }
        if (!mapped || residual > base_residual) {
            if (out->iterations == 1 || halvings >= s->max_halvings) {
                if (!mapped) {  /* the first guess, or a step that keeps failing */
                    status = rc;
                    break;
                }
            } else {
                halvings++;
                for (int i = 0; i < 3; i++) {
                    dy[i] *= 0.5;
                    y[i] = y_base[i] + dy[i];
                }
                continue;
            }
        }
        halvings = 0;
        base_residual = residual;
        if (out->iterations == s->max_iter)
            break;
        /* Newton: (M - I) dy = -r */
        for (int i = 0; i < 9; i++)
            A[i] = pm.M[i] - ((i % 4 == 0) ? 1.0 : 0.0);
        for (int i = 0; i < 3; i++)
            dy[i] = -r[i];
        if (solve_small(3, A, dy) != ZENER_PERIODIC_CONVERGED) {
            status = ZENER_PERIODIC_FAILED;
            break;
        }
        memcpy(y_base, y, sizeof y);
        for (int i = 0; i < 3; i++)
            y[i] += dy[i];
    }
    if (mapped && (status == ZENER_PERIODIC_CONVERGED || status == ZENER_PERIODIC_NOT_CONVERGED) &&
        orbit_fill(w, &fm, p->X0, y, &pm, out) != ZENER_PERIODIC_CONVERGED)
        status = ZENER_PERIODIC_FAILED;
    out->status = status;
    return status;
}

int zener_shoot(const zener_params *p, const zener_periodic_settings *s, double Omega,
                const double *y0, zener_orbit *out)
{
    if (out == NULL)
        return ZENER_PERIODIC_BAD_INPUT;
    if (zener_params_check(p) != ZENER_OK ||
        zener_periodic_settings_check(s) != ZENER_PERIODIC_CONVERGED) {
        orbit_clear(out, Omega, ZENER_PERIODIC_BAD_INPUT);
        return ZENER_PERIODIC_BAD_INPUT;
    }
    gsl_set_error_handler_off();  /* GSL's default handler aborts the process */
    shooter *w = shooter_alloc(s, DIM_MONODROMY);
    if (w == NULL) {
        orbit_clear(out, Omega, ZENER_PERIODIC_NO_MEMORY);
        return ZENER_PERIODIC_NO_MEMORY;
    }
    const int status = shoot(w, p, s, Omega, y0, out);
    shooter_free(w);
    return status;
}

static int cancelled(const zener_progress *progress)
{
    return progress != NULL && __atomic_load_n(&progress->cancel, __ATOMIC_RELAXED);
}

int zener_shoot_many(const zener_params *p, const zener_periodic_settings *s, size_t n,
                     const double *Omega, const double *y0, zener_orbit *out,
                     zener_progress *progress)
{
    if (out == NULL)
        return ZENER_PERIODIC_BAD_INPUT;
    int status = ZENER_PERIODIC_CONVERGED;
    if (zener_params_check(p) != ZENER_OK ||
        zener_periodic_settings_check(s) != ZENER_PERIODIC_CONVERGED ||
        (n > 0 && (Omega == NULL || y0 == NULL)))
        status = ZENER_PERIODIC_BAD_INPUT;
    gsl_set_error_handler_off();  /* GSL's default handler aborts the process */
    shooter *w = (status == ZENER_PERIODIC_CONVERGED) ? shooter_alloc(s, DIM_MONODROMY) : NULL;
    if (status == ZENER_PERIODIC_CONVERGED && w == NULL)
        status = ZENER_PERIODIC_NO_MEMORY;
    for (size_t i = 0; i < n; i++) {
        if (status == ZENER_PERIODIC_CONVERGED && cancelled(progress))
            status = ZENER_PERIODIC_CANCELLED;
        if (status == ZENER_PERIODIC_CONVERGED)
            shoot(w, p, s, Omega[i], &y0[3 * i], &out[i]);
        else
            orbit_clear(&out[i], (Omega != NULL) ? Omega[i] : NAN, status);
        if (progress != NULL)
            __atomic_fetch_add(&progress->done, 1, __ATOMIC_RELAXED);
    }
    shooter_free(w);
    return status;
}

/* ---- continuation in (y0, ln Omega) ---- */

/* The unknowns are u = (y0_0, y0_1 / Omega, y0_2 / Omega^2, ln Omega): for a
 * near-harmonic orbit the first three are all of the size of its amplitude,
 * so the arclength follows the amplitude and the frequency alike.  With
 * y = D(Omega)^-1 u_012 = (u_0, Omega u_1, Omega^2 u_2), the extended map is
 * F(u) = phi_T(y) - y and its Jacobian (3 x 4, row-major) is
 *   dF/du_j     = (M - I)_j Omega^j,
 *   dF/dln Omega = Omega dphi_T/dOmega + (M - I) (0, y_1, 2 y_2). */
typedef struct {
    double u[4];
    double y[3];
    double F[3];
    double J[12];
    double residual;
    flow_model fm;
    period_map pm;
} branch_eval;

static int branch_evaluate(shooter *w, const zener_params *p, const zener_periodic_settings *s,
                           const double u[4], branch_eval *e)
{
    const double W = exp(u[3]), power[3] = {1.0, W, W * W};
    memcpy(e->u, u, sizeof e->u);
    for (int i = 0; i < 3; i++)
        e->y[i] = power[i] * u[i];
    flow_model_init(&e->fm, p, s, W, DIM_SENSITIVITY);
    const int rc = flow_period(w, &e->fm, s, e->y, &e->pm);
    if (rc != ZENER_PERIODIC_CONVERGED)
        return rc;
    const double dy_dlnW[3] = {0.0, e->y[1], 2.0 * e->y[2]};
    for (int i = 0; i < 3; i++) {
        e->F[i] = e->pm.y[i] - e->y[i];
        e->J[4 * i + 3] = W * e->pm.dW[i];
        for (int j = 0; j < 3; j++) {
            const double A = e->pm.M[3 * i + j] - (i == j ? 1.0 : 0.0);
            e->J[4 * i + j] = A * power[j];
            e->J[4 * i + 3] += A * dy_dlnW[j];
        }
    }
    e->residual = residual_norm(e->F, e->y, &e->fm);
    return ZENER_PERIODIC_CONVERGED;
}

/* Newton on F(u) = 0 with c . (u - u_p) = 0, from u_p; *iterations counts period maps. */
static int branch_correct(shooter *w, const zener_params *p, const zener_periodic_settings *s,
                          int max_iter, const double u_p[4], const double c[4], branch_eval *e,
                          int *iterations, long *steps)
{
    double u[4];
    memcpy(u, u_p, sizeof u);
    for (*iterations = 1; *iterations <= max_iter; (*iterations)++) {
        const int rc = branch_evaluate(w, p, s, u, e);
        *steps += e->pm.steps;
        if (rc != ZENER_PERIODIC_CONVERGED)
            return rc;
        if (e->residual <= s->tol)
            return ZENER_PERIODIC_CONVERGED;
        double A[16], b[4];
        memcpy(A, e->J, sizeof e->J);
        memcpy(A + 12, c, 4 * sizeof c[0]);
        b[3] = 0.0;
        for (int i = 0; i < 4; i++)
            b[3] -= c[i] * (u[i] - u_p[i]);
        for (int i = 0; i < 3; i++)
            b[i] = -e->F[i];
        if (solve_small(4, A, b) != ZENER_PERIODIC_CONVERGED)
            return ZENER_PERIODIC_FAILED;
        for (int i = 0; i < 4; i++)
            u[i] += b[i];
    }
    *iterations = max_iter;
    return ZENER_PERIODIC_NOT_CONVERGED;
}

/* Unit tangent: J t = 0 with t_old . t > 0. */
static int branch_tangent(const double J[12], const double t_old[4], double t[4])
{
    double A[16];
    memcpy(A, J, 12 * sizeof J[0]);
    memcpy(A + 12, t_old, 4 * sizeof t_old[0]);
    t[0] = t[1] = t[2] = 0.0;
    t[3] = 1.0;
    if (solve_small(4, A, t) != ZENER_PERIODIC_CONVERGED)
        return ZENER_PERIODIC_FAILED;
    const double norm = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2] + t[3] * t[3]);
    for (int i = 0; i < 4; i++)
        t[i] /= norm;
    return ZENER_PERIODIC_CONVERGED;
}

/* A continued point with what special-point detection needs of it. */
typedef struct {
    double u[4];
    double t[4];
    double s;
} branch_node;

static int branch_point_fill(shooter *w, const zener_params *p, const branch_eval *e,
                             const branch_node *node, int iterations, long steps,
                             zener_branch_point *out)
{
    orbit_clear(&out->orbit, e->fm.m.Omega, ZENER_PERIODIC_CONVERGED);
    const int rc = orbit_fill(w, &e->fm, p->X0, e->y, &e->pm, &out->orbit);
    out->orbit.iterations = iterations;
    out->orbit.residual = e->residual;
    out->orbit.steps = steps;
    out->orbit.status = rc;
    out->s = node->s;
    out->dOmega_ds = e->fm.m.Omega * node->t[3];
    return rc;
}

/* The multiplier nearest `target` (+1 or -1). */
static int nearest_multiplier(const zener_orbit *o, double target)
{
    int best = 0;
    for (int i = 1; i < 3; i++)
        if (hypot(o->mu_re[i] - target, o->mu_im[i]) <
            hypot(o->mu_re[best] - target, o->mu_im[best]))
            best = i;
    return best;
}

/* det(M + I) = prod (1 + mu): changes sign when a real multiplier crosses -1. */
static double period_doubling_test(const zener_orbit *o)
{
    double re = 1.0, im = 0.0;
    for (int i = 0; i < 3; i++) {
        const double a = 1.0 + o->mu_re[i], b = o->mu_im[i];
        const double r = re * a - im * b;
        im = re * b + im * a;
        re = r;
    }
    return re;
}

/* |mu| - 1 of the complex pair, NaN when all multipliers are real. */
static double neimark_sacker_test(const zener_orbit *o)
{
    for (int i = 0; i < 3; i++)
        if (o->mu_im[i] != 0.0)
            return hypot(o->mu_re[i], o->mu_im[i]) - 1.0;
    return NAN;
}

static void special_interpolated(int kind, long index, double ga, double gb,
                                 const zener_branch_point *a, const zener_branch_point *b,
                                 double target, zener_special_point *sp)
{
    const double f = ga / (ga - gb);
    const zener_orbit *near = (f < 0.5) ? &a->orbit : &b->orbit;
    sp->kind = kind;
    sp->index = index;
    sp->located = 0;
    sp->s = a->s + f * (b->s - a->s);
    sp->Omega = a->orbit.Omega + f * (b->orbit.Omega - a->orbit.Omega);
    sp->X = a->orbit.X + f * (b->orbit.X - a->orbit.X);
    sp->Z = a->orbit.Z + f * (b->orbit.Z - a->orbit.Z);
    int k;
    if (kind == ZENER_NEIMARK_SACKER) {
        for (k = 0; k < 2 && near->mu_im[k] == 0.0; k++)
            ;
    } else {
        k = nearest_multiplier(near, target);
    }
    sp->mu_re = near->mu_re[k];
    sp->mu_im = near->mu_im[k];
}

/* The fold between nodes a and b (b reached from a with step ds): Illinois
 * on sigma for the Omega component of the tangent at the point corrected from
 * a + sigma t_a.  Returns ZENER_PERIODIC_CONVERGED if located. */
static int fold_locate(shooter *w, const zener_params *p, const zener_periodic_settings *s,
                       const zener_continuation_settings *cs, const branch_node *a,
                       const branch_node *b, double ds, zener_special_point *sp, long *steps)
{
    double lo = 0.0, f_lo = a->t[3], hi = ds, f_hi = b->t[3];
    int side = 0, iterations;
    branch_eval e;
    double t[4];
    for (int it = 0; it < FOLD_ITER; it++) {
        const double sigma = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        double u_p[4];
        for (int i = 0; i < 4; i++)
            u_p[i] = a->u[i] + sigma * a->t[i];
        if (branch_correct(w, p, s, cs->max_iter, u_p, a->t, &e, &iterations, steps) !=
                ZENER_PERIODIC_CONVERGED ||
            branch_tangent(e.J, a->t, t) != ZENER_PERIODIC_CONVERGED)
            return ZENER_PERIODIC_FAILED;
        if (fabs(t[3]) <= FOLD_TANGENT_TOL || hi - lo <= 1e-12 * ds) {
            zener_orbit o;
            orbit_clear(&o, e.fm.m.Omega, ZENER_PERIODIC_CONVERGED);
            if (orbit_fill(w, &e.fm, p->X0, e.y, &e.pm, &o) != ZENER_PERIODIC_CONVERGED)
                return ZENER_PERIODIC_FAILED;
            const int k = nearest_multiplier(&o, 1.0);
            sp->kind = ZENER_FOLD;
            sp->located = 1;
            sp->s = a->s + sigma;
            sp->Omega = o.Omega;
            sp->X = o.X;
            sp->Z = o.Z;
            sp->mu_re = o.mu_re[k];
            sp->mu_im = o.mu_im[k];
            return ZENER_PERIODIC_CONVERGED;
        }
        if ((t[3] < 0.0) == (f_hi < 0.0)) {
            hi = sigma;
            f_hi = t[3];
            if (side == -1)
                f_lo *= 0.5;
            side = -1;
        } else {
            lo = sigma;
            f_lo = t[3];
            if (side == 1)
                f_hi *= 0.5;
            side = 1;
        }
    }
    return ZENER_PERIODIC_NOT_CONVERGED;
}

/* Special points between branch points k - 1 and k (nodes a, b). */
static void detect_special(shooter *w, const zener_params *p, const zener_periodic_settings *s,
                           const zener_continuation_settings *cs, const branch_node *a,
                           const branch_node *b, double ds, const zener_branch_point *pts,
                           size_t k, size_t max_special, zener_special_point *special,
                           size_t *n_special, long *steps)
{
    const zener_branch_point *pa = &pts[k - 1], *pb = &pts[k];
    if (*n_special < max_special && (a->t[3] < 0.0) != (b->t[3] < 0.0)) {
        zener_special_point *sp = &special[*n_special];
        if (fold_locate(w, p, s, cs, a, b, ds, sp, steps) != ZENER_PERIODIC_CONVERGED)
            special_interpolated(ZENER_FOLD, (long)k - 1, a->t[3], b->t[3], pa, pb, 1.0, sp);
        sp->index = (long)k - 1;
        (*n_special)++;
    }
    const double pd_a = period_doubling_test(&pa->orbit), pd_b = period_doubling_test(&pb->orbit);
    if (*n_special < max_special && (pd_a < 0.0) != (pd_b < 0.0))
        special_interpolated(ZENER_PERIOD_DOUBLING, (long)k - 1, pd_a, pd_b, pa, pb, -1.0,
                             &special[(*n_special)++]);
    const double ns_a = neimark_sacker_test(&pa->orbit), ns_b = neimark_sacker_test(&pb->orbit);
    if (*n_special < max_special && isfinite(ns_a) && isfinite(ns_b) &&
        (ns_a < 0.0) != (ns_b < 0.0))
        special_interpolated(ZENER_NEIMARK_SACKER, (long)k - 1, ns_a, ns_b, pa, pb, 0.0,
                             &special[(*n_special)++]);
}

static int trace(shooter *w, const zener_params *p, const zener_periodic_settings *s,
                 const zener_continuation_settings *cs, double Omega, const double *y0,
                 int direction, size_t max_points, zener_branch_point *points, size_t *n_points,
                 size_t max_special, zener_special_point *special, size_t *n_special,
                 zener_progress *progress)
{
    const double ln_min = log(cs->Omega_min), ln_max = log(cs->Omega_max);
    branch_eval e;
    branch_node node, next;
    int iterations;
    long steps = 0;

    /* the first point at fixed Omega, its tangent pointing in the direction asked for */
    double u_p[4];
    const double fix_omega[4] = {0.0, 0.0, 0.0, 1.0};
    flow_model fm;
    flow_model_init(&fm, p, s, Omega, DIM_SENSITIVITY);
    zener_initial_state(&fm.m, y0, p->X0, u_p);
    u_p[1] /= Omega;
    u_p[2] /= Omega * Omega;
    u_p[3] = log(Omega);
    int rc = branch_correct(w, p, s, s->max_iter, u_p, fix_omega, &e, &iterations, &steps);
    const double t_dir[4] = {0.0, 0.0, 0.0, (direction > 0) ? 1.0 : -1.0};
    if (rc == ZENER_PERIODIC_CONVERGED)
        rc = branch_tangent(e.J, t_dir, node.t);
    if (rc != ZENER_PERIODIC_CONVERGED)
        return rc;
    memcpy(node.u, e.u, sizeof node.u);
    node.s = 0.0;
    if (branch_point_fill(w, p, &e, &node, iterations, steps, &points[0]) !=
        ZENER_PERIODIC_CONVERGED)
        return ZENER_PERIODIC_FAILED;
    *n_points = 1;

    double ds = cs->ds;
    const double min_turn_cos = cos(cs->max_turn);
    for (;;) {
        if (progress != NULL)
            __atomic_store_n(&progress->done, (long)*n_points, __ATOMIC_RELAXED);
        if (cancelled(progress))
            return ZENER_PERIODIC_CANCELLED;
        if (*n_points >= max_points)
            return ZENER_PERIODIC_FULL;
        if (ds < cs->ds_min)
            return ZENER_PERIODIC_NOT_CONVERGED;
        steps = 0;
        for (int i = 0; i < 4; i++)
            u_p[i] = node.u[i] + ds * node.t[i];
        rc = branch_correct(w, p, s, cs->max_iter, u_p, node.t, &e, &iterations, &steps);
        if (rc == ZENER_PERIODIC_CONVERGED)
            rc = branch_tangent(e.J, node.t, next.t);
        double turn_cos = 0.0;
        for (int i = 0; rc == ZENER_PERIODIC_CONVERGED && i < 4; i++)
            turn_cos += node.t[i] * next.t[i];
        if (rc != ZENER_PERIODIC_CONVERGED || turn_cos < min_turn_cos) {
            ds *= STEP_SHRINK;
            continue;
        }
        double step = ds;
        int last = 0;
        if (e.u[3] < ln_min || e.u[3] > ln_max) {
            /* past the end of the range: the last point on the bound itself */
            const double ln_b = (e.u[3] > ln_max) ? ln_max : ln_min;
            const double f = (ln_b - node.u[3]) / (e.u[3] - node.u[3]);
            for (int i = 0; i < 4; i++)
                u_p[i] = node.u[i] + f * (e.u[i] - node.u[i]);
            u_p[3] = ln_b;
            rc = branch_correct(w, p, s, cs->max_iter, u_p, fix_omega, &e, &iterations, &steps);
            if (rc == ZENER_PERIODIC_CONVERGED)
                rc = branch_tangent(e.J, node.t, next.t);
            if (rc != ZENER_PERIODIC_CONVERGED) {
                ds *= STEP_SHRINK;
                continue;
            }
            step = f * ds;
            last = 1;
        }
        memcpy(next.u, e.u, sizeof next.u);
        next.s = node.s + step;
        const size_t k = *n_points;
        if (branch_point_fill(w, p, &e, &next, iterations, steps, &points[k]) !=
            ZENER_PERIODIC_CONVERGED)
            return ZENER_PERIODIC_FAILED;
        *n_points = k + 1;
        detect_special(w, p, s, cs, &node, &next, step, points, k, max_special, special,
                       n_special, &points[k].orbit.steps);
        if (last) {
            if (progress != NULL)
                __atomic_store_n(&progress->done, (long)*n_points, __ATOMIC_RELAXED);
            return ZENER_PERIODIC_CONVERGED;
        }
        node = next;
        if (iterations <= EASY_ITER)
            ds = fmin(ds * STEP_GROW, cs->ds_max);
        else if (iterations >= HARD_ITER)
            ds *= STEP_SHRINK;
    }
}

int zener_continue(const zener_params *p, const zener_periodic_settings *s,
                   const zener_continuation_settings *cs, double Omega, const double *y0,
                   int direction, size_t max_points, zener_branch_point *points, size_t *n_points,
                   size_t max_special, zener_special_point *special, size_t *n_special,
                   zener_progress *progress)
{
    if (n_points == NULL || n_special == NULL)
        return ZENER_PERIODIC_BAD_INPUT;
    *n_points = *n_special = 0;
    if (zener_params_check(p) != ZENER_OK ||
        zener_periodic_settings_check(s) != ZENER_PERIODIC_CONVERGED ||
        zener_continuation_settings_check(cs) != ZENER_PERIODIC_CONVERGED ||
        !(isfinite(Omega) && Omega >= cs->Omega_min && Omega <= cs->Omega_max) || y0 == NULL ||
        !(isfinite(y0[0]) && isfinite(y0[1]) && isfinite(y0[2])) || direction == 0 ||
        max_points < 1 || points == NULL || (max_special > 0 && special == NULL))
        return ZENER_PERIODIC_BAD_INPUT;
    gsl_set_error_handler_off();  /* GSL's default handler aborts the process */
    shooter *w = shooter_alloc(s, DIM_SENSITIVITY);
    if (w == NULL)
        return ZENER_PERIODIC_NO_MEMORY;
    const int status = trace(w, p, s, cs, Omega, y0, direction, max_points, points, n_points,
                             max_special, special, n_special, progress);
    shooter_free(w);
    return status;
}
