/* multishoot.c: multiple shooting as a residual of the continuation driver, and
 * zener_continue's choice of the number of segments along a branch.
 *
 * Where the largest Floquet multiplier mu is huge (1e7 a period at N = 3, xi0 = 0.02 on
 * the middle branch), Newton on phi_T(y) - y has a basin of the size of 1 / |mu|: single
 * shooting stalls.  K segments of T / K, each from its own start y_k at tau = k T / K,
 * grow by |mu|^(1/K) each.  The unknowns are u = (w D^-1 y_0, .., w D^-1 y_{K-1}, ln Omega),
 * D = diag(1, Omega, Omega^2) as in single shooting and w = 1 / sqrt(K) so that the
 * arclength measures the orbit as single shooting's does (K starts of its size); the
 * residual is F_k = phi_{T/K}(y_k) - y_{k+1 mod K} (3 K equations), its Jacobian from each
 * segment's M_k = dphi/dy_k and dphi/dOmega (zener_flow_span), a cyclic block-bidiagonal
 * matrix whose blocks are no larger than the segment's growth.  The Floquet multipliers
 * are the eigenvalues of the product M_{K-1} .. M_0: for a 3 x 3 monodromy the product's
 * largest eigenvalues are as accurate as single shooting's (to rounding times |mu|, far
 * below the tolerance near mu = +-1, where the special points are); the smallest, below
 * rounding, are not resolved by either (a periodic Schur decomposition would; nothing reads
 * them).
 *
 * The choice ("auto", segments = 0): the trace starts with single shooting, bit for bit the
 * orbits it always gave; once an accepted point's per-segment growth |mu|^(1/K) passes
 * GROWTH_MAX, the trace stops there and goes on from that point with K chosen so that the
 * growth is GROWTH_START, the pieces appended into one branch.  A restart rather than a
 * regrid between steps: the driver's unknowns keep one dimension along a trace, and a
 * restart from a converged point costs one corrector at fixed Omega.  K only grows: more
 * segments cost no more integration (the same period, cut) and a bordered system of
 * 3 K + 1 unknowns is small, so going back to single shooting past the unstable part
 * would buy nothing but a second change of the arclength's grid. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "multishoot.h"

_Static_assert(3 * ZENER_SEGMENTS_MAX <= ZENER_CONTINUE_MAX_DIM,
               "the segments' unknowns fit the driver");

/* A trace stops for more segments where |mu|^(1/K) > GROWTH_MAX and goes on with K the
 * smallest with |mu|^(1/K) <= GROWTH_START.  Single shooting still converges at a growth
 * of 1e3 (it stalls past 1e5: xi0 = 0.02, Omega = 0.325, |mu| = 1.7e5), but its steps
 * shrink long before: at 30, xi0 = 0.05's curve takes 665 points instead of 2890 (Fig.
 * 18 (a), whose |mu| stays below 4.4, is single shooting throughout).  Multiple shooting
 * passes a symmetric pitchfork along the symmetric branch, where single shooting may walk
 * onto the asymmetric pair; the driver reports the pitchfork either way (det dF/dv or the
 * orbit's symmetry), and zener_continue_switch follows the pair. */
#define GROWTH_MAX 30.0
#define GROWTH_START 10.0

typedef struct {
    zener_flow *flow;
    const zener_params *p;
    const zener_periodic_settings *s;
    const zener_residual *single;  /* single shooting: its classify hook */
    int K;
    double w;                      /* 1 / sqrt(K) */
    double y[ZENER_SEGMENTS_MAX][3];  /* the last evaluated point's segment starts */
    zener_flow_model fm;              /* its model */
    zener_period_map pm[ZENER_SEGMENTS_MAX];  /* and its segment maps */
} multishoot;

static int multishoot_evaluate(void *state, const double *u, double *F, double *J,
                               double *norm, long *steps)
{
    multishoot *ms = state;
    const int K = ms->K;
    const size_t n = 3 * (size_t)K + 1;
    const double W = exp(u[n - 1]), power[3] = {1.0, W, W * W};
    for (int k = 0; k < K; k++)
        for (int j = 0; j < 3; j++)
            ms->y[k][j] = power[j] * u[3 * k + j] / ms->w;
    zener_flow_model_init(&ms->fm, ms->p, ms->s, W, ZENER_DIM_SENSITIVITY);
    memset(J, 0, 3 * (size_t)K * n * sizeof J[0]);
    *norm = 0.0;
    for (int k = 0; k < K; k++) {
        const zener_period_map *pm = &ms->pm[k];
        const int rc = zener_flow_span(ms->flow, &ms->fm, ms->s, k, K, ms->y[k], &ms->pm[k]);
        *steps += pm->steps;
        if (rc != ZENER_OK)
            return rc;
        const int next = (k + 1) % K;
        const double *y = ms->y[k], *y_next = ms->y[next];
        const double dy_dlnW[3] = {0.0, y[1], 2.0 * y[2]};
        for (int i = 0; i < 3; i++) {
            double *row = &J[(3 * (size_t)k + i) * n];
            F[3 * k + i] = pm->y[i] - y_next[i];
            /* d y_next / d ln Omega at fixed u, as dy_dlnW */
            row[n - 1] = W * pm->dW[i] - (i == 0 ? 0.0 : i * y_next[i]);
            for (int j = 0; j < 3; j++) {
                row[3 * k + j] += pm->M[3 * i + j] * power[j] / ms->w;
                row[n - 1] += pm->M[3 * i + j] * dy_dlnW[j];
            }
            row[3 * next + i] -= power[i] / ms->w;
        }
        *norm = fmax(*norm, zener_flow_residual(&F[3 * k], y_next, &ms->fm));
    }
    return ZENER_OK;
}

/* The period map the K segments make: the product of their Jacobians, their stats. */
static void period_from_segments(const multishoot *ms, zener_period_map *pm)
{
    *pm = ms->pm[0];
    for (int k = 1; k < ms->K; k++)
        zener_period_map_append(pm, &ms->pm[k]);
}

static int multishoot_orbit(void *state, zener_orbit *out)
{
    multishoot *ms = state;
    zener_period_map pm;
    period_from_segments(ms, &pm);
    zener_orbit_clear(out, ms->fm.m.Omega, ZENER_OK);
    return zener_orbit_fill(ms->flow, &ms->fm, ms->p->X0, ms->y[0], &pm, out);
}

/* u (3 K + 1) from the start y0 (integrator coordinates) at Omega = exp(ln_W): the
 * segment starts by integrating the segments from y0. */
static int segments_from_start(multishoot *ms, const double y0[3], double ln_W, double *u,
                               long *steps)
{
    const int K = ms->K;
    const double W = exp(ln_W), power[3] = {1.0, W, W * W};
    zener_flow_model fm;
    zener_flow_model_init(&fm, ms->p, ms->s, W, ZENER_DIM_SENSITIVITY);  /* the flow's dim */
    double y[3];
    memcpy(y, y0, sizeof y);
    for (int k = 0; k < K; k++) {
        for (int j = 0; j < 3; j++)
            u[3 * k + j] = ms->w * y[j] / power[j];
        if (k == K - 1)
            break;
        zener_period_map pm;
        const int rc = zener_flow_span(ms->flow, &fm, ms->s, k, K, y, &pm);
        *steps += pm.steps;
        if (rc != ZENER_OK)
            return rc;
        memcpy(y, pm.y, sizeof y);
    }
    u[3 * K] = ln_W;
    return ZENER_OK;
}

/* Single shooting's hook on the first segment's start; a point it moves (a pitchfork)
 * gets its other segments' starts from the new one. */
static int multishoot_classify(void *state, double *u, zener_special_point *sp, long *steps)
{
    multishoot *ms = state;
    const zener_residual *single = ms->single;
    if (single->type->classify == NULL)
        return ZENER_OK;
    const size_t last = 3 * (size_t)ms->K;
    const double before[4] = {u[0] / ms->w, u[1] / ms->w, u[2] / ms->w, u[last]};
    double u1[4];
    memcpy(u1, before, sizeof u1);
    const int rc = single->type->classify(single->state, u1, sp, steps);
    if (rc != ZENER_OK || memcmp(u1, before, sizeof u1) == 0)
        return rc;
    const double W = exp(u1[3]), y0[3] = {u1[0], W * u1[1], W * W * u1[2]};
    return segments_from_start(ms, y0, u1[3], u, steps);
}

static const zener_residual_type multishoot_type = {"multishoot", multishoot_evaluate,
                                                    multishoot_orbit, multishoot_classify};

/* The stop hook's state: where the trace stopped and the growth there. */
typedef struct {
    int K;
    double u[ZENER_CONTINUE_MAX_DIM + 1];
    double ln_mu;
} regrid;

static int regrid_stop(void *data, const double *u, const zener_orbit *orbit)
{
    regrid *g = data;
    const double ln_mu = log(hypot(orbit->mu_re[0], orbit->mu_im[0]));
    if (g->K >= ZENER_SEGMENTS_MAX || !(ln_mu > g->K * log(GROWTH_MAX)))
        return 0;  /* not (or no more segments to take): go on */
    memcpy(g->u, u, (3 * (size_t)g->K + 1) * sizeof u[0]);
    g->ln_mu = ln_mu;
    return 1;
}

/* One trace with ms->K segments from u into a branch of its own, appended to branch. */
static int trace_piece(multishoot *ms, zener_residual *r, const zener_continuation_settings *cs,
                       const double *u, zener_branch *branch, zener_progress *progress)
{
    const size_t kept = (branch->n_points > 0) ? branch->n_points - 1 : 0;
    zener_branch *piece = zener_branch_alloc(branch->max_points - kept,
                                             branch->max_special - branch->n_special,
                                             branch->unknowns != NULL ||
                                                 (branch->owned && branch->keep_unknowns));
    if (piece == NULL)
        return ZENER_NO_MEMORY;
    r->points_before = kept;
    int rc = zener_trace(r, cs, u, piece, progress);
    for (size_t i = 0; i < piece->n_points; i++) {
        piece->points[i].segments = ms->K;
        if (piece->unknowns != NULL)  /* single shooting's unknowns: y_0's, unweighted */
            for (int j = 0; j < 3; j++)
                piece->unknowns[i * r->dim + j] /= ms->w;
    }
    for (size_t i = 0; i < piece->n_special && piece->special_unknowns != NULL; i++)
        for (int j = 0; j < 3; j++)
            piece->special_unknowns[i * r->dim + j] /= ms->w;
    const int appended = zener_branch_append(branch, 3, piece, r->dim);
    zener_branch_free(piece);
    return (appended != ZENER_OK) ? appended : rc;
}

static void set_segments(multishoot *ms, zener_residual *r, int K)
{
    ms->K = K;
    ms->w = 1.0 / sqrt(K);
    r->dim = 3 * (size_t)K;
}

int zener_multishoot_continue(zener_flow *f, const zener_residual *single, const zener_params *p,
                              const zener_periodic_settings *s,
                              const zener_continuation_settings *cs, const double u0[4],
                              const double *v, zener_branch *branch, zener_progress *progress)
{
    const int choose = (s->segments == 0);
    regrid g = {.K = 1};
    zener_residual r1 = *single;
    if (choose) {
        r1.stop = regrid_stop;
        r1.stop_data = &g;
    }
    if (s->segments <= 1 || v != NULL) {
        const int rc = zener_trace_from(&r1, cs, u0, v, branch, progress);
        if (rc != ZENER_TRACE_STOPPED)
            return rc;
    }
    multishoot *ms = malloc(sizeof *ms);
    if (ms == NULL)
        return ZENER_NO_MEMORY;
    *ms = (multishoot){.flow = f, .p = p, .s = s, .single = single};
    zener_residual r = {&multishoot_type, ms, 3, s->tol, s->max_iter, .has_parameter = 0,
                        .stop_at_crossing = single->stop_at_crossing};
    if (choose) {
        r.stop = regrid_stop;
        r.stop_data = &g;
    }
    double u[ZENER_CONTINUE_MAX_DIM + 1];
    long steps = 0;  /* the restarts' integration, in no point's count */
    int rc;
    if (!choose) {
        set_segments(ms, &r, s->segments);
        const double W = exp(u0[3]), y0[3] = {u0[0], W * u0[1], W * W * u0[2]};
        rc = segments_from_start(ms, y0, u0[3], u, &steps);
        if (rc == ZENER_OK)
            rc = trace_piece(ms, &r, cs, u, branch, progress);
    } else {
        rc = ZENER_TRACE_STOPPED;
    }
    while (rc == ZENER_TRACE_STOPPED) {
        /* on from the last point, in the direction the branch went there */
        const double w = 1.0 / sqrt(g.K), ln_W = g.u[3 * g.K], W = exp(ln_W);
        const double y0[3] = {g.u[0] / w, W * g.u[1] / w, W * W * g.u[2] / w};
        int K = (int)ceil(g.ln_mu / log(GROWTH_START));
        K = (K <= g.K) ? g.K + 1 : (K > ZENER_SEGMENTS_MAX) ? ZENER_SEGMENTS_MAX : K;
        zener_continuation_settings on = *cs;
        on.direction = (branch->points[branch->n_points - 1].dOmega_ds < 0.0) ? -1 : 1;
        set_segments(ms, &r, K);
        g.K = K;
        rc = segments_from_start(ms, y0, ln_W, u, &steps);
        if (rc == ZENER_OK)
            rc = trace_piece(ms, &r, &on, u, branch, progress);
    }
    free(ms);
    return rc;
}
