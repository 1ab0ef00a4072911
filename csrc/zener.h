/* zener.h: the public C surface of the zener sweep engine.
 *
 * Integrates eq. 18 of the source paper (the third-order ODE of the Zener
 * isolator with a cubic main spring, nondimensional time tau = omega0 t),
 *
 *   z''' + alpha z'' + (N + 1 + 3 gamma z^2) z' + alpha (1 + gamma z^2) z
 *        = -x0''' - alpha x0'',        x0 = X0 cos(Omega tau),
 *
 * with GSL's gsl_odeiv2 explicit steppers, one frequency or a whole frequency
 * array spread over threads.  Every function returns a status code; nothing
 * aborts, exits or keeps global state.  Lengths in results are in units of X0.
 *
 * This file is also the cffi cdef of the Python binding (zener._core): keep it
 * to plain declarations (preprocessor lines are stripped by the generator).
 */
#ifndef ZENER_H
#define ZENER_H

#include <stddef.h>

/* Status of a frequency point; also the return code of every function. */
enum zener_status {
    ZENER_OK = 0,          /* integrated to t_end, results valid */
    ZENER_ESCAPED = 1,     /* |z|/X0 passed the escape bound, or the state became non-finite */
    ZENER_MAX_STEPS = 2,   /* step budget exhausted before t_end */
    ZENER_GSL_FAILED = 3,  /* a GSL stepper or controller returned an error */
    ZENER_BAD_INPUT = 4,   /* a parameter, setting or argument out of range */
    ZENER_CANCELLED = 5,   /* the cancel flag was raised before the point finished */
    ZENER_NO_MEMORY = 6    /* a GSL workspace could not be allocated */
};

/* Explicit GSL steppers, selectable by name (zener_method_from_name). */
enum zener_method {
    ZENER_RKF45 = 0,  /* gsl_odeiv2_step_rkf45, the paper's integrator */
    ZENER_RKCK = 1,
    ZENER_RK8PD = 2,
    ZENER_RK4 = 3,
    ZENER_RK2 = 4
};

/* Which state the integrator carries.  Both give the same trajectory; they
 * differ in rounding and error control (see zener_settings.coordinates). */
enum zener_coordinates {
    ZENER_ABSOLUTE = 0,  /* (x, x', x'') with x = z + x0: keeps |x| accurate when |x| << X0 */
    ZENER_RELATIVE = 1   /* (z, z', z''), eq. 18 exactly as printed */
};

typedef struct {
    double N;      /* secondary spring ratio, k2 = N k (> 0) */
    double xi0;    /* damping ratio c / (2 m omega0) (> 0) */
    double gamma;  /* cubic stiffness ratio k0 / k (finite; < 0 softening) */
    double X0;     /* base amplitude (> 0) */
} zener_params;

typedef struct {
    double t_end;          /* nondimensional end time (paper: 600) */
    double window;         /* fraction of t_end, at the end, kept for the steady state (paper: 0.1) */
    int method;            /* enum zener_method */
    double rtol;           /* relative tolerance of the step controller (> 0) */
    double atol;           /* absolute tolerance, in units of X0 (> 0) */
    double h0;             /* first step; 0 chooses min(1e-2, 1e-2 T) with T = 2 pi / Omega */
    long max_steps;        /* step budget per point (> 0) */
    double escape_factor;  /* gamma < 0: escape when |z|/X0 > escape_factor * sqrt((N+1) / (-gamma X0^2)) (> 1) */
    int coordinates;       /* enum zener_coordinates */
    double settle_tol;     /* > 0: stop once the state changes by less than this from one
                              forcing period to the next (twice running), then read the steady
                              state over 4 periods; 0: the fixed window (the paper's setup) */
} zener_settings;

/* The steady state of one frequency point, taken over the window. */
typedef struct {
    double X;         /* peak |x|/X0 on the continuous (interpolated) solution */
    double Z;         /* peak |z|/X0, likewise */
    double X_h1;      /* first-harmonic amplitude of x/X0 over the whole periods at the end of the window */
    double beta_h1;   /* its phase: x ~ X0 X_h1 cos(Omega tau + beta_h1), radians */
    double periods;   /* forcing periods the window holds (may be < 1) */
    double settling;  /* |P1 - P2| / P2, P1 and P2 the peak |x| in the first and second half of the window */
    double t_settled; /* with settle_tol: time from the start until settled; NaN if not (or not asked) */
    long steps;       /* accepted steps */
    int status;       /* enum zener_status */
} zener_point;

/* Memory shared with the caller while a sweep runs: done is advanced once per
 * finished point; setting cancel non-zero stops the sweep within ~1000 steps. */
typedef struct {
    long done;
    int cancel;
} zener_progress;

void zener_settings_default(zener_settings *settings);
int zener_params_check(const zener_params *params);
int zener_settings_check(const zener_settings *settings);
int zener_method_from_name(const char *name);  /* enum zener_method, or -1 if unknown */
const char *zener_method_name(int method);     /* NULL if unknown */
const char *zener_status_name(int status);     /* "ok", "escaped", ...; "unknown" otherwise */

/* One frequency.  y0: NULL for the physical rest state (eqs. 11-12 with
 * z = z' = z1 = 0, hence z''(0) = X0 Omega^2), or (z, z', z'') at tau = 0 in
 * length units.  progress may be NULL.  The point's status is also returned. */
int zener_solve(const zener_params *params, const zener_settings *settings,
                double Omega, const double *y0, zener_point *out,
                zener_progress *progress);

/* n frequencies over threads (0: all online cores).  Points are independent
 * and integrated identically, so results are bitwise the same for any thread
 * count.  Returns ZENER_OK when every point ran (each has its own status),
 * ZENER_CANCELLED if cancelled (unfinished points have that status),
 * ZENER_BAD_INPUT for bad arguments (then every point has that status). */
int zener_sweep(const zener_params *params, const zener_settings *settings,
                size_t n, const double *Omega, const double *y0, int threads,
                zener_point *out, zener_progress *progress);

/* n frequencies in array order, one after another, each starting from the
 * previous one's end state with the base motion's phase continued: a slow
 * experimental sweep, which shows hysteresis (jumps up and down) where the
 * independent sweep from rest cannot.  After a point that is not ok the next
 * starts from rest.  Returns as zener_sweep. */
int zener_sweep_sequential(const zener_params *params, const zener_settings *settings,
                           size_t n, const double *Omega, const double *y0,
                           zener_point *out, zener_progress *progress);

/* One frequency with the solution sampled at n ascending times in [0, t_end]:
 * x/X0, z/X0 and x1/X0 (x1 the internal coordinate between damper and second
 * spring, eqs. 2 and 12).  The steady-state summary goes to *out as in
 * zener_solve; samples past a failure are NaN. */
int zener_simulate(const zener_params *params, const zener_settings *settings,
                   double Omega, const double *y0, size_t n, const double *t,
                   double *x, double *z, double *x1, zener_point *out,
                   zener_progress *progress);

#endif
