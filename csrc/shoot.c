/* shoot.c: periodic orbits of eq. 18 by Newton shooting on the period map,
 * and shooting as a residual of the continuation driver (zener_continue). */
#include <math.h>
#include <string.h>

#include "continue.h"
#include "flow.h"
#include "multishoot.h"

static int shoot(zener_flow *f, const zener_params *p, const zener_periodic_settings *s,
                 double Omega, const double *y0, zener_orbit *out)
{
    zener_orbit_clear(out, Omega, ZENER_BAD_INPUT);
    if (!zener_omega_check(Omega) || y0 == NULL ||
        !(isfinite(y0[0]) && isfinite(y0[1]) && isfinite(y0[2])))
        return ZENER_BAD_INPUT;
    zener_flow_model fm;
    zener_flow_model_init(&fm, p, s, Omega, ZENER_DIM_MONODROMY);
    double y[3], y_base[3], dy[3] = {0.0, 0.0, 0.0};
    zener_initial_state(&fm.m, y0, p->X0, y);
    memcpy(y_base, y, sizeof y);

    /* Newton with backtracking: a step whose trial orbit escapes, fails or
     * raises the residual is halved (up to max_halvings times running) */
    zener_period_map pm;
    int status = ZENER_NOT_CONVERGED, mapped = 0, halvings = 0, stalled = 0;
    double base_residual = INFINITY;  /* at y_base, the last accepted iterate */
    double lowest = INFINITY;         /* the lowest accepted residual */
    while (out->iterations < s->max_iter) {
        out->iterations++;
        const int rc = zener_flow_period(f, &fm, s, y, &pm);
        out->steps += pm.steps;
        mapped = (rc == ZENER_OK);
        if (rc == ZENER_CANCELLED) {
            status = rc;
            break;
        }
        double r[3], A[9], residual = INFINITY;
        if (mapped) {
            for (int i = 0; i < 3; i++)
                r[i] = pm.y[i] - y[i];
            residual = zener_flow_residual(r, y, &fm);
            out->residual = residual;
        }
        if (mapped && residual <= s->tol) {
            status = ZENER_OK;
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
        stalled = (residual < lowest) ? 0 : stalled + 1;  /* accepted steps, halvings apart */
        lowest = fmin(lowest, residual);
        if (out->iterations == s->max_iter || stalled >= ZENER_NEWTON_STALL)
            break;
        /* Newton: (M - I) dy = -r */
        for (int i = 0; i < 9; i++)
            A[i] = pm.M[i] - ((i % 4 == 0) ? 1.0 : 0.0);
        for (int i = 0; i < 3; i++)
            dy[i] = -r[i];
        if (zener_linear_solve(3, A, dy) != ZENER_OK) {
            status = ZENER_GSL_FAILED;
            break;
        }
        memcpy(y_base, y, sizeof y);
        for (int i = 0; i < 3; i++)
            y[i] += dy[i];
    }
    if (mapped && (status == ZENER_OK || status == ZENER_NOT_CONVERGED) &&
        zener_orbit_fill(f, &fm, p->X0, y, &pm, out) != ZENER_OK)
        status = ZENER_GSL_FAILED;
    out->status = status;
    return status;
}

int zener_shoot(const zener_params *p, const zener_periodic_settings *s, double Omega,
                const double *y0, zener_orbit *out)
{
    if (out == NULL)
        return ZENER_BAD_INPUT;
    if (zener_params_check(p) != ZENER_OK || zener_periodic_settings_check(s) != ZENER_OK) {
        zener_orbit_clear(out, Omega, ZENER_BAD_INPUT);
        return ZENER_BAD_INPUT;
    }
    zener_gsl_handler_off();
    zener_flow *f = zener_flow_alloc(s, ZENER_DIM_MONODROMY);
    if (f == NULL) {
        zener_orbit_clear(out, Omega, ZENER_NO_MEMORY);
        return ZENER_NO_MEMORY;
    }
    const int status = shoot(f, p, s, Omega, y0, out);
    zener_flow_free(f);
    return status;
}

int zener_shoot_many(const zener_params *p, const zener_periodic_settings *s, size_t n,
                     const double *Omega, const double *y0, zener_orbit *out,
                     zener_progress *progress)
{
    if (out == NULL)
        return ZENER_BAD_INPUT;
    int status = ZENER_OK;
    if (zener_params_check(p) != ZENER_OK || zener_periodic_settings_check(s) != ZENER_OK ||
        (n > 0 && (Omega == NULL || y0 == NULL)))
        status = ZENER_BAD_INPUT;
    zener_gsl_handler_off();
    zener_flow *f = (status == ZENER_OK) ? zener_flow_alloc(s, ZENER_DIM_MONODROMY) : NULL;
    if (status == ZENER_OK && f == NULL)
        status = ZENER_NO_MEMORY;
    if (f != NULL)
        f->progress = progress;
    for (size_t i = 0; i < n; i++) {
        if (status == ZENER_OK && zener_cancelled(progress))
            status = ZENER_CANCELLED;
        if (status != ZENER_OK)
            zener_orbit_clear(&out[i], (Omega != NULL) ? Omega[i] : NAN, status);
        else if (shoot(f, p, s, Omega[i], &y0[3 * i], &out[i]) == ZENER_CANCELLED)
            status = ZENER_CANCELLED;
        zener_progress_advance(progress);
    }
    zener_flow_free(f);
    return status;
}

/* ---- shooting as a residual of the continuation driver ----
 *
 * The unknowns are u = (y0_0, y0_1 / Omega, y0_2 / Omega^2, ln Omega): for a
 * near-harmonic orbit the first three are all of the size of its amplitude,
 * so the arclength follows the amplitude and the frequency alike.  With
 * y = D(Omega)^-1 u_012 = (u_0, Omega u_1, Omega^2 u_2), the extended map is
 * F(u) = phi_T(y) - y and its Jacobian (3 x 4, row-major) is
 *   dF/du_j     = (M - I)_j Omega^j,
 *   dF/dln Omega = Omega dphi_T/dOmega + (M - I) (0, y_1, 2 y_2). */
typedef struct {
    zener_flow *flow;
    const zener_params *p;
    const zener_periodic_settings *s;
    double y[3];           /* the last evaluated point: the integrator's state at tau = 0, */
    zener_flow_model fm;   /* its model */
    zener_period_map pm;   /* and its period map */
} shooting;

static int shooting_evaluate(void *state, const double *u, double *F, double *J, double *norm,
                             long *steps)
{
    shooting *sh = state;
    const double W = exp(u[3]), power[3] = {1.0, W, W * W};
    for (int i = 0; i < 3; i++)
        sh->y[i] = power[i] * u[i];
    zener_flow_model_init(&sh->fm, sh->p, sh->s, W, ZENER_DIM_SENSITIVITY);
    const int rc = zener_flow_period(sh->flow, &sh->fm, sh->s, sh->y, &sh->pm);
    *steps += sh->pm.steps;
    if (rc != ZENER_OK)
        return rc;
    const double dy_dlnW[3] = {0.0, sh->y[1], 2.0 * sh->y[2]};
    for (int i = 0; i < 3; i++) {
        F[i] = sh->pm.y[i] - sh->y[i];
        J[4 * i + 3] = W * sh->pm.dW[i];
        for (int j = 0; j < 3; j++) {
            const double A = sh->pm.M[3 * i + j] - (i == j ? 1.0 : 0.0);
            J[4 * i + j] = A * power[j];
            J[4 * i + 3] += A * dy_dlnW[j];
        }
    }
    *norm = zener_flow_residual(F, sh->y, &sh->fm);
    return ZENER_OK;
}

static int shooting_orbit(void *state, zener_orbit *out)
{
    shooting *sh = state;
    zener_orbit_clear(out, sh->fm.m.Omega, ZENER_OK);
    return zener_orbit_fill(sh->flow, &sh->fm, sh->p->X0, sh->y, &sh->pm, out);
}

/* ---- symmetry-breaking pitchforks ----
 *
 * Eq. 18 under x0 = cos(Omega tau) is symmetric under (z, tau) -> (-z, tau + T/2): a
 * symmetric orbit is a fixed point of the half-period map G(y) = -phi_{T/2}(y), whose
 * Jacobian M_h squares to the monodromy.  A multiplier +1 of the monodromy is M_h's +1
 * (a fold) or M_h's -1 (a pitchfork: the symmetric branch goes on, an asymmetric pair
 * branches off, and the tangent, walking onto it, turns there as at a fold).  Newton on
 * G(y) = y is regular at the pitchfork (M_h - I is not singular there). */
#define HALF_NEWTON_ITER 20
#define HALF_NEWTON_TOL 1e-11
/* A fold is a pitchfork when the symmetric orbit at its frequency lies within this of it
 * (as zener_flow_residual: the asymmetry near the pitchfork, one step away, is ~1e-2), its
 * M_h's eigenvalue nearest +-1 is nearer -1, and the zero of that eigenvalue + 1 is found
 * within PITCHFORK_LN_OMEGA of the fold in ln Omega. */
#define PITCHFORK_NEAR 0.2
#define PITCHFORK_LN_OMEGA 0.05
#define PITCHFORK_ITER 40
#define PITCHFORK_TOL 1e-12

/* The symmetric orbit at fm's frequency from y (in place) by Newton on G(y) = y; pm, M_h
 * and its eigenvalues those of the last iterate.  ZENER_OK when converged. */
static int half_newton(shooting *sh, double y[3], zener_period_map *pm, double M_h[9],
                       double re[3], double im[3], long *steps)
{
    for (int it = 0; it < HALF_NEWTON_ITER; it++) {
        double residual, A[9], dy[3];
        const int rc = zener_flow_half_map(sh->flow, &sh->fm, sh->s, y, pm, &residual, M_h, re, im);
        *steps += pm->steps;
        if (rc != ZENER_OK)
            return rc;
        if (residual <= HALF_NEWTON_TOL)
            return ZENER_OK;
        /* G(y + dy) - (y + dy) = 0: (M_h - I) dy = phi_{T/2}(y) + y */
        for (int i = 0; i < 9; i++)
            A[i] = M_h[i] - ((i % 4 == 0) ? 1.0 : 0.0);
        for (int i = 0; i < 3; i++)
            dy[i] = pm->y[i] + y[i];
        if (zener_linear_solve(3, A, dy) != ZENER_OK)
            return ZENER_GSL_FAILED;
        for (int i = 0; i < 3; i++)
            y[i] += dy[i];
    }
    return ZENER_NOT_CONVERGED;
}

/* M_h's real eigenvalue nearest -1 plus 1 (its index in *k), at the symmetric orbit at
 * Omega = exp(ln_W) from y (in place). */
static int pitchfork_test(shooting *sh, double ln_W, double y[3], zener_period_map *pm,
                          double re[3], double im[3], int *k, double *g, long *steps)
{
    double M_h[9];
    zener_flow_model_init(&sh->fm, sh->p, sh->s, exp(ln_W), ZENER_DIM_SENSITIVITY);
    const int rc = half_newton(sh, y, pm, M_h, re, im, steps);
    if (rc != ZENER_OK)
        return rc;
    *k = 0;
    for (int i = 1; i < 3; i++)
        if (hypot(re[i] + 1.0, im[i]) < hypot(re[*k] + 1.0, im[*k]))
            *k = i;
    *g = re[*k] + 1.0;
    return (im[*k] == 0.0) ? ZENER_OK : ZENER_NOT_CONVERGED;
}

static int shooting_classify_at(shooting *sh, double *u, zener_special_point *sp, long *steps);

/* The hook: sh's last evaluated model is kept (the driver's next orbit() reads it). */
static int shooting_classify(void *state, double *u, zener_special_point *sp, long *steps)
{
    shooting *sh = state;
    const zener_flow_model fm = sh->fm;
    const int rc = shooting_classify_at(sh, u, sp, steps);
    sh->fm = fm;
    return rc;
}

static int shooting_classify_at(shooting *sh, double *u, zener_special_point *sp, long *steps)
{
    const double W = exp(u[3]);
    const double y_fold[3] = {u[0], W * u[1], W * W * u[2]};
    double y[3] = {y_fold[0], y_fold[1], y_fold[2]}, re[3], im[3], r[3];
    zener_period_map pm;
    int k;
    double g;
    int rc = pitchfork_test(sh, u[3], y, &pm, re, im, &k, &g, steps);
    if (rc != ZENER_OK)
        return rc;
    for (int i = 0; i < 3; i++)
        r[i] = y[i] - y_fold[i];
    int nearest = 0;  /* M_h's eigenvalue nearest +-1 */
    for (int i = 1; i < 3; i++)
        if (fmin(hypot(re[i] - 1.0, im[i]), hypot(re[i] + 1.0, im[i])) <
            fmin(hypot(re[nearest] - 1.0, im[nearest]), hypot(re[nearest] + 1.0, im[nearest])))
            nearest = i;
    if (!(zener_flow_residual(r, y, &sh->fm) <= PITCHFORK_NEAR) || nearest != k ||
        !(hypot(re[k] + 1.0, im[k]) < hypot(re[k] - 1.0, im[k])))
        return ZENER_OK;  /* a fold */
    /* secant in ln Omega on g, each point's symmetric orbit from the last one's */
    double w0 = u[3], g0 = g, w1 = u[3] + 1e-4, g1, y1[3];
    memcpy(y1, y, sizeof y);
    rc = pitchfork_test(sh, w1, y1, &pm, re, im, &k, &g1, steps);
    for (int it = 0; rc == ZENER_OK && fabs(g1) > PITCHFORK_TOL; it++) {
        if (it == PITCHFORK_ITER || g1 == g0 || fabs(w1 - u[3]) > PITCHFORK_LN_OMEGA)
            return ZENER_NOT_CONVERGED;
        const double w2 = w1 - g1 * (w1 - w0) / (g1 - g0);
        w0 = w1;
        g0 = g1;
        w1 = w2;
        rc = pitchfork_test(sh, w1, y1, &pm, re, im, &k, &g1, steps);
    }
    if (rc != ZENER_OK || fabs(w1 - u[3]) > PITCHFORK_LN_OMEGA)
        return rc;
    const double W1 = exp(w1);
    sp->kind = ZENER_PITCHFORK;
    sp->located = 1;
    sp->Omega = W1;
    sp->X = pm.stats.X;  /* over half the period: a symmetric orbit's peaks */
    sp->Z = pm.stats.Z;
    sp->mu_re = re[k];
    sp->mu_im = im[k];
    u[0] = y1[0];
    u[1] = y1[1] / W1;
    u[2] = y1[2] / (W1 * W1);
    u[3] = w1;
    return ZENER_OK;
}

static const zener_residual_type shooting_type = {"shooting", shooting_evaluate, shooting_orbit,
                                                  shooting_classify};

int zener_half_period(const zener_params *p, const zener_periodic_settings *s, double Omega,
                      const double *y0, double *residual, double *M_h, double *mu_re,
                      double *mu_im)
{
    if (zener_params_check(p) != ZENER_OK || zener_periodic_settings_check(s) != ZENER_OK ||
        !zener_omega_check(Omega) || y0 == NULL || residual == NULL || mu_re == NULL ||
        mu_im == NULL || !(isfinite(y0[0]) && isfinite(y0[1]) && isfinite(y0[2])))
        return ZENER_BAD_INPUT;
    zener_gsl_handler_off();
    zener_flow *f = zener_flow_alloc(s, ZENER_DIM_MONODROMY);
    if (f == NULL)
        return ZENER_NO_MEMORY;
    zener_flow_model fm;
    zener_flow_model_init(&fm, p, s, Omega, ZENER_DIM_MONODROMY);
    double y[3], A[9];
    zener_period_map pm;
    zener_initial_state(&fm.m, y0, p->X0, y);
    const int status = zener_flow_half_map(f, &fm, s, y, &pm, residual, (M_h != NULL) ? M_h : A,
                                           mu_re, mu_im);
    zener_flow_free(f);
    return status;
}

int zener_continue(const zener_params *p, const zener_periodic_settings *s,
                   const zener_continuation_settings *cs, double Omega, const double *y0,
                   zener_branch *branch, zener_progress *progress)
{
    if (zener_branch_open(cs, branch) != ZENER_OK || zener_params_check(p) != ZENER_OK ||
        zener_periodic_settings_check(s) != ZENER_OK ||
        !(zener_omega_check(Omega) && Omega >= cs->Omega_min && Omega <= cs->Omega_max) ||
        y0 == NULL ||
        !(isfinite(y0[0]) && isfinite(y0[1]) && isfinite(y0[2])))
        return ZENER_BAD_INPUT;
    zener_gsl_handler_off();
    zener_flow *f = zener_flow_alloc(s, ZENER_DIM_SENSITIVITY);
    if (f == NULL)
        return ZENER_NO_MEMORY;
    f->progress = progress;
    shooting sh = {.flow = f, .p = p, .s = s};
    const zener_residual r = {&shooting_type, &sh, 3, s->tol, s->max_iter, .has_parameter = 0};
    /* the first point's unknowns from (Omega, y0) */
    zener_model m;
    zener_model_init(&m, p, Omega, s->coordinates, s->escape_factor);
    double u0[4];
    zener_initial_state(&m, y0, p->X0, u0);
    u0[1] /= Omega;
    u0[2] /= Omega * Omega;
    u0[3] = log(Omega);
    const int status = zener_multishoot_continue(f, &r, p, s, cs, u0, branch, progress);
    zener_flow_free(f);
    return status;
}
