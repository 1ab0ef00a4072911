/* fold.c: fold curves of the harmonic balance in (Omega, q), the residual the
 * continuation driver traces for them (see zener.h, "Fold curves").
 *
 * At u = (v, sigma, ln Omega), sigma = ln |q|, the residual is (F, g): F the
 * balance of hb.c at the parameters with q = sign e^sigma, g the fold condition
 * from the bordered system (M b; c^T 0) (phi; g) = (0; 1), M = dF/dv.  With psi
 * from the transposed system, dg = -psi^T (dM) phi (differentiate the bordered
 * system, borders fixed): the derivatives of M along phi come from the analytic
 * Jacobian at v +- eps phi (all columns at once, ln Omega's included, since
 * d(M phi)/dx_k = d(dF/dx_k)/dv phi), those in sigma from the Jacobian at sigma +-
 * delta.  After each evaluation the borders become the unit null vectors found,
 * so the bordered matrix stays well conditioned along the curve; g's zero set is
 * J's singular set whatever the borders.
 *
 * References: W. Govaerts, Numerical Methods for Bifurcations of Dynamical
 * Equilibria, SIAM (2000), Section 3.4 (the bordered fold condition). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>

#include "hb.h"

/* Central-difference steps: along the unit null vector (coefficients of z/X0, which
 * are of order one or more), and in ln |q|.  Their errors (~eps^2) only slow Newton:
 * (F, g) themselves are exact. */
#define FD_NULL 1e-5
#define FD_PARAMETER 1e-5

#define MAX_COEFFICIENTS (ZENER_CONTINUE_MAX_DIM - 1)  /* leaves room for sigma */

static const char *const PARAMETER_NAMES[] = {"xi0", "X0", "gamma", "N"};
#define N_PARAMETERS ((int)(sizeof PARAMETER_NAMES / sizeof PARAMETER_NAMES[0]))

const char *zener_parameter_name(int parameter)
{
    return (parameter >= 0 && parameter < N_PARAMETERS) ? PARAMETER_NAMES[parameter] : NULL;
}

typedef struct {
    zener_hb *h;
    zener_params base;      /* the caller's parameters */
    zener_params p;         /* those of the last evaluation (h->p points here) */
    int parameter;          /* enum zener_parameter */
    double sign;            /* of q */
    double escape_factor;
    size_t n;               /* coefficients */
    double b[MAX_COEFFICIENTS], c[MAX_COEFFICIENTS];  /* borders (unit) */
    int have_borders;
} fold_problem;

static double *parameter_field(zener_params *p, int parameter)
{
    switch (parameter) {
    case ZENER_PARAMETER_XI0: return &p->xi0;
    case ZENER_PARAMETER_X0: return &p->X0;
    case ZENER_PARAMETER_GAMMA: return &p->gamma;
    default: return &p->N;
    }
}

/* The parameters at sigma into fp->p and the balance's model; ZENER_OK if valid. */
static int parameter_set(fold_problem *fp, double sigma, double W)
{
    fp->p = fp->base;
    *parameter_field(&fp->p, fp->parameter) = fp->sign * exp(sigma);
    if (zener_params_check(&fp->p) != ZENER_OK)
        return ZENER_BAD_INPUT;
    zener_model_init(&fp->h->m, &fp->p, W, ZENER_RELATIVE, fp->escape_factor);
    return ZENER_OK;
}

/* The right and left singular vectors of M's smallest singular value: the first borders. */
static int borders_init(fold_problem *fp, const double *M)
{
    const size_t n = fp->n;
    double A[MAX_COEFFICIENTS * MAX_COEFFICIENTS], V[MAX_COEFFICIENTS * MAX_COEFFICIENTS];
    double S[MAX_COEFFICIENTS], work[MAX_COEFFICIENTS];
    memcpy(A, M, n * n * sizeof A[0]);
    gsl_matrix_view Av = gsl_matrix_view_array(A, n, n), Vv = gsl_matrix_view_array(V, n, n);
    gsl_vector_view Sv = gsl_vector_view_array(S, n), wv = gsl_vector_view_array(work, n);
    if (gsl_linalg_SV_decomp(&Av.matrix, &Vv.matrix, &Sv.vector, &wv.vector) != GSL_SUCCESS)
        return ZENER_GSL_FAILED;
    for (size_t i = 0; i < n; i++) {
        fp->b[i] = A[i * n + n - 1];  /* U's last column: the left null vector */
        fp->c[i] = V[i * n + n - 1];
    }
    fp->have_borders = 1;
    return ZENER_OK;
}

/* (phi; g) from (M b; c^T 0) x = e_n, or (psi; g) from its transpose. */
static int bordered_solve(const fold_problem *fp, const double *M, int transpose, double *x)
{
    const size_t n = fp->n, m = n + 1;
    double A[(MAX_COEFFICIENTS + 1) * (MAX_COEFFICIENTS + 1)];
    for (size_t i = 0; i < n; i++) {
        for (size_t l = 0; l < n; l++)
            A[i * m + l] = transpose ? M[l * n + i] : M[i * n + l];
        A[i * m + n] = transpose ? fp->c[i] : fp->b[i];
        A[n * m + i] = transpose ? fp->b[i] : fp->c[i];
        x[i] = 0.0;
    }
    A[n * m + n] = 0.0;
    x[n] = 1.0;
    return zener_linear_solve(m, A, x);
}

static double norm2(const double *x, size_t n)
{
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        s += x[i] * x[i];
    return sqrt(s);
}

/* The balance's F (n) and J (n x (n + 1)) at (v, sigma, W); ZENER_OK if finite. */
static int balance(fold_problem *fp, const double *v, double sigma, double W, double *F,
                   double *J, double *norm)
{
    if (parameter_set(fp, sigma, W) != ZENER_OK)
        return ZENER_BAD_INPUT;
    *norm = zener_hb_evaluate(fp->h, W, v, F, J);
    return isfinite(*norm) ? ZENER_OK : ZENER_GSL_FAILED;
}

static int fold_evaluate(void *state, const double *u, double *Fout, double *Jout, double *norm,
                         long *steps)
{
    fold_problem *fp = state;
    (void)steps;
    const size_t n = fp->n, cols = n + 1, out_cols = n + 2;
    const double sigma = u[n], W = exp(u[n + 1]);
    if (!zener_omega_check(W) || !isfinite(sigma))
        return ZENER_BAD_INPUT;
    double F[MAX_COEFFICIENTS], J[MAX_COEFFICIENTS * (MAX_COEFFICIENTS + 1)];
    double M[MAX_COEFFICIENTS * MAX_COEFFICIENTS], phi[MAX_COEFFICIENTS + 1];
    double psi[MAX_COEFFICIENTS + 1], normF;
    int rc = balance(fp, u, sigma, W, F, J, &normF);
    if (rc != ZENER_OK)
        return rc;
    for (size_t i = 0; i < n; i++)
        memcpy(&M[i * n], &J[i * cols], n * sizeof M[0]);
    if (!fp->have_borders && (rc = borders_init(fp, M)) != ZENER_OK)
        return rc;
    if (bordered_solve(fp, M, 0, phi) != ZENER_OK || bordered_solve(fp, M, 1, psi) != ZENER_OK)
        return ZENER_GSL_FAILED;
    const double g = phi[n], phi_size = norm2(phi, n), psi_size = norm2(psi, n);
    if (!(phi_size > 0.0 && psi_size > 0.0))
        return ZENER_GSL_FAILED;
    for (size_t i = 0; i < n; i++)
        Fout[i] = F[i];
    Fout[n] = g;
    *norm = fmax(normF, fabs(g));
    if (Jout != NULL) {
        /* the balance's rows: dF/dv, dF/dsigma (central difference), dF/dln Omega */
        double Fp[MAX_COEFFICIENTS], Fm[MAX_COEFFICIENTS], unused;
        double Jp[MAX_COEFFICIENTS * (MAX_COEFFICIENTS + 1)];
        double Jm[MAX_COEFFICIENTS * (MAX_COEFFICIENTS + 1)];
        if ((rc = balance(fp, u, sigma + FD_PARAMETER, W, Fp, Jp, &unused)) != ZENER_OK ||
            (rc = balance(fp, u, sigma - FD_PARAMETER, W, Fm, Jm, &unused)) != ZENER_OK)
            return rc;
        double g_sigma = 0.0;
        for (size_t i = 0; i < n; i++) {
            memcpy(&Jout[i * out_cols], &J[i * cols], n * sizeof J[0]);
            Jout[i * out_cols + n] = (Fp[i] - Fm[i]) / (2.0 * FD_PARAMETER);
            Jout[i * out_cols + n + 1] = J[i * cols + n];
            double dM_phi = 0.0;  /* row i of (dM/dsigma) phi */
            for (size_t l = 0; l < n; l++)
                dM_phi += (Jp[i * cols + l] - Jm[i * cols + l]) * phi[l];
            g_sigma -= psi[i] * dM_phi / (2.0 * FD_PARAMETER);
        }
        /* g's row: -psi^T (dM/dx_k) phi, the v and ln Omega columns along phi */
        double vp[MAX_COEFFICIENTS], vm[MAX_COEFFICIENTS];
        const double eps = FD_NULL / phi_size;
        for (size_t l = 0; l < n; l++) {
            vp[l] = u[l] + eps * phi[l];
            vm[l] = u[l] - eps * phi[l];
        }
        if ((rc = balance(fp, vp, sigma, W, Fp, Jp, &unused)) != ZENER_OK ||
            (rc = balance(fp, vm, sigma, W, Fm, Jm, &unused)) != ZENER_OK)
            return rc;
        double *g_row = &Jout[n * out_cols];
        for (size_t k = 0; k < cols; k++) {
            double s = 0.0;
            for (size_t i = 0; i < n; i++)
                s += psi[i] * (Jp[i * cols + k] - Jm[i * cols + k]);
            g_row[k < n ? k : n + 1] = -s / (2.0 * eps);
        }
        g_row[n] = g_sigma;
        /* back to the point itself, for the orbit */
        if ((rc = balance(fp, u, sigma, W, F, NULL, &unused)) != ZENER_OK)
            return rc;
    }
    for (size_t i = 0; i < n; i++) {  /* the next borders: this point's null vectors */
        fp->b[i] = psi[i] / psi_size;
        fp->c[i] = phi[i] / phi_size;
    }
    return ZENER_OK;
}

static int fold_orbit(void *state, zener_orbit *out)
{
    fold_problem *fp = state;
    return zener_hb_orbit(fp->h, fp->h->m.Omega, fp->h->v, out);
}

static const zener_residual_type fold_type = {"fold_curve", fold_evaluate, fold_orbit, NULL};

int zener_hb_fold_continue(const zener_params *p, const zener_hb_settings *s,
                           const zener_continuation_settings *cs, int parameter, double q_min,
                           double q_max, double W, const double *guess, zener_branch *branch,
                           zener_progress *progress)
{
    if (zener_branch_open(cs, branch) != ZENER_OK || zener_params_check(p) != ZENER_OK ||
        zener_hb_settings_check(s) != ZENER_OK || s->period != 1 ||
        zener_parameter_name(parameter) == NULL ||
        !zener_omega_check(W) || !(W >= cs->Omega_min && W <= cs->Omega_max) || guess == NULL)
        return ZENER_BAD_INPUT;
    const size_t n = zener_hb_dim(s);
    if (n > MAX_COEFFICIENTS)
        return ZENER_BAD_INPUT;
    for (size_t j = 0; j < n; j++)
        if (!isfinite(guess[j]))
            return ZENER_BAD_INPUT;
    fold_problem fp = {.base = *p, .p = *p, .parameter = parameter, .n = n};
    const double q = *parameter_field(&fp.base, parameter);
    fp.sign = (q < 0.0) ? -1.0 : 1.0;
    /* q's range: of q's sign, around q, away from zero */
    if (!(q != 0.0 && q_min < q_max && q_min * fp.sign > 0.0 && q_max * fp.sign > 0.0 &&
          q >= q_min && q <= q_max && isfinite(q_min) && isfinite(q_max)))
        return ZENER_BAD_INPUT;
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    fp.escape_factor = ps.escape_factor;
    zener_gsl_handler_off();
    fp.h = zener_hb_alloc(&fp.p, s->H, s->full_basis, zener_hb_samples(s), s->max_steps);
    if (fp.h == NULL)
        return ZENER_NO_MEMORY;
    fp.h->progress = progress;
    const double lo = log(fabs(q_min)), hi = log(fabs(q_max));
    const zener_residual r = {&fold_type, &fp, n + 1, s->tol, s->max_iter,
                              .has_parameter = 1, .parameter = n,
                              .lower = fmin(lo, hi), .upper = fmax(lo, hi)};
    double u0[ZENER_CONTINUE_MAX_DIM + 1];
    memcpy(u0, guess, n * sizeof *u0);
    u0[n] = log(fabs(q));
    u0[n + 1] = log(W);
    const int status = zener_trace(&r, cs, u0, branch, progress);
    zener_hb_free(fp.h);
    return status;
}
