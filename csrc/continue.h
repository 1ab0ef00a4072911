/* continue.h: the pseudo-arclength driver and the residual interface it
 * continues (internal; see continue.c).
 *
 * A residual is a problem F(u) = 0 in u = (v_0 .. v_{dim-1}, ln Omega), dim
 * equations, whose solutions stand for periodic orbits: shooting's period map
 * (shoot.c) is one, with v the scaled initial state; harmonic balance, with v
 * the Fourier coefficients, is the next.  As with GSL's gsl_odeiv2_step_type,
 * a residual is a table of functions (the type, one static instance per kind)
 * and the state one problem of that kind carries. */
#ifndef ZENER_CONTINUE_H
#define ZENER_CONTINUE_H

#include "model.h"

/* Most unknowns besides ln Omega a residual may have: the driver's bordered
 * systems have dim + 1 unknowns and are solved by zener_linear_solve. */
#define ZENER_CONTINUE_MAX_DIM (ZENER_LINEAR_MAX - 1)

typedef struct {
    const char *name;
    /* F (dim components) and its Jacobian J (dim x (dim + 1), row-major, the
     * last column dF/dln Omega) at u (dim + 1 components); *norm the size of F
     * that is compared with the residual's tol; *steps increased by the work
     * done (integrator steps; 0 for a residual without time integration).  The
     * state keeps what orbit needs of this last evaluated point.  Returns
     * ZENER_OK or a zener_status saying why F could not be evaluated. */
    int (*evaluate)(void *state, const double *u, double *F, double *J, double *norm, long *steps);
    /* The orbit of the last evaluated point: every field but iterations,
     * residual, steps and status, which the driver sets.  Returns ZENER_OK or
     * a zener_status (the orbit's fields then may be NaN). */
    int (*orbit)(void *state, zener_orbit *out);
    /* Optional (NULL: none): a fold (dOmega/ds = 0) or a branch point (dF/dv singular
     * without a turn), located or interpolated, at the unknowns u (dim + 1), that is
     * another special point (shooting: a symmetry-breaking pitchfork, which the tangent
     * may see as a turn) is made that one here: sp's kind, place and critical multiplier,
     * u moved to it.  Left as they are otherwise, or when the test could not be made (the
     * return value then a zener_status).  *steps adds work; the state's last evaluated
     * point may change. */
    int (*classify)(void *state, double *u, zener_special_point *sp, long *steps);
} zener_residual_type;

typedef struct {
    const zener_residual_type *type;
    void *state;        /* the problem, passed to type's functions */
    size_t dim;         /* unknowns besides ln Omega (1 .. ZENER_CONTINUE_MAX_DIM) */
    double tol;         /* a point is converged once evaluate's norm <= tol (> 0) */
    int max_iter;       /* corrector iterations for the first point, at fixed Omega (> 0) */
    /* Optional, for a residual with a second parameter among its unknowns (a fold
     * curve's): has_parameter != 0 says unknown `parameter` (< dim) is one; the
     * trace then also ends, on the bound, where it leaves [lower, upper], and the
     * turning points of the branch in it (its tangent component changing sign) are
     * special points of kind ZENER_TURN. */
    int has_parameter;
    size_t parameter;
    double lower, upper;
    /* 1: every solution is a symmetric orbit and F does not see the symmetry-breaking
     * modes (a balance in odd harmonics only), so that a multiplier crossing +1 where
     * det dF/dv keeps its sign is a pitchfork; 0: the residual sees every mode. */
    int symmetric;
    /* 1: the trace ends (ZENER_OK) one step past the first pitchfork or branch point it
     * meets: a branch switched onto has reached another branch there. */
    int stop_at_crossing;
    /* Optional (NULL: never): called with each branch point the trace accepts after the
     * first (its unknowns u, dim + 1, and its orbit); non-zero ends the trace there, with
     * ZENER_TRACE_STOPPED, so that the caller goes on from it with another residual
     * (zener_continue: more shooting segments). */
    int (*stop)(void *data, const double *u, const zener_orbit *orbit);
    void *stop_data;
    size_t points_before;  /* progress->done counts these more: a trace going on from another */
} zener_residual;

/* zener_trace's return when r->stop ended it (internal: never a zener_status). */
#define ZENER_TRACE_STOPPED (-1)

/* The start of every trace: empties branch (no points, no special points; branch may
 * be NULL) and returns ZENER_OK if the settings and the branch's buffers are valid,
 * else ZENER_BAD_INPUT. */
int zener_branch_open(const zener_continuation_settings *cs, zener_branch *branch);

/* Trace the branch of r through the point corrected from u0 at fixed Omega
 * (dim + 1 components, ln Omega last, inside the range of cs), as zener_continue
 * describes: the same statuses, the same output. */
int zener_trace(const zener_residual *r, const zener_continuation_settings *cs, const double *u0,
                zener_branch *branch, zener_progress *progress);

/* Trace the branch of r that leaves u0 (dim + 1 components: a point where branches cross,
 * as a branch point, a pitchfork or a period doubling of another branch) by the step v
 * (dim + 1, nonzero; its length the first step's, which may be shorter than cs->ds): its
 * first point is corrected from u0 + v on the hyperplane normal to v, its tangent along
 * v; then as zener_trace, from step cs->ds on. */
int zener_trace_from(const zener_residual *r, const zener_continuation_settings *cs,
                     const double *u0, const double *v, zener_branch *branch,
                     zener_progress *progress);
/* Append src's points from index 1 on (its point 0 being dst's last point; all of them to
 * an empty dst) and its special
 * points to dst, their arclength s and indices moved to follow dst's, growing dst's
 * buffers if the core owns them; the first dim of each src row of src_dim unknowns go to
 * dst's rows (dim), if dst keeps them.  Returns ZENER_OK, FULL (what fits is appended) or
 * NO_MEMORY. */
int zener_branch_append(zener_branch *dst, size_t dim, const zener_branch *src, size_t src_dim);

#endif
