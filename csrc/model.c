/* model.c: the right-hand sides of eq. 18, the initial state, and input checks. */
#include <math.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "model.h"

static const char *const METHOD_NAMES[] = {"rkf45", "rkck", "rk8pd", "rk4", "rk2"};
#define N_METHODS ((int)(sizeof METHOD_NAMES / sizeof METHOD_NAMES[0]))

static const char *const STATUS_NAMES[] = {
    "ok", "escaped", "max_steps", "failed", "bad_input", "cancelled", "no_memory"};
#define N_STATUSES ((int)(sizeof STATUS_NAMES / sizeof STATUS_NAMES[0]))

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

int zener_settings_check(const zener_settings *s)
{
    if (s == NULL)
        return ZENER_BAD_INPUT;
    if (!(isfinite(s->t_end) && s->t_end > 0.0) ||
        !(isfinite(s->window) && s->window > 0.0 && s->window <= 1.0) ||
        zener_method_name(s->method) == NULL ||
        !(isfinite(s->rtol) && s->rtol > 0.0) || !(isfinite(s->atol) && s->atol > 0.0) ||
        !(isfinite(s->h0) && s->h0 >= 0.0) || s->max_steps <= 0 ||
        !(isfinite(s->escape_factor) && s->escape_factor > 1.0) ||
        (s->coordinates != ZENER_ABSOLUTE && s->coordinates != ZENER_RELATIVE) ||
        !(isfinite(s->settle_tol) && s->settle_tol >= 0.0))
        return ZENER_BAD_INPUT;
    return ZENER_OK;
}

int zener_method_from_name(const char *name)
{
    if (name == NULL)
        return -1;
    for (int i = 0; i < N_METHODS; i++)
        if (strcmp(name, METHOD_NAMES[i]) == 0)
            return i;
    return -1;
}

const char *zener_method_name(int method)
{
    return (method >= 0 && method < N_METHODS) ? METHOD_NAMES[method] : NULL;
}

const char *zener_status_name(int status)
{
    return (status >= 0 && status < N_STATUSES) ? STATUS_NAMES[status] : "unknown";
}

const gsl_odeiv2_step_type *zener_stepper(int method)
{
    switch (method) {
    case ZENER_RKF45: return gsl_odeiv2_step_rkf45;
    case ZENER_RKCK: return gsl_odeiv2_step_rkck;
    case ZENER_RK8PD: return gsl_odeiv2_step_rk8pd;
    case ZENER_RK4: return gsl_odeiv2_step_rk4;
    case ZENER_RK2: return gsl_odeiv2_step_rk2;
    default: return NULL;
    }
}

void zener_model_init(zener_model *m, const zener_params *p, const zener_settings *s, double Omega)
{
    m->alpha = p->N / (2.0 * p->xi0);
    m->N = p->N;
    m->g = p->gamma * p->X0 * p->X0;  /* the cubic coefficient once lengths are in units of X0 */
    m->Omega = Omega;
    m->coordinates = s->coordinates;
    m->escape_bound = (m->g < 0.0) ? s->escape_factor * sqrt((p->N + 1.0) / (-m->g)) : INFINITY;
}

/* Eq. 18 in units of X0, state y = (z, z', z''). */
static int rhs_relative(double t, const double y[], double f[], void *data)
{
    const zener_model *m = data;
    const double a = m->alpha, W = m->Omega, z = y[0], z2 = z * z;
    f[0] = y[1];
    f[1] = y[2];
    /* right-hand side -x0''' - alpha x0'' with x0 = cos(W t) */
    f[2] = -a * y[2] - (m->N + 1.0 + 3.0 * m->g * z2) * y[1] - a * (1.0 + m->g * z2) * z +
           W * W * (a * cos(W * t) - W * sin(W * t));
    return GSL_SUCCESS;
}

/* Eq. 18 after z = x - x0, state y = (x, x', x''): the x0''' and alpha x0''
 * terms cancel and the linear part is eq. 4,
 *   x''' + alpha x'' + (N+1) x' + alpha x + gamma (3 z^2 z' + alpha z^3) = (N+1) x0' + alpha x0.
 * The small |x| of the isolation range is then a state, not a difference. */
static int rhs_absolute(double t, const double y[], double f[], void *data)
{
    const zener_model *m = data;
    const double a = m->alpha, W = m->Omega, c = cos(W * t), s = sin(W * t);
    const double z = y[0] - c, dz = y[1] + W * s;
    f[0] = y[1];
    f[1] = y[2];
    f[2] = -a * y[2] - (m->N + 1.0) * y[1] - a * y[0] - m->g * z * z * (3.0 * dz + a * z) +
           a * c - (m->N + 1.0) * W * s;
    return GSL_SUCCESS;
}

gsl_odeiv2_system zener_model_system(zener_model *m)
{
    gsl_odeiv2_system sys = {m->coordinates == ZENER_ABSOLUTE ? rhs_absolute : rhs_relative,
                             NULL, 3, m};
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
