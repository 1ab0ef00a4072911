/* integrate.c: one frequency point, from the initial state to t_end, with the
 * steady state read off the continuous solution over the window. */
#include <float.h>
#include <math.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "dense.h"
#include "kernel.h"
#include "model.h"

/* A peak X below this many absolute tolerances is not resolved (ZENER_UNRESOLVED):
 * the global error of a point is tens of local errors (gamma = 0, Omega = 1000,
 * rtol = atol = 1e-4 gives X = 12 atol where eq. 6 has 0.04 atol). */
#define RESOLVED_ATOLS 100.0
/* Early steady state (settle_tol > 0): Poincare sections a whole number of
 * forcing periods apart, spanning at least SETTLE_SPAN time units (a free
 * period at the unit natural frequency, so that the transient has visibly
 * changed between sections); settled after SETTLE_CALM_SECTIONS consecutive
 * sections whose estimated distance from the steady state is below
 * settle_tol; the window is then SETTLED_WINDOW_PERIODS whole periods. */
#define SETTLE_SPAN (2.0 * M_PI)
#define SETTLE_CALM_SECTIONS 2
#define SETTLED_WINDOW_PERIODS 4
/* A stepper of higher order than the septic fit (bsimp, msadams) takes steps whose end
 * states are accurate but over which the fit is not: bsimp's period / 8 steps read the
 * window peak 3e-5 off at rtol 1e-8.  From FIT_LEAD_PERIODS before the window (and
 * while looking for a settled one) its steps are also bounded so that the fit's own
 * error, estimated from the quintic fit on the same step, stays below FIT_TOL of the
 * tolerance (the estimate assumes one frequency; with a tenth, the peaks of stiff points
 * from alpha = 150 to 1.5e5 were within 3 rtol of a tight reference, rtol 1e-6 to 1e-10). */
#define FIT_ORDER 8
#define FIT_LEAD_PERIODS 2.0
#define FIT_TOL 0.1

/* What is gathered over the window while stepping. */
typedef struct {
    double t_window, t_mid, t_end, t_h1;  /* window start, middle, end; start of the whole periods */
    double period;
    double peak_x[2], peak_z;             /* peak |x| in each half, peak |z| */
    double a1, b1;                        /* integrals of x cos and x sin over [t_h1, t_end] */
} window_stats;

static void window_init(window_stats *w, double t_window, double t_end, double Omega)
{
    w->t_window = t_window;
    w->t_end = t_end;
    w->t_mid = 0.5 * (t_window + t_end);
    w->period = 2.0 * M_PI / Omega;
    const double whole = floor((t_end - t_window) / w->period * (1.0 + 1e-12));
    w->t_h1 = (whole >= 1.0) ? t_end - whole * w->period : NAN;
    w->peak_x[0] = w->peak_x[1] = w->peak_z = 0.0;
    w->a1 = w->b1 = 0.0;
}

/* Fold one accepted step [t0, t1] into the window statistics. */
static void window_add(window_stats *w, const dense_hermite *q, const dense_signal *x,
                       const dense_signal *z)
{
    const double t0 = q->t0, t1 = q->t0 + q->h;
    const double bounds[3] = {w->t_window, w->t_mid, w->t_end};
    /* a step bounded within the peak held cannot raise it: most steps, unscanned */
    double bound_x, bound_z;
    dense_signal_bounds(x, z, &bound_x, &bound_z);
    for (int half = 0; half < 2; half++) {
        const double lo = fmax(t0, bounds[half]), hi = fmin(t1, bounds[half + 1]);
        if (hi > lo) {
            const double sa = (lo - t0) / q->h, sb = (hi - t0) / q->h;
            const int inside = (sa >= 0.0 && sb <= 1.0);  /* where the bounds hold */
            if (!(inside && bound_x <= w->peak_x[half]))
                w->peak_x[half] = fmax(w->peak_x[half], dense_scan_peak(x, sa, sb, w->period));
            if (!(inside && bound_z <= w->peak_z))
                w->peak_z = fmax(w->peak_z, dense_scan_peak(z, sa, sb, w->period));
        }
    }
    const double lo = fmax(t0, w->t_h1), hi = fmin(t1, w->t_end);  /* false when t_h1 is NaN */
    if (hi > lo) {
        const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
        for (int i = 0; i < 5; i++) {
            const double t = mid + half * DENSE_GL_X[i], sn = (t - t0) / q->h;
            const double v = dense_signal_value(x, sn), wt = half * DENSE_GL_W[i];
            double c, s;
            if (x->rotate) {
                dense_signal_forcing(x, sn, &c, &s);
            } else {
                c = cos(x->Omega * t);
                s = sin(x->Omega * t);
            }
            w->a1 += wt * v * c;
            w->b1 += wt * v * s;
        }
    }
}

static void window_finish(const window_stats *w, zener_point *out)
{
    out->X = fmax(w->peak_x[0], w->peak_x[1]);
    out->Z = w->peak_z;
    out->settling = fabs(w->peak_x[0] - w->peak_x[1]) / w->peak_x[1];
    if (isnan(w->t_h1)) {
        out->X_h1 = out->beta_h1 = NAN;
    } else {
        /* x ~ A cos + B sin = X_h1 cos(Omega t + beta), A = X_h1 cos(beta), B = -X_h1 sin(beta) */
        const double L = w->t_end - w->t_h1, A = 2.0 * w->a1 / L, B = 2.0 * w->b1 / L;
        out->X_h1 = hypot(A, B);
        out->beta_h1 = atan2(-B, A);
    }
}

/* x, z, x1 (units of X0) at time t from the first state component and its two
 * time derivatives qd = (q, q', q''); shift_x is +1 when q is z, 0 when q is x. */
static void sample_state(const zener_model *m, double shift_x, double t, const double qd[3],
                         double *xs, double *zs, double *x1s)
{
    const double c = cos(m->Omega * t);
    const double xv = qd[0] + shift_x * c, zv = xv - c;
    const double xdd = qd[2] - shift_x * m->Omega * m->Omega * c;
    *xs = xv;
    *zs = zv;
    /* eqs. 11-12: z1 = -(z'' + z + gamma z^3 + x0'') / N, and z'' + x0'' = x'' */
    *x1s = c - (xdd + zv + m->g * zv * zv * zv) / m->N;
}

/* The state (q, q', q'') at time t inside the step fitted from y0 to y1.  A step
 * so short that h^2 underflows (t_end ~ 1e-300) leaves no second derivative in
 * the fit: then the nearer end's state, which differs by far below rounding. */
static void hermite_state(const dense_hermite *q, const double y0[3], const double y1[3],
                          double t, double state[3])
{
    const double s = (t - q->t0) / q->h;
    if (!(q->h * q->h >= DBL_MIN)) {
        memcpy(state, (s < 0.5) ? y0 : y1, 3 * sizeof state[0]);
        return;
    }
    state[0] = dense_hermite_value(q, s);
    state[1] = dense_hermite_slope(q, s) / q->h;
    state[2] = dense_hermite_curvature(q, s) / (q->h * q->h);
}

/* Change of the state between two Poincare sections (whole periods apart),
 * each derivative scaled by Omega so the three components weigh alike. */
double zener_section_change(const double a[3], const double b[3], double Omega)
{
    const double scale[3] = {1.0, 1.0 / Omega, 1.0 / (Omega * Omega)};
    double diff = 0.0, size = 0.0;
    for (int i = 0; i < 3; i++) {
        diff = fmax(diff, fabs(a[i] - b[i]) * scale[i]);
        size = fmax(size, fabs(b[i]) * scale[i]);
    }
    return (size > 0.0) ? diff / size : diff;
}

void zener_rest_state(zener_model *m, double t0, const double *y0_length, double X0,
                      zener_state *st)
{
    double c, s;
    zener_forcing(m, t0, &c, &s);  /* exactly (1, 0) at t0 = 0 */
    st->t = t0;
    zener_initial_state_at(m, c, s, y0_length, X0, st->y);
}

/* One point being integrated: the model, GSL's system, the last step and the
 * septic fit over it (x and z read the fit). */
typedef struct {
    zener_model m;
    gsl_odeiv2_system sys;
    double t0, t, h, h_max, period;
    double *y;                  /* the state, the caller's */
    double t_prev, y_prev[3];   /* the step's start */
    double jerk_prev, t_jerk;   /* q''' at t_jerk, for the septic fit */
    dense_hermite q;
    dense_signal x, z;
    int fit_control;            /* the stepper's order is above FIT_ORDER */
    double h_fit, q_scale;      /* the fit's step bound; the largest |q| at its step ends */
} point_run;

/* The sampled output of zener_simulate: times from t0, next sample k. */
typedef struct {
    size_t n, k;
    const double *t;
    double *x, *z, *x1;
} samples;

/* Early steady state (settle_tol > 0): the Poincare sections met so far. */
typedef struct {
    double spacing;             /* whole periods between sections */
    double section_prev[3], change_prev;
    long n;                     /* the next section's number */
    int calm;                   /* calm sections in a row */
} settling;

static void point_run_init(point_run *r, const zener_params *p, const zener_settings *s,
                           int method, double Omega, zener_state *st)
{
    zener_model_init(&r->m, p, Omega, s->coordinates, s->escape_factor);
    r->sys = zener_model_system(&r->m);
    const int absolute = (r->m.coordinates == ZENER_ABSOLUTE);
    r->x = (dense_signal){&r->q, absolute ? 0.0 : 1.0, Omega, 0, 1.0, 0.0};
    r->z = (dense_signal){&r->q, absolute ? -1.0 : 0.0, Omega, 0, 1.0, 0.0};
    r->t0 = r->t = st->t;
    r->y = st->y;
    r->period = 2.0 * M_PI / Omega;
    r->h_max = r->period / ZENER_STEPS_PER_PERIOD_MIN;
    r->h = (s->h0 > 0.0) ? s->h0 : fmin(1e-2, 1e-2 * r->period);
    r->jerk_prev = r->t_jerk = NAN;
    r->fit_control = zener_method_order(method) > FIT_ORDER;
    r->h_fit = INFINITY;
    r->q_scale = 0.0;
}

/* A step's start, within the budget and unless cancelled: ZENER_OK, or the status
 * that ends the point. */
static int point_step_begin(point_run *r, const zener_workspace *ws, const zener_settings *s,
                            long steps, zener_progress *progress)
{
    if (steps >= s->max_steps)
        return ZENER_MAX_STEPS;
    if (zener_cancelled(progress))  /* a relaxed load: nothing beside a step */
        return ZENER_CANCELLED;
    r->t_prev = r->t;
    memcpy(r->y_prev, r->y, sizeof r->y_prev);
    if (ws->kernel != NULL && ws->kernel->have_f && ws->kernel->t == r->t) {
        r->jerk_prev = ws->kernel->f[2];  /* the fit's jerk at the start: the kernel's f */
        r->t_jerk = r->t;
    }
    r->h = fmin(r->h, fmin(r->h_max, r->h_fit));
    return ZENER_OK;
}

/* A step's end, the stepper having returned rc: ZENER_OK, or the status that ends
 * the point. */
static int point_step_end(point_run *r, const zener_workspace *ws, int rc, long *steps)
{
    /* the forcing at the new t: the kernel's (zener_forcing there, the same bits) */
    double c, s_unused;
    if (ws->kernel != NULL && ws->kernel->have_f && ws->kernel->t == r->t)
        c = ws->kernel->c;
    else
        zener_forcing(&r->m, r->t, &c, &s_unused);
    if (rc != ZENER_OK)
        return zener_escaped(&r->m, c, r->y, 3) ? ZENER_ESCAPED : ZENER_GSL_FAILED;
    (*steps)++;
    return zener_escaped(&r->m, c, r->y, 3) ? ZENER_ESCAPED : ZENER_OK;
}

/* One accepted step towards t_stop, within the budget and unless cancelled:
 * ZENER_OK, or the status that ends the point. */
static int point_step(point_run *r, zener_workspace *ws, const zener_settings *s, double t_stop,
                      long *steps, zener_progress *progress)
{
    const int status = point_step_begin(r, ws, s, *steps, progress);
    if (status != ZENER_OK)
        return status;
    const int rc =
        (ws->kernel != NULL)
            ? zener_kernel_apply(ws->kernel, &r->m, &r->t, t_stop, &r->h, r->y)
            : (gsl_odeiv2_evolve_apply(ws->evolve, ws->control, ws->step, &r->sys, &r->t,
                                       t_stop, &r->h, r->y) == GSL_SUCCESS)
                  ? ZENER_OK
                  : ZENER_GSL_FAILED;
    return point_step_end(r, ws, rc, steps);
}

/* The septic fit over the last step: q''' from eq. 18 at the ends (one evaluation
 * a step; none with the native kernel, which holds f at the step's ends).
 * ZENER_ESCAPED if it is not finite. */
static int point_fit(point_run *r, const zener_workspace *ws)
{
    if (r->t_jerk != r->t_prev)
        r->jerk_prev = zener_model_jerk(&r->m, r->t_prev, r->y_prev);
    const double jerk =
        (ws->kernel != NULL) ? ws->kernel->f[2] : zener_model_jerk(&r->m, r->t, r->y);
    dense_hermite_fit7(&r->q, r->t_prev, r->y_prev, r->jerk_prev, r->t, r->y, jerk);
    r->jerk_prev = jerk;
    r->t_jerk = r->t;
    return dense_hermite_finite(&r->q) ? ZENER_OK : ZENER_ESCAPED;
}

/* The bound on the next step from the fit over the last one: for one frequency w
 * over a step h, the quintic fit is off by (w h)^6 / 46080 of the amplitude at
 * mid-step, the septic by (w h)^8 / 10321920; their difference gives w h. */
static void fit_bound(point_run *r, double rtol, double atol)
{
    dense_hermite q5;
    dense_hermite_fit5(&q5, r->t_prev, r->y_prev, r->t, r->y);
    r->q_scale = fmax(r->q_scale, fmax(fabs(r->y_prev[0]), fabs(r->y[0])));
    double gap = 0.0;
    for (int i = 1; i <= 3; i++)
        gap = fmax(gap, fabs(dense_hermite_value(&r->q, 0.25 * i) -
                             dense_hermite_value(&q5, 0.25 * i)));
    const double h = r->t - r->t_prev, a = r->q_scale;
    if (!(gap > 0.0 && a > 0.0)) {
        r->h_fit = 2.0 * h;
        return;
    }
    const double err = a * pow(46080.0 * gap / a, 4.0 / 3.0) / 10321920.0;
    const double grow = 0.9 * pow(FIT_TOL * (atol + rtol * a) / err, 1.0 / 8.0);
    r->h_fit = h * fmin(2.0, fmax(0.2, grow));
}

/* The sections within the last step; once settled, the window becomes the few
 * periods from there (*w and *t_stop) and out->t_settled is set. */
static void settle_sections(point_run *r, settling *st, const zener_settings *s,
                            window_stats *w, double *t_stop, zener_point *out)
{
    const double t0 = r->t0, Omega = r->m.Omega;
    double section[3];
    for (double t_sec = t0 + st->n * st->spacing; t_sec <= r->t;
         t_sec = t0 + (++st->n) * st->spacing) {
        hermite_state(&r->q, r->y_prev, r->y, t_sec, section);
        /* a transient decaying by rho per section, changing by d now, is still
           about d rho / (1 - rho) from the steady state */
        const double change =
            (st->n > 1) ? zener_section_change(section, st->section_prev, Omega) : NAN;
        const double rho = change / st->change_prev;
        const int calm = (rho < 1.0 && change * rho / (1.0 - rho) < s->settle_tol);
        st->calm = calm ? st->calm + 1 : 0;
        st->change_prev = change;
        memcpy(st->section_prev, section, sizeof section);
        const double t_done = t_sec + SETTLED_WINDOW_PERIODS * r->period;
        if (st->calm >= SETTLE_CALM_SECTIONS && t_done <= t0 + s->t_end) {
            /* settled: the steady state is read over a few periods from here */
            out->t_settled = t_sec - t0;
            *t_stop = t_done;
            window_init(w, t_sec, *t_stop, Omega);
            return;
        }
    }
}

/* The samples at times <= 0, before the first step: the state itself. */
static void sample_start(const point_run *r, samples *out)
{
    for (; out->k < out->n && out->t[out->k] <= 0.0; out->k++)
        sample_state(&r->m, r->x.shift, r->t0, r->y, &out->x[out->k], &out->z[out->k],
                     &out->x1[out->k]);
}

/* The samples up to the end of the last step, from the fit. */
static void sample_step(const point_run *r, samples *out)
{
    for (; out->k < out->n && r->t0 + out->t[out->k] <= r->t; out->k++) {
        double qd[3];
        hermite_state(&r->q, r->y_prev, r->y, r->t0 + out->t[out->k], qd);
        sample_state(&r->m, r->x.shift, r->t0 + out->t[out->k], qd, &out->x[out->k],
                     &out->z[out->k], &out->x1[out->k]);
    }
}

static void settling_init(const point_run *r, settling *st)
{
    *st = (settling){r->period * ceil(SETTLE_SPAN / r->period * (1.0 - 1e-12)), {0.0}, NAN, 1, 0};
}

/* point_after's work on a step that is read: the fit, its bound, the sections, the
 * window, the samples.  Kept out of line so that the steps read off nothing (most)
 * do not pay for its registers. */
static __attribute__((noinline)) int point_read(point_run *r, const zener_workspace *ws,
                                                const zener_settings *s, samples *smp,
                                                window_stats *w, settling *st, double *t_stop,
                                                zener_point *out, int want_sections,
                                                int bound_fit)
{
    const int status = point_fit(r, ws);
    if (status != ZENER_OK)
        return status;
    if (bound_fit)
        fit_bound(r, s->rtol, s->atol);
    if (want_sections)
        settle_sections(r, st, s, w, t_stop, out);
    if (r->t > w->t_window) {
        if (ws->kernel != NULL) {  /* the window's forcing by rotation from the step start */
            double c0, s0;
            zener_forcing(&r->m, r->t_prev, &c0, &s0);
            r->x.rotate = r->z.rotate = 1;
            r->x.c0 = r->z.c0 = c0;
            r->x.s0 = r->z.s0 = s0;
        }
        window_add(w, &r->q, &r->x, &r->z);
    }
    sample_step(r, smp);
    if (r->t >= *t_stop && smp->k < smp->n)  /* settled early: on to the last sample */
        *t_stop = r->t0 + smp->t[smp->n - 1];
    return ZENER_OK;
}

/* What follows an accepted step: ZENER_OK, or the status that ends the point. */
static int point_after(point_run *r, const zener_workspace *ws, const zener_settings *s,
                       samples *smp, window_stats *w, settling *st, double *t_stop,
                       zener_point *out)
{
    const int want_sections = (s->settle_tol > 0.0) && isnan(out->t_settled);
    const int bound_fit = r->fit_control &&
                          (r->t > w->t_window - FIT_LEAD_PERIODS * r->period || want_sections);
    if (!(r->t > w->t_window || want_sections || bound_fit || smp->k < smp->n))
        return ZENER_OK;
    return point_read(r, ws, s, smp, w, st, t_stop, out, want_sections, bound_fit);
}

/* Step from r's state to t0 + t_end, or to the end of a settled window (then on to
 * the last sample), or until a status ends the point. */
static int point_loop(point_run *r, zener_workspace *ws, const zener_settings *s, samples *smp,
                      window_stats *w, zener_point *out, zener_progress *progress)
{
    double t_stop = r->t0 + s->t_end;
    settling st;
    settling_init(r, &st);
    while (r->t < t_stop) {
        int status = point_step(r, ws, s, t_stop, &out->steps, progress);
        if (status == ZENER_OK)
            status = point_after(r, ws, s, smp, w, &st, &t_stop, out);
        if (status != ZENER_OK)
            return status;
    }
    return ZENER_OK;
}

/* zener_integrate's start: checks, r, the stepper reset, the first samples and the
 * window.  ZENER_OK, or ZENER_BAD_INPUT (then out says so). */
static int point_open(point_run *r, zener_workspace *ws, const zener_params *p,
                      const zener_settings *s, double Omega, zener_state *st, samples *smp,
                      window_stats *w, zener_point *out)
{
    out->steps = 0;
    out->t_settled = NAN;
    out->periods = zener_omega_check(Omega) ? s->t_end * s->window * Omega / (2.0 * M_PI) : NAN;
    if (!zener_omega_check(Omega) ||
        !(isfinite(st->t) && isfinite(st->y[0]) && isfinite(st->y[1]) && isfinite(st->y[2])) ||
        !zener_window_resolvable(st->t, s->t_end, s->window)) {
        zener_point_invalid(out, ZENER_BAD_INPUT);
        return ZENER_BAD_INPUT;
    }
    point_run_init(r, p, s, ws->method, Omega, st);
    if (ws->kernel != NULL) {
        zener_kernel_reset(ws->kernel);
    } else {
        gsl_odeiv2_step_reset(ws->step);
        gsl_odeiv2_evolve_reset(ws->evolve);
    }
    sample_start(r, smp);  /* sample times count from the start, t0 */
    window_init(w, r->t0 + s->t_end * (1.0 - s->window), r->t0 + s->t_end, Omega);
    return ZENER_OK;
}

/* zener_integrate's end, the loop having returned status: the samples left, the end
 * state, the window's results and the point's status. */
static int point_close(const point_run *r, const zener_settings *s, samples *smp,
                       const window_stats *w, zener_state *st, int status, zener_point *out)
{
    for (; smp->k < smp->n; smp->k++)
        smp->x[smp->k] = smp->z[smp->k] = smp->x1[smp->k] = NAN;
    st->t = r->t;
    if (status == ZENER_OK) {
        window_finish(w, out);
        out->periods = (w->t_end - w->t_window) / r->period;
        if (!(out->X >= RESOLVED_ATOLS * s->atol))
            status = ZENER_UNRESOLVED;
    }
    if (status != ZENER_OK)
        zener_point_invalid(out, status);
    out->status = status;
    return status;
}

int zener_integrate(zener_workspace *ws, const zener_params *p, const zener_settings *s,
                    double Omega, zener_state *st, size_t n_samples, const double *t_samples,
                    double *xs, double *zs, double *x1s, zener_point *out,
                    zener_progress *progress)
{
    point_run r;
    samples smp = {n_samples, 0, t_samples, xs, zs, x1s};
    window_stats w;
    if (point_open(&r, ws, p, s, Omega, st, &smp, &w, out) != ZENER_OK)
        return ZENER_BAD_INPUT;
    const int status = point_loop(&r, ws, s, &smp, &w, out, progress);
    return point_close(&r, s, &smp, &w, st, status, out);
}

int zener_solve(const zener_params *p, const zener_settings *s, double Omega, const double *y0,
                zener_point *out, zener_progress *progress)
{
    return zener_simulate(p, s, Omega, y0, 0, NULL, NULL, NULL, NULL, out, progress);
}

int zener_simulate(const zener_params *p, const zener_settings *s, double Omega,
                   const double *y0, size_t n, const double *t, double *x, double *z,
                   double *x1, zener_point *out, zener_progress *progress)
{
    if (out == NULL)
        return ZENER_BAD_INPUT;
    int bad = (zener_params_check(p) != ZENER_OK || zener_settings_check(s) != ZENER_OK);
    if (!bad && n > 0) {
        bad = (t == NULL || x == NULL || z == NULL || x1 == NULL);
        for (size_t i = 0; !bad && i < n; i++)
            bad = !(isfinite(t[i]) && t[i] >= 0.0 && t[i] <= s->t_end && (i == 0 || t[i] >= t[i - 1]));
    }
    if (bad) {
        zener_point_not_run(out, ZENER_BAD_INPUT);
        return ZENER_BAD_INPUT;
    }
    zener_gsl_handler_off();
    zener_workspaces set = {s->atol, s->rtol, {NULL}};
    zener_workspace *ws = zener_workspace_for(&set, zener_method_for(p, s, Omega));
    if (ws == NULL) {
        zener_point_not_run(out, ZENER_NO_MEMORY);
        return ZENER_NO_MEMORY;
    }
    zener_model m;
    zener_model_init(&m, p, Omega, s->coordinates, s->escape_factor);
    zener_state st;
    zener_rest_state(&m, 0.0, y0, p->X0, &st);
    const int status = zener_integrate(ws, p, s, Omega, &st, n, t, x, z, x1, out, progress);
    zener_workspaces_free(&set);
    return status;
}

/* A sweep thread's points ZENER_LANES at a time (zener_sweep_lanes): each lane one point,
 * integrated as zener_integrate does, by the same functions, but an attempt at a time,
 * so that the lanes' DOP853 attempts run as one (zener_dop853_attempt_lanes): a step's 12
 * stages are a chain of dependent operations, and chains side by side keep the core
 * busier than one.  Each lane's attempt is bitwise the one-lane attempt, so a point's
 * result does not depend on its lane, its neighbour or the thread count. */
typedef struct {
    zener_workspaces set;  /* the lane's own (a kernel holds its point's state) */
    zener_workspace *ws;
    zener_state st;
    point_run r;
    samples smp;
    window_stats w;
    settling sett;
    double t_stop;
    zener_point *out;
    int busy;       /* a point is being integrated */
    int in_step;    /* its step has begun (point_step_begin, zener_kernel_begin) */
    int rejected;   /* of the step's attempts so far */
    double step;    /* the pending attempt's */
    int last;
} lane;

/* The lane's point ends with status. */
static void lane_close(lane *L, const zener_settings *s, int status, zener_progress *progress)
{
    point_close(&L->r, s, &L->smp, &L->w, &L->st, status, L->out);
    L->busy = 0;
    zener_progress_advance(progress);
}

/* Takes the next point into an idle lane; points a kernel does not step are
 * integrated here whole.  0 when no point is left. */
static int lane_take(lane *L, const zener_params *p, const zener_settings *s, size_t n,
                     const double *Omega, const double *y0, size_t *next, zener_point *out,
                     zener_progress *progress, int *status)
{
    for (;;) {
        const size_t i = __atomic_fetch_add(next, 1, __ATOMIC_RELAXED);
        if (i >= n)
            return 0;
        L->out = &out[i];
        if (zener_cancelled(progress)) {
            zener_point_not_run(L->out, ZENER_CANCELLED);
            zener_progress_advance(progress);
            continue;
        }
        L->ws = zener_workspace_for(&L->set, zener_method_for(p, s, Omega[i]));
        if (L->ws == NULL) {
            zener_point_not_run(L->out, ZENER_NO_MEMORY);
            *status = ZENER_NO_MEMORY;
            zener_progress_advance(progress);
            continue;
        }
        zener_model m;
        zener_model_init(&m, p, Omega[i], s->coordinates, s->escape_factor);
        zener_rest_state(&m, 0.0, y0, p->X0, &L->st);
        if (L->ws->kernel == NULL) {
            zener_integrate(L->ws, p, s, Omega[i], &L->st, 0, NULL, NULL, NULL, NULL, L->out,
                            progress);
            zener_progress_advance(progress);
            continue;
        }
        L->smp = (samples){0, 0, NULL, NULL, NULL, NULL};
        if (point_open(&L->r, L->ws, p, s, Omega[i], &L->st, &L->smp, &L->w, L->out) !=
            ZENER_OK) {
            zener_progress_advance(progress);
            continue;
        }
        L->t_stop = L->r.t0 + s->t_end;
        settling_init(&L->r, &L->sett);
        L->busy = 1;
        L->in_step = 0;
        return 1;
    }
}

/* Readies the lane's next attempt (point_loop's and zener_kernel_apply's, in parts):
 * 1, or 0 when the point has ended (or none was left). */
static int lane_ready(lane *L, const zener_params *p, const zener_settings *s, size_t n,
                      const double *Omega, const double *y0, size_t *next, zener_point *out,
                      zener_progress *progress, int *status)
{
    for (;;) {
        if (!L->busy && !lane_take(L, p, s, n, Omega, y0, next, out, progress, status))
            return 0;
        point_run *r = &L->r;
        if (!L->in_step) {
            if (!(r->t < L->t_stop)) {
                lane_close(L, s, ZENER_OK, progress);
                continue;
            }
            const int st = point_step_begin(r, L->ws, s, L->out->steps, progress);
            if (st != ZENER_OK) {
                lane_close(L, s, st, progress);
                continue;
            }
            zener_kernel_begin(L->ws->kernel, &r->m, r->t, r->y);
            L->in_step = 1;
            L->rejected = 0;
        }
        if (zener_kernel_propose(r->t, L->t_stop, r->h, &L->step, &L->last) == ZENER_OK)
            return 1;
        L->in_step = 0;
        lane_close(L, s, point_step_end(r, L->ws, ZENER_GSL_FAILED, &L->out->steps), progress);
    }
}

/* The lane's attempt gave (y1, err). */
static void lane_finish(lane *L, const zener_settings *s, const double y1[3], double err,
                        zener_progress *progress)
{
    point_run *r = &L->r;
    if (!zener_kernel_take(L->ws->kernel, &r->m, L->step, L->last, err, &L->rejected, &r->t,
                           L->t_stop, &r->h, r->y, y1))
        return;  /* rejected: lane_ready retries with the smaller step */
    L->in_step = 0;
    int st = point_step_end(r, L->ws, ZENER_OK, &L->out->steps);
    if (st == ZENER_OK)
        st = point_after(r, L->ws, s, &L->smp, &L->w, &L->sett, &L->t_stop, L->out);
    if (st != ZENER_OK)
        lane_close(L, s, st, progress);
}

int zener_sweep_lanes(const zener_params *p, const zener_settings *s, size_t n,
                      const double *Omega, const double *y0, size_t *next, zener_point *out,
                      zener_progress *progress)
{
    lane lanes[ZENER_LANES];
    int status = ZENER_OK;
    for (int l = 0; l < ZENER_LANES; l++) {
        lanes[l].set = (zener_workspaces){s->atol, s->rtol, {NULL}};
        lanes[l].ws = NULL;
        lanes[l].busy = 0;
    }
    for (;;) {
        int ready[ZENER_LANES], any = 0;
        for (int l = 0; l < ZENER_LANES; l++)
            any |= ready[l] = lane_ready(&lanes[l], p, s, n, Omega, y0, next, out, progress,
                                         &status);
        if (!any)
            break;
        /* the ready DOP853 lanes in one call; any other method's attempt alone */
        double y1[ZENER_LANES][3], err[ZENER_LANES];
        int packed[ZENER_LANES], np = 0;
        for (int l = 0; l < ZENER_LANES; l++)
            if (ready[l] && lanes[l].ws->method == ZENER_DOP853)
                packed[np++] = l;
        if (np > 0) {
            const zener_model *m[ZENER_LANES];
            const double *y[ZENER_LANES], *f0[ZENER_LANES];
            double h[ZENER_LANES], c0[ZENER_LANES], s0[ZENER_LANES], e[ZENER_LANES];
            double *y1p[ZENER_LANES];
            for (int j = 0; j < np; j++) {
                lane *L = &lanes[packed[j]];
                const zener_kernel *k = L->ws->kernel;
                m[j] = &L->r.m;
                h[j] = L->step;
                c0[j] = k->c;
                s0[j] = k->s;
                y[j] = L->r.y;
                f0[j] = k->f;
                y1p[j] = y1[packed[j]];
            }
            const zener_kernel *k = lanes[packed[0]].ws->kernel;
            const int rc =
                zener_dop853_attempt_lanes(np, m, h, c0, s0, y, f0, k->atol, k->rtol, y1p, e);
            for (int j = 0; j < np; j++)  /* not made: failed, as a lone attempt's */
                err[packed[j]] = (rc == ZENER_OK) ? e[j] : NAN;
        }
        for (int l = 0; l < ZENER_LANES; l++) {
            const zener_kernel *k = ready[l] ? lanes[l].ws->kernel : NULL;
            if (k != NULL && lanes[l].ws->method != ZENER_DOP853 &&
                k->method->attempt(&lanes[l].r.m, lanes[l].r.t, lanes[l].step, k->c, k->s,
                                   lanes[l].r.y, k->f, k->atol, k->rtol, y1[l],
                                   &err[l]) != ZENER_OK)
                err[l] = NAN;
        }
        for (int l = 0; l < ZENER_LANES; l++)
            if (ready[l])
                lane_finish(&lanes[l], s, y1[l], err[l], progress);
    }
    for (int l = 0; l < ZENER_LANES; l++)
        zener_workspaces_free(&lanes[l].set);
    return status;
}
