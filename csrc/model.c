/* model.c: eq. 18's right-hand side, the initial state, the escape and cancel
 * tests, the GSL workspace and error handler, input checks, the stepper table, and
 * the names and messages. */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_permutation.h>

#include "model.h"

/* The stepper table: one row per stepper, in the order of enum zener_method (as GSL's
 * step types and SciPy's METHODS).  The names, zener_stepper's dispatch, the explicit
 * test, the order and the fuzzers all read it; a new stepper is one row here and its
 * value in enum zener_method.  GSL's step types are pointer variables, not constants,
 * hence the address of each. */
typedef struct {
    const char *name;
    const gsl_odeiv2_step_type *const *type;
    int explicit_rk;     /* explicit one-step Runge-Kutta: no Jacobian, no driver */
    int needs_jacobian;  /* reads the analytic Jacobian of eq. 18 and its df/dt */
    int order;           /* of the solution it carries on (variable order: the highest) */
} stepper_row;

static const stepper_row STEPPERS[] = {
    [ZENER_RKF45] = {"rkf45", &gsl_odeiv2_step_rkf45, 1, 0, 5},
    [ZENER_RKCK] = {"rkck", &gsl_odeiv2_step_rkck, 1, 0, 5},
    [ZENER_RK8PD] = {"rk8pd", &gsl_odeiv2_step_rk8pd, 1, 0, 8},
    [ZENER_RK4] = {"rk4", &gsl_odeiv2_step_rk4, 1, 0, 4},
    [ZENER_RK2] = {"rk2", &gsl_odeiv2_step_rk2, 1, 0, 2},
    [ZENER_RK4IMP] = {"rk4imp", &gsl_odeiv2_step_rk4imp, 0, 1, 4},
    [ZENER_BSIMP] = {"bsimp", &gsl_odeiv2_step_bsimp, 0, 1, 12},
    [ZENER_MSADAMS] = {"msadams", &gsl_odeiv2_step_msadams, 0, 0, 12},  /* functional iteration */
    [ZENER_MSBDF] = {"msbdf", &gsl_odeiv2_step_msbdf, 0, 1, 5},
    [ZENER_DOP853] = {"dop853", &zener_step_dop853, 1, 0, 8},
};
#define N_STEPPERS ((int)(sizeof STEPPERS / sizeof STEPPERS[0]))
_Static_assert(N_STEPPERS == ZENER_STEPPERS, "a row for every stepper of enum zener_method");
/* "auto" is named too, after the steppers (Python reads the names 0, 1, ... until NULL) */
static const char AUTO_NAME[] = "auto";

/* method="auto": stiff where alpha / max(Omega, 1) exceeds this (zener_method_for) */
#define AUTO_STIFFNESS 100.0

static const char *const COORDINATE_NAMES[] = {"absolute", "relative"};
#define N_COORDINATES ((int)(sizeof COORDINATE_NAMES / sizeof COORDINATE_NAMES[0]))

static const char *const STATUS_NAMES[] = {"ok",        "escaped",   "max_steps",
                                           "failed",    "bad_input", "cancelled",
                                           "no_memory", "not_converged", "full",
                                           "unresolved"};
#define N_STATUSES ((int)(sizeof STATUS_NAMES / sizeof STATUS_NAMES[0]))
_Static_assert(N_STATUSES == ZENER_UNRESOLVED + 1, "a name for every enum zener_status");

/* What each status means and what to try, for users: the Python binding shows these
 * (summary(), the CLI), so settings go by their Python names. */
static const char *const STATUS_MESSAGES[] = {
    /* ok */
    "done: integrated to t_end, Newton converged, or the branch traced to the end of its range",
    /* escaped */
    "the response passed the escape bound beyond the softening barrier (gamma < 0), or became "
    "non-finite: the mass was thrown over the barrier, which is physics, not an error; a larger "
    "escape_factor only follows it further",
    /* max_steps */
    "the step budget ran out before t_end (shooting: within one period): raise max_steps, or "
    "use method=\"auto\" (an implicit stepper where the damper is stiff)",
    /* failed */
    "a GSL stepper, controller or eigensolver returned an error, a Newton or tangent matrix "
    "was singular, or an orbit's Floquet multiplier or peak is beyond double range (an orbit "
    "so unstable that its stability cannot be given): try another method or a tighter rtol "
    "and atol; for an orbit, another guess",
    /* bad_input */
    "a parameter, setting or argument is out of range (in a sequential sweep also a window too "
    "short to measure at the continued start time): check the values against their bounds",
    /* cancelled */
    "cancelled (an interrupt, or the cancel flag) before the work finished: run it again",
    /* no_memory */
    "a GSL workspace could not be allocated: free memory, or use fewer threads or a smaller H",
    /* not_converged */
    "Newton did not converge in max_iter iterations, or stalled (its residual stopped "
    "decreasing: tol below what the problem can reach) (continuation: the step fell below "
    "ds_min, or the start lies outside the range): raise max_iter, loosen tol, or start nearer",
    /* full */
    "the branch filled its max_points before leaving the range: raise max_points, or narrow "
    "the range",
    /* unresolved */
    "integrated to t_end, but the peak X is below 100 atol, so the step control does not "
    "resolve it: lower atol",
};
_Static_assert(sizeof STATUS_MESSAGES / sizeof STATUS_MESSAGES[0] == N_STATUSES,
               "a message for every enum zener_status");

/* See zener_tolerance_max in zener.h. */
#define TOLERANCE_MAX 1e-2
/* See zener_newton_tol_min and zener_newton_max_iter in zener.h. */
#define NEWTON_TOL_MIN 1e-15
#define NEWTON_MAX_ITER 1000
/* See zener_window_check in zener.h: the window spans at least this many units
 * in the last place of its end time, so that each of its halves holds hundreds
 * of representable times (a step needs one). */
#define WINDOW_MIN_ULPS 1024.0

void zener_settings_default(zener_settings *s)
{
    s->t_end = 600.0;
    s->window = 0.1;
    s->method = ZENER_RKF45;
    s->rtol = 1e-8;
    s->atol = 1e-12;
    s->h0 = 0.0;
    s->max_steps = 20000000;
    s->escape_factor = 2.0;
    s->coordinates = ZENER_ABSOLUTE;
    s->settle_tol = 0.0;
}

int zener_params_check(const zener_params *p)
{
    if (p == NULL)
        return ZENER_BAD_INPUT;
    if (!(isfinite(p->N) && p->N > 0.0) || !(isfinite(p->xi0) && p->xi0 > 0.0) ||
        !isfinite(p->gamma) || !(isfinite(p->X0) && p->X0 > 0.0))
        return ZENER_BAD_INPUT;
    return ZENER_OK;
}

double zener_tolerance_max(void)
{
    return TOLERANCE_MAX;
}

double zener_newton_tol_min(void)
{
    return NEWTON_TOL_MIN;
}

int zener_newton_max_iter(void)
{
    return NEWTON_MAX_ITER;
}

int zener_newton_budget_check(double tol, int max_iter)
{
    return isfinite(tol) && tol >= NEWTON_TOL_MIN && max_iter >= 1 &&
           max_iter <= NEWTON_MAX_ITER;
}

/* The checks zener_settings and zener_periodic_settings share: 1 if all hold. */
static int integration_valid(int method, double rtol, double atol, double escape_factor,
                             int coordinates)
{
    return zener_method_name(method) != NULL && rtol > 0.0 && rtol <= TOLERANCE_MAX &&
           atol > 0.0 && atol <= TOLERANCE_MAX && isfinite(escape_factor) &&
           escape_factor > 1.0 && zener_coordinates_name(coordinates) != NULL;
}

int zener_window_resolvable(double t0, double t_end, double window)
{
    const double t_window = t0 + t_end * (1.0 - window), t_stop = t0 + t_end;
    const double t_mid = 0.5 * (t_window + t_stop);
    return t_window < t_mid && t_mid < t_stop &&
           t_stop - t_window >= WINDOW_MIN_ULPS * (nextafter(t_stop, INFINITY) - t_stop);
}

int zener_window_check(double t_end, double window)
{
    return isfinite(t_end) && t_end > 0.0 && isfinite(window) && window > 0.0 && window <= 1.0 &&
           zener_window_resolvable(0.0, t_end, window);
}

int zener_settings_check(const zener_settings *s)
{
    if (s == NULL)
        return ZENER_BAD_INPUT;
    if (!zener_window_check(s->t_end, s->window) ||
        !integration_valid(s->method, s->rtol, s->atol, s->escape_factor, s->coordinates) ||
        !(isfinite(s->h0) && s->h0 >= 0.0) || s->max_steps <= 0 ||
        !(isfinite(s->settle_tol) && s->settle_tol >= 0.0))
        return ZENER_BAD_INPUT;
    return ZENER_OK;
}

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
        return ZENER_BAD_INPUT;
    if (!integration_valid(s->method, s->rtol, s->atol, s->escape_factor, s->coordinates) ||
        !zener_method_explicit(s->method) ||  /* the variational flow has no Jacobian */
        !zener_newton_budget_check(s->tol, s->max_iter) || s->max_halvings < 0 ||
        s->steps_per_period < 8 || s->max_steps <= 0)
        return ZENER_BAD_INPUT;
    return ZENER_OK;
}

/* The row of a stepper, NULL for ZENER_AUTO and unknown codes. */
static const stepper_row *stepper(int method)
{
    return (method >= 0 && method < N_STEPPERS) ? &STEPPERS[method] : NULL;
}

int zener_method_from_name(const char *name)
{
    if (name == NULL)
        return -1;
    for (int i = 0; i <= ZENER_AUTO; i++)
        if (strcmp(name, zener_method_name(i)) == 0)
            return i;
    return -1;
}

const char *zener_method_name(int method)
{
    const stepper_row *row = stepper(method);
    return (row != NULL) ? row->name : (method == ZENER_AUTO) ? AUTO_NAME : NULL;
}

int zener_method_explicit(int method)
{
    const stepper_row *row = stepper(method);
    return row != NULL && row->explicit_rk;
}

int zener_method_needs_jacobian(int method)
{
    const stepper_row *row = stepper(method);
    return row != NULL && row->needs_jacobian;
}

int zener_method_order(int method)
{
    const stepper_row *row = stepper(method);
    return (row != NULL) ? row->order : 0;
}

double zener_auto_stiffness(void)
{
    return AUTO_STIFFNESS;
}

int zener_method_for(const zener_params *p, const zener_settings *s, double Omega)
{
    if (zener_params_check(p) != ZENER_OK || zener_settings_check(s) != ZENER_OK)
        return -1;
    if (s->method != ZENER_AUTO)
        return s->method;
    const double alpha = p->N / (2.0 * p->xi0);
    return (alpha / fmax(Omega, 1.0) > AUTO_STIFFNESS) ? ZENER_BSIMP : ZENER_RK8PD;
}

/* See zener_omega_max in zener.h. */
#define OMEGA_MAX 1e8

double zener_omega_max(void)
{
    return OMEGA_MAX;
}

int zener_omega_check(double Omega)
{
    return isfinite(Omega) && Omega > 0.0 && Omega <= OMEGA_MAX;
}

const char *zener_coordinates_name(int coordinates)
{
    return (coordinates >= 0 && coordinates < N_COORDINATES) ? COORDINATE_NAMES[coordinates] : NULL;
}

const char *zener_status_name(int status)
{
    return (status >= 0 && status < N_STATUSES) ? STATUS_NAMES[status] : "unknown";
}

const char *zener_status_message(int status)
{
    return (status >= 0 && status < N_STATUSES) ? STATUS_MESSAGES[status] : "unknown";
}

const gsl_odeiv2_step_type *zener_stepper(int method)
{
    const stepper_row *row = stepper(method);
    return (row != NULL) ? *row->type : NULL;
}

void zener_model_init(zener_model *m, const zener_params *p, double Omega, int coordinates,
                      double escape_factor)
{
    m->alpha = p->N / (2.0 * p->xi0);
    m->N = p->N;
    m->g = p->gamma * p->X0 * p->X0;  /* the cubic coefficient once lengths are in units of X0 */
    m->Omega = Omega;
    m->coordinates = coordinates;
    m->escape_bound = (m->g < 0.0) ? escape_factor * sqrt((p->N + 1.0) / (-m->g)) : INFINITY;
    m->cells_per_time = 4.0 * Omega / M_PI;
    m->cell[0] = m->cell[1] = NAN;  /* no cell yet */
    m->newer = 0;
}

/* Eq. 18 as a first-order system in either coordinate choice. */
static int rhs(double t, const double y[], double f[], void *data)
{
    zener_model *m = data;
    const int absolute = (m->coordinates == ZENER_ABSOLUTE);
    double c, s;
    zener_forcing(m, t, &c, &s);
    const double z = absolute ? y[0] - c : y[0];
    f[0] = y[1];
    f[1] = y[2];
    f[2] = zener_jerk(m, y, c, s, absolute ? m->g * z * z : m->g * (z * z));
    return GSL_SUCCESS;
}

/* Its Jacobian (row-major) and df/dt, for the implicit and multistep steppers: the
 * last row from zener_jerk_gradient at (z, z'); df/dt from the forcing alone. */
static int jacobian(double t, const double y[], double *dfdy, double dfdt[], void *data)
{
    zener_model *m = data;
    const double a = m->alpha, W = m->Omega, g = m->g;
    double c, s, j[3];
    zener_forcing(m, t, &c, &s);
    const int absolute = (m->coordinates == ZENER_ABSOLUTE);
    const double z = absolute ? y[0] - c : y[0], dz = absolute ? y[1] + W * s : y[1];
    zener_jerk_gradient(m, z, dz, j);
    static const double first_rows[6] = {0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
    memcpy(dfdy, first_rows, sizeof first_rows);
    memcpy(dfdy + 6, j, sizeof j);
    dfdt[0] = dfdt[1] = 0.0;
    if (absolute) {
        /* z = x - cos(W t), z' = x' + W sin(W t): dz/dt = W s, dz'/dt = W^2 c */
        dfdt[2] = -g * (2.0 * z * W * s * (3.0 * dz + a * z) +
                        z * z * (3.0 * W * W * c + a * W * s)) -
                  a * W * s - (m->N + 1.0) * W * W * c;
    } else {
        dfdt[2] = -W * W * W * (a * s + W * c);  /* of W^2 (alpha cos(W t) - W sin(W t)) */
    }
    return GSL_SUCCESS;
}

double zener_model_jerk(zener_model *m, double t, const double y[3])
{
    const int absolute = (m->coordinates == ZENER_ABSOLUTE);
    double c, s;
    zener_forcing(m, t, &c, &s);
    const double z = absolute ? y[0] - c : y[0];
    return zener_jerk(m, y, c, s, absolute ? m->g * z * z : m->g * (z * z));
}

gsl_odeiv2_system zener_model_system(zener_model *m)
{
    gsl_odeiv2_system sys = {rhs, jacobian, 3, m};
    return sys;
}

void zener_initial_state(const zener_model *m, const double *y0_length, double X0, double y[3])
{
    const double W2 = m->Omega * m->Omega;
    double z[3];
    if (y0_length == NULL) {
        /* rest: z = z' = z1 = 0 in eq. 11 leaves z'' = -x0''(0) = X0 Omega^2 */
        z[0] = 0.0;
        z[1] = 0.0;
        z[2] = W2;
    } else {
        for (int i = 0; i < 3; i++)
            z[i] = y0_length[i] / X0;
    }
    if (m->coordinates == ZENER_ABSOLUTE) {
        /* x = z + x0 with x0(0) = 1, x0'(0) = 0, x0''(0) = -Omega^2 */
        y[0] = z[0] + 1.0;
        y[1] = z[1];
        y[2] = z[2] - W2;
    } else {
        memcpy(y, z, sizeof z);
    }
}

void zener_point_invalid(zener_point *out, int status)
{
    out->X = out->Z = out->X_h1 = out->beta_h1 = out->settling = out->t_settled = NAN;
    out->status = status;
}

void zener_point_not_run(zener_point *out, int status)
{
    out->steps = 0;
    out->periods = NAN;
    zener_point_invalid(out, status);
}

void zener_state_continue(double Omega_from, const zener_model *to, zener_state *st)
{
    /* same forcing phase psi at the new frequency: t = psi / Omega_to */
    const double psi = fmod(Omega_from * st->t, 2.0 * M_PI), c = cos(psi), s = sin(psi);
    if (to->coordinates == ZENER_RELATIVE) {
        /* x, x', x'' are what carries over (the mass, its velocity and the spring
         * forces are continuous); z = x - x0 follows from the new base motion */
        const double a = Omega_from, b = to->Omega;
        st->y[1] += (b - a) * s;
        st->y[2] += (b * b - a * a) * c;
    }
    st->t = psi / to->Omega;
}

int zener_escaped(const zener_model *m, double c, const double *y, size_t dim)
{
    for (size_t i = 0; i < dim; i++)
        if (!isfinite(y[i]))
            return 1;
    const double z = (m->coordinates == ZENER_ABSOLUTE) ? y[0] - c : y[0];
    return fabs(z) > m->escape_bound;
}

int zener_cancelled(const zener_progress *progress)
{
    return progress != NULL && __atomic_load_n(&progress->cancel, __ATOMIC_RELAXED);
}

void zener_progress_advance(zener_progress *progress)
{
    if (progress != NULL)
        __atomic_fetch_add(&progress->done, 1, __ATOMIC_RELAXED);
}

static pthread_once_t gsl_handler_once = PTHREAD_ONCE_INIT;

static void gsl_handler_set_off(void)
{
    gsl_set_error_handler_off();
}

void zener_gsl_handler_off(void)
{
    /* once: the handler is one pointer for the whole process, and the sweeps'
     * threads must not race on it */
    pthread_once(&gsl_handler_once, gsl_handler_set_off);
}

zener_workspace *zener_workspace_alloc(int method, size_t dim, double atol, double rtol)
{
    zener_workspace *w = calloc(1, sizeof *w);
    if (w == NULL)
        return NULL;
    w->dim = dim;
    w->atol = atol;
    w->rtol = rtol;
    w->step = gsl_odeiv2_step_alloc(zener_stepper(method), dim);
    w->control = gsl_odeiv2_control_y_new(atol, rtol);
    w->evolve = gsl_odeiv2_evolve_alloc(dim);
    if (w->step == NULL || w->control == NULL || w->evolve == NULL) {
        zener_workspace_free(w);
        return NULL;
    }
    /* the implicit and multistep steppers read the control's error levels through a driver */
    w->driver.s = w->step;
    w->driver.c = w->control;
    w->driver.e = w->evolve;
    if (!zener_method_explicit(method))
        gsl_odeiv2_step_set_driver(w->step, &w->driver);
    return w;
}

int zener_workspace_scale(zener_workspace *w, const double *scale)
{
    gsl_odeiv2_control *c =
        gsl_odeiv2_control_scaled_new(w->atol, w->rtol, 1.0, 0.0, scale, w->dim);
    if (c == NULL)
        return ZENER_NO_MEMORY;
    gsl_odeiv2_control_free(w->control);
    w->control = w->driver.c = c;
    return ZENER_OK;
}

zener_workspace *zener_workspace_for(zener_workspaces *set, int method)
{
    if (stepper(method) == NULL)
        return NULL;
    if (set->by_method[method] == NULL)
        set->by_method[method] = zener_workspace_alloc(method, 3, set->atol, set->rtol);
    return set->by_method[method];
}

void zener_workspaces_free(zener_workspaces *set)
{
    for (int i = 0; i < N_STEPPERS; i++)
        zener_workspace_free(set->by_method[i]);
}

void zener_workspace_free(zener_workspace *w)
{
    if (w == NULL)
        return;
    /* GSL's _free functions accept NULL (a part that failed to allocate) */
    gsl_odeiv2_evolve_free(w->evolve);
    gsl_odeiv2_control_free(w->control);
    gsl_odeiv2_step_free(w->step);
    free(w);
}

int zener_linear_solve(size_t n, double *A, double *b)
{
    if (n == 0 || n > ZENER_LINEAR_MAX)
        return ZENER_BAD_INPUT;
    gsl_matrix_view Av = gsl_matrix_view_array(A, n, n);
    gsl_vector_view bv = gsl_vector_view_array(b, n);
    size_t perm_data[ZENER_LINEAR_MAX];
    gsl_permutation perm = {n, perm_data};
    int sign;
    if (gsl_linalg_LU_decomp(&Av.matrix, &perm, &sign) != GSL_SUCCESS ||
        gsl_linalg_LU_svx(&Av.matrix, &perm, &bv.vector) != GSL_SUCCESS)
        return ZENER_GSL_FAILED;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(b[i]))
            return ZENER_GSL_FAILED;
    return ZENER_OK;
}
