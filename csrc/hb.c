/* hb.c: multi-harmonic balance of eq. 18 (alternating frequency-time), its
 * analytic Jacobian, Newton at one frequency, Floquet multipliers of the
 * balanced orbit, and harmonic balance as a residual of the continuation
 * driver (zener_hb_continue).  The form and units are zener_jerk's (model.h):
 * lengths in units of X0, relative coordinates z = x - x0,
 *   z''' + alpha z'' + (N+1) z' + alpha z + g (d/dtau + alpha) z^3
 *     = Omega^2 (alpha cos(Omega tau) - Omega sin(Omega tau)),   g = gamma X0^2,
 * the cubic term 3 g z^2 z' + alpha g z^3 of eq. 18 written as g (D + alpha) z^3. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hb.h"

/* Fine grid of the peak search, points per highest harmonic (then Newton on z' = 0). */
#define PEAK_GRID_PER_HARMONIC 32
#define PEAK_GRID_MIN 256
#define PEAK_NEWTON 8

void zener_hb_settings_default(zener_hb_settings *s)
{
    s->H = 9;
    s->full_basis = 0;
    s->samples = 0;
    s->tol = 1e-12;
    s->max_iter = 30;
    s->max_steps = 1000000;
}

static size_t dim_of(int H, int full_basis)
{
    return full_basis ? 2 * (size_t)H + 1 : 2 * (((size_t)H + 1) / 2);
}

static int samples_of(const zener_hb_settings *s)
{
    return s->samples == 0 ? 4 * s->H + 1 : s->samples;
}

int zener_hb_settings_check(const zener_hb_settings *s)
{
    if (s == NULL || s->H < 1 || s->H > 2 * ZENER_CONTINUE_MAX_DIM ||
        (s->full_basis != 0 && s->full_basis != 1) ||
        dim_of(s->H, s->full_basis) > ZENER_CONTINUE_MAX_DIM ||
        !(s->samples == 0 || (s->samples >= 4 * s->H + 1 && s->samples <= ZENER_HB_MAX_SAMPLES)) ||
        !(s->tol > 0.0 && isfinite(s->tol)) || s->max_iter < 1 || s->max_steps < 1)
        return ZENER_BAD_INPUT;
    return ZENER_OK;
}

size_t zener_hb_dim(const zener_hb_settings *s)
{
    return zener_hb_settings_check(s) == ZENER_OK ? dim_of(s->H, s->full_basis) : 0;
}

void zener_hb_free(zener_hb *h)
{
    if (h == NULL)
        return;
    free(h->k);
    free(h->is_sin);
    free(h->B);
    free(h->z);
    free(h->d);
    free(h->Q);
    free(h->dQ);
    zener_flow_free(h->flow);
    free(h);
}

zener_hb *zener_hb_alloc(const zener_params *p, int H, int full_basis, int samples,
                         long max_steps)
{
    const size_t dim = dim_of(H, full_basis), M = (size_t)samples;
    if (H < 1 || samples < 1 || samples > ZENER_HB_MAX_SAMPLES || dim > ZENER_CONTINUE_MAX_DIM)
        return NULL;
    zener_hb *h = calloc(1, sizeof *h);
    if (h == NULL)
        return NULL;
    h->p = p;
    h->H = H;
    h->full_basis = full_basis;
    h->M = samples;
    h->dim = dim;
    zener_periodic_settings_default(&h->ps);
    h->ps.max_steps = max_steps;
    zener_model_init(&h->m, p, 1.0, ZENER_RELATIVE, h->ps.escape_factor);
    h->k = malloc(dim * sizeof *h->k);
    h->is_sin = malloc(dim * sizeof *h->is_sin);
    h->B = malloc(M * dim * sizeof *h->B);
    h->z = malloc(M * sizeof *h->z);
    h->d = malloc(M * sizeof *h->d);
    h->Q = malloc(dim * sizeof *h->Q);
    h->dQ = malloc(dim * dim * sizeof *h->dQ);
    h->flow = zener_flow_alloc(&h->ps, ZENER_DIM_MONODROMY);
    if (!h->k || !h->is_sin || !h->B || !h->z || !h->d || !h->Q || !h->dQ || !h->flow) {
        zener_hb_free(h);
        return NULL;
    }
    size_t j = 0;
    if (full_basis) {
        h->k[j] = 0;
        h->is_sin[j++] = 0;
    }
    for (int k = 1; k <= H; k += full_basis ? 1 : 2) {
        h->k[j] = k;
        h->is_sin[j++] = 0;
        h->k[j] = k;
        h->is_sin[j++] = 1;
    }
    for (size_t m = 0; m < M; m++) {
        const double theta = 2.0 * M_PI * (double)m / (double)M;
        for (j = 0; j < dim; j++)
            h->B[m * dim + j] = (h->k[j] == 0) ? 1.0
                                : h->is_sin[j] ? sin(h->k[j] * theta)
                                               : cos(h->k[j] * theta);
    }
    return h;
}

/* Q = P(z^3) and, if want_dQ, dQ = dP(z^3)/dv, P the projection on the basis. */
static void project_cubic(zener_hb *h, const double *v, int want_dQ)
{
    const size_t dim = h->dim, M = (size_t)h->M;
    for (size_t m = 0; m < M; m++) {
        const double *b = &h->B[m * dim];
        double z = 0.0;
        for (size_t j = 0; j < dim; j++)
            z += b[j] * v[j];
        h->z[m] = z;
        h->d[m] = 3.0 * z * z;
    }
    for (size_t j = 0; j < dim; j++) {
        const double c = (h->k[j] == 0 ? 1.0 : 2.0) / (double)M;
        double q = 0.0;
        for (size_t m = 0; m < M; m++)
            q += h->B[m * dim + j] * (h->z[m] * h->z[m] * h->z[m]);
        h->Q[j] = c * q;
        if (!want_dQ)
            continue;
        for (size_t l = 0; l < dim; l++) {
            double s = 0.0;
            for (size_t m = 0; m < M; m++)
                s += h->B[m * dim + j] * h->d[m] * h->B[m * dim + l];
            h->dQ[j * dim + l] = c * s;
        }
    }
}

double zener_hb_evaluate(zener_hb *h, double W, const double *v, double *F, double *J)
{
    const size_t dim = h->dim, cols = dim + 1;
    const double a = h->m.alpha, N1 = h->m.N + 1.0, g = h->m.g;
    h->m.Omega = W;
    memcpy(h->v, v, dim * sizeof *v);
    project_cubic(h, v, J != NULL);
    double norm = 0.0;
    size_t j = 0;
    if (h->full_basis) {  /* the constant: alpha (c_0 + g Q_0) = 0, divided by alpha */
        F[0] = v[0] + g * h->Q[0];
        if (J != NULL) {
            for (size_t l = 0; l < dim; l++)
                J[l] = (l == 0 ? 1.0 : 0.0) + g * h->dQ[l];
            J[dim] = 0.0;
        }
        norm = fabs(F[0]);
        j = 1;
    }
    for (; j < dim; j += 2) {
        const size_t jc = j, js = j + 1;
        const int k = h->k[j];
        const double kw = k * W, kw2 = kw * kw, kw3 = kw2 * kw;
        /* L(i k Omega) = Lr + i Li, L(s) = s^3 + alpha s^2 + (N+1) s + alpha */
        const double Lr = a * (1.0 - kw2), Li = N1 * kw - kw3;
        const double fc = (k == 1) ? a * W * W : 0.0, fs = (k == 1) ? -W * W * W : 0.0;
        const double Qc = h->Q[jc], Qs = h->Q[js];
        const double Rc = Lr * v[jc] + Li * v[js] + g * (a * Qc + kw * Qs) - fc;
        const double Rs = Lr * v[js] - Li * v[jc] + g * (a * Qs - kw * Qc) - fs;
        const double S = 1.0 / (1.0 + kw3);
        F[jc] = S * Rc;
        F[js] = S * Rs;
        norm = fmax(norm, fmax(fabs(F[jc]), fabs(F[js])));
        if (J == NULL)
            continue;
        for (size_t l = 0; l < dim; l++) {
            const double dQc = h->dQ[jc * dim + l], dQs = h->dQ[js * dim + l];
            J[jc * cols + l] = S * ((l == jc ? Lr : 0.0) + (l == js ? Li : 0.0) +
                                    g * (a * dQc + kw * dQs));
            J[js * cols + l] = S * ((l == js ? Lr : 0.0) - (l == jc ? Li : 0.0) +
                                    g * (a * dQs - kw * dQc));
        }
        /* d/dln Omega: d(k Omega) = k Omega */
        const double dLr = -2.0 * a * kw2, dLi = N1 * kw - 3.0 * kw3;
        const double dfc = 2.0 * fc, dfs = 3.0 * fs;
        const double dRc = dLr * v[jc] + dLi * v[js] + g * kw * Qs - dfc;
        const double dRs = dLr * v[js] - dLi * v[jc] - g * kw * Qc - dfs;
        const double dS = -3.0 * kw3 * S * S;
        J[jc * cols + dim] = dS * Rc + S * dRc;
        J[js * cols + dim] = dS * Rs + S * dRs;
    }
    return norm;
}

/* The series f(theta) = sum_k c[k] cos(k theta) + s[k] sin(k theta), k = 0 .. H, and
 * its derivatives d^n f / dtheta^n for n = 0, 1, 2 at theta. */
static void series(const double *c, const double *s, int H, double theta, double f[3])
{
    f[0] = f[1] = f[2] = 0.0;
    for (int k = 0; k <= H; k++) {
        const double ck = cos(k * theta), sk = sin(k * theta);
        f[0] += c[k] * ck + s[k] * sk;
        f[1] += k * (s[k] * ck - c[k] * sk);
        f[2] -= (double)k * k * (c[k] * ck + s[k] * sk);
    }
}

/* Peak |f| of the series over a period: a fine grid, then Newton on f' = 0 from the
 * grid's largest and smallest values (kept only if they improve on the grid). */
static double series_peak(const double *c, const double *s, int H)
{
    const int n = (PEAK_GRID_PER_HARMONIC * H > PEAK_GRID_MIN) ? PEAK_GRID_PER_HARMONIC * H
                                                                : PEAK_GRID_MIN;
    double f[3], th_max = 0.0, th_min = 0.0, f_max = -INFINITY, f_min = INFINITY;
    for (int i = 0; i < n; i++) {
        const double th = 2.0 * M_PI * i / n;
        series(c, s, H, th, f);
        if (f[0] > f_max) {
            f_max = f[0];
            th_max = th;
        }
        if (f[0] < f_min) {
            f_min = f[0];
            th_min = th;
        }
    }
    double peak = fmax(fabs(f_max), fabs(f_min));
    const double start[2] = {th_max, th_min}, step = 2.0 * M_PI / n;
    for (int e = 0; e < 2; e++) {
        double th = start[e];
        for (int it = 0; it < PEAK_NEWTON; it++) {
            series(c, s, H, th, f);
            if (f[2] == 0.0)
                break;
            const double dth = -f[1] / f[2];
            if (!(fabs(dth) <= step))  /* not the grid point's extremum: keep the grid's */
                break;
            th += dth;
        }
        series(c, s, H, th, f);
        if (isfinite(f[0]) && fabs(th - start[e]) <= step)
            peak = fmax(peak, fabs(f[0]));
    }
    return peak;
}

int zener_hb_orbit(zener_hb *h, double W, const double *v, zener_orbit *out)
{
    zener_orbit_clear(out, W, ZENER_OK);
    const double X0 = h->p->X0;
    double zc[2 * ZENER_CONTINUE_MAX_DIM + 1] = {0.0}, zs[2 * ZENER_CONTINUE_MAX_DIM + 1] = {0.0};
    double xc[2 * ZENER_CONTINUE_MAX_DIM + 1], xs[2 * ZENER_CONTINUE_MAX_DIM + 1];
    for (size_t j = 0; j < h->dim; j++) {
        if (h->is_sin[j])
            zs[h->k[j]] = v[j];
        else
            zc[h->k[j]] = v[j];
    }
    memcpy(xc, zc, sizeof xc);
    memcpy(xs, zs, sizeof xs);
    xc[1] += 1.0;  /* x = z + x0, x0 = cos(Omega tau) in units of X0 */
    double f[3];
    series(zc, zs, h->H, 0.0, f);
    const double y0[3] = {X0 * f[0], X0 * W * f[1], X0 * W * W * f[2]};
    out->Z = series_peak(zc, zs, h->H);
    out->X = series_peak(xc, xs, h->H);
    for (int k = 1; k <= ZENER_N_HARMONICS; k++) {
        out->Z_h[k - 1] = (k <= h->H) ? hypot(zc[k], zs[k]) : 0.0;
        out->X_h[k - 1] = (k <= h->H) ? hypot(xc[k], xs[k]) : (k == 1 ? 1.0 : 0.0);
    }
    /* Floquet multipliers: the variational equations over one period from y0 */
    zener_flow_model fm;
    zener_flow_model_init(&fm, h->p, &h->ps, W, ZENER_DIM_MONODROMY);
    double y[3];
    zener_initial_state(&fm.m, y0, X0, y);
    zener_period_map pm;
    int rc = zener_flow_period(h->flow, &fm, &h->ps, y, &pm);
    out->steps = pm.steps;
    if (rc == ZENER_OK) {
        zener_orbit o;
        zener_orbit_clear(&o, W, ZENER_OK);
        rc = zener_orbit_fill(h->flow, &fm, X0, y, &pm, &o);
        memcpy(out->mu_re, o.mu_re, sizeof o.mu_re);
        memcpy(out->mu_im, o.mu_im, sizeof o.mu_im);
        out->stable = o.stable;
    }
    memcpy(out->y0, y0, sizeof y0);
    return rc;
}

/* Newton at fixed Omega from v (overwritten with the last iterate). */
static int hb_newton(zener_hb *h, const zener_hb_settings *s, double W, double *v,
                     zener_orbit *out)
{
    const size_t dim = h->dim, cols = dim + 1;
    double F[ZENER_CONTINUE_MAX_DIM], J[ZENER_CONTINUE_MAX_DIM * (ZENER_CONTINUE_MAX_DIM + 1)];
    double A[ZENER_CONTINUE_MAX_DIM * ZENER_CONTINUE_MAX_DIM];
    int status = ZENER_NOT_CONVERGED, iterations = 0;
    double norm = INFINITY;
    while (iterations < s->max_iter) {
        iterations++;
        norm = zener_hb_evaluate(h, W, v, F, J);
        if (!isfinite(norm)) {
            status = ZENER_GSL_FAILED;
            break;
        }
        if (norm <= s->tol) {
            status = ZENER_OK;
            break;
        }
        if (iterations == s->max_iter)
            break;
        for (size_t i = 0; i < dim; i++) {
            for (size_t l = 0; l < dim; l++)
                A[i * dim + l] = J[i * cols + l];
            F[i] = -F[i];
        }
        if (zener_linear_solve(dim, A, F) != ZENER_OK) {
            status = ZENER_GSL_FAILED;
            break;
        }
        for (size_t i = 0; i < dim; i++)
            v[i] += F[i];
    }
    const int rc = (status == ZENER_OK || status == ZENER_NOT_CONVERGED)
                       ? zener_hb_orbit(h, W, v, out) : status;
    if (rc != ZENER_OK) {  /* no orbit: the balance, or its stability integration, failed */
        const long steps = out->steps;
        zener_orbit_clear(out, W, rc);
        out->steps = (rc == ZENER_MAX_STEPS || rc == ZENER_ESCAPED) ? steps : 0;
        status = rc;
    }
    out->iterations = iterations;
    out->residual = norm;
    out->status = status;
    return status;
}

static int inputs_check(const zener_params *p, const zener_hb_settings *s, double W,
                        const double *v)
{
    if (zener_params_check(p) != ZENER_OK || zener_hb_settings_check(s) != ZENER_OK ||
        !zener_omega_check(W) || v == NULL)
        return ZENER_BAD_INPUT;
    for (size_t j = 0; j < dim_of(s->H, s->full_basis); j++)
        if (!isfinite(v[j]))
            return ZENER_BAD_INPUT;
    return ZENER_OK;
}

int zener_hb_residual(const zener_params *p, const zener_hb_settings *s, double W,
                      const double *v, double *F, double *J)
{
    if (inputs_check(p, s, W, v) != ZENER_OK || F == NULL)
        return ZENER_BAD_INPUT;
    zener_gsl_handler_off();
    zener_hb *h = zener_hb_alloc(p, s->H, s->full_basis, samples_of(s), s->max_steps);
    if (h == NULL)
        return ZENER_NO_MEMORY;
    zener_hb_evaluate(h, W, v, F, J);
    zener_hb_free(h);
    return ZENER_OK;
}

int zener_hb_solve(const zener_params *p, const zener_hb_settings *s, double W,
                   const double *guess, double *coefficients_out, zener_orbit *out)
{
    if (out == NULL)
        return ZENER_BAD_INPUT;
    if (inputs_check(p, s, W, guess) != ZENER_OK) {
        zener_orbit_clear(out, W, ZENER_BAD_INPUT);
        return ZENER_BAD_INPUT;
    }
    zener_gsl_handler_off();
    zener_hb *h = zener_hb_alloc(p, s->H, s->full_basis, samples_of(s), s->max_steps);
    if (h == NULL) {
        zener_orbit_clear(out, W, ZENER_NO_MEMORY);
        return ZENER_NO_MEMORY;
    }
    double v[ZENER_CONTINUE_MAX_DIM];
    memcpy(v, guess, h->dim * sizeof *v);
    const int status = hb_newton(h, s, W, v, out);
    if (coefficients_out != NULL)
        memcpy(coefficients_out, v, h->dim * sizeof *v);
    zener_hb_free(h);
    return status;
}

/* ---- harmonic balance as a residual of the continuation driver: u = (v, ln Omega) ---- */
static int hb_residual_evaluate(void *state, const double *u, double *F, double *J,
                                double *norm, long *steps)
{
    zener_hb *h = state;
    (void)steps;
    const double W = exp(u[h->dim]);
    if (!zener_omega_check(W))
        return ZENER_BAD_INPUT;
    *norm = zener_hb_evaluate(h, W, u, F, J);
    return isfinite(*norm) ? ZENER_OK : ZENER_GSL_FAILED;
}

static int hb_residual_orbit(void *state, zener_orbit *out)
{
    zener_hb *h = state;
    return zener_hb_orbit(h, h->m.Omega, h->v, out);
}

static const zener_residual_type hb_type = {"harmonic_balance", hb_residual_evaluate,
                                            hb_residual_orbit};

int zener_hb_continue(const zener_params *p, const zener_hb_settings *s,
                      const zener_continuation_settings *cs, double W, const double *guess,
                      zener_branch *branch, zener_progress *progress)
{
    if (zener_branch_open(cs, branch) != ZENER_OK || inputs_check(p, s, W, guess) != ZENER_OK ||
        !(W >= cs->Omega_min && W <= cs->Omega_max))
        return ZENER_BAD_INPUT;
    zener_gsl_handler_off();
    zener_hb *h = zener_hb_alloc(p, s->H, s->full_basis, samples_of(s), s->max_steps);
    if (h == NULL)
        return ZENER_NO_MEMORY;
    h->flow->progress = progress;
    const zener_residual r = {&hb_type, h, h->dim, s->tol, s->max_iter};
    double u0[ZENER_CONTINUE_MAX_DIM + 1];
    memcpy(u0, guess, h->dim * sizeof *u0);
    u0[h->dim] = log(W);
    const int status = zener_trace(&r, cs, u0, branch, progress);
    zener_hb_free(h);
    return status;
}
