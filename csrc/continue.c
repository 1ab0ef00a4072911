/* continue.c: pseudo-arclength continuation of a residual F(u) = 0 through folds.
 *
 * u = (v, ln Omega) with dim + 1 components and F has dim: its solutions form
 * a curve, a branch, traced by an Euler predictor along the unit tangent and a
 * Newton corrector on F(u) = 0 bordered by the arclength condition
 * t . (u - u_p) = 0.  What v is and which orbit a solution stands for is the
 * residual's business (continue.h); here nothing depends on it.
 *
 * Special points, each refined to the zero of its test function between two branch points:
 * - a pitchfork where the orbit's symmetry changes (the mean of z through 0, or from or to
 *   0): first, since the trace may walk from one branch onto another there, the tangent
 *   turning or not, and near it the tangent is ill-determined (dF/du loses rank) and may
 *   flip for one point, which would look like a pair of folds;
 * - a fold where the tangent's ln Omega component changes sign;
 * - a branch point where det dF/dv (the Jacobian without its ln Omega column) changes sign
 *   without a turn;
 * - a pitchfork where a multiplier crosses +1 and det dF/dv does not change sign (the
 *   residual does not see the mode: a balance in odd harmonics only, whose orbits are
 *   symmetric, at a symmetry-breaking pitchfork);
 * - period doublings (a real multiplier through -1) and Neimark-Sacker points (a complex
 *   pair through |mu| = 1) from the orbits' Floquet multipliers;
 * - turning points in a residual's parameter where its tangent component changes sign.
 * The residual's classify hook may then name a fold or a branch point more precisely. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "continue.h"

/* Step control (step_control): grow after an easy corrector, shrink after a hard one. */
#define EASY_ITER 3
#define HARD_ITER 6
#define STEP_GROW 1.5
#define STEP_SHRINK 0.5
/* Fold and turn refinement (Illinois on a component of the tangent), and that of the
 * other special points (Illinois on their test function along the chord between two
 * branch points, until the bracket is LOCATE_TOL of the chord). */
#define FOLD_ITER 60
#define FOLD_TANGENT_TOL 1e-11
#define LOCATE_TOL 1e-12
/* A trace ends where a step passes within CLOSED_NEAR step lengths of its first point,
 * CLOSED_STEPS step lengths or more of arclength after it: the branch has closed. */
#define CLOSED_NEAR 0.25
#define CLOSED_STEPS 10.0
/* Two pitchforks met one interval apart within this (relative, in Omega) are one. */
#define PITCHFORK_SAME 1e-9
/* A located turn is a cusp when the tangent's ln Omega component is below this too
 * (at a smooth turn it is of order one; at a cusp as small as the location's error). */
#define CUSP_TANGENT_TOL 1e-6
/* The largest step (zener_continuation_ds_limit): the arclength's units are the orbit's
 * own size (X0) and ln Omega, and a step of a factor e in Omega still sees the
 * resonance of eq. 18 coming (the tangent turns by more than max_turn); 2-3 times more
 * stepped over it whole (Params(3, 0.1, -0.1) and 95 others, both directions). */
#define DS_LIMIT 1.0
/* An owned branch's first buffers (then doubled as needed). */
#define FIRST_POINTS 256
#define FIRST_SPECIAL 16

#define MAX_UNKNOWNS (ZENER_CONTINUE_MAX_DIM + 1)
#define N_MULTIPLIERS ((int)(sizeof(((zener_orbit *)0)->mu_re) / sizeof(double)))

static const char *const SPECIAL_NAMES[] = {"fold", "period_doubling", "neimark_sacker", "turn",
                                            "cusp", "pitchfork", "branch_point"};
#define N_SPECIALS ((int)(sizeof SPECIAL_NAMES / sizeof SPECIAL_NAMES[0]))

void zener_continuation_settings_default(zener_continuation_settings *c)
{
    c->Omega_min = 0.1;
    c->Omega_max = 100.0;
    c->ds = 0.01;
    c->ds_min = 1e-7;
    c->ds_max = 0.05;
    c->max_turn = 0.2;
    c->max_iter = 8;
    c->direction = 1;
}

int zener_continuation_settings_check(const zener_continuation_settings *c)
{
    if (c == NULL)
        return ZENER_BAD_INPUT;
    if (!zener_omega_check(c->Omega_min) || !zener_omega_check(c->Omega_max) ||
        !(c->Omega_max > c->Omega_min) ||
        !(isfinite(c->ds_min) && c->ds_min > 0.0) ||
        !(isfinite(c->ds) && c->ds >= c->ds_min) ||
        !(isfinite(c->ds_max) && c->ds_max >= c->ds && c->ds_max <= DS_LIMIT) ||
        !(isfinite(c->max_turn) && c->max_turn > 0.0) || c->max_iter <= 0 || c->direction == 0)
        return ZENER_BAD_INPUT;
    return ZENER_OK;
}

double zener_continuation_ds_limit(void)
{
    return DS_LIMIT;
}

const char *zener_special_name(int kind)
{
    return (kind >= 0 && kind < N_SPECIALS) ? SPECIAL_NAMES[kind] : "unknown";
}

zener_branch *zener_branch_alloc(size_t max_points, size_t max_special, int keep_unknowns)
{
    if (max_points < 1)
        return NULL;
    zener_branch *b = calloc(1, sizeof *b);
    if (b == NULL)
        return NULL;
    b->owned = 1;
    b->keep_unknowns = (keep_unknowns != 0);
    b->max_points = max_points;
    b->max_special = max_special;
    b->capacity = (max_points < FIRST_POINTS) ? max_points : FIRST_POINTS;
    b->special_capacity = (max_special < FIRST_SPECIAL) ? max_special : FIRST_SPECIAL;
    b->points = malloc(b->capacity * sizeof b->points[0]);
    if (b->special_capacity > 0)
        b->special = malloc(b->special_capacity * sizeof b->special[0]);
    if (b->points == NULL || (b->special_capacity > 0 && b->special == NULL)) {
        zener_branch_free(b);
        return NULL;
    }
    return b;
}

void zener_branch_free(zener_branch *b)
{
    if (b == NULL || !b->owned)
        return;
    free(b->points);
    free(b->special);
    free(b->unknowns);
    free(b->special_unknowns);
    free(b);
}

int zener_branch_open(const zener_continuation_settings *cs, zener_branch *b)
{
    if (b == NULL)
        return ZENER_BAD_INPUT;
    b->n_points = b->n_special = 0;
    if (!b->owned) {  /* the caller's buffers, their full size */
        b->capacity = b->max_points;
        b->special_capacity = b->max_special;
    }
    if (zener_continuation_settings_check(cs) != ZENER_OK || b->max_points < 1 ||
        b->points == NULL || b->capacity < 1 || b->capacity > b->max_points ||
        b->special_capacity > b->max_special || (b->special_capacity > 0 && b->special == NULL))
        return ZENER_BAD_INPUT;
    return ZENER_OK;
}

/* p reallocated to n items of size bytes (n, size > 0); NULL if that failed (p is
 * then as it was). */
static void *resized(void *p, size_t n, size_t size)
{
    return (n > SIZE_MAX / size) ? NULL : realloc(p, n * size);
}

/* An owned branch's rows of unknowns (dim each) for its capacities. */
static int unknowns_resize(zener_branch *b, size_t dim)
{
    if (!b->owned || !b->keep_unknowns)
        return ZENER_OK;
    double *u = resized(b->unknowns, b->capacity, dim * sizeof(double));
    if (u == NULL)
        return ZENER_NO_MEMORY;
    b->unknowns = u;
    if (b->special_capacity > 0) {
        u = resized(b->special_unknowns, b->special_capacity, dim * sizeof(double));
        if (u == NULL)
            return ZENER_NO_MEMORY;
        b->special_unknowns = u;
    }
    return ZENER_OK;
}

/* The next capacity of an owned buffer of `capacity` entries, at most `most`. */
static size_t doubled(size_t capacity, size_t most)
{
    return (capacity > most / 2) ? most : 2 * capacity;
}

/* Room for one more point (ZENER_OK), growing an owned branch's buffers. */
static int point_room(zener_branch *b, size_t dim)
{
    if (b->n_points < b->capacity)
        return ZENER_OK;
    if (!b->owned || b->capacity >= b->max_points)
        return ZENER_FULL;
    const size_t cap = doubled(b->capacity, b->max_points);
    zener_branch_point *p = resized(b->points, cap, sizeof b->points[0]);
    if (p == NULL)
        return ZENER_NO_MEMORY;
    b->points = p;
    b->capacity = cap;
    return unknowns_resize(b, dim);
}

/* Room for one more special point (ZENER_OK), growing an owned branch's buffers;
 * ZENER_FULL at max_special. */
static int special_room(zener_branch *b, size_t dim)
{
    if (b->n_special < b->special_capacity)
        return ZENER_OK;
    if (!b->owned || b->special_capacity >= b->max_special)
        return ZENER_FULL;
    const size_t cap = doubled(b->special_capacity, b->max_special);
    zener_special_point *sp = resized(b->special, cap, sizeof b->special[0]);
    if (sp == NULL)
        return ZENER_NO_MEMORY;
    b->special = sp;
    b->special_capacity = cap;
    return unknowns_resize(b, dim);
}

/* A continued point with what special-point detection needs of it. */
typedef struct {
    double u[MAX_UNKNOWNS];
    double t[MAX_UNKNOWNS];  /* unit tangent */
    double s;                /* arclength */
    int singular_sign;       /* sign of det dF/dv (0: unknown) */
    double singular_log;     /* ln |det dF/dv| */
} branch_node;

/* The driver's working memory: the last evaluation and the bordered system. */
typedef struct {
    const zener_residual *r;
    const zener_continuation_settings *cs;
    size_t n;                                          /* unknowns, r->dim + 1, ln Omega last */
    double u[MAX_UNKNOWNS];                            /* the last evaluated point */
    double F[ZENER_CONTINUE_MAX_DIM];                  /* F(u) */
    double J[ZENER_CONTINUE_MAX_DIM * MAX_UNKNOWNS];   /* dF/du, row-major, dim x n */
    double norm;                                       /* the residual's size of F(u) */
    double A[MAX_UNKNOWNS * MAX_UNKNOWNS];             /* the bordered matrix, n x n */
    int no_memory;                                     /* a special point found no room */
    int crossed;                                       /* branches cross in the last interval */
} tracer;

/* A = (J; c), the Jacobian bordered by the row c. */
static void border(tracer *tr, const double *c)
{
    const size_t n = tr->n, rows = n - 1;
    memcpy(tr->A, tr->J, rows * n * sizeof tr->J[0]);
    memcpy(tr->A + rows * n, c, n * sizeof c[0]);
}

/* Newton on F(u) = 0 with c . (u - u_p) = 0, from u_p, leaving the solution in
 * tr->u; *iterations counts evaluations, *steps adds their work. */
static int correct(tracer *tr, int max_iter, const double *u_p, const double *c, int *iterations,
                   long *steps)
{
    const size_t n = tr->n, last = n - 1;
    double b[MAX_UNKNOWNS];
    memcpy(tr->u, u_p, n * sizeof u_p[0]);
    for (*iterations = 1; *iterations <= max_iter; (*iterations)++) {
        const int rc = tr->r->type->evaluate(tr->r->state, tr->u, tr->F, tr->J, &tr->norm, steps);
        if (rc != ZENER_OK)
            return rc;
        if (tr->norm <= tr->r->tol)
            return ZENER_OK;
        border(tr, c);
        b[last] = 0.0;
        for (size_t i = 0; i < n; i++)
            b[last] -= c[i] * (tr->u[i] - u_p[i]);
        for (size_t i = 0; i < last; i++)
            b[i] = -tr->F[i];
        if (zener_linear_solve(n, tr->A, b) != ZENER_OK)
            return ZENER_GSL_FAILED;
        for (size_t i = 0; i < n; i++)
            tr->u[i] += b[i];
    }
    *iterations = max_iter;
    return ZENER_NOT_CONVERGED;
}

/* Unit tangent at tr->u: J t = 0 with t_old . t > 0. */
static int tangent(tracer *tr, const double *t_old, double *t)
{
    const size_t n = tr->n, last = n - 1;
    border(tr, t_old);
    for (size_t i = 0; i < last; i++)
        t[i] = 0.0;
    t[last] = 1.0;
    if (zener_linear_solve(n, tr->A, t) != ZENER_OK)
        return ZENER_GSL_FAILED;
    double norm = 0.0;
    for (size_t i = 0; i < n; i++)
        norm += t[i] * t[i];
    norm = sqrt(norm);
    for (size_t i = 0; i < n; i++)
        t[i] /= norm;
    return ZENER_OK;
}

/* ln |det dF/dv| at the last evaluation, its sign in *sign (0 if it could not be had). */
static double singular_log(tracer *tr, int *sign)
{
    const size_t dim = tr->n - 1;
    double A[ZENER_CONTINUE_MAX_DIM * ZENER_CONTINUE_MAX_DIM];
    for (size_t i = 0; i < dim; i++)
        memcpy(&A[i * dim], &tr->J[i * tr->n], dim * sizeof A[0]);
    return zener_linear_log_det(dim, A, sign);
}

/* Branch point k from the last evaluation, node being its place on the branch (its
 * unknowns kept only if its orbit is: a failed point is not on the branch). */
static int point_fill(tracer *tr, const branch_node *node, int iterations, long steps,
                      zener_branch *br, size_t k)
{
    zener_branch_point *out = &br->points[k];
    const int rc = tr->r->type->orbit(tr->r->state, &out->orbit);
    out->orbit.iterations = iterations;
    out->orbit.residual = tr->norm;
    out->orbit.steps = steps;
    out->orbit.status = rc;
    out->s = node->s;
    out->dOmega_ds = exp(tr->u[tr->n - 1]) * node->t[tr->n - 1];
    out->segments = 1;
    if (rc == ZENER_OK && br->unknowns != NULL)
        memcpy(&br->unknowns[k * tr->r->dim], tr->u, tr->r->dim * sizeof tr->u[0]);
    return rc;
}

/* The multiplier nearest `target` (+1 or -1). */
static int nearest_multiplier(const zener_orbit *o, double target)
{
    int best = 0;
    for (int i = 1; i < N_MULTIPLIERS; i++)
        if (hypot(o->mu_re[i] - target, o->mu_im[i]) <
            hypot(o->mu_re[best] - target, o->mu_im[best]))
            best = i;
    return best;
}

/* Re prod (mu - target) = det(M - target I): changes sign when a real multiplier
 * crosses target (+1 or -1). */
static double multiplier_test(const zener_orbit *o, double target)
{
    double re = 1.0, im = 0.0;
    for (int i = 0; i < N_MULTIPLIERS; i++) {
        const double a = o->mu_re[i] - target, b = o->mu_im[i];
        const double r = re * a - im * b;
        im = re * b + im * a;
        re = r;
    }
    return re;
}

/* |mu| - 1 of the complex pair, NaN when all multipliers are real. */
static double neimark_sacker_test(const zener_orbit *o)
{
    for (int i = 0; i < N_MULTIPLIERS; i++)
        if (o->mu_im[i] != 0.0)
            return hypot(o->mu_re[i], o->mu_im[i]) - 1.0;
    return NAN;
}

/* An orbit is symmetric, (z, tau) -> (-z, tau + T/2) mapping it onto itself, when the
 * mean of z is below this (relative to its peak): integration error, not asymmetry. */
#define SYMMETRIC_TOL 1e-8
/* The test of the symmetry test function (not a kind): the mean of z. */
#define SYMMETRY_TEST (-1)

/* The symmetry test function: the mean of z, 0 on a symmetric orbit (NaN: not known). */
static double symmetry_test(const zener_orbit *o)
{
    return (fabs(o->z_mean) <= SYMMETRIC_TOL * o->Z) ? 0.0 : o->z_mean;
}

/* The test function of a special point of kind (not a fold or turn) at orbit o: a
 * branch point's is det dF/dv at the last evaluation, divided by e^ref (its size at the
 * ends of the interval), the symmetry test's the mean of z, the others' the
 * multipliers'. */
static double special_test(tracer *tr, int kind, const zener_orbit *o, double ref)
{
    int sign;
    switch (kind) {
    case SYMMETRY_TEST:
        return symmetry_test(o);
    case ZENER_BRANCH_POINT: {
        const double ln = singular_log(tr, &sign);
        return (sign == 0) ? ((ln == -INFINITY) ? 0.0 : NAN) : sign * exp(ln - ref);
    }
    case ZENER_PERIOD_DOUBLING:
        return multiplier_test(o, -1.0);
    case ZENER_NEIMARK_SACKER:
        return neimark_sacker_test(o);
    default: /* a pitchfork the residual does not see */
        return multiplier_test(o, 1.0);
    }
}

/* The critical multiplier of a special point of kind: the complex one (Neimark-Sacker),
 * else the one nearest -1 (period doubling) or +1. */
static int critical_multiplier(const zener_orbit *o, int kind)
{
    if (kind == ZENER_NEIMARK_SACKER) {
        int k;
        for (k = 0; k < N_MULTIPLIERS - 1 && o->mu_im[k] == 0.0; k++)
            ;
        return k;
    }
    return nearest_multiplier(o, (kind == ZENER_PERIOD_DOUBLING) ? -1.0 : 1.0);
}

/* The special point's unknowns into its row of br->special_unknowns, if kept. */
static void special_unknowns(const tracer *tr, zener_branch *br, const double *u)
{
    if (br->special_unknowns != NULL)
        memcpy(&br->special_unknowns[br->n_special * tr->r->dim], u,
               tr->r->dim * sizeof u[0]);
}

/* The special point being added at unknowns u0, its kind set: a fold or branch point the
 * residual's classify hook may make another kind (moving it), then its unknowns kept. */
static void special_classify(const tracer *tr, zener_branch *br, const double *u0, long *steps)
{
    zener_special_point *sp = &br->special[br->n_special];
    double u[MAX_UNKNOWNS];
    memcpy(u, u0, tr->n * sizeof u[0]);
    if ((sp->kind == ZENER_FOLD || sp->kind == ZENER_BRANCH_POINT) &&
        tr->r->type->classify != NULL)
        tr->r->type->classify(tr->r->state, u, sp, steps);  /* not made: as found */
    special_unknowns(tr, br, u);
}

/* Whether the special point being added is a pitchfork the one before it already is, one
 * interval earlier: a trace that steps off the symmetric orbit for one point sees the
 * pitchfork it passes twice. */
static int seen_twice(const zener_branch *br)
{
    const zener_special_point *sp = &br->special[br->n_special], *before = sp - 1;
    return br->n_special > 0 && sp->kind == ZENER_PITCHFORK && before->kind == ZENER_PITCHFORK &&
           sp->index - before->index <= 1 &&
           fabs(sp->Omega - before->Omega) <= PITCHFORK_SAME * sp->Omega;
}

/* The special point of kind at the orbit o, arclength s, located or not, to br. */
static void special_add(tracer *tr, int kind, long index, int located, double s,
                        const zener_orbit *o, const double *u, zener_branch *br, long *steps)
{
    zener_special_point *sp = &br->special[br->n_special];
    const int k = critical_multiplier(o, kind);
    sp->kind = kind;
    sp->index = index;
    sp->located = located;
    sp->s = s;
    sp->Omega = o->Omega;
    sp->X = o->X;
    sp->Z = o->Z;
    sp->mu_re = o->mu_re[k];
    sp->mu_im = o->mu_im[k];
    if (kind == ZENER_PITCHFORK && sp->mu_im == 0.0 && sp->mu_re > 0.0)
        sp->mu_re = -sqrt(sp->mu_re);  /* the half-period map's eigenvalue, as shooting's */
    special_classify(tr, br, u, steps);
    if (!seen_twice(br))
        br->n_special++;
}

/* A special point interpolated linearly where its test function (ga at a, gb at b)
 * changes sign, its multiplier the nearer point's. */
static void special_interpolated(tracer *tr, int kind, long index, double ga, double gb,
                                 const branch_node *na, const branch_node *nb,
                                 const zener_branch_point *a, const zener_branch_point *b,
                                 zener_branch *br, long *steps)
{
    const double f = ga / (ga - gb);
    double u[MAX_UNKNOWNS];
    for (size_t i = 0; i < tr->n; i++)
        u[i] = na->u[i] + f * (nb->u[i] - na->u[i]);
    zener_orbit o = (f < 0.5) ? a->orbit : b->orbit;
    o.Omega = a->orbit.Omega + f * (b->orbit.Omega - a->orbit.Omega);
    o.X = a->orbit.X + f * (b->orbit.X - a->orbit.X);
    o.Z = a->orbit.Z + f * (b->orbit.Z - a->orbit.Z);
    special_add(tr, kind, index, 0, a->s + f * (b->s - a->s), &o, u, br, steps);
}

/* A sign change of a function of sigma, bracketed: f_lo at lo, f_hi at hi, and which
 * end moved last (side), for the Illinois method (regula falsi, the end that stays put
 * twice running halved in weight). */
typedef struct {
    double lo, f_lo, hi, f_hi;
    int side;
} bracket;

/* The next sigma to try: the secant through the two ends. */
static double illinois_next(const bracket *x)
{
    return (x->lo * x->f_hi - x->hi * x->f_lo) / (x->f_hi - x->f_lo);
}

/* The bracket narrowed by the value f at sigma. */
static void illinois(bracket *x, double sigma, double f)
{
    if ((f < 0.0) == (x->f_hi < 0.0)) {
        x->hi = sigma;
        x->f_hi = f;
        if (x->side == -1)
            x->f_lo *= 0.5;
        x->side = -1;
    } else {
        x->lo = sigma;
        x->f_lo = f;
        if (x->side == 1)
            x->f_hi *= 0.5;
        x->side = 1;
    }
}

/* The zero of tangent component c between nodes a and b (b reached from a with step
 * ds), a special point of that kind: Illinois on sigma for t_c at the point corrected
 * from a + sigma t_a.  Returns ZENER_OK if located (and then adds it to br). */
static int turn_locate(tracer *tr, size_t c, int kind, const branch_node *a,
                       const branch_node *b, double ds, long index, zener_branch *br,
                       long *steps)
{
    const size_t n = tr->n;
    bracket x = {0.0, a->t[c], ds, b->t[c], 0};
    int iterations;
    double t[MAX_UNKNOWNS], u_p[MAX_UNKNOWNS];
    for (int it = 0; it < FOLD_ITER; it++) {
        const double sigma = illinois_next(&x);
        for (size_t i = 0; i < n; i++)
            u_p[i] = a->u[i] + sigma * a->t[i];
        if (correct(tr, tr->cs->max_iter, u_p, a->t, &iterations, steps) != ZENER_OK ||
            tangent(tr, a->t, t) != ZENER_OK)
            return ZENER_GSL_FAILED;
        if (fabs(t[c]) <= FOLD_TANGENT_TOL || x.hi - x.lo <= 1e-12 * ds) {
            zener_orbit o;
            if (tr->r->type->orbit(tr->r->state, &o) != ZENER_OK)
                return ZENER_GSL_FAILED;
            const int cusp = (kind == ZENER_TURN && fabs(t[n - 1]) <= CUSP_TANGENT_TOL);
            special_add(tr, cusp ? ZENER_CUSP : kind, index, 1, a->s + sigma, &o, tr->u, br,
                        steps);
            return ZENER_OK;
        }
        illinois(&x, sigma, t[c]);
    }
    return ZENER_NOT_CONVERGED;
}

/* The zero of a test function (special_test's test: ga at a, gb at b; ref as it takes
 * it) between nodes a and b, a special point of kind: Illinois on sigma along the chord
 * from a to b, each point corrected on the hyperplane normal to the chord (the tangent is
 * not trusted: near a branch point it is ill-determined).  Returns ZENER_OK if located
 * (and adds it to br). */
static int test_locate(tracer *tr, int test, int kind, const branch_node *a,
                       const branch_node *b, double ga, double gb, double ref, long index,
                       zener_branch *br, long *steps)
{
    const size_t n = tr->n;
    double d[MAX_UNKNOWNS], length = 0.0;
    for (size_t i = 0; i < n; i++) {
        d[i] = b->u[i] - a->u[i];
        length += d[i] * d[i];
    }
    length = sqrt(length);
    if (!(length > 0.0))
        return ZENER_NOT_CONVERGED;
    for (size_t i = 0; i < n; i++)
        d[i] /= length;
    bracket x = {0.0, ga, length, gb, 0};
    double u_p[MAX_UNKNOWNS];
    int iterations;
    for (int it = 0; it < FOLD_ITER; it++) {
        const double sigma = illinois_next(&x);
        for (size_t i = 0; i < n; i++)
            u_p[i] = a->u[i] + sigma * d[i];
        zener_orbit o;
        if (correct(tr, tr->cs->max_iter, u_p, d, &iterations, steps) != ZENER_OK ||
            tr->r->type->orbit(tr->r->state, &o) != ZENER_OK)
            return ZENER_GSL_FAILED;
        const double g = special_test(tr, test, &o, ref);
        if (!isfinite(g))
            return ZENER_GSL_FAILED;
        if (g == 0.0 || x.hi - x.lo <= LOCATE_TOL * length) {
            special_add(tr, kind, index, 1, a->s + sigma / length * (b->s - a->s), &o, tr->u,
                        br, steps);
            return ZENER_OK;
        }
        illinois(&x, sigma, g);
    }
    return ZENER_NOT_CONVERGED;
}

/* Whether br has room for one more special point (grown if the core owns it); an
 * allocation that failed is noted in tr, the trace then ends with ZENER_NO_MEMORY. */
static int has_room(tracer *tr, zener_branch *br)
{
    const int rc = special_room(br, tr->r->dim);
    if (rc == ZENER_NO_MEMORY)
        tr->no_memory = 1;
    return rc == ZENER_OK;
}

/* A zero of tangent component c between nodes a and b: located, or interpolated. */
static void turn_detect(tracer *tr, size_t c, int kind, const branch_node *a,
                        const branch_node *b, double ds, zener_branch *br, size_t k, long *steps)
{
    if ((a->t[c] < 0.0) == (b->t[c] < 0.0) || !has_room(tr, br))
        return;
    if (turn_locate(tr, c, kind, a, b, ds, (long)k - 1, br, steps) != ZENER_OK)
        special_interpolated(tr, kind, (long)k - 1, a->t[c], b->t[c], a, b, &br->points[k - 1],
                             &br->points[k], br, steps);
}

/* A zero of a test function (special_test's test) between branch points k - 1 and k
 * (nodes a, b), a special point of kind: located, or interpolated.  Returns 1 if the
 * test function changes sign there (or reaches 0 at one end only). */
static int test_detect(tracer *tr, int test, int kind, const branch_node *a,
                       const branch_node *b, zener_branch *br, size_t k, long *steps)
{
    const zener_orbit *oa = &br->points[k - 1].orbit, *ob = &br->points[k].orbit;
    double ga, gb, ref = 0.0;
    if (test == ZENER_BRANCH_POINT) {
        ref = fmax(a->singular_log, b->singular_log);
        ga = a->singular_sign * exp(a->singular_log - ref);
        gb = b->singular_sign * exp(b->singular_log - ref);
    } else {
        ga = special_test(tr, test, oa, ref);
        gb = special_test(tr, test, ob, ref);
    }
    if (!(isfinite(ga) && isfinite(gb)) || (ga == 0.0 && gb == 0.0) ||
        (ga != 0.0 && gb != 0.0 && (ga < 0.0) == (gb < 0.0)))
        return 0;
    if (has_room(tr, br) &&
        test_locate(tr, test, kind, a, b, ga, gb, ref, (long)k - 1, br, steps) != ZENER_OK)
        special_interpolated(tr, kind, (long)k - 1, ga, gb, a, b, &br->points[k - 1],
                             &br->points[k], br, steps);
    return 1;
}

/* Special points between branch points k - 1 and k (nodes a, b).  Where the orbit's
 * symmetry changes (an asymmetric orbit's mean of z through 0, to a mirror image, or
 * from or to a symmetric orbit) the branch has met a pitchfork, which the multiplier
 * tests may not see: the trace may walk from one branch onto another there, det dF/dv
 * keeping its sign and the tangent turning or not.  The classify hook names it. */
static void detect_special(tracer *tr, const branch_node *a, const branch_node *b, double ds,
                           zener_branch *br, size_t k, long *steps)
{
    const size_t last = tr->n - 1;
    const int turn = (a->t[last] < 0.0) != (b->t[last] < 0.0);
    const int singular = (a->singular_sign != 0 && b->singular_sign != 0 &&
                          a->singular_sign != b->singular_sign);
    tr->crossed = test_detect(tr, SYMMETRY_TEST, ZENER_BRANCH_POINT, a, b, br, k, steps);
    if (tr->crossed)
        ;  /* the crossing accounts for the turn or the singular Jacobian */
    else if (turn)
        turn_detect(tr, last, ZENER_FOLD, a, b, ds, br, k, steps);
    else if (singular)
        tr->crossed = test_detect(tr, ZENER_BRANCH_POINT, ZENER_BRANCH_POINT, a, b, br, k, steps);
    else if (tr->r->symmetric)
        test_detect(tr, ZENER_PITCHFORK, ZENER_PITCHFORK, a, b, br, k, steps);
    if (tr->r->has_parameter)
        turn_detect(tr, tr->r->parameter, ZENER_TURN, a, b, ds, br, k, steps);
    test_detect(tr, ZENER_PERIOD_DOUBLING, ZENER_PERIOD_DOUBLING, a, b, br, k, steps);
    test_detect(tr, ZENER_NEIMARK_SACKER, ZENER_NEIMARK_SACKER, a, b, br, k, steps);
}

/* Whether u is past an end of the range, Omega's or the parameter's; if so the
 * component and the bound it passed. */
static int past_end(const tracer *tr, const double *u, size_t *c, double *bound)
{
    const size_t last = tr->n - 1;
    const double ln_min = log(tr->cs->Omega_min), ln_max = log(tr->cs->Omega_max);
    if (u[last] < ln_min || u[last] > ln_max) {
        *c = last;
        *bound = (u[last] > ln_max) ? ln_max : ln_min;
        return 1;
    }
    const zener_residual *r = tr->r;
    if (r->has_parameter && (u[r->parameter] < r->lower || u[r->parameter] > r->upper)) {
        *c = r->parameter;
        *bound = (u[r->parameter] > r->upper) ? r->upper : r->lower;
        return 1;
    }
    return 0;
}

static void progress_set(zener_progress *progress, size_t done)
{
    if (progress != NULL)
        __atomic_store_n(&progress->done, (long)done, __ATOMIC_RELAXED);
}

/* The first point, corrected from u0 at fixed Omega (v NULL) or from a step along v,
 * its tangent pointing in the direction asked for: branch point 0 and *node. */
static int trace_start(tracer *tr, const double *u0, const double *v, zener_branch *br,
                       branch_node *node)
{
    const size_t n = tr->n, last = n - 1;
    double u_p[MAX_UNKNOWNS], fix[MAX_UNKNOWNS] = {0.0}, t_dir[MAX_UNKNOWNS] = {0.0};
    if (v == NULL) {  /* at u0's Omega, the tangent pointing the direction asked for */
        fix[last] = 1.0;
        t_dir[last] = (tr->cs->direction > 0) ? 1.0 : -1.0;
        memcpy(u_p, u0, n * sizeof u0[0]);
    } else {  /* the step v from u0, corrected normal to it, the tangent along v */
        double norm = 0.0;
        for (size_t i = 0; i < n; i++)
            norm += v[i] * v[i];
        norm = sqrt(norm);
        for (size_t i = 0; i < n; i++) {
            fix[i] = t_dir[i] = v[i] / norm;
            u_p[i] = u0[i] + v[i];
        }
    }
    int iterations;
    long steps = 0;
    int rc = correct(tr, tr->r->max_iter, u_p, fix, &iterations, &steps);
    size_t c;
    double bound;
    if (rc == ZENER_OK && past_end(tr, tr->u, &c, &bound))
        rc = ZENER_NOT_CONVERGED;  /* found, but its parameter outside the range */
    if (rc == ZENER_OK)
        rc = tangent(tr, t_dir, node->t);
    if (rc != ZENER_OK)
        return rc;
    memcpy(node->u, tr->u, n * sizeof tr->u[0]);
    node->s = 0.0;
    node->singular_log = singular_log(tr, &node->singular_sign);
    if (point_fill(tr, node, iterations, steps, br, 0) != ZENER_OK)
        return ZENER_GSL_FAILED;
    br->n_points = 1;
    return ZENER_OK;
}

/* Predictor and corrector: the point corrected from arclength ds along node's tangent
 * (in tr->u), its tangent in next->t.  ZENER_OK, or not when the corrector or the
 * tangent failed or the tangent turned by more than max_turn (min_turn_cos). */
static int predict_correct(tracer *tr, const branch_node *node, double ds, double min_turn_cos,
                           branch_node *next, int *iterations, long *steps)
{
    const size_t n = tr->n;
    double u_p[MAX_UNKNOWNS];
    for (size_t i = 0; i < n; i++)
        u_p[i] = node->u[i] + ds * node->t[i];
    int rc = correct(tr, tr->cs->max_iter, u_p, node->t, iterations, steps);
    if (rc == ZENER_OK)
        rc = tangent(tr, node->t, next->t);
    if (rc != ZENER_OK)
        return rc;
    double turn_cos = 0.0;
    for (size_t i = 0; i < n; i++)
        turn_cos += node->t[i] * next->t[i];
    return (turn_cos < min_turn_cos) ? ZENER_NOT_CONVERGED : ZENER_OK;
}

/* The range end: a corrected point past an end of the range, Omega's or the
 * parameter's, is corrected again on the bound itself (*at_end then 1).  *step is the
 * arclength from node to the point kept. */
static int range_end(tracer *tr, const branch_node *node, branch_node *next, double ds,
                     double *step, int *at_end, int *iterations, long *steps)
{
    const size_t n = tr->n;
    size_t c;
    double bound;
    *step = ds;
    *at_end = 0;
    if (!past_end(tr, tr->u, &c, &bound))
        return ZENER_OK;
    const double f = (bound - node->u[c]) / (tr->u[c] - node->u[c]);
    double u_p[MAX_UNKNOWNS], fix[MAX_UNKNOWNS] = {0.0};
    fix[c] = 1.0;
    for (size_t i = 0; i < n; i++)
        u_p[i] = node->u[i] + f * (tr->u[i] - node->u[i]);
    u_p[c] = bound;
    int rc = correct(tr, tr->cs->max_iter, u_p, fix, iterations, steps);
    if (rc == ZENER_OK)
        rc = tangent(tr, node->t, next->t);
    if (rc != ZENER_OK)
        return rc;
    *step = f * ds;
    *at_end = 1;
    return ZENER_OK;
}

/* The corrected point (tr->u) as the next branch point, step on from node, with the
 * special points between the two. */
static int accept(tracer *tr, const branch_node *node, branch_node *next, double step,
                  int iterations, long steps, zener_branch *br)
{
    memcpy(next->u, tr->u, tr->n * sizeof tr->u[0]);
    next->s = node->s + step;
    next->singular_log = singular_log(tr, &next->singular_sign);
    const size_t k = br->n_points;
    if (point_fill(tr, next, iterations, steps, br, k) != ZENER_OK)
        return ZENER_GSL_FAILED;
    br->n_points = k + 1;
    detect_special(tr, node, next, step, br, k, &br->points[k].orbit.steps);
    return ZENER_OK;
}

/* Step control: grow after an easy corrector, shrink after a hard one. */
static double step_control(const zener_continuation_settings *cs, double ds, int iterations)
{
    if (iterations <= EASY_ITER)
        return fmin(ds * STEP_GROW, cs->ds_max);
    if (iterations >= HARD_ITER)
        return ds * STEP_SHRINK;
    return ds;
}


/* Whether the step from node a to node b passes through `first` (the trace's first
 * point) after the trace has gone CLOSED_STEPS such steps: the branch is a closed loop
 * (an isola, or an asymmetric pair and its mirror image joined at their pitchforks).
 * A trace that goes on from another (zener_continue with more segments) closes at its
 * own first point, once round from there. */
static int closes(const tracer *tr, const branch_node *first, const branch_node *a,
                  const branch_node *b)
{
    double ab = 0.0, af = 0.0;
    for (size_t i = 0; i < tr->n; i++) {
        ab += (b->u[i] - a->u[i]) * (b->u[i] - a->u[i]);
        af += (first->u[i] - a->u[i]) * (b->u[i] - a->u[i]);
    }
    if (!(ab > 0.0) || b->s - first->s < CLOSED_STEPS * sqrt(ab))
        return 0;
    const double f = fmin(fmax(af / ab, 0.0), 1.0);
    double d = 0.0;
    for (size_t i = 0; i < tr->n; i++) {
        const double e = a->u[i] + f * (b->u[i] - a->u[i]) - first->u[i];
        d += e * e;
    }
    return d <= CLOSED_NEAR * CLOSED_NEAR * ab;
}

static int trace(tracer *tr, const double *u0, const double *v, zener_branch *br,
                 zener_progress *progress)
{
    const zener_continuation_settings *cs = tr->cs;
    branch_node node, next;
    int rc = trace_start(tr, u0, v, br, &node);
    if (rc != ZENER_OK)
        return rc;
    const branch_node first = node;
    double ds = cs->ds;
    const double min_turn_cos = cos(cs->max_turn);
    for (;;) {
        progress_set(progress, tr->r->points_before + br->n_points);
        if (zener_cancelled(progress))
            return ZENER_CANCELLED;
        rc = point_room(br, tr->r->dim);
        if (rc != ZENER_OK)
            return rc;
        if (ds < cs->ds_min)
            return ZENER_NOT_CONVERGED;
        int iterations, at_end;
        long steps = 0;
        double step;
        if (predict_correct(tr, &node, ds, min_turn_cos, &next, &iterations, &steps) != ZENER_OK ||
            range_end(tr, &node, &next, ds, &step, &at_end, &iterations, &steps) != ZENER_OK) {
            ds *= STEP_SHRINK;  /* retried shorter */
            continue;
        }
        if (accept(tr, &node, &next, step, iterations, steps, br) != ZENER_OK)
            return ZENER_GSL_FAILED;
        if (tr->no_memory)
            return ZENER_NO_MEMORY;
        if (!at_end && tr->r->stop != NULL &&
            tr->r->stop(tr->r->stop_data, next.u, &br->points[br->n_points - 1].orbit))
            return ZENER_TRACE_STOPPED;
        /* a branch switched onto ends where it meets another; a loop where it closes */
        if (at_end || (tr->crossed && tr->r->stop_at_crossing) ||
            closes(tr, &first, &node, &next)) {
            progress_set(progress, tr->r->points_before + br->n_points);
            return ZENER_OK;
        }
        node = next;
        ds = step_control(cs, ds, iterations);
    }
}

int zener_trace(const zener_residual *r, const zener_continuation_settings *cs, const double *u0,
                zener_branch *branch, zener_progress *progress)
{
    return zener_trace_from(r, cs, u0, NULL, branch, progress);
}

int zener_trace_from(const zener_residual *r, const zener_continuation_settings *cs,
                     const double *u0, const double *v, zener_branch *branch,
                     zener_progress *progress)
{
    if (zener_branch_open(cs, branch) != ZENER_OK || r == NULL || r->type == NULL ||
        r->dim < 1 || r->dim > ZENER_CONTINUE_MAX_DIM || !(r->tol > 0.0) || r->max_iter <= 0 ||
        u0 == NULL)
        return ZENER_BAD_INPUT;
    double v_norm = 0.0;
    for (size_t i = 0; i <= r->dim; i++) {
        if (!isfinite(u0[i]) || (v != NULL && !isfinite(v[i])))
            return ZENER_BAD_INPUT;
        v_norm += (v != NULL) ? v[i] * v[i] : 0.0;
    }
    if (v != NULL && !(v_norm > 0.0))
        return ZENER_BAD_INPUT;
    if (!(u0[r->dim] >= log(cs->Omega_min) && u0[r->dim] <= log(cs->Omega_max)))
        return ZENER_BAD_INPUT;
    if (r->has_parameter && !(r->parameter < r->dim && r->lower < r->upper &&
                              u0[r->parameter] >= r->lower && u0[r->parameter] <= r->upper))
        return ZENER_BAD_INPUT;
    zener_gsl_handler_off();
    if (unknowns_resize(branch, r->dim) != ZENER_OK)
        return ZENER_NO_MEMORY;
    tracer *tr = malloc(sizeof *tr);
    if (tr == NULL)
        return ZENER_NO_MEMORY;
    tr->r = r;
    tr->cs = cs;
    tr->n = r->dim + 1;
    tr->no_memory = 0;
    tr->crossed = 0;
    const int status = trace(tr, u0, v, branch, progress);
    free(tr);
    return status;
}

int zener_branch_append(zener_branch *dst, size_t dim, const zener_branch *src, size_t src_dim)
{
    if (unknowns_resize(dst, dim) != ZENER_OK)  /* a dst no trace has filled has no rows yet */
        return ZENER_NO_MEMORY;
    const size_t offset = (dst->n_points > 0) ? dst->n_points - 1 : 0;
    const double s0 = (dst->n_points > 0) ? dst->points[offset].s : 0.0;
    for (size_t i = (dst->n_points > 0) ? 1 : 0; i < src->n_points; i++) {
        const int rc = point_room(dst, dim);
        if (rc != ZENER_OK)
            return rc;
        const size_t k = dst->n_points++;
        dst->points[k] = src->points[i];
        dst->points[k].s += s0;
        if (dst->unknowns != NULL && src->unknowns != NULL)
            memcpy(&dst->unknowns[k * dim], &src->unknowns[i * src_dim], dim * sizeof(double));
    }
    for (size_t i = 0; i < src->n_special; i++) {
        const int rc = special_room(dst, dim);
        if (rc != ZENER_OK)
            return rc;
        const size_t k = dst->n_special++;
        dst->special[k] = src->special[i];
        dst->special[k].s += s0;
        dst->special[k].index += (long)offset;
        if (dst->special_unknowns != NULL && src->special_unknowns != NULL)
            memcpy(&dst->special_unknowns[k * dim], &src->special_unknowns[i * src_dim],
                   dim * sizeof(double));
    }
    return ZENER_OK;
}
