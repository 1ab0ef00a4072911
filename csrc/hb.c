/* hb.c: multi-harmonic balance of eq. 18 (alternating frequency-time), its
 * analytic Jacobian, Newton at one frequency, Floquet multipliers of the
 * balanced orbit (its variational equations), and harmonic balance as a residual of the continuation
 * driver (zener_hb_continue).  The form and units are zener_jerk's (model.h):
 * lengths in units of X0, relative coordinates z = x - x0,
 *   z''' + alpha z'' + (N+1) z' + alpha z + g (d/dtau + alpha) z^3
 *     = Omega^2 (alpha cos(Omega tau) - Omega sin(Omega tau)),   g = gamma X0^2,
 * the cubic term 3 g z^2 z' + alpha g z^3 of eq. 18 written as g (D + alpha) z^3. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>

#include "dop853.h"
#include "hb.h"
#include "kernel.h"

/* Fine grid of the peak search, points per highest harmonic (then Newton on z' = 0). */
#define PEAK_GRID_PER_HARMONIC 32
#define PEAK_GRID_MIN 256
#define PEAK_NEWTON 8
/* The variational equations take at least this many steps (bounded work between cancel checks). */
#define STABILITY_STEPS_MIN 8
/* Their tolerance (rtol and atol of DOP853's weights, dop853_attempt as the flow's):
 * the multipliers then agree with Hill's method to 1e-8 and their product with
 * Liouville's exp(-alpha T) to 1e-7 (tests/test_hb.py; at 5e-10 the product misses at
 * Omega = 5, by 1.6e-7).  53 steps per orbit, mean over Fig. 18 (a) at H = 9, as many as
 * GSL's rk8pd took at 5e-10, each cheaper (12 stages, no driver): the curve 15.0 -> 12.7 ms. */
#define STABILITY_TOL 2e-10
/* The monodromy (9 components) and the forcing's oscillator (2). */
#define VARIATIONAL_DIM 11

void zener_hb_settings_default(zener_hb_settings *s)
{
    s->H = 9;
    s->full_basis = 0;
    s->period = 1;
    s->samples = 0;
    s->tol = 1e-12;
    s->max_iter = 30;
    s->max_steps = 1000000;
}

static size_t dim_of(int H, int full_basis)
{
    return full_basis ? 2 * (size_t)H + 1 : 2 * (((size_t)H + 1) / 2);
}

int zener_hb_samples(const zener_hb_settings *s)
{
    return s->samples == 0 ? 4 * s->H + 1 : s->samples;
}

int zener_hb_settings_check(const zener_hb_settings *s)
{
    if (s == NULL || s->H < 1 || s->H > 2 * ZENER_CONTINUE_MAX_DIM ||
        (s->full_basis != 0 && s->full_basis != 1) ||
        !(s->period == 1 || (s->period == 2 && s->full_basis)) ||
        dim_of(s->H, s->full_basis) > ZENER_CONTINUE_MAX_DIM ||
        !(s->samples == 0 || (s->samples >= 4 * s->H + 1 && s->samples <= ZENER_HB_MAX_SAMPLES)) ||
        !zener_newton_budget_check(s->tol, s->max_iter) || s->max_steps < 1)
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
    free(h->B_grid);
    free(h->cos_grid);
    free(h->z_grid);
    free(h->x_grid);
    gsl_eigen_nonsymm_free(h->eigen);
    free(h);
}

/* The basis at n points per period into B (n x dim, row-major). */
static void tabulate(const zener_hb *h, size_t n, double *B)
{
    for (size_t m = 0; m < n; m++) {
        const double theta = 2.0 * M_PI * (double)m / (double)n;
        for (size_t j = 0; j < h->dim; j++)
            B[m * h->dim + j] = (h->k[j] == 0) ? 1.0
                                : h->is_sin[j] ? sin(h->k[j] * theta)
                                               : cos(h->k[j] * theta);
    }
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
    h->period = 1;
    h->M = samples;
    h->dim = dim;
    zener_periodic_settings ps;  /* shooting's integrator */
    zener_periodic_settings_default(&ps);
    h->max_steps = max_steps;
    h->tol = 1e-12;  /* the settings' default; the traces set theirs */
    zener_model_init(&h->m, p, 1.0, ZENER_RELATIVE, ps.escape_factor);
    h->k = malloc(dim * sizeof *h->k);
    h->is_sin = malloc(dim * sizeof *h->is_sin);
    h->B = malloc(M * dim * sizeof *h->B);
    h->z = malloc(M * sizeof *h->z);
    h->d = malloc(M * sizeof *h->d);
    h->Q = malloc(dim * sizeof *h->Q);
    h->dQ = malloc(dim * dim * sizeof *h->dQ);
    h->n_grid = (PEAK_GRID_PER_HARMONIC * H > PEAK_GRID_MIN) ? PEAK_GRID_PER_HARMONIC * H
                                                              : PEAK_GRID_MIN;
    const size_t n = (size_t)h->n_grid;
    h->B_grid = malloc(n * dim * sizeof *h->B_grid);
    h->cos_grid = malloc(n * sizeof *h->cos_grid);
    h->z_grid = malloc(n * sizeof *h->z_grid);
    h->x_grid = malloc(n * sizeof *h->x_grid);
    h->eigen = zener_multipliers_alloc();
    if (!h->k || !h->is_sin || !h->B || !h->z || !h->d || !h->Q || !h->dQ || !h->B_grid ||
        !h->cos_grid || !h->z_grid || !h->x_grid || !h->eigen) {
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
    tabulate(h, M, h->B);
    tabulate(h, (size_t)h->n_grid, h->B_grid);
    for (int i = 0; i < h->n_grid; i++)
        h->cos_grid[i] = cos(2.0 * M_PI * i / h->n_grid);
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
        for (size_t l = j; l < dim; l++) {  /* B' diag(d) B is symmetric: half of it */
            double s = 0.0;
            for (size_t m = 0; m < M; m++)
                s += h->B[m * dim + j] * h->d[m] * h->B[m * dim + l];
            h->dQ[j * dim + l] = c * s;
        }
    }
    if (want_dQ)  /* the lower half, each row with its own harmonic's factor c */
        for (size_t j = 1; j < dim; j++)
            for (size_t l = 0; l < j; l++)
                h->dQ[j * dim + l] = h->dQ[l * dim + j] * ((h->k[j] == 0 ? 1.0 : 2.0) /
                                                           (h->k[l] == 0 ? 1.0 : 2.0));
}

/* max(norm, |f|), NaN once either is: fmax would drop a NaN component and call an
 * overflowed balance converged. */
static double worse(double norm, double f)
{
    f = fabs(f);
    return (isnan(f) || f > norm) ? f : norm;
}

double zener_hb_evaluate(zener_hb *h, double W, const double *v, double *F, double *J)
{
    const size_t dim = h->dim, cols = dim + 1;
    const double a = h->m.alpha, N1 = h->m.N + 1.0, g = h->m.g, w = W / h->period;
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
        const double kw = k * w, kw2 = kw * kw, kw3 = kw2 * kw;  /* the basis's w */
        /* L(i k Omega) = Lr + i Li, L(s) = s^3 + alpha s^2 + (N+1) s + alpha */
        const double Lr = a * (1.0 - kw2), Li = N1 * kw - kw3;
        const int forced = (k == h->period);  /* the forcing's Omega */
        const double fc = forced ? a * W * W : 0.0, fs = forced ? -W * W * W : 0.0;
        const double Qc = h->Q[jc], Qs = h->Q[js];
        const double Rc = Lr * v[jc] + Li * v[js] + g * (a * Qc + kw * Qs) - fc;
        const double Rs = Lr * v[js] - Li * v[jc] + g * (a * Qs - kw * Qc) - fs;
        const double S = 1.0 / (1.0 + kw3);
        F[jc] = S * Rc;
        F[js] = S * Rs;
        norm = worse(worse(norm, F[jc]), F[js]);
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
 * its derivatives d^n f / dtheta^n for n = 0, 1, 2 at theta (cos and sin of k theta by
 * rotation from one sincos: the error grows as k eps, far below the tolerances). */
static void series(const double *c, const double *s, int H, double theta, double f[3])
{
    const double c1 = cos(theta), s1 = sin(theta);
    double ck = 1.0, sk = 0.0;
    f[0] = f[1] = f[2] = 0.0;
    for (int k = 0; k <= H; k++) {
        const double even = c[k] * ck + s[k] * sk;
        f[0] += even;
        f[1] += k * (s[k] * ck - c[k] * sk);
        f[2] -= (double)k * k * even;
        const double c_next = ck * c1 - sk * s1;
        sk = sk * c1 + ck * s1;
        ck = c_next;
    }
}

/* Peak |f| of the series over a period: the largest |f| on the grid of h->n_grid
 * points (f_grid), then Newton on f' = 0 from the grid's largest and smallest values
 * (kept only if they improve on the grid). */
static double series_peak(const zener_hb *h, const double *c, const double *s,
                          const double *f_grid)
{
    const int n = h->n_grid, H = h->H;
    double f[3], th_max = 0.0, th_min = 0.0, f_max = -INFINITY, f_min = INFINITY;
    for (int i = 0; i < n; i++) {
        if (f_grid[i] > f_max) {
            f_max = f_grid[i];
            th_max = 2.0 * M_PI * i / n;
        }
        if (f_grid[i] < f_min) {
            f_min = f_grid[i];
            th_min = 2.0 * M_PI * i / n;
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

/* z/X0 of the balanced orbit at the angle whose cosine and sine are c1, s1, summed over
 * its unknowns only (every other harmonic in the odd basis, by rotation). */
static double orbit_z(const zener_hb *h, double c1, double s1)
{
    const int step = h->full_basis ? 1 : 2;
    const double cs = step == 1 ? c1 : c1 * c1 - s1 * s1, ss = step == 1 ? s1 : 2.0 * s1 * c1;
    double ck = c1, sk = s1;  /* harmonic 1 */
    double z = h->full_basis ? h->zc[0] : 0.0;
    for (int k = 1; k <= h->H; k += step) {
        z += h->zc[k] * ck + h->zs[k] * sk;
        const double c_next = ck * cs - sk * ss;
        sk = sk * cs + ck * ss;
        ck = c_next;
    }
    return z;
}

/* The variational equations of eq. 18 along the balanced orbit, Phi' = A(tau) Phi with
 * Phi row-major in y[0..8], in the state (z, z', u), u = z'' + z + g z^3 - Omega^2 cos:
 * eq. 18 is (d/dtau + alpha) u + N z' = 0, so A's rows are (0 1 0), (b 0 1),
 * (0 -N -alpha) with b = -(1 + 3 g z^2) the only entry that varies (in (z, z', z'') the
 * last row varies, with alpha g z^2 and g z z' in it: GSL's rk8pd took 69 steps at 1e-9 there
 * against 53 here at 5e-10, mean over Fig. 18 (a) at H = 9).  The map from (z, z', z'') is the
 * same at tau = 0 and P (z^2 is P-periodic): the same multipliers.  y[9], y[10] carry
 * (cos, sin)(Omega tau) as the oscillator c' = -Omega s, s' = Omega c, so that no stage
 * needs a sincos (as in flow.c). */
static inline __attribute__((always_inline)) void
rhs_variational(const void *ctx, double t, const double y[], double f[])
{
    const zener_hb *h = ctx;
    const double W = h->m.Omega / h->period;  /* the basis's frequency */
    const double z = orbit_z(h, y[9], y[10]);
    const double b = -(1.0 + 3.0 * h->m.g * z * z), N = h->m.N, a = h->m.alpha;
    (void)t;
    for (int k = 0; k < 3; k++) {
        f[k] = y[3 + k];
        f[3 + k] = b * y[k] + y[6 + k];
        f[6 + k] = -N * y[3 + k] - a * y[6 + k];
    }
    f[9] = -W * y[10];
    f[10] = W * y[9];
}

/* Floquet multipliers of the orbit in h->zc, h->zs at h->m.Omega.  Odd harmonics
 * only make z(tau + T/2) = -z(tau), so A has period T/2 and the monodromy is
 * Phi(T/2)^2: half a period is integrated and its multipliers squared.  half != 0 (a
 * symmetric orbit in the full basis): Phi(T/2)'s own eigenvalues, not squared. */
static int hb_multipliers(zener_hb *h, int half, zener_orbit *out)
{
    const double W = h->m.Omega, T = 2.0 * M_PI * h->period / W;  /* the basis's period */
    const double P = (h->full_basis && !half) ? T : 0.5 * T;
    const int square = !h->full_basis;
    const double base = fmax(1.0, W);  /* entry ij of Phi scales as base^(i - j) */
    const double powers[5] = {1.0 / (base * base), 1.0 / base, 1.0, base, base * base};
    double scale[VARIATIONAL_DIM] = {[9] = 1.0, [10] = 1.0};
    double y[VARIATIONAL_DIM] = {[0] = 1.0, [4] = 1.0, [8] = 1.0, [9] = 1.0};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            scale[3 * i + j] = powers[2 + i - j];
    const double h_max = P / STABILITY_STEPS_MIN;
    double t = 0.0, f0[VARIATIONAL_DIM], y1[VARIATIONAL_DIM];
    dop853_control c = {h_max, zener_kernel_memory(1.0)};
    rhs_variational(h, t, y, f0);
    while (t < P) {
        if (out->steps >= h->max_steps)
            return ZENER_MAX_STEPS;
        if (zener_cancelled(h->progress))
            return ZENER_CANCELLED;
        if (dop853_advance(rhs_variational, h, VARIATIONAL_DIM, t, P, h_max, y, f0, scale,
                           STABILITY_TOL, STABILITY_TOL, &c, y1, &t))
            return ZENER_GSL_FAILED;
        memcpy(y, y1, sizeof y);
        out->steps++;
        for (int i = 0; i < VARIATIONAL_DIM; i++)
            if (!isfinite(y[i]))
                return ZENER_GSL_FAILED;
        rhs_variational(h, t, y, f0);
    }
    double re[3], im[3];
    if (zener_multipliers(h->eigen, y, re, im) != ZENER_OK)
        return ZENER_GSL_FAILED;
    for (int i = 0; i < 3; i++) {  /* mu = nu^2 over half a period; the order is kept */
        out->mu_re[i] = square ? re[i] * re[i] - im[i] * im[i] : re[i];
        out->mu_im[i] = square ? 2.0 * re[i] * im[i] : im[i];
        if (!(isfinite(out->mu_re[i]) && isfinite(out->mu_im[i])))
            return ZENER_GSL_FAILED;  /* beyond double (nu^2 can overflow): no stability */
    }
    out->stable = (hypot(out->mu_re[0], out->mu_im[0]) < 1.0);
    return ZENER_OK;
}

/* The coefficients v by harmonic into h->zc, h->zs. */
static void harmonics_set(zener_hb *h, const double *v)
{
    memset(h->zc, 0, sizeof h->zc);
    memset(h->zs, 0, sizeof h->zs);
    for (size_t j = 0; j < h->dim; j++) {
        if (h->is_sin[j])
            h->zs[h->k[j]] = v[j];
        else
            h->zc[h->k[j]] = v[j];
    }
}

int zener_hb_orbit(zener_hb *h, double W, const double *v, zener_orbit *out)
{
    zener_orbit_clear(out, W, ZENER_OK);
    h->m.Omega = W;
    const double X0 = h->p->X0, w = W / h->period;  /* w: the basis's frequency */
    const int q = h->period;
    double xc[ZENER_HB_MAX_HARMONIC + 1], xs[ZENER_HB_MAX_HARMONIC + 1];
    harmonics_set(h, v);
    memcpy(xc, h->zc, sizeof xc);
    memcpy(xs, h->zs, sizeof xs);
    xc[q] += 1.0;  /* x = z + x0, x0 = cos(Omega tau) in units of X0: harmonic q of w */
    double f[3];
    series(h->zc, h->zs, h->H, 0.0, f);
    const double y0[3] = {X0 * f[0], X0 * w * f[1], X0 * w * w * f[2]};
    const int rc = hb_multipliers(h, 0, out);
    if (rc != ZENER_OK)
        return rc;
    /* z/X0 on the peak grid from the basis table; x/X0 = z/X0 + cos(theta) */
    const size_t dim = h->dim;
    for (int i = 0; i < h->n_grid; i++) {
        const double *b = &h->B_grid[(size_t)i * dim];
        double z = 0.0;
        for (size_t j = 0; j < dim; j++)
            z += b[j] * v[j];
        h->z_grid[i] = z;
        h->x_grid[i] = z + h->cos_grid[(q * i) % h->n_grid];
    }
    out->Z = series_peak(h, h->zc, h->zs, h->z_grid);
    out->X = series_peak(h, xc, xs, h->x_grid);
    if (!(isfinite(out->X) && isfinite(out->Z)))
        return ZENER_GSL_FAILED;
    for (int k = 1; k <= ZENER_N_HARMONICS; k++) {  /* harmonic k of Omega: q k of w */
        const int j = q * k;
        out->Z_h[k - 1] = (j <= h->H) ? hypot(h->zc[j], h->zs[j]) : 0.0;
        out->X_h[k - 1] = (j <= h->H) ? hypot(xc[j], xs[j]) : (k == 1 ? 1.0 : 0.0);
    }
    out->z_mean = h->zc[0];  /* 0 in the odd basis */
    if (q == 2) {  /* half the difference of the two periods' means, as shooting's: the odd
                    * sines', 2 b_j / (pi j); 0 on an orbit of period T */
        out->z_mean = 0.0;
        for (int j = 1; j <= h->H; j += 2)
            out->z_mean += 2.0 * h->zs[j] / (M_PI * j);
    }
    memcpy(out->y0, y0, sizeof y0);
    return ZENER_OK;
}

/* Newton at fixed Omega from v (overwritten with the last iterate). */
static int hb_newton(zener_hb *h, const zener_hb_settings *s, double W, double *v,
                     zener_orbit *out)
{
    const size_t dim = h->dim, cols = dim + 1;
    double F[ZENER_CONTINUE_MAX_DIM], J[ZENER_CONTINUE_MAX_DIM * (ZENER_CONTINUE_MAX_DIM + 1)];
    double A[ZENER_CONTINUE_MAX_DIM * ZENER_CONTINUE_MAX_DIM];
    int status = ZENER_NOT_CONVERGED, iterations = 0, stalled = 0;
    double norm = INFINITY, lowest = INFINITY;
    while (iterations < s->max_iter) {
        if (zener_cancelled(h->progress)) {
            status = ZENER_CANCELLED;
            break;
        }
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
        stalled = (norm < lowest) ? 0 : stalled + 1;
        lowest = fmin(lowest, norm);
        if (iterations == s->max_iter || stalled >= ZENER_NEWTON_STALL)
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
        out->steps = (rc == ZENER_MAX_STEPS) ? steps : 0;
        status = rc;
    }
    out->iterations = iterations;
    out->residual = norm;
    out->status = status;
    return status;
}

/* The problem of valid settings s, in their basis. */
static zener_hb *hb_from_settings(const zener_params *p, const zener_hb_settings *s)
{
    zener_hb *h = zener_hb_alloc(p, s->H, s->full_basis, zener_hb_samples(s), s->max_steps);
    if (h != NULL)
        h->period = s->period;
    return h;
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
    zener_hb *h = hb_from_settings(p, s);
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
    zener_hb *h = hb_from_settings(p, s);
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

int zener_hb_solve_many(const zener_params *p, const zener_hb_settings *s, size_t n,
                        const double *Omega, const double *guesses, double *coefficients_out,
                        zener_orbit *out, zener_progress *progress)
{
    if (out == NULL)
        return ZENER_BAD_INPUT;
    int status = ZENER_OK;
    if (zener_params_check(p) != ZENER_OK || zener_hb_settings_check(s) != ZENER_OK ||
        (n > 0 && (Omega == NULL || guesses == NULL)))
        status = ZENER_BAD_INPUT;
    zener_gsl_handler_off();
    zener_hb *h = (status == ZENER_OK)
                      ? hb_from_settings(p, s)
                      : NULL;
    if (status == ZENER_OK && h == NULL)
        status = ZENER_NO_MEMORY;
    if (h != NULL)
        h->progress = progress;
    const size_t dim = (h != NULL) ? h->dim : 0;
    for (size_t i = 0; i < n; i++) {
        const double W = (Omega != NULL) ? Omega[i] : NAN;
        if (status == ZENER_OK && zener_cancelled(progress))
            status = ZENER_CANCELLED;
        if (status != ZENER_OK) {
            zener_orbit_clear(&out[i], W, status);
        } else if (inputs_check(p, s, W, &guesses[i * dim]) != ZENER_OK) {
            zener_orbit_clear(&out[i], W, ZENER_BAD_INPUT);
        } else {
            double v[ZENER_CONTINUE_MAX_DIM];
            memcpy(v, &guesses[i * dim], dim * sizeof *v);
            if (hb_newton(h, s, W, v, &out[i]) == ZENER_CANCELLED)
                status = ZENER_CANCELLED;
            if (coefficients_out != NULL)
                memcpy(&coefficients_out[i * dim], v, dim * sizeof *v);
        }
        zener_progress_advance(progress);
    }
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
    if (zener_cancelled(h->progress))  /* the corrector's iterations: no steps to check at */
        return ZENER_CANCELLED;
    *norm = zener_hb_evaluate(h, W, u, F, J);
    return isfinite(*norm) ? ZENER_OK : ZENER_GSL_FAILED;
}

static int hb_residual_orbit(void *state, zener_orbit *out)
{
    zener_hb *h = state;
    return zener_hb_orbit(h, h->m.Omega, h->v, out);
}

/* ---- branch points of the full basis: pitchforks and period doublings ----
 *
 * An orbit lacking one parity of harmonics splits dF/dv into a block of the modes it
 * keeps and one of those it lacks (3 g z^2 then holds even harmonics only: it maps odd
 * to odd, even to even).  In harmonics of Omega a symmetric orbit keeps the odd ones
 * (its symmetry (z, tau) -> (-z, tau + T/2) flips the even ones); in harmonics of
 * Omega / 2 (period 2) an orbit of period T keeps the even ones (tau -> tau + T flips
 * the odd ones).  A fold of that orbit makes the kept block singular; a pitchfork
 * (period 1) or a period doubling (period 2) the lost one: det dF/dv changes sign there
 * without a turn (the driver's branch point) and the new branch (the asymmetric pair, the
 * period-2 orbit) leaves along the lost block's null vector.  The point is located by
 * Newton on (F_kept = 0, g = 0) in (kept coefficients, ln Omega), the lost ones held at
 * zero, g the bordered test of the lost block (J_ll b; c^T 0) (phi; g) = (0; 1), the
 * borders J_ll's singular vectors of its smallest singular value at the start: regular
 * there, where Newton in all coefficients is not (J is singular there), and the
 * balance's own point, not an interpolation.  g's derivatives by forward differences
 * of the analytic Jacobian (they only slow Newton: F and g themselves are exact).  A
 * period-2 orbit is never symmetric under (z, tau) -> (-z, tau + T/2) (twice applied,
 * it would have period T): its branch points are period doublings or branch points. */
#define PITCHFORK_NEAR 0.2        /* lost part / largest coefficient: one step off, as shooting's */
#define PITCHFORK_LN_OMEGA 0.05   /* the point found this near in ln Omega, or not at all */
#define PITCHFORK_ITER 30
#define PITCHFORK_TOL 1e-13       /* Newton's last step in ln Omega */
#define PITCHFORK_FD 1e-7
/* The switched branch's first step at most this (arclength), as shooting's SWITCH_DS. */
#define SWITCH_DS 1e-3

#define MAX_DIM ZENER_CONTINUE_MAX_DIM
#define JAC_SIZE (MAX_DIM * (MAX_DIM + 1))

typedef struct {
    size_t n_kept, n_lost;                /* unknowns the orbit keeps and lacks */
    size_t kept[MAX_DIM], lost[MAX_DIM];  /* their indices */
    double b[MAX_DIM], c[MAX_DIM];        /* borders of the lost block's test */
} pitchfork_problem;

/* Kept: odd harmonics of Omega (period 1), even ones of Omega / 2 (period 2; c_0 even). */
static void parity_split(const zener_hb *h, pitchfork_problem *pf)
{
    pf->n_kept = pf->n_lost = 0;
    for (size_t j = 0; j < h->dim; j++) {
        if (h->k[j] % 2 == h->period % 2)
            pf->kept[pf->n_kept++] = j;
        else
            pf->lost[pf->n_lost++] = j;
    }
}

/* The rows and columns idx (n of them) of J (dim x (dim + 1)) into A (n x n). */
static void block(const zener_hb *h, const double *J, const size_t *idx, size_t n, double *A)
{
    for (size_t i = 0; i < n; i++)
        for (size_t l = 0; l < n; l++)
            A[i * n + l] = J[idx[i] * (h->dim + 1) + idx[l]];
}

/* The smallest singular value of the n x n matrix A (overwritten) and, if not NULL, its
 * left (b) and right (c) singular vectors (unit). */
static int smallest_singular(size_t n, double *A, double *sigma, double *b, double *c)
{
    double V[MAX_DIM * MAX_DIM], S[MAX_DIM], work[MAX_DIM];
    gsl_matrix_view Av = gsl_matrix_view_array(A, n, n), Vv = gsl_matrix_view_array(V, n, n);
    gsl_vector_view Sv = gsl_vector_view_array(S, n), wv = gsl_vector_view_array(work, n);
    if (gsl_linalg_SV_decomp(&Av.matrix, &Vv.matrix, &Sv.vector, &wv.vector) != GSL_SUCCESS)
        return ZENER_GSL_FAILED;
    *sigma = S[n - 1];
    for (size_t i = 0; i < n; i++) {
        if (b != NULL)
            b[i] = A[i * n + n - 1];
        if (c != NULL)
            c[i] = V[i * n + n - 1];
    }
    return isfinite(*sigma) ? ZENER_OK : ZENER_GSL_FAILED;
}

/* The lost block's bordered test g at the Jacobian J. */
static int pitchfork_test(const zener_hb *h, const pitchfork_problem *pf, const double *J,
                          double *g)
{
    const size_t n = pf->n_lost, m = n + 1, cols = h->dim + 1;
    double A[(MAX_DIM + 1) * (MAX_DIM + 1)], x[MAX_DIM + 1];
    for (size_t i = 0; i < n; i++) {
        for (size_t l = 0; l < n; l++)
            A[i * m + l] = J[pf->lost[i] * cols + pf->lost[l]];
        A[i * m + n] = pf->b[i];
        A[n * m + i] = pf->c[i];
        x[i] = 0.0;
    }
    A[n * m + n] = 0.0;
    x[n] = 1.0;
    if (zener_linear_solve(m, A, x) != ZENER_OK || !isfinite(x[n]))
        return ZENER_GSL_FAILED;
    *g = x[n];
    return ZENER_OK;
}

/* The pitchfork or period doubling from the coefficients v (full basis) at ln Omega *w,
 * both in place (the lost coefficients set to zero): Newton on (F_kept, g) = 0.  ZENER_OK
 * when converged (|F| <= tol, the last step in ln Omega <= PITCHFORK_TOL); NOT_CONVERGED
 * also when it wanders more than PITCHFORK_LN_OMEGA from the start. */
static int pitchfork_locate(zener_hb *h, pitchfork_problem *pf, double tol, double *v, double *w)
{
    const size_t n = pf->n_kept, m = n + 1, dim = h->dim, cols = dim + 1;
    const double w_start = *w;
    double F[MAX_DIM], J[JAC_SIZE], F_h[MAX_DIM], J_h[JAC_SIZE], A[MAX_DIM * MAX_DIM], sigma;
    for (size_t i = 0; i < pf->n_lost; i++)
        v[pf->lost[i]] = 0.0;
    if (!isfinite(zener_hb_evaluate(h, exp(*w), v, F, J)))
        return ZENER_GSL_FAILED;
    block(h, J, pf->lost, pf->n_lost, A);
    int rc = smallest_singular(pf->n_lost, A, &sigma, pf->b, pf->c);
    for (int it = 0; rc == ZENER_OK; it++) {
        double g, N[(MAX_DIM + 1) * (MAX_DIM + 1)], d[MAX_DIM + 1];
        if (zener_cancelled(h->progress))
            return ZENER_CANCELLED;
        if (it == PITCHFORK_ITER || fabs(*w - w_start) > PITCHFORK_LN_OMEGA)
            return ZENER_NOT_CONVERGED;
        if ((rc = pitchfork_test(h, pf, J, &g)) != ZENER_OK)
            return rc;
        for (size_t i = 0; i < n; i++) {
            for (size_t l = 0; l < n; l++)
                N[i * m + l] = J[pf->kept[i] * cols + pf->kept[l]];
            N[i * m + n] = J[pf->kept[i] * cols + dim];
            d[i] = -F[pf->kept[i]];
        }
        d[n] = -g;
        for (size_t l = 0; l <= n; l++) {  /* the g row: each unknown moved in turn */
            double v_h[MAX_DIM], w_h = *w, step = PITCHFORK_FD, g_h;
            memcpy(v_h, v, dim * sizeof v[0]);
            if (l < n) {
                step *= 1.0 + fabs(v[pf->kept[l]]);
                v_h[pf->kept[l]] += step;
            } else {
                w_h += step;
            }
            if (!isfinite(zener_hb_evaluate(h, exp(w_h), v_h, F_h, J_h)) ||
                pitchfork_test(h, pf, J_h, &g_h) != ZENER_OK)
                return ZENER_GSL_FAILED;
            N[n * m + l] = (g_h - g) / step;
        }
        if (zener_linear_solve(m, N, d) != ZENER_OK)
            return ZENER_GSL_FAILED;
        for (size_t i = 0; i < n; i++)
            v[pf->kept[i]] += d[i];
        *w += d[n];
        const double norm = zener_hb_evaluate(h, exp(*w), v, F, J);
        if (!isfinite(norm))
            return ZENER_GSL_FAILED;
        if (fabs(d[n]) <= PITCHFORK_TOL && norm <= tol)
            return ZENER_OK;
    }
    return rc;
}

/* The hook, in the full basis: a branch point (or fold) at an orbit within
 * PITCHFORK_NEAR of lacking the lost modes (symmetric; of period T in the period-2
 * basis), where the lost block is nearer singular than the kept one (not a fold of that
 * orbit), is a pitchfork (period 1: its multiplier the half-period map's nearest -1) or
 * a period doubling (period 2: the period map's nearest -1), located. */
static int hb_classify_at(zener_hb *h, double *u, zener_special_point *sp, long *steps)
{
    const size_t dim = h->dim;
    pitchfork_problem pf;
    parity_split(h, &pf);
    double largest = 0.0, lost = 0.0;
    for (size_t j = 0; j < dim; j++)
        largest = fmax(largest, fabs(u[j]));
    for (size_t i = 0; i < pf.n_lost; i++)
        lost = fmax(lost, fabs(u[pf.lost[i]]));
    if (!(lost <= PITCHFORK_NEAR * largest))
        return ZENER_OK;  /* an asymmetric (period-2) orbit: as found */
    double v[MAX_DIM], w = u[dim], F[MAX_DIM], J[JAC_SIZE], A[MAX_DIM * MAX_DIM];
    double sigma_kept, sigma_lost;
    memcpy(v, u, dim * sizeof v[0]);
    for (size_t i = 0; i < pf.n_lost; i++)
        v[pf.lost[i]] = 0.0;
    if (!isfinite(zener_hb_evaluate(h, exp(w), v, F, J)))
        return ZENER_GSL_FAILED;
    block(h, J, pf.kept, pf.n_kept, A);
    int rc = smallest_singular(pf.n_kept, A, &sigma_kept, NULL, NULL);
    block(h, J, pf.lost, pf.n_lost, A);
    if (rc == ZENER_OK)
        rc = smallest_singular(pf.n_lost, A, &sigma_lost, NULL, NULL);
    if (rc != ZENER_OK)
        return rc;
    if (!(sigma_lost < sigma_kept))
        return ZENER_OK;  /* a fold of the symmetric (period-1) branch */
    if ((rc = pitchfork_locate(h, &pf, h->tol, v, &w)) != ZENER_OK)
        return rc;
    const double W = exp(w);
    zener_orbit o, half;
    rc = zener_hb_orbit(h, W, v, &o);
    *steps += o.steps;
    if (rc != ZENER_OK)
        return rc;
    zener_orbit_clear(&half, W, ZENER_OK);
    /* Phi over half the basis's period along the orbit zener_hb_orbit set: T/2, or T */
    rc = hb_multipliers(h, 1, &half);
    *steps += half.steps;
    if (rc != ZENER_OK)
        return rc;
    /* period 1: the half-period map is -Phi(T/2) (the symmetry flips z, z' and u), its
     * eigenvalue nearest -1 is -(Phi(T/2)'s nearest +1); period 2: Phi(T) is the map */
    const double target = (h->period == 1) ? 1.0 : -1.0, sign = (h->period == 1) ? -1.0 : 1.0;
    int k = 0;
    for (int i = 1; i < 3; i++)
        if (hypot(half.mu_re[i] - target, half.mu_im[i]) <
            hypot(half.mu_re[k] - target, half.mu_im[k]))
            k = i;
    sp->kind = (h->period == 1) ? ZENER_PITCHFORK : ZENER_PERIOD_DOUBLING;
    sp->located = 1;
    sp->Omega = W;
    sp->X = o.X;
    sp->Z = o.Z;
    sp->mu_re = sign * half.mu_re[k];
    sp->mu_im = sign * half.mu_im[k];
    memcpy(u, v, dim * sizeof v[0]);
    u[dim] = w;
    return ZENER_OK;
}

/* The hook: the last evaluated point is kept (the driver's next orbit() reads it). */
static int hb_classify(void *state, double *u, zener_special_point *sp, long *steps)
{
    zener_hb *h = state;
    if (!h->full_basis || !(sp->kind == ZENER_BRANCH_POINT || sp->kind == ZENER_FOLD))
        return ZENER_OK;
    double v_last[MAX_DIM];
    const double W_last = h->m.Omega;
    memcpy(v_last, h->v, h->dim * sizeof v_last[0]);
    const int rc = hb_classify_at(h, u, sp, steps);
    memcpy(h->v, v_last, h->dim * sizeof v_last[0]);
    h->m.Omega = W_last;
    return rc;
}

static const zener_residual_type hb_type = {"harmonic_balance", hb_residual_evaluate,
                                            hb_residual_orbit, hb_classify};

int zener_hb_continue(const zener_params *p, const zener_hb_settings *s,
                      const zener_continuation_settings *cs, double W, const double *guess,
                      zener_branch *branch, zener_progress *progress)
{
    if (zener_branch_open(cs, branch) != ZENER_OK || inputs_check(p, s, W, guess) != ZENER_OK ||
        !(W >= cs->Omega_min && W <= cs->Omega_max))
        return ZENER_BAD_INPUT;
    zener_gsl_handler_off();
    zener_hb *h = hb_from_settings(p, s);
    if (h == NULL)
        return ZENER_NO_MEMORY;
    h->progress = progress;
    h->tol = s->tol;
    const zener_residual r = {&hb_type, h, h->dim, s->tol, s->max_iter, .has_parameter = 0,
                              .symmetric = !s->full_basis};
    double u0[ZENER_CONTINUE_MAX_DIM + 1];
    memcpy(u0, guess, h->dim * sizeof *u0);
    u0[h->dim] = log(W);
    const int status = zener_trace(&r, cs, u0, branch, progress);
    zener_hb_free(h);
    return status;
}

/* Parent unknown i of basis full_basis: its harmonic *k and whether a sine (*is_sin). */
static void basis_unknown(int full_basis, size_t i, int *k, int *is_sin)
{
    if (full_basis) {
        *k = (int)((i + 1) / 2);
        *is_sin = (i > 0 && i % 2 == 0);
    } else {
        *k = 2 * (int)(i / 2) + 1;
        *is_sin = (int)(i % 2);
    }
}

int zener_hb_continue_switch(const zener_params *p, const zener_hb_settings *s,
                             const zener_continuation_settings *cs, int kind, double W,
                             const double *coefficients, int side, zener_branch *branch,
                             zener_progress *progress)
{
    /* the new basis: full, in harmonics of Omega / q, q H of them (the same resolution) */
    if (zener_branch_open(cs, branch) != ZENER_OK ||
        inputs_check(p, s, W, coefficients) != ZENER_OK ||
        !(kind == ZENER_PITCHFORK || kind == ZENER_PERIOD_DOUBLING) || s->period != 1 ||
        !(side == 1 || side == -1) || !(W >= cs->Omega_min && W <= cs->Omega_max))
        return ZENER_BAD_INPUT;
    const int q = (kind == ZENER_PERIOD_DOUBLING) ? 2 : 1;
    zener_hb_settings t = *s;
    t.full_basis = 1;
    t.period = q;
    t.H = q * s->H;
    t.samples = q * s->samples;
    if (zener_hb_settings_check(&t) != ZENER_OK)
        return ZENER_BAD_INPUT;
    zener_gsl_handler_off();
    zener_hb *h = hb_from_settings(p, &t);
    if (h == NULL)
        return ZENER_NO_MEMORY;
    h->progress = progress;
    h->tol = s->tol;
    const size_t dim = h->dim;
    double v[MAX_DIM] = {0.0}, w = log(W), F[MAX_DIM], J[JAC_SIZE], A[MAX_DIM * MAX_DIM];
    for (size_t i = 0; i < dim_of(s->H, s->full_basis); i++) {  /* harmonic k to q k */
        int k, is_sin;
        basis_unknown(s->full_basis, i, &k, &is_sin);
        v[k == 0 ? 0 : 2 * (size_t)(q * k) - 1 + (size_t)is_sin] = coefficients[i];
    }
    pitchfork_problem pf;
    parity_split(h, &pf);
    /* the critical orbit, then the null vector of dF/dv there (the lost modes: even
     * harmonics at a pitchfork, odd ones of Omega / 2 at a period doubling) along which
     * the new branch leaves it */
    int status = pitchfork_locate(h, &pf, s->tol, v, &w);
    if (status == ZENER_OK && !(w >= log(cs->Omega_min) && w <= log(cs->Omega_max)))
        status = ZENER_NOT_CONVERGED;
    double phi[MAX_DIM + 1] = {0.0}, sigma;
    if (status == ZENER_OK)
        status = isfinite(zener_hb_evaluate(h, exp(w), v, F, J)) ? ZENER_OK : ZENER_GSL_FAILED;
    if (status == ZENER_OK) {
        size_t idx[MAX_DIM];
        for (size_t j = 0; j < dim; j++)
            idx[j] = j;
        block(h, J, idx, dim, A);
        status = smallest_singular(dim, A, &sigma, NULL, phi);
    }
    if (status == ZENER_OK) {
        /* side 1: at a pitchfork the half whose mean of z grows (phi's c_0 > 0; its
         * largest entry if 0), at a period doubling the half along phi's largest entry
         * (its c_0 is rounding there) */
        size_t lead = 0;
        for (size_t j = 1; j < dim && (q == 2 || phi[0] == 0.0); j++)
            if (fabs(phi[j]) > fabs(phi[lead]))
                lead = j;
        const double sign = ((phi[lead] < 0.0) ? -side : side) * fmin(cs->ds, SWITCH_DS);
        double u0[MAX_DIM + 1];
        for (size_t j = 0; j < dim; j++) {
            u0[j] = v[j];
            phi[j] *= sign;
        }
        u0[dim] = w;
        phi[dim] = 0.0;  /* the new branch leaves at constant Omega */
        const zener_residual r = {&hb_type, h, dim, s->tol, s->max_iter, .has_parameter = 0,
                                  .symmetric = 0, .stop_at_crossing = 1};
        /* phi (a unit vector) times sign: a short first step, see SWITCH_DS */
        status = zener_trace_from(&r, cs, u0, phi, branch, progress);
    }
    zener_hb_free(h);
    return status;
}
