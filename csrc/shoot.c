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
    int periods;           /* 1, or 2: period-2 orbits, F = phi_T(phi_T(y)) - y */
    double y[3];           /* the last evaluated point: the integrator's state at tau = 0, */
    zener_flow_model fm;   /* its model */
    zener_period_map pm;   /* and its map over the periods */
} shooting;

/* first := second after first, the map over both periods (zener_period_map_append),
 * with the harmonics of Omega the mean of the two periods' and z_sum half the difference
 * of theirs (zener_orbit_fill's z_mean: 0 on an orbit of period T, of opposite signs on a
 * period-2 orbit and its shift by T). */
static void period_compose(zener_period_map *first, const zener_period_map *second)
{
    const double z_first = first->stats.z_sum;
    zener_period_map_append(first, second);
    zener_orbit_stats *a = &first->stats;
    a->z_sum = 0.5 * (z_first - second->stats.z_sum);
    for (int k = 0; k < ZENER_N_HARMONICS; k++) {
        a->xa[k] *= 0.5;
        a->xb[k] *= 0.5;
        a->za[k] *= 0.5;
        a->zb[k] *= 0.5;
    }
}

/* sh->pm: the map over sh's periods from y, at sh->fm. */
static int shooting_map(shooting *sh, const double y[3], long *steps)
{
    int rc = zener_flow_period(sh->flow, &sh->fm, sh->s, y, &sh->pm);
    if (rc == ZENER_OK && sh->periods == 2) {
        zener_period_map second;
        rc = zener_flow_period(sh->flow, &sh->fm, sh->s, sh->pm.y, &second);
        period_compose(&sh->pm, &second);
    }
    *steps += sh->pm.steps;
    return rc;
}

static int shooting_evaluate(void *state, const double *u, double *F, double *J, double *norm,
                             long *steps)
{
    shooting *sh = state;
    const double W = exp(u[3]), power[3] = {1.0, W, W * W};
    for (int i = 0; i < 3; i++)
        sh->y[i] = power[i] * u[i];
    zener_flow_model_init(&sh->fm, sh->p, sh->s, W, ZENER_DIM_SENSITIVITY);
    const int rc = shooting_map(sh, sh->y, steps);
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
/* A fold or branch point is a pitchfork when the symmetric orbit at its frequency lies
 * within PITCHFORK_NEAR of it (as zener_flow_residual: the asymmetry near the pitchfork,
 * one step away, is ~1e-2), its M_h's eigenvalue nearest +-1 is nearer -1, and the
 * pitchfork is found within PITCHFORK_LN_OMEGA of it in ln Omega. */
#define PITCHFORK_NEAR 0.2
#define PITCHFORK_LN_OMEGA 0.05
#define PITCHFORK_ITER 20
#define PITCHFORK_TOL 1e-13  /* Newton's last step in ln Omega */
#define PITCHFORK_FD 1e-7    /* finite-difference step, relative to the state's sizes */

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

/* det(M_h + I): zero where M_h has an eigenvalue -1 (smooth, unlike a sorted eigenvalue). */
static double pitchfork_det(const double M_h[9])
{
    double A[9];
    for (int i = 0; i < 9; i++)
        A[i] = M_h[i] + ((i % 4 == 0) ? 1.0 : 0.0);
    return A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
           A[2] * (A[3] * A[7] - A[4] * A[6]);
}

/* The map of a critical point's Newton at (y, ln_W): the half-period map G(y) =
 * -phi_{T/2}(y) (half != 0: pitchforks) or the period map phi_T(y) (period doublings),
 * M_x its Jacobian, re and im M_x's eigenvalues; R = (map(y) - y, det(M_x + I)). */
static int critical_map(shooting *sh, int half, const double y[3], double ln_W, double R[4],
                        zener_period_map *pm, double M_x[9], double re[3], double im[3],
                        long *steps)
{
    const double sign = half ? -1.0 : 1.0;
    zener_flow_model_init(&sh->fm, sh->p, sh->s, exp(ln_W), ZENER_DIM_SENSITIVITY);
    int rc = zener_flow_span(sh->flow, &sh->fm, sh->s, 0, half ? 2 : 1, y, pm);
    *steps += pm->steps;
    if (rc != ZENER_OK)
        return rc;
    for (int i = 0; i < 9; i++)
        M_x[i] = sign * pm->M[i];
    rc = zener_multipliers(sh->flow->eigen, M_x, re, im);
    if (rc != ZENER_OK)
        return rc;
    for (int i = 0; i < 3; i++)
        R[i] = sign * pm->y[i] - y[i];
    R[3] = pitchfork_det(M_x);
    return isfinite(R[3]) ? ZENER_OK : ZENER_GSL_FAILED;
}

/* The critical point from the orbit y at ln Omega *ln_W (both in place): the pitchfork
 * (half != 0) or the period doubling where M_x has an eigenvalue -1, by Newton on
 * map(y) - y = 0, det(M_x + I) = 0 in (y, ln Omega): regular there, and even where the
 * branch is nearly vertical in Omega (a secant in ln Omega is not); the det row's
 * derivatives by forward differences.  pm, re, im: the last iterate's. */
static int critical_locate(shooting *sh, int half, double y[3], double *ln_W,
                           zener_period_map *pm, double re[3], double im[3], long *steps)
{
    const double w_start = *ln_W, sign = half ? -1.0 : 1.0;
    double M_x[9], R[4];
    int rc = critical_map(sh, half, y, *ln_W, R, pm, M_x, re, im, steps);
    for (int it = 0; rc == ZENER_OK; it++) {
        if (it == PITCHFORK_ITER || fabs(*ln_W - w_start) > PITCHFORK_LN_OMEGA)
            return ZENER_NOT_CONVERGED;
        double A[16], d[4];
        const double W = exp(*ln_W);
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++)
                A[4 * i + j] = M_x[3 * i + j] - ((i == j) ? 1.0 : 0.0);
            A[4 * i + 3] = sign * W * pm->dW[i];
        }
        /* the det row: each unknown moved by h in turn */
        zener_period_map pm_h;
        double M_h[9], R_h[4], re_h[3], im_h[3];
        for (int j = 0; j < 4 && rc == ZENER_OK; j++) {
            double y_h[3] = {y[0], y[1], y[2]}, w_h = *ln_W, h;
            if (j < 3) {
                h = PITCHFORK_FD * (sh->fm.scale[j] + fabs(y[j]));
                y_h[j] += h;
            } else {
                h = PITCHFORK_FD;
                w_h += h;
            }
            rc = critical_map(sh, half, y_h, w_h, R_h, &pm_h, M_h, re_h, im_h, steps);
            A[12 + j] = (R_h[3] - R[3]) / h;
        }
        for (int i = 0; i < 4; i++)
            d[i] = -R[i];
        if (rc != ZENER_OK || zener_linear_solve(4, A, d) != ZENER_OK)
            return (rc != ZENER_OK) ? rc : ZENER_GSL_FAILED;
        for (int i = 0; i < 3; i++)
            y[i] += d[i];
        *ln_W += d[3];
        rc = critical_map(sh, half, y, *ln_W, R, pm, M_x, re, im, steps);
        if (rc == ZENER_OK && fabs(d[3]) <= PITCHFORK_TOL)
            return ZENER_OK;
    }
    return rc;
}

/* The special point of kind at critical_locate's result (y, ln Omega w, pm, M_x's
 * eigenvalues re, im): its place, peaks and critical multiplier (the eigenvalue nearest
 * -1) to sp, its unknowns to u (located there). */
static void critical_point(int kind, const double y[3], double w, const zener_period_map *pm,
                           const double re[3], const double im[3], zener_special_point *sp,
                           double *u)
{
    int k = 0;
    for (int i = 1; i < 3; i++)
        if (hypot(re[i] + 1.0, im[i]) < hypot(re[k] + 1.0, im[k]))
            k = i;
    const double W = exp(w);
    sp->kind = kind;
    sp->located = 1;
    sp->Omega = W;
    sp->X = pm->stats.X;
    sp->Z = pm->stats.Z;
    sp->mu_re = re[k];
    sp->mu_im = im[k];
    u[0] = y[0];
    u[1] = y[1] / W;
    u[2] = y[2] / (W * W);
    u[3] = w;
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
    const double y_special[3] = {u[0], W * u[1], W * W * u[2]};
    double y[3] = {y_special[0], y_special[1], y_special[2]}, re[3], im[3], r[3], M_h[9];
    zener_period_map pm;
    zener_flow_model_init(&sh->fm, sh->p, sh->s, W, ZENER_DIM_SENSITIVITY);
    int rc = half_newton(sh, y, &pm, M_h, re, im, steps);
    if (rc != ZENER_OK)
        return rc;
    for (int i = 0; i < 3; i++)
        r[i] = y[i] - y_special[i];
    int nearest = 0;  /* M_h's eigenvalue nearest +-1 */
    for (int i = 1; i < 3; i++)
        if (fmin(hypot(re[i] - 1.0, im[i]), hypot(re[i] + 1.0, im[i])) <
            fmin(hypot(re[nearest] - 1.0, im[nearest]), hypot(re[nearest] + 1.0, im[nearest])))
            nearest = i;
    if (!(zener_flow_residual(r, y, &sh->fm) <= PITCHFORK_NEAR) || im[nearest] != 0.0 ||
        !(re[nearest] < 0.0))
        return ZENER_OK;  /* as found */
    double w = u[3];
    rc = critical_locate(sh, 1, y, &w, &pm, re, im, steps);
    if (rc == ZENER_OK)  /* the half period's peaks: a symmetric orbit's */
        critical_point(ZENER_PITCHFORK, y, w, &pm, re, im, sp, u);
    return rc;
}

static const zener_residual_type shooting_type = {"shooting", shooting_evaluate, shooting_orbit,
                                                  shooting_classify};

/* ---- branch switching ----
 *
 * At a pitchfork the asymmetric pair leaves the symmetric orbit along M_h's eigenvector
 * for -1 (the monodromy's for +1); at a period doubling the period-2 branch leaves along
 * the monodromy's eigenvector for -1, as a branch of F = phi_T(phi_T(y)) - y, whose
 * period-1 orbits are solutions too.  Either is traced from the critical orbit along
 * that vector (zener_trace_from) until it meets another branch. */

/* The first step from the critical orbit at most this (arclength; the trace's own ds
 * after it): the new branch bends away from the critical eigenvector within a few 1e-3
 * (X0 = 1.5's period doubling at 0.48920, where the period-2 branch doubles again 1.5e-4
 * further on); a longer first step landed off it, and the two halves then differed. */
#define SWITCH_DS 1e-3

/* The hook of period-2 shooting: where the branch meets period-1 orbits (the mean of z
 * over the two periods alike: a branch point of F) it meets them at a period doubling,
 * located on the period-1 map. */
static int period2_classify(void *state, double *u, zener_special_point *sp, long *steps)
{
    shooting *sh = state;
    if (sp->kind != ZENER_BRANCH_POINT)
        return ZENER_OK;
    const zener_flow_model fm = sh->fm;
    double w = u[3], W = exp(w), y[3] = {u[0], W * u[1], W * W * u[2]}, re[3], im[3];
    zener_period_map pm;
    const int rc = critical_locate(sh, 0, y, &w, &pm, re, im, steps);
    sh->fm = fm;
    if (rc == ZENER_OK)
        critical_point(ZENER_PERIOD_DOUBLING, y, w, &pm, re, im, sp, u);
    return rc;
}

static const zener_residual_type period2_type = {"shooting_2T", shooting_evaluate, shooting_orbit,
                                                 period2_classify};

/* A unit null vector of the 3 x 3 matrix A of rank 2: the largest cross product of two
 * of its rows.  ZENER_GSL_FAILED if A's rank is below 2 (no direction is singled out). */
static int null_vector(const double A[9], double v[3])
{
    double best = 0.0;
    for (int a = 0; a < 3; a++) {
        const int b = (a + 1) % 3;
        const double *r = &A[3 * a], *q = &A[3 * b];
        const double c[3] = {r[1] * q[2] - r[2] * q[1], r[2] * q[0] - r[0] * q[2],
                             r[0] * q[1] - r[1] * q[0]};
        const double norm = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        if (norm > best) {
            best = norm;
            for (int i = 0; i < 3; i++)
                v[i] = c[i] / norm;
        }
    }
    return (best > 0.0 && isfinite(best)) ? ZENER_OK : ZENER_GSL_FAILED;
}

int zener_continue_switch(const zener_params *p, const zener_periodic_settings *s,
                          const zener_continuation_settings *cs, int kind, double Omega,
                          const double *y0, int side, zener_branch *branch,
                          zener_progress *progress)
{
    if (zener_branch_open(cs, branch) != ZENER_OK || zener_params_check(p) != ZENER_OK ||
        zener_periodic_settings_check(s) != ZENER_OK ||
        !(kind == ZENER_PITCHFORK || kind == ZENER_PERIOD_DOUBLING) ||
        !(side == 1 || side == -1) ||
        !(zener_omega_check(Omega) && Omega >= cs->Omega_min && Omega <= cs->Omega_max) ||
        y0 == NULL || !(isfinite(y0[0]) && isfinite(y0[1]) && isfinite(y0[2])))
        return ZENER_BAD_INPUT;
    zener_gsl_handler_off();
    zener_flow *f = zener_flow_alloc(s, ZENER_DIM_SENSITIVITY);
    if (f == NULL)
        return ZENER_NO_MEMORY;
    f->progress = progress;
    shooting sh = {.flow = f, .p = p, .s = s, .periods = 1};
    const int half = (kind == ZENER_PITCHFORK);
    double y[3], w = log(Omega), R[4], M_x[9], re[3], im[3];
    zener_period_map pm;
    long steps = 0;
    zener_flow_model_init(&sh.fm, p, s, Omega, ZENER_DIM_SENSITIVITY);
    zener_initial_state(&sh.fm.m, y0, p->X0, y);
    /* the critical orbit, then the vector along which the new branch leaves it */
    int status = half ? half_newton(&sh, y, &pm, M_x, re, im, &steps) : ZENER_OK;
    if (status == ZENER_OK)
        status = critical_locate(&sh, half, y, &w, &pm, re, im, &steps);
    if (status == ZENER_OK)
        status = critical_map(&sh, half, y, w, R, &pm, M_x, re, im, &steps);
    if (status == ZENER_OK && !(w >= log(cs->Omega_min) && w <= log(cs->Omega_max)))
        status = ZENER_NOT_CONVERGED;
    double phi[3] = {0.0, 0.0, 0.0};
    if (status == ZENER_OK) {
        for (int i = 0; i < 9; i += 4)
            M_x[i] += 1.0;
        status = null_vector(M_x, phi);
    }
    if (status == ZENER_OK) {
        const double W = exp(w);
        const double u0[4] = {y[0], y[1] / W, y[2] / (W * W), w};
        double v[4] = {phi[0], phi[1] / W, phi[2] / (W * W), 0.0};
        const double step =
            side * fmin(cs->ds, SWITCH_DS) / sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        for (int i = 0; i < 3; i++)  /* a short first step: see SWITCH_DS */
            v[i] *= step;
        sh.periods = half ? 1 : 2;
        const zener_residual r = {half ? &shooting_type : &period2_type, &sh, 3, s->tol,
                                  s->max_iter, .has_parameter = 0, .stop_at_crossing = 1};
        /* the pair as zener_continue's branches, by multiple shooting where |mu| is large;
         * the period-2 branch by single shooting over 2T */
        status = half ? zener_multishoot_continue(f, &r, p, s, cs, u0, v, branch, progress)
                      : zener_trace_from(&r, cs, u0, v, branch, progress);
    }
    zener_flow_free(f);
    return status;
}

int zener_orbit_image(const zener_params *p, const zener_periodic_settings *s, int kind, size_t n,
                      const double *Omega, const double *y0, double *out)
{
    if (zener_params_check(p) != ZENER_OK || zener_periodic_settings_check(s) != ZENER_OK ||
        !(kind == ZENER_PITCHFORK || kind == ZENER_PERIOD_DOUBLING) ||
        (n > 0 && (Omega == NULL || y0 == NULL || out == NULL)))
        return ZENER_BAD_INPUT;
    zener_gsl_handler_off();
    zener_flow *f = zener_flow_alloc(s, ZENER_DIM_MONODROMY);
    if (f == NULL)
        return ZENER_NO_MEMORY;
    const int half = (kind == ZENER_PITCHFORK);
    int status = ZENER_OK;
    for (size_t k = 0; k < n; k++) {
        const double *start = &y0[3 * k];
        double *image = &out[3 * k];
        image[0] = image[1] = image[2] = NAN;
        if (!(zener_omega_check(Omega[k]) && isfinite(start[0]) && isfinite(start[1]) &&
              isfinite(start[2]))) {
            status = (status == ZENER_OK) ? ZENER_BAD_INPUT : status;
            continue;
        }
        zener_flow_model fm;
        zener_flow_model_init(&fm, p, s, Omega[k], ZENER_DIM_MONODROMY);
        double y[3];
        zener_period_map pm;
        zener_initial_state(&fm.m, start, p->X0, y);
        const int rc = zener_flow_span(f, &fm, s, 0, half ? 2 : 1, y, &pm);
        if (rc != ZENER_OK) {
            status = (status == ZENER_OK) ? rc : status;
            continue;
        }
        for (int i = 0; i < 3; i++)
            y[i] = half ? -pm.y[i] : pm.y[i];
        zener_length_state(&fm.m, y, p->X0, image);
    }
    zener_flow_free(f);
    return status;
}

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
    const int status = zener_multishoot_continue(f, &r, p, s, cs, u0, NULL, branch, progress);
    zener_flow_free(f);
    return status;
}
