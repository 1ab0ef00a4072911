/* zener.h: the public C surface of the zener sweep engine.
 *
 * Integrates eq. 18 of the source paper (the third-order ODE of the Zener
 * isolator with a cubic main spring, nondimensional time tau = omega0 t),
 *
 *   z''' + alpha z'' + (N + 1 + 3 gamma z^2) z' + alpha (1 + gamma z^2) z
 *        = -x0''' - alpha x0'',        x0 = X0 cos(Omega tau),
 *
 * with GSL's gsl_odeiv2 explicit steppers, one frequency or a whole frequency
 * array spread over threads, and finds its periodic orbits by shooting and
 * continuation.  Every function returns a status code; nothing aborts or
 * exits.  Lengths in results are in units of X0.
 *
 * State: the library keeps none of its own.  GSL's error handler, though, is
 * process-wide, and GSL's default one aborts the process: the first call of
 * any function that integrates or solves (zener_solve, zener_simulate, the
 * sweeps, zener_shoot[_many], zener_continue) turns it off with
 * gsl_set_error_handler_off(), once per process, so that GSL errors come back
 * as statuses.  A program that installs a handler of its own afterwards
 * decides what GSL errors do inside these functions too.
 *
 * This file is also the cffi cdef of the Python binding (zener._core): keep it
 * to plain declarations (preprocessor lines, and the extern "C" braces between
 * them, are stripped by the generator, tools/gen_cffi.py).
 */
#ifndef ZENER_H
#define ZENER_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The return code of every function, and the status of every result (a
 * frequency point, an orbit, a traced branch).  zener_status_name names them. */
enum zener_status {
    ZENER_OK = 0,             /* done: integrated to t_end, Newton converged, or the branch
                                 traced to the end of its range */
    ZENER_ESCAPED = 1,        /* |z|/X0 passed the escape bound, or the state (or its
                                 interpolant on a step) became non-finite */
    ZENER_MAX_STEPS = 2,      /* a step budget ran out (zener_settings.max_steps per point,
                                 zener_periodic_settings.max_steps per period) */
    ZENER_GSL_FAILED = 3,     /* "failed": a GSL stepper, controller or eigensolver returned an
                                 error, a Newton or tangent matrix was singular, or an orbit's
                                 Floquet multiplier or peak is beyond double range */
    ZENER_BAD_INPUT = 4,      /* a parameter, setting or argument out of range */
    ZENER_CANCELLED = 5,      /* the cancel flag was raised before the work finished */
    ZENER_NO_MEMORY = 6,      /* a GSL workspace could not be allocated */
    ZENER_NOT_CONVERGED = 7,  /* Newton: no convergence in max_iter, or stalled;
                                 continuation: the step fell below ds_min */
    ZENER_FULL = 8,           /* continuation: the branch's output buffer is full */
    ZENER_UNRESOLVED = 9,     /* integrated to t_end, but the peak X is below 100 atol: the
                                 step control does not resolve it (tighten atol) */
    ZENER_UNSETTLED = 10      /* zener_ensemble: a start used its max_periods without its
                                 stroboscopic map recurring */
};

/* Steppers, selectable by name (zener_method_from_name); each is one row of the
 * stepper table in model.c, which zener_method_name, _explicit, _needs_jacobian,
 * _native and _order read.  The first five and dop853 are explicit Runge-Kutta
 * (zener_method_explicit).  dop853 and rodas5p are native (zener_method_native): our own
 * stepping loops, no GSL (csrc/kernel.c for eq. 18's state, csrc/flow.c for the periodic
 * solvers' variational flow); the others are GSL's.  rk4imp (implicit Gauss, 4th
 * order), bsimp (Bader-Deuflhard semi-implicit extrapolation) and msbdf (variable-order BDF, for
 * stiff points: large alpha = N / (2 xi0)) take the analytic Jacobian of eq. 18 and
 * its df/dt (zener_method_needs_jacobian); msadams (variable-order Adams in Nordsieck
 * form) iterates without it; rodas5p (Rodas5P, Steinebach 2023: 8 stages, order 5,
 * L-stable, with the analytic Jacobian) is native only, for stiff points in the sweeps
 * and zener_simulate.  "auto" chooses per point (zener_method_for).  The
 * periodic solvers (shooting, continuation, the stability of harmonic balance) take
 * the explicit ones only.  A new stepper: its value here (before ZENER_AUTO), its row
 * in the table. */
enum zener_method {
    ZENER_RKF45 = 0,  /* gsl_odeiv2_step_rkf45, the paper's integrator */
    ZENER_RKCK = 1,
    ZENER_RK8PD = 2,
    ZENER_RK4 = 3,
    ZENER_RK2 = 4,
    ZENER_RK4IMP = 5,
    ZENER_BSIMP = 6,
    ZENER_MSADAMS = 7,
    ZENER_MSBDF = 8,
    ZENER_DOP853 = 9, /* Dormand-Prince 8(5,3), Hairer's error estimate; native only
                         (csrc/kernel.c, csrc/flow.c) */
    ZENER_RODAS5P = 10, /* Rosenbrock, eq. 18's Jacobian; native only (csrc/rosenbrock.c) */
    ZENER_AUTO = 11   /* per point, zener_method_for's choice: not a stepper itself */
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

/* Every step is at most T / 8 (T = 2 pi / Omega): an explicit stepper's error
 * estimate is fooled by a forcing it steps over, and the dense output, a septic
 * Hermite interpolant per step (from the state and eq. 18 at its ends), is read
 * on it.  The work of one step is bounded, and the cancel flag is read at every
 * step. */
typedef struct {
    double t_end;          /* nondimensional end time (paper: 600) */
    double window;         /* fraction of t_end, at the end, kept for the steady state (paper: 0.1);
                              in (0, 1] and resolvable, see zener_window_check */
    int method;            /* enum zener_method */
    double rtol;           /* relative tolerance of the step controller
                              (0 < rtol <= zener_tolerance_max()) */
    double atol;           /* absolute tolerance, in units of X0 (0 < atol <= zener_tolerance_max());
                              a peak X below 100 atol is not resolved: ZENER_UNRESOLVED */
    double h0;             /* first step (at most T / 8 is taken); 0 chooses min(1e-2, 1e-2 T) */
    long max_steps;        /* step budget per point (> 0) */
    double escape_factor;  /* gamma < 0: escape when |z|/X0 > escape_factor * sqrt((N+1) / (-gamma X0^2)) (> 1) */
    int coordinates;       /* enum zener_coordinates */
    double settle_tol;     /* > 0: stop once the state changes by less than this from one
                              forcing period to the next (twice running), then read the steady
                              state over 4 periods; 0: the fixed window (the paper's setup) */
} zener_settings;

/* The steady state of one frequency point, taken over the window (the
 * amplitudes, settling and t_settled NaN unless status is ZENER_OK).  ZENER_OK
 * says the integration kept its tolerances, not how accurate X is: above
 * resonance the small peak carries the slow drift of the global error (gamma = 0,
 * Omega = 1000, rtol = 1e-4, atol = 1e-12: X 11 times eq. 6, X_h1 right to 1e-4);
 * compare with X_h1, or with a run at a smaller rtol. */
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

/* Memory shared with the caller while a sweep, shooting or continuation runs:
 * done counts finished points; setting cancel non-zero stops the work at the
 * next integrator step (well within a millisecond).  Status ZENER_OK after a
 * cancel means the work had finished. */
typedef struct {
    long done;
    int cancel;
} zener_progress;

void zener_settings_default(zener_settings *settings);
int zener_params_check(const zener_params *params);
int zener_settings_check(const zener_settings *settings);
int zener_method_from_name(const char *name);  /* enum zener_method, or -1 if unknown */
const char *zener_method_name(int method);     /* NULL if unknown */
int zener_method_explicit(int method);         /* 1 for the explicit Runge-Kutta steppers */
int zener_method_needs_jacobian(int method);   /* 1 for the steppers that read eq. 18's Jacobian */
/* 1 for the steppers that zener_solve, zener_simulate and the sweeps run on the native
 * kernel (the project's own stepping loop with eq. 18 inlined, csrc/kernel.c; the
 * flow's, csrc/flow.c) instead of GSL's evolve and control */
int zener_method_native(int method);
/* The order of the solution a stepper carries on (variable-order ones: the highest);
 * 0 for ZENER_AUTO and unknown codes. */
int zener_method_order(int method);
/* The stepper a point at Omega is integrated with: settings->method, or with
 * ZENER_AUTO, rodas5p where the damper's relaxation is stiff against the motion,
 * alpha / Omega > zener_auto_stiffness() (alpha = N / (2 xi0)), else dop853: both
 * native.  The threshold is where rodas5p overtakes dop853 at equal tolerance
 * (bench/bench_steppers.py).  -1 for invalid settings. */
int zener_method_for(const zener_params *params, const zener_settings *settings, double Omega);
double zener_auto_stiffness(void);
const char *zener_coordinates_name(int coordinates);  /* "absolute", "relative"; NULL if unknown */
const char *zener_status_name(int status);     /* "ok", ... "unresolved"; "unknown" otherwise */
/* One or two sentences for users: what the status means and what to try (settings by
 * their Python names); "unknown" past the end, as zener_status_name. */
const char *zener_status_message(int status);
/* The largest frequency ratio any function takes (ZENER_BAD_INPUT above it):
 * there |x|/X0 ~ (N + 1) / Omega^2 is below the rounding of the base motion, and
 * Omega^3 in eq. 18 nears overflow long before Omega^2 does. */
double zener_omega_max(void);
/* The core's identity, "core <hash> gsl <version>": a hash of its sources and headers
 * (made at build time) and the GSL it was compiled against.  Two builds that may compute
 * different numbers report different strings; a grid store records it. */
const char *zener_version(void);
/* 1 if Omega is a frequency ratio the functions take: finite, > 0, <= zener_omega_max(). */
int zener_omega_check(double Omega);
/* The largest rtol and atol the settings take (1e-2): a controller allowed more
 * error per step than a percent of the state, or of X0, controls nothing the
 * window could measure. */
double zener_tolerance_max(void);
/* The smallest Newton tol the periodic solvers take (1e-15, about 4.5 units in the
 * last place of 1): their residuals are relative (shooting) or of the size of the
 * coefficients (harmonic balance), and rounding alone keeps them near 1e-16, so a
 * smaller tol could only be met by chance. */
double zener_newton_tol_min(void);
/* The largest Newton max_iter they take (1000): a converging Newton needs tens of
 * iterations (the defaults are 20 and 30), more only prolong a wander; it bounds a
 * solve's work to 1000 evaluations (in shooting, a period map each).  A Newton whose
 * lowest residual has not decreased over 16 iterations in a row (shooting: accepted
 * steps) stops early, NOT_CONVERGED. */
int zener_newton_max_iter(void);
/* Most segments of zener_continue's multiple shooting (zener_periodic_settings.segments). */
int zener_segments_max(void);
/* 1 if tol (>= zener_newton_tol_min()) and max_iter (1 .. zener_newton_max_iter()) are
 * a Newton budget the periodic solvers take. */
int zener_newton_budget_check(double tol, int max_iter);
/* 1 if t_end (finite, > 0) and window (in (0, 1]) leave a window that can be
 * measured: it spans at least 1024 units in the last place of t_end, so that
 * each half holds steps.  A shorter one is refused (ZENER_BAD_INPUT), as is,
 * for a point continued from its predecessor (zener_sweep_sequential), a window
 * that the continued start time leaves unresolved. */
int zener_window_check(double t_end, double window);

/* One frequency.  y0: NULL for the physical rest state (eqs. 11-12 with
 * z = z' = z1 = 0, hence z''(0) = X0 Omega^2), or (z, z', z'') at tau = 0 in
 * length units.  progress may be NULL.  The point's status is also returned. */
int zener_solve(const zener_params *params, const zener_settings *settings,
                double Omega, const double *y0, zener_point *out,
                zener_progress *progress);

/* n frequencies over threads (0: all online cores; more than n, or than 1024,
 * are not started: points are shared out one at a time).  Points are independent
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
 * starts from rest (an unresolved one, integrated to the end, is gone on from).
 * Returns as zener_sweep. */
int zener_sweep_sequential(const zener_params *params, const zener_settings *settings,
                           size_t n, const double *Omega, const double *y0,
                           zener_point *out, zener_progress *progress);

/* One frequency with the solution sampled at n ascending times in [0, t_end]:
 * x/X0, z/X0 and x1/X0 (x1 the internal coordinate between damper and second
 * spring, eqs. 2 and 12).  The steady-state summary goes to *out as in
 * zener_solve; samples past a failure (escape, step budget, cancel) are NaN,
 * all others are filled.  With settle_tol > 0 the summary is read over the four
 * periods after settling, as zener_solve reads it, and the integration then goes
 * on to the last sample time within the same step budget. */
int zener_simulate(const zener_params *params, const zener_settings *settings,
                   double Omega, const double *y0, size_t n, const double *t,
                   double *x, double *z, double *x1, zener_point *out,
                   zener_progress *progress);

/* ---- Periodic steady states: shooting, Floquet multipliers, continuation ----
 *
 * A T-periodic orbit (T = 2 pi / Omega) of eq. 18 is a fixed point of the
 * period map, phi_T(y0) = y0.  zener_shoot finds it by Newton iteration, the
 * monodromy matrix dphi_T/dy0 coming from the variational equations integrated
 * alongside eq. 18 (3 + 9 components).  Its eigenvalues are the Floquet
 * multipliers: the orbit is stable when all lie inside the unit circle, and
 * their product is exp(-alpha T) (the trace of the Jacobian is -alpha).
 * zener_continue traces a whole response curve through its folds by
 * pseudo-arclength continuation in (y0, ln Omega) (y0 scaled as (y_0, y_1/Omega, y_2/Omega^2)
 * so that its components are all of the orbit's size), dphi_T/dOmega coming from
 * three more variational components.  States y0 are (z, z', z'') at tau = 0
 * in length units, as zener_solve takes them; amplitudes are in units of X0.
 * Statuses are those of enum zener_status. */

/* Special points met along a continued branch. */
enum zener_special_kind {
    ZENER_FOLD = 0,              /* dOmega/ds = 0, a multiplier at +1: a jump frequency */
    ZENER_PERIOD_DOUBLING = 1,   /* a real multiplier crosses -1 */
    ZENER_NEIMARK_SACKER = 2,    /* a complex pair crosses |mu| = 1 */
    ZENER_TURN = 3,              /* a fold curve's parameter turns (zener_hb_fold_continue) */
    ZENER_CUSP = 4,              /* ... at a cusp: Omega stops there too, the two folds meet */
    ZENER_PITCHFORK = 5,         /* a symmetric orbit's half-period map has an eigenvalue -1
                                    (its monodromy a multiplier +1, no turn): symmetry breaks
                                    (zener_continue; the critical multiplier is that -1) */
    ZENER_BRANCH_POINT = 6       /* the residual's Jacobian singular without a turn (branches
                                    cross there) and not shown to be a pitchfork */
};

typedef struct {
    int method;            /* enum zener_method; default rk8pd */
    double rtol;           /* step control over all components
                              (0 < rtol <= zener_tolerance_max()) */
    double atol;           /* likewise, in units of X0, for component i times its size s_i
                              (0 < atol <= zener_tolerance_max()) */
    double tol;            /* Newton converged once max_i |phi_T(y0)_i - y0_i| / (s_i + |y0_i|) <= tol
                              (>= zener_newton_tol_min());
                              sizes s_i = max(1, Omega)^(i - 2) for (x, x', x''), max(1, Omega)^i for (z, z', z'') */
    int max_iter;          /* Newton iterations (1 .. zener_newton_max_iter()) */
    int max_halvings;      /* Newton step halvings when a trial orbit escapes or fails (>= 0) */
    int steps_per_period;  /* the step is at most T / steps_per_period, for the dense output (>= 8) */
    long max_steps;        /* step budget per period (> 0); exhausting it is ZENER_MAX_STEPS */
    double escape_factor;  /* as in zener_settings (> 1) */
    int coordinates;       /* enum zener_coordinates */
    int segments;          /* zener_continue's multiple shooting: K segments of T / K
                              (1 .. zener_segments_max(); 1 is single shooting), or 0
                              (default): chosen along the branch from the multipliers,
                              1 while the orbit is mildly unstable (zener_shoot: 1) */
} zener_periodic_settings;

/* One periodic orbit. */
typedef struct {
    double Omega;
    double y0[3];        /* (z, z', z'') at tau = 0 in length units: the orbit's start */
    double X;            /* peak |x|/X0 over one period, on the continuous (interpolated) solution */
    double Z;            /* peak |z|/X0, likewise */
    double X_h[5];       /* amplitudes of the harmonics k = 1..5 of x/X0 over the period */
    double Z_h[5];       /* likewise for z/X0 */
    double z_mean;       /* mean of z/X0 over the period: 0 on a symmetric orbit, of opposite
                            signs on the two orbits of an asymmetric pair (NaN: not known) */
    double mu_re[3];     /* Floquet multipliers, |mu| descending */
    double mu_im[3];
    int stable;          /* 1 when every |mu| < 1 */
    int iterations;      /* Newton iterations (period maps evaluated) */
    double residual;     /* max_i |phi_T(y0)_i - y0_i| / (s_i + |y0_i|) at the end (see tol) */
    long steps;          /* accepted integrator steps, all iterations */
    int status;          /* enum zener_status: ZENER_OK when Newton converged; amplitudes
                            NaN unless OK or NOT_CONVERGED (the last iterate's, if mapped) */
} zener_orbit;

typedef struct {
    double Omega_min;     /* the branch is traced until Omega leaves [Omega_min, Omega_max]
                             (0 < Omega_min < Omega_max) */
    double Omega_max;
    double ds;            /* first step, arclength in ((x, x'/Omega, x''/Omega^2)/X0 at tau = 0,
                             ln Omega) (>= ds_min) */
    double ds_min;        /* smallest step before giving up (> 0) */
    double ds_max;        /* largest step (>= ds, <= zener_continuation_ds_limit()) */
    double max_turn;      /* a step is retried shorter when the tangent turns by more (radians, > 0) */
    int max_iter;         /* corrector iterations per step (> 0) */
    int direction;        /* first step towards increasing Omega if > 0, decreasing if < 0
                             (not 0; default +1) */
} zener_continuation_settings;

typedef struct {
    zener_orbit orbit;
    double s;             /* pseudo-arclength from the start */
    double dOmega_ds;     /* Omega component of the unit tangent: changes sign at a fold */
    int segments;         /* zener_continue: the shooting segments its orbit was found with
                             (1 for the other traces) */
} zener_branch_point;

typedef struct {
    int kind;             /* enum zener_special_kind */
    long index;           /* lies between branch points index and index + 1 */
    int located;          /* 1: refined to the zero of its test function; 0: interpolated */
    double s;
    double Omega;
    double X;             /* peak |x|/X0 */
    double Z;             /* peak |z|/X0 */
    double mu_re;         /* the critical multiplier (the nearer point's, when interpolated) */
    double mu_im;
} zener_special_point;

/* A traced branch: its buffers, and how much of them was filled.  The buffers are
 * the caller's (capacity and owned 0: max_points and max_special entries, kept as
 * they are) or the core's own, from zener_branch_alloc: those start small and grow
 * (doubling) as points are traced, up to max_points and max_special, so that the
 * memory follows the points traced rather than the bound. */
typedef struct {
    size_t max_points;              /* most points (>= 1) */
    zener_branch_point *points;     /* branch points in order along the branch */
    size_t n_points;                /* set: points filled */
    size_t max_special;             /* most special points (>= 0) */
    zener_special_point *special;   /* special points in order along the branch (NULL allowed
                                       when max_special is 0) */
    size_t n_special;               /* set: special points filled */
    double *unknowns;               /* NULL, or a row per point of its own unknowns
                                       (row-major): zener_hb_continue's coefficients
                                       (zener_hb_dim per row), zener_continue's start in the
                                       integrator's coordinates, component i divided by
                                       Omega^i (3 per row) */
    double *special_unknowns;       /* NULL, or a row per special point of its unknowns,
                                       as unknowns */
    int owned;                      /* 1: the buffers are the core's (zener_branch_alloc) */
    int keep_unknowns;              /* owned only: 1 keeps unknowns and special_unknowns */
    size_t capacity;                /* set: points (and unknowns rows) allocated */
    size_t special_capacity;        /* set: special points (and special_unknowns rows) */
} zener_branch;

/* A branch owning growable buffers for up to max_points (>= 1) points and max_special
 * special points, their unknowns kept if keep_unknowns; NULL when out of memory or
 * max_points is 0.  Free it with zener_branch_free (NULL is allowed). */
zener_branch *zener_branch_alloc(size_t max_points, size_t max_special, int keep_unknowns);
void zener_branch_free(zener_branch *branch);

/* The largest ds_max (hence ds) continuation takes, in arclength units: the orbit's own
 * size (X0) and ln Omega.  A longer step can cross a whole resonance, its folds with it,
 * and land on a point the tangent and multipliers cannot tell from one before it. */
double zener_continuation_ds_limit(void);

void zener_periodic_settings_default(zener_periodic_settings *settings);
int zener_periodic_settings_check(const zener_periodic_settings *settings);
void zener_continuation_settings_default(zener_continuation_settings *settings);
int zener_continuation_settings_check(const zener_continuation_settings *settings);
const char *zener_special_name(int kind);            /* "fold", ...; "unknown" otherwise */

/* The periodic orbit at Omega by Newton iteration from the guess y0 ((z, z', z'')
 * at tau = 0, length units).  The orbit's status is also returned: ZENER_OK,
 * NOT_CONVERGED, ESCAPED (the first guess, or every halved step, escaped),
 * MAX_STEPS (likewise, the step budget of a period ran out), GSL_FAILED,
 * BAD_INPUT or NO_MEMORY. */
int zener_shoot(const zener_params *params, const zener_periodic_settings *settings,
                double Omega, const double *y0, zener_orbit *out);

/* n frequencies one after another, guess i at y0[3 i .. 3 i + 2].  progress may
 * be NULL; its done counts finished points; a cancel stops inside the period map
 * (zener_shoot, without progress, runs to its end: bound it by max_steps).
 * Returns ZENER_OK when every point ran (each has its own status), CANCELLED,
 * NO_MEMORY or BAD_INPUT (then every point has that status). */
int zener_shoot_many(const zener_params *params, const zener_periodic_settings *settings,
                     size_t n, const double *Omega, const double *y0, zener_orbit *out,
                     zener_progress *progress);

/* The symmetry of eq. 18, (z, tau) -> (-z, tau + T/2), at the orbit start y0 ((z, z', z'')
 * at tau = 0, length units, as zener_orbit's y0) and Omega: *residual =
 * max_i |phi_{T/2}(y)_i + y_i| / (s_i + |y_i|) in the integrator's coordinates y (as tol's;
 * 0 on a symmetric orbit), M_h = -dphi_{T/2}/dy (3 x 3 row-major, NULL allowed; on a symmetric
 * orbit the half-period map's Jacobian, M_h^2 the monodromy) and its eigenvalues mu_re,
 * mu_im (|mu| descending).  Returns ZENER_OK, ESCAPED, MAX_STEPS, GSL_FAILED, BAD_INPUT or
 * NO_MEMORY. */
int zener_half_period(const zener_params *params, const zener_periodic_settings *settings,
                      double Omega, const double *y0, double *residual, double *M_h,
                      double *mu_re, double *mu_im);

/* Trace the branch through the orbit found from (Omega, y0), first in the
 * direction continuation->direction, until Omega leaves [Omega_min, Omega_max]
 * (the last point then lies on the bound).  Up to branch->max_points branch
 * points in order and branch->max_special special points go to its buffers (grown
 * as needed if the core owns them),
 * their counts to branch->n_points and n_special.  progress->done counts branch
 * points.  Returns the status of the trace: ZENER_OK (traced to the end of the
 * range), NOT_CONVERGED (step below ds_min), FULL, CANCELLED, BAD_INPUT,
 * NO_MEMORY, or the first orbit's status if it was not found. */
int zener_continue(const zener_params *params, const zener_periodic_settings *settings,
                   const zener_continuation_settings *continuation, double Omega,
                   const double *y0, zener_branch *branch, zener_progress *progress);

/* Branch switching: trace the branch that leaves a special point of zener_continue's, of
 * kind ZENER_PITCHFORK (one of the asymmetric pair: the mirror image is the other) or
 * ZENER_PERIOD_DOUBLING (the period-2 branch: each point's orbit has period 2T, its
 * multipliers are those of phi_T twice, X and Z its peaks over 2T, X_h and Z_h the
 * harmonics of Omega, z_mean half the difference of the two periods' means, unknowns and
 * y0 its start), at about Omega from y0 (the orbit at or near the special point, as
 * zener_orbit's y0: the nearest branch point's will do).  The critical orbit is found
 * first (Newton on the half-period or the period map with the multiplier condition), then
 * the branch leaves it along the critical eigenvector times side (+1 or -1: the two
 * halves, mirror images or shifts by T of each other), traced as zener_continue does and
 * ending one step past the first pitchfork or period doubling it meets (it has reached
 * another branch there; that point is its last special point), else at the range's end.
 * Returns zener_continue's statuses; NOT_CONVERGED also when the critical orbit is not
 * found within 0.05 of Omega in ln Omega. */
int zener_continue_switch(const zener_params *params, const zener_periodic_settings *settings,
                          const zener_continuation_settings *continuation, int kind,
                          double Omega, const double *y0, int side, zener_branch *branch,
                          zener_progress *progress);

/* The other half of a switched branch, point by point: the image of the orbit start
 * y0[3 k ..] at Omega[k] (k < n; length units, as zener_orbit's y0) under the symmetry
 * that maps one half onto the other: (z, tau) -> (-z, tau + T/2), the start -phi_{T/2}(y0)
 * (kind ZENER_PITCHFORK: an asymmetric orbit's mirror image), or tau -> tau + T, the start
 * phi_T(y0) (ZENER_PERIOD_DOUBLING: a period-2 orbit shifted by one period), to
 * out[3 k ..].  Returns ZENER_OK, or the first point's failure (ESCAPED, MAX_STEPS,
 * GSL_FAILED; BAD_INPUT for a bad Omega or start: that point's image is NaN), BAD_INPUT
 * or NO_MEMORY. */
int zener_orbit_image(const zener_params *params, const zener_periodic_settings *settings,
                      int kind, size_t n, const double *Omega, const double *y0, double *out);

/* ---- Multi-harmonic balance ----
 *
 * The periodic orbit of eq. 18 as a truncated Fourier series of z/X0 in
 *   z/X0 = c_0 + sum_k (a_k cos(k w tau) + b_k sin(k w tau)),  w = Omega / period,
 * k = 1, 3, 5, ... <= H (the odd basis, default: the cubic term of eq. 18 maps
 * odd harmonics to odd ones) or, with full_basis, c_0 and every k = 1 .. H (the
 * even coefficients then come out zero).  H is the highest harmonic.  The
 * coefficients, in that order (c_0 first in the full basis, then a_k, b_k for
 * each k ascending), are the unknowns: zener_hb_dim of them.  The cubic terms
 * gamma (3 z^2 z' + alpha z^3) = gamma (d/dtau + alpha) z^3 are balanced by
 * alternating frequency-time: z^3 sampled at M points per period and projected
 * back, exact (no aliasing) for M >= 4 H + 1.  The balance equation of each
 * harmonic k is divided by 1 + (k Omega)^3 (and the constant's by alpha), so that
 * the residual is of the size of the coefficients. */
typedef struct {
    int H;             /* highest harmonic (>= 1; the unknowns at most 64) */
    int full_basis;    /* 0: odd harmonics 1, 3, ... <= H; 1: constant and 1 .. H */
    int period;        /* 1 (default): harmonics of Omega; 2: of Omega / 2, the orbits of
                          period 2T (full basis only; the forcing is harmonic 2, the peaks
                          and multipliers over 2T, X_h and Z_h those of Omega, z_mean half
                          the difference of the two periods' means, as shooting's) */
    int samples;       /* AFT samples per period: 0 chooses 4 H + 1; else 4 H + 1 .. 4096 */
    double tol;        /* Newton converged once max_i |F_i| <= tol (>= zener_newton_tol_min()) */
    int max_iter;      /* Newton iterations (1 .. zener_newton_max_iter()) */
    long max_steps;    /* step budget of the variational equations per orbit (> 0) */
} zener_hb_settings;

void zener_hb_settings_default(zener_hb_settings *settings);
int zener_hb_settings_check(const zener_hb_settings *settings);
/* Unknowns of these settings (0 if they are not valid). */
size_t zener_hb_dim(const zener_hb_settings *settings);

/* The scaled balance residual F (zener_hb_dim components) at the coefficients v
 * and Omega and, unless J is NULL, its analytic Jacobian J (dim x (dim + 1),
 * row-major, the last column dF/dln Omega).  Returns ZENER_OK or BAD_INPUT. */
int zener_hb_residual(const zener_params *params, const zener_hb_settings *settings,
                      double Omega, const double *v, double *F, double *J);

/* The orbit at Omega by Newton iteration from the coefficients guess; the solution's
 * coefficients go to coefficients_out (zener_hb_dim of them; may be NULL), the orbit
 * to *out: y0, peaks X and Z of the series on a fine grid (refined by Newton), the
 * harmonics, and the Floquet multipliers: the eigenvalues of the monodromy of the
 * variational equations of eq. 18 along the series (DOP853, rtol = atol = 2e-10,
 * the entries scaled as shooting's; over half a period in the odd basis, whose
 * orbits have z(tau + T/2) = -z(tau); out->steps counts those steps).
 * out->residual is max |F_i|.  Returns the orbit's status: ZENER_OK, NOT_CONVERGED,
 * GSL_FAILED (a singular Jacobian, a residual not finite, the variational equations
 * or the eigensolver, a multiplier or peak beyond double range: never OK with one
 * not finite), MAX_STEPS (the variational equations: the amplitudes are then NaN too),
 * BAD_INPUT or NO_MEMORY.  NOT_CONVERGED also when the residual stalls (see
 * zener_newton_max_iter).  Without a cancel flag it runs to its end: its work is bounded
 * by max_iter evaluations and max_steps steps. */
int zener_hb_solve(const zener_params *params, const zener_hb_settings *settings, double Omega,
                   const double *coefficients_guess, double *coefficients_out, zener_orbit *out);

/* n frequencies one after another, as zener_hb_solve: guess i at coefficients_guess[dim i ..]
 * and its solution to coefficients_out[dim i ..] (may be NULL), dim = zener_hb_dim.
 * progress may be NULL; its done counts finished points; a cancel stops within a Newton
 * iteration or a step of the variational equations (unfinished points CANCELLED).
 * Returns ZENER_OK when every point ran (each has its own status; a bad Omega or guess
 * is that point's BAD_INPUT), CANCELLED, NO_MEMORY or BAD_INPUT (then every point has
 * that status). */
int zener_hb_solve_many(const zener_params *params, const zener_hb_settings *settings, size_t n,
                        const double *Omega, const double *coefficients_guess,
                        double *coefficients_out, zener_orbit *out, zener_progress *progress);

/* Trace the branch through the orbit found from (Omega, coefficients_guess) as
 * zener_continue does, in (coefficients, ln Omega): the same statuses and output. */
int zener_hb_continue(const zener_params *params, const zener_hb_settings *settings,
                      const zener_continuation_settings *continuation, double Omega,
                      const double *coefficients_guess, zener_branch *branch,
                      zener_progress *progress);

/* Branch switching of the balance (settings: the parent's, period 1), kind:
 * ZENER_PITCHFORK, a symmetry-breaking pitchfork of a symmetric branch (zener_hb_continue's,
 * either basis), onto one of the asymmetric pair (the mirror image is the other: even
 * harmonics k negated, c_0 included, odd ones kept), in the full basis of H harmonics of
 * Omega; or ZENER_PERIOD_DOUBLING, a period doubling of any branch, onto the period-2
 * branch (its shift by T is the other half: harmonic k of Omega / 2 times (-1)^k), in the
 * full basis of 2 H harmonics of Omega / 2 (period 2; samples doubled too, unless 0).  The
 * rows hold zener_hb_dim of those settings.  coefficients: the orbit at or near the
 * special point at about Omega (zener_hb_dim(settings) of them, embedded in the new
 * basis: harmonic k to k, or to 2 k of Omega / 2; the modes the orbit lacks set to zero).
 * The special point is found again (Newton on the balance of the modes the orbit keeps,
 * odd harmonics or even ones of Omega / 2, with the bordered singularity of dF/dv's block
 * of the others, in (coefficients, ln Omega)), then the branch leaves it along side (+1
 * or -1: side 1 is the half whose mean of z grows at a pitchfork, the half along the null
 * vector's largest component at a period doubling) times the null vector of dF/dv there
 * (the lost modes only) and is traced as zener_hb_continue does, ending one step past the
 * first pitchfork, period doubling back to period 1 or branch point it meets (another
 * branch: for the pair, the symmetric one at its other pitchfork, located), else at the
 * range's end.  Returns zener_hb_continue's statuses; BAD_INPUT also for a period-2
 * basis beyond 64 unknowns (H > 15) or 4096 samples; NOT_CONVERGED also when the special
 * point is not found within 0.05 of Omega in ln Omega. */
int zener_hb_continue_switch(const zener_params *params, const zener_hb_settings *settings,
                             const zener_continuation_settings *continuation, int kind,
                             double Omega, const double *coefficients, int side,
                             zener_branch *branch, zener_progress *progress);

/* ---- Fold curves: the folds of the balance in two parameters ----
 *
 * A fold (jump frequency) of the balance at one parameter set is continued in
 * (Omega, q), q one of the parameters (settings of period 1), as the solutions of the
 * balance F = 0 with the bordered fold condition g = 0: (J b; c^T 0) (phi; g) = (0; 1),
 * J = dF/dv, which vanishes exactly where J is singular (the borders b, c follow the left
 * and right null vectors from point to point).  The unknowns are the coefficients, then
 * ln |q| (the sign of q is kept), then ln Omega; g's derivatives come from central
 * differences of the analytic Jacobian along the null vector and in ln |q|.  Along
 * the curve, ZENER_FOLD special points are its turning points in Omega, ZENER_TURN
 * ones those in q, and ZENER_CUSP ones those turns where Omega stops as well (the
 * tangent lies in the coefficients alone): there the two folds of a branch meet and
 * vanish, and q is critical for jumps. */
enum zener_parameter {
    ZENER_PARAMETER_XI0 = 0,
    ZENER_PARAMETER_X0 = 1,
    ZENER_PARAMETER_GAMMA = 2,
    ZENER_PARAMETER_N = 3
};
const char *zener_parameter_name(int parameter);  /* "xi0", ...; NULL if unknown */

/* Trace the fold curve through the fold corrected from (Omega, coefficients_guess) at
 * params (Omega held fixed, q free), within Omega_min .. Omega_max of continuation and
 * q_min .. q_max (of q's sign; q != 0), as zener_hb_continue does: the same statuses
 * (NOT_CONVERGED also when the fold corrected from the start has q outside the range)
 * and output, each point's orbit the balanced orbit at its (Omega, q), its unknowns
 * (coefficients, ln |q|) (zener_hb_dim + 1 per row). */
int zener_hb_fold_continue(const zener_params *params, const zener_hb_settings *settings,
                           const zener_continuation_settings *continuation, int parameter,
                           double q_min, double q_max, double Omega,
                           const double *coefficients_guess, zener_branch *branch,
                           zener_progress *progress);

/* ---- Ensembles: many starts at one frequency, classified by where they go ----
 *
 * Each start (z, z', z'') (length units, as zener_solve's y0) is taken at tau0 = phase /
 * Omega, where the base is at X0 cos(phase) (the forcing stays cos(Omega tau): the sweeps
 * start at tau = 0, phase 0), and integrated until it escapes (zener_escaped's test after
 * every step, as the sweeps') or its stroboscopic map settles: at each section tau0 + m T
 * (T = 2 pi / Omega; a step ends exactly there, so a section is as accurate as the
 * stepper), the state is compared with the last max_period sections; the smallest k with
 * zener_section_change (the sweeps' settle measure) <= recurrence_tol, the changes over
 * fewer periods all above sqrt(recurrence_tol) (the k points distinct: a transient decaying
 * with a multiplier near -1 recurs over 2 periods long before it does over 1), is the
 * section's recurrence, and a recurrence of the same k confirm sections in a row settles the start
 * (ZENER_OK, period k).  The work of a start is bounded by max_periods periods
 * (ZENER_UNSETTLED after them) and max_steps steps (ZENER_MAX_STEPS). */
typedef struct {
    int method;            /* a native stepper (zener_method_native): the kernel steps the
                              starts; default dop853, the fastest explicit one (order 8, a
                              step in 12 stages with eq. 18 inlined: bench/results/steppers.md) */
    double rtol;           /* as zener_settings' (0 < rtol <= zener_tolerance_max()) */
    double atol;           /* likewise, in units of X0 */
    long max_periods;      /* forcing periods a start is followed at most (>= 1) */
    int max_period;        /* longest recurrence looked for (1 .. zener_ensemble_period_max()) */
    double recurrence_tol; /* a section recurs when its zener_section_change from one k periods
                              before is at most this (finite, > 0, < 1) */
    int confirm;           /* recurrences of the same k in a row that settle a start (>= 1) */
    long max_steps;        /* step budget per start (> 0) */
    double escape_factor;  /* as in zener_settings (> 1) */
    int coordinates;       /* enum zener_coordinates */
} zener_ensemble_settings;

/* One start's fate. */
typedef struct {
    double section[3];  /* the last section reached, (z, z', z'') in length units; NaN unless
                           OK or UNSETTLED */
    double t_escape;    /* time from the start to the end of the step that escaped (NaN if none) */
    double t_settled;   /* time from the start to the first section of the recurrence that
                           settled it (the first of the confirm in a row; NaN if none) */
    long periods;       /* sections reached */
    long steps;         /* accepted steps */
    int period;         /* k of the recurrence, 0 unless OK */
    int status;         /* OK, ESCAPED (also a state or step gone non-finite), UNSETTLED,
                           MAX_STEPS, GSL_FAILED (the step no longer advances), CANCELLED,
                           BAD_INPUT (a start not finite) */
} zener_start;

void zener_ensemble_settings_default(zener_ensemble_settings *settings);
int zener_ensemble_settings_check(const zener_ensemble_settings *settings);
/* The largest max_period (32). */
int zener_ensemble_period_max(void);

/* n starts (start i at starts[3 i .. 3 i + 2]) over threads as zener_sweep's (0: all online
 * cores; bitwise the same results for any thread count), to out[i] and, unless orbit is
 * NULL, the attractor's section points to orbit[3 max_period i ..] (max_period rows of 3,
 * row j the section at tau0 + m T with m = j modulo k, of the last k; NaN past row k and
 * unless OK).  progress may be NULL; its done counts finished starts; a cancel stops within
 * a step (unfinished starts CANCELLED).  Returns ZENER_OK when every start ran (each has its
 * own status), CANCELLED, or BAD_INPUT for bad arguments (then every start has that status;
 * a start not finite is its own BAD_INPUT). */
int zener_ensemble(const zener_params *params, const zener_ensemble_settings *settings,
                   double Omega, double phase, size_t n, const double *starts, int threads,
                   zener_start *out, double *orbit, zener_progress *progress);

#ifdef __cplusplus
}
#endif

#endif
