/* model.h: internal declarations shared by the C core's files (not part of the
 * public surface): eq. 18 and its Jacobian, the escape and cancel tests, the GSL
 * workspace, small linear systems, one point's integration. */
#ifndef ZENER_MODEL_H
#define ZENER_MODEL_H

#include <math.h>

#include <gsl/gsl_odeiv2.h>

#include "zener.h"

/* Eq. 18 coefficients for one frequency, lengths in units of X0. */
typedef struct {
    double alpha;         /* N / (2 xi0) */
    double N;
    double g;             /* gamma X0^2 */
    double Omega;
    int coordinates;      /* enum zener_coordinates */
    double escape_bound;  /* on |z|/X0; INFINITY when gamma >= 0 */
    /* zener_forcing's cache: the forcing at the start of the last two cells used */
    double cells_per_time;       /* 4 Omega / pi: cells of pi/4 in Omega t */
    double cell[2], t_cell[2], c_cell[2], s_cell[2];  /* index, start, forcing there */
    int newer;                   /* which of the two was filled last */
} zener_model;

/* coordinates: enum zener_coordinates; escape_factor as in zener_settings. */
void zener_model_init(zener_model *m, const zener_params *p, double Omega, int coordinates,
                      double escape_factor);

/* Eq. 18 in units of X0, the one place it is written: the third derivative of
 * the carried displacement at the state y ((z, z', z'') or (x, x', x''), see
 * m->coordinates), the forcing being (c, s) = (cos, sin)(Omega t).  After
 * z = x - x0 the x0''' and alpha x0'' terms cancel and the linear part is eq. 4,
 *   x''' + alpha x'' + (N+1) x' + alpha x + gamma (3 z^2 z' + alpha z^3) = (N+1) x0' + alpha x0:
 * the small |x| of the isolation range is then a state, not a difference.
 * gz2 = g z^2 comes from the caller because its two callers round it
 * differently, the flow as g (z z) (z z is shared with the Jacobian), the plain
 * right-hand side as (g z) z in absolute coordinates; each keeps its own so
 * that results stay bitwise what they were. */
static inline double zener_jerk(const zener_model *m, const double y[3], double c, double s,
                                double gz2)
{
    const double a = m->alpha, W = m->Omega;
    if (m->coordinates == ZENER_ABSOLUTE) {
        const double z = y[0] - c, dz = y[1] + W * s;
        return -a * y[2] - (m->N + 1.0) * y[1] - a * y[0] - gz2 * (3.0 * dz + a * z) + a * c -
               (m->N + 1.0) * W * s;
    }
    /* the right-hand side -x0''' - alpha x0'' with x0 = cos(W t) */
    return -a * y[2] - (m->N + 1.0 + 3.0 * m->g * (y[0] * y[0])) * y[1] - a * (1.0 + gz2) * y[0] +
           W * W * (a * c - W * s);
}

/* The last row (j0, j1, j2) of the Jacobian of eq. 18 (its first two rows are
 * (0 1 0) and (0 0 1)), the same in either coordinate choice, at the relative
 * displacement z and velocity dz. */
static inline void zener_jerk_gradient(const zener_model *m, double z, double dz, double j[3])
{
    const double z2 = z * z;
    j[0] = -m->alpha * (1.0 + 3.0 * m->g * z2) - 6.0 * m->g * z * dz;
    j[1] = -(m->N + 1.0 + 3.0 * m->g * z2);
    j[2] = -m->alpha;
}

/* (c0, s0) rotated by the angle d, |d| <= pi/4: (cos, sin)(theta + d) from (cos, sin)(theta),
 * with cos d and sin d by the minimax polynomials of fdlibm's __kernel_cos and
 * __kernel_sin (error below 2^-58), no libm call: the forcing inside a step or a cell. */
static inline void zener_rotate(double c0, double s0, double d, double *c, double *s)
{
    const double z = d * d;
    const double rc = z * (4.16666666666666019037e-02 +
                      z * (-1.38888888888741095749e-03 +
                      z * (2.48015872894767294178e-05 +
                      z * (-2.75573143513906633035e-07 +
                      z * (2.08757232129817482790e-09 +
                      z * -1.13596475577881948265e-11)))));
    const double rs = 8.33333333332248946124e-03 +
                      z * (-1.98412698298579493134e-04 +
                      z * (2.75573137070700676789e-06 +
                      z * (-2.50507602534068634195e-08 +
                      z * 1.58969099521155010221e-10)));
    const double cd = 1.0 - (0.5 * z - z * rc);
    const double sd = d + d * z * (-1.66666666666666324348e-01 + z * rs);
    *c = c0 * cd - s0 * sd;
    *s = s0 * cd + c0 * sd;
}

/* (cos, sin)(Omega t) as a pure function of t, with one sincos per cell instead of
 * one per stage: time is cut into cells of pi/4 in Omega t; at a cell's start t_k
 * the forcing is libm's, within it a rotation by the small angle d = Omega (t - t_k)
 * in [0, pi/4] (zener_rotate).  The last two cells are kept: a step (at most a
 * period / 8, one cell) has its stages in at most two.  That the result depends on t
 * alone, not on what was evaluated before, keeps every result independent of which
 * extra evaluations (dense output, sampling) happen beside the stepper's. */
static inline void zener_forcing(zener_model *m, double t, double *c, double *s)
{
    const double k = floor(t * m->cells_per_time);
    int i = (m->cell[m->newer] == k) ? m->newer : (m->cell[!m->newer] == k) ? !m->newer : -1;
    if (i < 0) {
        i = m->newer = !m->newer;
        m->cell[i] = k;
        m->t_cell[i] = k / m->cells_per_time;
        m->c_cell[i] = cos(m->Omega * m->t_cell[i]);
        m->s_cell[i] = sin(m->Omega * m->t_cell[i]);
    }
    zener_rotate(m->c_cell[i], m->s_cell[i], m->Omega * (t - m->t_cell[i]), c, s);
}

/* The explicit time derivative of eq. 18's jerk (zener_jerk) at the forcing (c, s),
 * the relative displacement z and velocity dz: the df/dt of the implicit steppers. */
static inline double zener_jerk_time_derivative(const zener_model *m, double z, double dz,
                                                double c, double s)
{
    const double a = m->alpha, W = m->Omega, g = m->g;
    if (m->coordinates == ZENER_ABSOLUTE)
        /* z = x - cos(W t), z' = x' + W sin(W t): dz/dt = W s, dz'/dt = W^2 c */
        return -g * (2.0 * z * W * s * (3.0 * dz + a * z) + z * z * (3.0 * W * W * c + a * W * s)) -
               a * W * s - (m->N + 1.0) * W * W * c;
    return -W * W * W * (a * s + W * c);  /* of W^2 (alpha cos(W t) - W sin(W t)) */
}

gsl_odeiv2_system zener_model_system(zener_model *m);
/* The third derivative of the carried displacement, eq. 18 at (t, y): for the dense
 * output, beside the stepper. */
double zener_model_jerk(zener_model *m, double t, const double y[3]);
/* The integrator's state at a time where the forcing is (c, s) = (cos, sin)(Omega t), from
 * (z, z', z'') in length units, or the rest state (eqs. 11-12 with z = z' = z1 = 0) if NULL. */
void zener_initial_state_at(const zener_model *m, double c, double s, const double *y0_length,
                            double X0, double y[3]);
/* Its inverse: (z, z', z'') in length units from the integrator's state y there. */
void zener_length_state_at(const zener_model *m, double c, double s, const double y[3],
                           double X0, double y0_length[3]);
/* Both at tau = 0, (c, s) = (1, 0). */
void zener_initial_state(const zener_model *m, const double *y0_length, double X0, double y[3]);
void zener_length_state(const zener_model *m, const double y[3], double X0, double y0_length[3]);
/* The checks zener_settings, zener_periodic_settings and zener_ensemble_settings share:
 * 1 if the method is known, the tolerances and escape_factor in range, the coordinates known. */
int zener_integration_valid(int method, double rtol, double atol, double escape_factor,
                            int coordinates);
/* The change between two Poincare sections a and b (state triples, whole periods apart):
 * max_i |a_i - b_i| s_i / max_i |b_i| s_i with s = (1, 1/Omega, 1/Omega^2), so that the
 * three components weigh alike (the absolute change if b is 0). */
double zener_section_change(const double a[3], const double b[3], double Omega);
/* Runs work(job) on threads threads (0: all online cores; at most n and 1024), the caller's
 * among them, and returns when all have: the sweeps' pool.  A thread that cannot be
 * started only means fewer workers; work shares out the job itself. */
void zener_threads_run(int threads, size_t n, void *(*work)(void *), void *job);
/* 1 if any of the dim components of y is not finite, or |z|/X0 passed the escape
 * bound (z = y[0], or y[0] - c in absolute coordinates, c = cos(Omega t) the caller's). */
/* (inline: it runs after every step) */
static inline int zener_escaped(const zener_model *m, double c, const double *y, size_t dim)
{
    for (size_t i = 0; i < dim; i++)
        if (!isfinite(y[i]))
            return 1;
    const double z = (m->coordinates == ZENER_ABSOLUTE) ? y[0] - c : y[0];
    return fabs(z) > m->escape_bound;
}
/* Steppers in the table of model.c: the codes of enum zener_method before ZENER_AUTO. */
#define ZENER_STEPPERS ZENER_AUTO
/* The GSL step type of a stepper (the table's row), NULL for ZENER_AUTO and unknown codes. */
const gsl_odeiv2_step_type *zener_stepper(int method);

/* 1 if the window [t0 + t_end (1 - window), t0 + t_end] is resolved in floating point at
 * these times (see zener_window_check, which is this at t0 = 0 with the ranges checked). */
int zener_window_resolvable(double t0, double t_end, double window);

/* A Newton (shooting, harmonic balance) whose lowest residual has not decreased over
 * this many iterations in a row (shooting: accepted steps, halvings apart) has stalled
 * and stops, NOT_CONVERGED.  Near a root each iteration lowers the residual
 * (quadratically): over the converging solves of the tests and of the Fig. 18
 * parameters (every branch, H 1 to 21) at most 3 iterations in a row did not (shooting:
 * none); from 80 random far starts with max_iter = 1000, one shooting Newton wandered
 * 8 to 11 steps before converging at iteration 129, and 16 cut none of them. */
#define ZENER_NEWTON_STALL 16
/* Whether the caller raised the cancel flag (progress may be NULL). */
int zener_cancelled(const zener_progress *progress);
/* One more point finished (progress may be NULL). */
void zener_progress_advance(zener_progress *progress);
/* GSL's default error handler aborts the process: every entry point calls this
 * first; it turns the (process-wide) handler off, once. */
void zener_gsl_handler_off(void);

/* A point without results: amplitudes NaN, the status given (steps and periods kept). */
void zener_point_invalid(zener_point *out, int status);
/* Likewise for a point never integrated: no steps, periods NaN. */
void zener_point_not_run(zener_point *out, int status);

/* GSL objects for one thread, reused from integration to integration (reset
 * before each): the sweep's on the 3-component state with GSL's standard
 * control, the flow's on the state and its variational equations with the
 * control rescaled per frequency (zener_workspace_scale).  A stepper with a native
 * method (kernel.h) has, on the 3-component state, the native kernel's instead and
 * no GSL objects. */
struct zener_kernel;
typedef struct {
    int method;  /* enum zener_method */
    size_t dim;
    double atol, rtol;
    gsl_odeiv2_step *step;
    gsl_odeiv2_control *control;
    gsl_odeiv2_evolve *evolve;
    gsl_odeiv2_driver driver;  /* no system: how msadams and msbdf reach the control */
    struct zener_kernel *kernel;  /* non-NULL: the native kernel steps, step etc. are NULL */
} zener_workspace;

/* method: enum zener_method; the control holds |error_i| <= atol + rtol |y_i| (the
 * native kernel: <= atol + rtol max(|y0_i|, |y1_i|)). */
zener_workspace *zener_workspace_alloc(int method, size_t dim, double atol, double rtol);
/* Replace the control by one holding |error_i| <= atol scale[i] + rtol |y_i|
 * (scale has dim components).  Returns ZENER_OK or ZENER_NO_MEMORY. */
int zener_workspace_scale(zener_workspace *w, const double *scale);
void zener_workspace_free(zener_workspace *w);

/* A point's workspace for each stepper it may be given (method "auto"), each
 * allocated on first use with dim 3 and the tolerances here. */
typedef struct {
    double atol, rtol;
    zener_workspace *by_method[ZENER_STEPPERS];
} zener_workspaces;

/* The workspace of method (a stepper, not ZENER_AUTO), or NULL if out of memory. */
zener_workspace *zener_workspace_for(zener_workspaces *set, int method);
void zener_workspaces_free(zener_workspaces *set);

/* Largest system zener_linear_solve takes (continuation: its unknowns plus ln Omega). */
#define ZENER_LINEAR_MAX 65
/* Most multiple-shooting segments: 3 unknowns each, and ln Omega, in a bordered system. */
#define ZENER_SEGMENTS_MAX ((ZENER_LINEAR_MAX - 1) / 3)
/* Solve the n x n system A x = b (row-major, both overwritten; x in b), n <= ZENER_LINEAR_MAX.
 * Returns ZENER_OK, or ZENER_GSL_FAILED if A is singular or x not finite. */
int zener_linear_solve(size_t n, double *A, double *b);
/* ln |det A| of the n x n matrix A (row-major, overwritten; n <= ZENER_LINEAR_MAX), its
 * sign in *sign: -1 or +1; 0 when A is singular (-inf returned) or not finite (NaN). */
double zener_linear_log_det(size_t n, double *A, int *sign);

/* Every step of the sweeps and the ensembles is at most a forcing period / this (see
 * zener_settings), as the flow's smallest steps_per_period: over 45 degrees of the forcing
 * the error estimate cannot be fooled by aliasing, and the peak scan does two pieces.  The
 * controller's own proposals stay below a period / 15 on the Fig. 18 grids (rkf45, rtol
 * 1e-8), where the bound never binds. */
#define ZENER_STEPS_PER_PERIOD_MIN 8

/* The integrator's state y at time t (the forcing is cos(Omega t) in absolute time). */
typedef struct {
    double t;
    double y[3];
} zener_state;

/* The start of an independent point: t = t0, y from (z, z', z'') in length units there or
 * rest if NULL (zener_initial_state_at at the forcing of t0, zener_forcing's). */
void zener_rest_state(zener_model *m, double t0, const double *y0_length, double X0,
                      zener_state *st);

/* Go on at frequency to->Omega from *st, the end state at Omega_from: time moves to
 * where the new base motion has the same phase, and the absolute state carries over. */
void zener_state_continue(double Omega_from, const zener_model *to, zener_state *st);

/* Integrate one point with workspace w (dim 3) from *st over t_end; *st is left at the
 * end state.  Optional sampling as in zener_simulate (times counted from st->t). */
int zener_integrate(zener_workspace *w, const zener_params *p, const zener_settings *s,
                    double Omega, zener_state *st, size_t n_samples, const double *t_samples,
                    double *x, double *z, double *x1, zener_point *out, zener_progress *progress);

/* A sweep thread's share of the n independent points (zener_sweep): each taken from the
 * shared counter *next, integrated as zener_integrate from rest, ZENER_LANES at a time in
 * lockstep (integrate.c), each point's result bitwise as if alone; a point taken after
 * the cancel flag is raised is not run.  ZENER_OK, or ZENER_NO_MEMORY if a point had
 * none. */
int zener_sweep_lanes(const zener_params *p, const zener_settings *s, size_t n,
                      const double *Omega, const double *y0, size_t *next, zener_point *out,
                      zener_progress *progress);

#endif
