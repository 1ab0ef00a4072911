/* test_continue.c: the continuation driver on residuals known in closed form (an
 * S-curve with two folds, the cusp's normal form): nothing of a period map, so the
 * driver alone is tested. */
#include <math.h>
#include <string.h>

#include "harness.h"
#include "continue.h"  /* the driver and its residual interface (internal) */

/* ---- the continuation driver on a residual known in closed form ----
 *
 * F(v, l) = (v_0^3 - 3 v_0 - l, v_1 - v_0, ..., v_{dim-1} - v_0) with l = ln Omega:
 * the branch l = v_0^3 - 3 v_0 is an S-curve with folds at v_0 = -1 (Omega = e^2)
 * and v_0 = 1 (Omega = e^-2).  Its "multiplier" mu = exp(3 - 3 v_0^2) is 1 at the
 * folds and above 1 between them, so the middle part is unstable, as shooting's is.
 * Nothing of a period map: the driver must trace this as it traces shooting. */
typedef struct {
    size_t dim;
    double u[ZENER_CONTINUE_MAX_DIM + 1];  /* the last evaluated point */
} s_curve;

static int s_curve_evaluate(void *state, const double *u, double *F, double *J, double *norm,
                            long *steps)
{
    s_curve *c = state;
    const size_t n = c->dim + 1;
    const double v = u[0];
    memcpy(c->u, u, n * sizeof u[0]);
    memset(J, 0, c->dim * n * sizeof J[0]);
    F[0] = v * v * v - 3.0 * v - u[c->dim];
    J[0] = 3.0 * v * v - 3.0;
    J[c->dim] = -1.0;
    *norm = fabs(F[0]);
    for (size_t i = 1; i < c->dim; i++) {
        F[i] = u[i] - v;
        J[i * n] = -1.0;
        J[i * n + i] = 1.0;
        *norm = fmax(*norm, fabs(F[i]));
    }
    (*steps)++;
    return ZENER_OK;
}

static int s_curve_orbit(void *state, zener_orbit *out)
{
    const s_curve *c = state;
    const double v = c->u[0];
    memset(out, 0, sizeof *out);
    out->Omega = exp(c->u[c->dim]);
    out->y0[0] = v;
    out->X = out->Z = fabs(v);
    out->mu_re[0] = exp(3.0 - 3.0 * v * v);
    out->mu_re[1] = out->mu_re[2] = 0.5;
    out->stable = out->mu_re[0] < 1.0;
    return ZENER_OK;
}

static const zener_residual_type S_CURVE = {"s_curve", s_curve_evaluate, s_curve_orbit, NULL};

#define S_POINTS 4000
static zener_branch_point s_points[S_POINTS];

/* Trace the S-curve with dim unknowns besides ln Omega over Omega in [e^-3, e^3],
 * from the end that direction starts at, into the branch b. */
static int s_curve_run(size_t dim, int direction, zener_branch *b, zener_progress *progress)
{
    static s_curve c;
    c.dim = dim;
    const zener_residual r = {&S_CURVE, &c, dim, 1e-13, 20, .has_parameter = 0};
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    cs.Omega_min = exp(-3.0);
    cs.Omega_max = exp(3.0);
    cs.direction = direction;
    double u0[ZENER_CONTINUE_MAX_DIM + 2];  /* room for the too-large dim that must be refused */
    for (size_t i = 0; i < dim; i++)
        u0[i] = (direction > 0) ? -2.0 : 2.0;  /* the roots are -+2.1038 */
    u0[dim] = (direction > 0) ? -3.0 : 3.0;
    return zener_trace(&r, &cs, u0, b, progress);
}

/* s_curve_run into s_points and *b, buffers of the caller. */
static int s_curve_trace(size_t dim, int direction, size_t max_points, zener_branch *b,
                         zener_progress *progress)
{
    static zener_special_point special[8];
    const zener_branch out = {max_points, s_points, 0, 8, special, 0, NULL, NULL, 0, 0, 0, 0};
    *b = out;
    return s_curve_run(dim, direction, b, progress);
}

static void test_driver_traces_a_closed_form_s_curve(size_t dim, int direction)
{
    zener_branch b;
    CHECK(s_curve_trace(dim, direction, S_POINTS, &b, NULL) == ZENER_OK);
    CHECK(b.n_points > 100 && b.n_points < S_POINTS);
    const double W_first = (direction > 0) ? exp(-3.0) : exp(3.0);
    CHECK(fabs(s_points[0].orbit.Omega / W_first - 1.0) < 1e-14);
    CHECK(fabs(s_points[b.n_points - 1].orbit.Omega / (1.0 / W_first) - 1.0) < 1e-14);
    int on_curve = 1, turns = 0;
    for (size_t k = 0; k < b.n_points; k++) {
        const double v = s_points[k].orbit.y0[0], l = log(s_points[k].orbit.Omega);
        on_curve &= fabs(v * v * v - 3.0 * v - l) <= 1e-12 && s_points[k].orbit.status == ZENER_OK;
        turns += (k > 0 && (s_points[k].dOmega_ds < 0.0) != (s_points[k - 1].dOmega_ds < 0.0));
    }
    CHECK(on_curve);
    CHECK(turns == 2);
    /* the folds, in the order met, located where the closed form has them */
    CHECK(b.n_special == 2);
    const double folds[2] = {exp(2.0), exp(-2.0)};
    for (size_t i = 0; i < b.n_special && i < 2; i++) {
        const zener_special_point *sp = &b.special[i];
        const double W = (direction > 0) ? folds[i] : folds[1 - i];
        CHECK(sp->kind == ZENER_FOLD && sp->located == 1);
        CHECK(fabs(sp->Omega / W - 1.0) < 1e-12);
        CHECK(fabs(sp->X - 1.0) < 1e-6 && fabs(sp->mu_re - 1.0) < 1e-9 && sp->mu_im == 0.0);
        const zener_branch_point *pa = &s_points[sp->index], *pb = &s_points[sp->index + 1];
        CHECK((pa->dOmega_ds < 0.0) != (pb->dOmega_ds < 0.0));
        CHECK(pa->orbit.stable != pb->orbit.stable);  /* stability changes at each fold */
    }
}

static void test_driver_stops_as_told(void)
{
    zener_branch b;
    CHECK(s_curve_trace(1, 1, 5, &b, NULL) == ZENER_FULL && b.n_points == 5);
    zener_progress progress = {0, 1};
    CHECK(s_curve_trace(2, 1, S_POINTS, &b, &progress) == ZENER_CANCELLED);
    CHECK(b.n_points == 1 && progress.done == 1);
    CHECK(s_curve_trace(0, 1, S_POINTS, &b, NULL) == ZENER_BAD_INPUT);
    CHECK(s_curve_trace(ZENER_CONTINUE_MAX_DIM + 1, 1, S_POINTS, &b, NULL) == ZENER_BAD_INPUT);
    CHECK(s_curve_trace(ZENER_CONTINUE_MAX_DIM, 1, S_POINTS, &b, NULL) == ZENER_OK);
}

/* A branch the core owns grows with the points traced, not with max_points, and holds
 * bitwise what the caller's full-size buffers do. */
static void test_owned_branch_memory_follows_the_points_traced(void)
{
    static double unknowns[S_POINTS * 2];
    static zener_special_point special[8];
    zener_branch ref = {S_POINTS, s_points, 0, 8, special, 0, unknowns, NULL, 0, 0, 0, 0};
    CHECK(s_curve_run(2, 1, &ref, NULL) == ZENER_OK);
    zener_branch *b = zener_branch_alloc(1000000, 1000000, 1);
    CHECK(b != NULL);
    if (b == NULL)
        return;
    CHECK(s_curve_run(2, 1, b, NULL) == ZENER_OK);
    CHECK(b->n_points == ref.n_points && b->n_points > 256);  /* grown at least once */
    CHECK(b->capacity >= b->n_points && b->capacity < 2 * b->n_points);
    CHECK(b->special_capacity < 64 && b->n_special == ref.n_special);
    int same = 1;  /* field by field: the structs' padding is not theirs to compare */
    for (size_t k = 0; k < b->n_points; k++) {
        const zener_branch_point *p = &b->points[k], *q = &s_points[k];
        same &= p->s == q->s && p->dOmega_ds == q->dOmega_ds && p->orbit.Omega == q->orbit.Omega &&
                p->orbit.y0[0] == q->orbit.y0[0] && p->orbit.mu_re[0] == q->orbit.mu_re[0] &&
                p->orbit.iterations == q->orbit.iterations &&
                p->orbit.residual == q->orbit.residual && p->orbit.status == q->orbit.status &&
                b->unknowns[2 * k] == unknowns[2 * k] &&
                b->unknowns[2 * k + 1] == unknowns[2 * k + 1];
    }
    for (size_t k = 0; k < b->n_special; k++)
        same &= b->special[k].Omega == special[k].Omega && b->special[k].s == special[k].s &&
                b->special[k].mu_re == special[k].mu_re && b->special[k].index == special[k].index;
    CHECK(same);
    zener_branch_free(b);
    b = zener_branch_alloc(300, 1, 0);  /* full at max_points, past its first buffer */
    CHECK(b != NULL && s_curve_run(1, 1, b, NULL) == ZENER_FULL && b->n_points == 300);
    CHECK(b->n_special == 1 && b->unknowns == NULL);
    zener_branch_free(b);
    CHECK(zener_branch_alloc(0, 8, 0) == NULL);
    zener_branch_free(NULL);
}

/* A step longer than the limit could cross a resonance whole: refused. */
static void test_steps_beyond_the_limit_are_refused(void)
{
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    cs.ds = cs.ds_max = zener_continuation_ds_limit();
    CHECK(zener_continuation_settings_check(&cs) == ZENER_OK);
    cs.ds_max = 1.5 * zener_continuation_ds_limit();
    CHECK(zener_continuation_settings_check(&cs) == ZENER_BAD_INPUT);
    CHECK(cs.ds_max > 1.0);  /* the limit is of order one: the orbit's size, ln Omega */
}

/* The cusp's normal form as a fold curve with a parameter: u = (v, q, ln Omega),
 * F = (v^3 + q v - ln Omega, 3 v^2 + q), whose solutions (q, ln Omega) = (-3 v^2, -2 v^3)
 * have a cusp at v = 0: q turns, and Omega stops without turning. */
typedef struct {
    double u[3];
} cusp_form;

static int cusp_evaluate(void *state, const double *u, double *F, double *J, double *norm,
                         long *steps)
{
    cusp_form *c = state;
    memcpy(c->u, u, sizeof c->u);
    const double v = u[0], q = u[1];
    F[0] = v * v * v + q * v - u[2];
    F[1] = 3.0 * v * v + q;
    const double rows[6] = {3.0 * v * v + q, v, -1.0, 6.0 * v, 1.0, 0.0};
    memcpy(J, rows, sizeof rows);
    *norm = fmax(fabs(F[0]), fabs(F[1]));
    (void)steps;
    return ZENER_OK;
}

static int cusp_orbit(void *state, zener_orbit *out)
{
    const cusp_form *c = state;
    memset(out, 0, sizeof *out);
    out->Omega = exp(c->u[2]);
    out->X = out->Z = fabs(c->u[0]);
    out->mu_re[0] = out->mu_re[1] = out->mu_re[2] = 0.5;
    out->stable = 1;
    return ZENER_OK;
}

static const zener_residual_type CUSP_FORM = {"cusp_form", cusp_evaluate, cusp_orbit, NULL};

static void test_driver_finds_the_cusp_of_a_curve_in_two_parameters(void)
{
    static zener_branch_point points[4000];
    zener_special_point special[8];
    double unknowns[4000 * 2], special_unknowns[8 * 2];
    cusp_form c;
    const zener_residual r = {&CUSP_FORM, &c, 2, 1e-14, 20, .has_parameter = 1, .parameter = 1,
                              .lower = -3.5, .upper = 1.0};
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    cs.Omega_min = exp(-3.0);
    cs.Omega_max = exp(3.0);
    cs.direction = -1;
    zener_branch b = {4000, points, 0, 8, special, 0, unknowns, special_unknowns,
                      0, 0, 0, 0};
    const double u0[3] = {-1.0, -3.0, 2.0};  /* v = -1 on the curve */
    CHECK(zener_trace(&r, &cs, u0, &b, NULL) == ZENER_OK);
    /* it ends on the parameter's bound, past the cusp */
    CHECK(b.n_points > 20 && fabs(unknowns[2 * (b.n_points - 1) + 1] + 3.5) < 1e-14);
    int on_curve = 1;
    for (size_t k = 0; k < b.n_points; k++) {
        const double v = unknowns[2 * k], q = unknowns[2 * k + 1];
        on_curve &= fabs(q + 3.0 * v * v) < 1e-12 &&
                    fabs(log(points[k].orbit.Omega) + 2.0 * v * v * v) < 1e-12;
    }
    CHECK(on_curve);
    /* a fold in Omega and a turn in q, both located at the cusp v = 0, q = 0, Omega = 1 */
    /* one special point: q turns at the cusp v = 0, q = 0, Omega = 1, where Omega stops
       too (its tangent component has a double zero there, so no fold is flagged) */
    CHECK(b.n_special == 1 && special[0].kind == ZENER_CUSP && special[0].located == 1);
    CHECK(fabs(special[0].Omega - 1.0) < 1e-12);
    CHECK(fabs(special_unknowns[0]) < 1e-9 && fabs(special_unknowns[1]) < 1e-15);
    CHECK(strcmp(zener_special_name(ZENER_CUSP), "cusp") == 0);
    /* a start outside the parameter's range is refused */
    const double outside[3] = {-1.2, -4.32, 3.456};
    CHECK(zener_trace(&r, &cs, outside, &b, NULL) == ZENER_BAD_INPUT);
}

/* ---- branch points, pitchforks and period doublings ----
 *
 * F(x, y, l) = (l x - x^3, y - l) with l = ln Omega: the trivial branch x = 0 and, for
 * l > 0, the pair x = +-sqrt(l), mirror images under x -> -x, meet in a pitchfork at
 * l = 0 (Omega = 1), where det dF/dv = l - 3 x^2 vanishes without a turn.  The
 * "multipliers" are exp(l - 3 x^2) (+1 at the pitchfork; on the pair exp(-2 l)),
 * -exp(l - PD_L) (through -1 at l = PD_L, on every branch) and 0.1.  The classify hook
 * names a branch point on x = 0 a pitchfork and puts it where x = 0 meets the pair, as
 * shooting's names and locates a symmetric orbit's. */
#define PD_L 0.5
typedef struct {
    double u[3];
} fork;

static int fork_evaluate(void *state, const double *u, double *F, double *J, double *norm,
                         long *steps)
{
    fork *c = state;
    memcpy(c->u, u, sizeof c->u);
    const double x = u[0], l = u[2];
    F[0] = l * x - x * x * x;
    F[1] = u[1] - l;
    const double J_fork[6] = {l - 3.0 * x * x, 0.0, x, 0.0, 1.0, -1.0};
    memcpy(J, J_fork, sizeof J_fork);
    *norm = fmax(fabs(F[0]), fabs(F[1]));
    (*steps)++;
    return ZENER_OK;
}

static int fork_orbit(void *state, zener_orbit *out)
{
    const fork *c = state;
    const double x = c->u[0], l = c->u[2];
    memset(out, 0, sizeof *out);
    out->Omega = exp(l);
    out->y0[0] = x;
    out->X = out->Z = fabs(x);
    out->z_mean = x;  /* the pair's mirror images have opposite signs */
    out->mu_re[0] = exp(l - 3.0 * x * x);
    out->mu_re[1] = -exp(l - PD_L);
    out->mu_re[2] = 0.1;
    out->stable = out->mu_re[0] < 1.0 && -out->mu_re[1] < 1.0;
    return ZENER_OK;
}

static int fork_classify(void *state, double *u, zener_special_point *sp, long *steps)
{
    (void)state;
    (void)steps;
    if (sp->kind == ZENER_BRANCH_POINT && fabs(u[0]) < 1e-9) {
        sp->kind = ZENER_PITCHFORK;  /* where x = 0 meets the pair, as shooting's hook does */
        sp->mu_re = -1.0;
        sp->Omega = 1.0;
        u[1] = u[2] = 0.0;
    }
    return ZENER_OK;
}

static const zener_residual_type FORK = {"fork", fork_evaluate, fork_orbit, fork_classify};

static void test_driver_locates_a_pitchfork_and_a_period_doubling_and_follows_both_branches(void)
{
    static fork c;
    static zener_branch_point points[2000];
    static zener_special_point special[8];
    static double special_u[8 * 2];
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    cs.Omega_min = exp(-1.0);
    cs.Omega_max = exp(1.0);
    zener_residual r = {&FORK, &c, 2, 1e-14, 20, .has_parameter = 0};
    zener_branch b = {2000, points, 0, 8, special, 0, NULL, special_u, 0, 0, 0, 0};
    const double u0[3] = {0.0, -1.0, -1.0};
    CHECK(zener_trace(&r, &cs, u0, &b, NULL) == ZENER_OK);
    /* the trivial branch through both, no fold: the pitchfork at l = 0, the doubling at PD_L */
    CHECK(b.n_special == 2);
    CHECK(special[0].kind == ZENER_PITCHFORK && special[0].located == 1);
    CHECK(fabs(special[0].Omega - 1.0) < 1e-12 && special[0].mu_re == -1.0);
    CHECK(special[1].kind == ZENER_PERIOD_DOUBLING && special[1].located == 1);
    CHECK(fabs(special[1].Omega / exp(PD_L) - 1.0) < 1e-12);
    CHECK(fabs(special[1].mu_re + 1.0) < 1e-12 && special[1].mu_im == 0.0);
    int trivial = 1;
    for (size_t k = 0; k < b.n_points; k++)
        trivial &= (points[k].orbit.y0[0] == 0.0);
    CHECK(trivial && fabs(points[b.n_points - 1].orbit.Omega / exp(1.0) - 1.0) < 1e-14);

    /* the pair, from the pitchfork along +x: x = sqrt(l), its own period doubling met too */
    const double v[3] = {0.01, 0.0, 0.0};
    CHECK(zener_trace_from(&r, &cs, special_u, v, &b, NULL) == ZENER_OK);
    int on_pair = 1;
    for (size_t k = 0; k < b.n_points; k++) {
        const double x = points[k].orbit.y0[0], l = log(points[k].orbit.Omega);
        on_pair &= x > 0.0 && fabs(x * x - l) < 1e-12;
    }
    CHECK(b.n_points > 10 && on_pair);
    CHECK(fabs(points[b.n_points - 1].orbit.Omega / exp(1.0) - 1.0) < 1e-14);
    CHECK(b.n_special == 1 && special[0].kind == ZENER_PERIOD_DOUBLING);
    CHECK(fabs(special[0].Omega / exp(PD_L) - 1.0) < 1e-12);

    /* told to stop at a crossing, the pair's trace from l = 1 down ends at the pitchfork */
    r.stop_at_crossing = 1;
    cs.direction = -1;
    const double u1[3] = {1.0, 1.0, 1.0};
    CHECK(zener_trace(&r, &cs, u1, &b, NULL) == ZENER_OK);
    CHECK(b.n_special == 2 && special[1].kind == ZENER_PITCHFORK);
    CHECK(fabs(special[1].Omega - 1.0) < 1e-12);
    CHECK(points[b.n_points - 1].orbit.Omega > exp(-1.0) * 1.01);
}

/* A line F = v - l whose complex pair of "multipliers" exp(l - NS_L) e^(+-i) crosses the
 * unit circle at l = NS_L: a Neimark-Sacker point, located on the test |mu| - 1. */
#define NS_L 0.3
static int line_evaluate(void *state, const double *u, double *F, double *J, double *norm,
                         long *steps)
{
    memcpy(state, u, 2 * sizeof u[0]);
    F[0] = u[0] - u[1];
    J[0] = 1.0;
    J[1] = -1.0;
    *norm = fabs(F[0]);
    (*steps)++;
    return ZENER_OK;
}

static int line_orbit(void *state, zener_orbit *out)
{
    const double *u = state, r = exp(u[1] - NS_L);
    memset(out, 0, sizeof *out);
    out->Omega = exp(u[1]);
    out->X = out->Z = fabs(u[0]);
    out->mu_re[0] = out->mu_re[1] = r * cos(1.0);
    out->mu_im[0] = r * sin(1.0);
    out->mu_im[1] = -out->mu_im[0];
    out->mu_re[2] = 0.5;
    out->stable = r < 1.0;
    return ZENER_OK;
}

static const zener_residual_type LINE = {"line", line_evaluate, line_orbit, NULL};

static void test_driver_locates_a_neimark_sacker_point(void)
{
    static double u_last[2];
    static zener_branch_point points[500];
    static zener_special_point special[4];
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    cs.Omega_min = exp(-1.0);
    cs.Omega_max = exp(1.0);
    const zener_residual r = {&LINE, u_last, 1, 1e-14, 20, .has_parameter = 0};
    zener_branch b = {500, points, 0, 4, special, 0, NULL, NULL, 0, 0, 0, 0};
    const double u0[2] = {-1.0, -1.0};
    CHECK(zener_trace(&r, &cs, u0, &b, NULL) == ZENER_OK);
    CHECK(b.n_special == 1 && special[0].kind == ZENER_NEIMARK_SACKER && special[0].located);
    CHECK(fabs(special[0].Omega / exp(NS_L) - 1.0) < 1e-12);
    CHECK(fabs(hypot(special[0].mu_re, special[0].mu_im) - 1.0) < 1e-12);
}

int main(void)
{
    test_driver_traces_a_closed_form_s_curve(1, 1);
    test_driver_traces_a_closed_form_s_curve(1, -1);
    test_driver_traces_a_closed_form_s_curve(4, 1);
    test_driver_stops_as_told();
    test_owned_branch_memory_follows_the_points_traced();
    test_steps_beyond_the_limit_are_refused();
    test_driver_finds_the_cusp_of_a_curve_in_two_parameters();
    test_driver_locates_a_pitchfork_and_a_period_doubling_and_follows_both_branches();
    test_driver_locates_a_neimark_sacker_point();
    return harness_report("continue");
}
