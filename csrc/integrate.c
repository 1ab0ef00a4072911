/* integrate.c: one frequency point, from the initial state to t_end, with the
 * steady state read off the continuous solution over the window. */
#include <float.h>
#include <math.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "dense.h"
#include "model.h"

/* Every step is at most a forcing period / this (see zener_settings), as the
 * flow's smallest steps_per_period: over 45 degrees of the forcing the error
 * estimate cannot be fooled by aliasing, and the peak scan does two pieces.  The
 * controller's own proposals stay below a period / 15 on the Fig. 18 grids
 * (rkf45, rtol 1e-8), where the bound never binds. */
#define STEPS_PER_PERIOD_MIN 8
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
    for (int half = 0; half < 2; half++) {
        const double lo = fmax(t0, bounds[half]), hi = fmin(t1, bounds[half + 1]);
        if (hi > lo) {
            const double sa = (lo - t0) / q->h, sb = (hi - t0) / q->h;
            w->peak_x[half] = fmax(w->peak_x[half], dense_scan_peak(x, sa, sb, w->period));
            w->peak_z = fmax(w->peak_z, dense_scan_peak(z, sa, sb, w->period));
        }
    }
    const double lo = fmax(t0, w->t_h1), hi = fmin(t1, w->t_end);  /* false when t_h1 is NaN */
    if (hi > lo) {
        const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
        for (int i = 0; i < 5; i++) {
            const double t = mid + half * DENSE_GL_X[i];
            const double v = dense_signal_value(x, (t - t0) / q->h), wt = half * DENSE_GL_W[i];
            w->a1 += wt * v * cos(x->Omega * t);
            w->b1 += wt * v * sin(x->Omega * t);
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
static double section_change(const double a[3], const double b[3], double Omega)
{
    const double scale[3] = {1.0, 1.0 / Omega, 1.0 / (Omega * Omega)};
    double diff = 0.0, size = 0.0;
    for (int i = 0; i < 3; i++) {
        diff = fmax(diff, fabs(a[i] - b[i]) * scale[i]);
        size = fmax(size, fabs(b[i]) * scale[i]);
    }
    return (size > 0.0) ? diff / size : diff;
}

void zener_rest_state(const zener_model *m, const double *y0_length, double X0, zener_state *st)
{
    st->t = 0.0;
    zener_initial_state(m, y0_length, X0, st->y);
}

int zener_integrate(zener_workspace *ws, const zener_params *p, const zener_settings *s,
                    double Omega, zener_state *st, size_t n_samples, const double *t_samples,
                    double *xs, double *zs, double *x1s, zener_point *out,
                    zener_progress *progress)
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

    zener_model m;
    zener_model_init(&m, p, Omega, s->coordinates, s->escape_factor);
    gsl_odeiv2_system sys = zener_model_system(&m);
    gsl_odeiv2_step_reset(ws->step);
    gsl_odeiv2_evolve_reset(ws->evolve);

    const double t0 = st->t;
    double *y = st->y, y_prev[3];
    const int absolute = (m.coordinates == ZENER_ABSOLUTE);
    dense_hermite q;
    const dense_signal x = {&q, absolute ? 0.0 : 1.0, Omega}, z = {&q, absolute ? -1.0 : 0.0, Omega};

    size_t k = 0;  /* next sample; sample times count from the start, t0 */
    for (; k < n_samples && t_samples[k] <= 0.0; k++)
        sample_state(&m, x.shift, t0, y, &xs[k], &zs[k], &x1s[k]);

    const double period = 2.0 * M_PI / Omega, h_max = period / STEPS_PER_PERIOD_MIN;
    const double spacing = period * ceil(SETTLE_SPAN / period * (1.0 - 1e-12));
    double t_stop = t0 + s->t_end;
    window_stats w;
    window_init(&w, t0 + s->t_end * (1.0 - s->window), t_stop, Omega);

    /* early steady state: Poincare sections one period apart */
    const int settling = (s->settle_tol > 0.0);
    double section_prev[3], section[3], change_prev = NAN;
    long n_section = 1;
    int calm_sections = 0;

    double t = t0, h = (s->h0 > 0.0) ? s->h0 : fmin(1e-2, 1e-2 * period);
    double jerk_prev = NAN, t_jerk = NAN;  /* q''' at t_jerk, for the septic fit */
    int status = ZENER_OK;
    while (t < t_stop) {
        if (out->steps >= s->max_steps) {
            status = ZENER_MAX_STEPS;
            break;
        }
        if (zener_cancelled(progress)) {  /* a relaxed load: nothing beside a step */
            status = ZENER_CANCELLED;
            break;
        }
        const double t_prev = t;
        y_prev[0] = y[0];
        y_prev[1] = y[1];
        y_prev[2] = y[2];
        h = fmin(h, h_max);
        const int rc = gsl_odeiv2_evolve_apply(ws->evolve, ws->control, ws->step, &sys, &t,
                                               t_stop, &h, y);
        double c, s_unused;
        zener_forcing(&m, t, &c, &s_unused);
        if (rc != GSL_SUCCESS) {
            status = zener_escaped(&m, c, y, 3) ? ZENER_ESCAPED : ZENER_GSL_FAILED;
            break;
        }
        out->steps++;
        if (zener_escaped(&m, c, y, 3)) {
            status = ZENER_ESCAPED;
            break;
        }
        const int want_sections = settling && isnan(out->t_settled);
        const int in_window = (t > w.t_window);
        if (in_window || want_sections || k < n_samples) {
            /* the septic fit: q''' from eq. 18 at the ends (one evaluation a step) */
            if (t_jerk != t_prev)
                jerk_prev = zener_model_jerk(&m, t_prev, y_prev);
            const double jerk = zener_model_jerk(&m, t, y);
            dense_hermite_fit7(&q, t_prev, y_prev, jerk_prev, t, y, jerk);
            jerk_prev = jerk;
            t_jerk = t;
            if (!dense_hermite_finite(&q)) {
                status = ZENER_ESCAPED;
                break;
            }
        }
        for (double t_sec = t0 + n_section * spacing; want_sections && t_sec <= t;
             t_sec = t0 + (++n_section) * spacing) {
            hermite_state(&q, y_prev, y, t_sec, section);
            /* a transient decaying by rho per section, changing by d now, is still
               about d rho / (1 - rho) from the steady state */
            const double change = (n_section > 1) ? section_change(section, section_prev, Omega) : NAN;
            const double rho = change / change_prev;
            const int calm = (rho < 1.0 && change * rho / (1.0 - rho) < s->settle_tol);
            calm_sections = calm ? calm_sections + 1 : 0;
            change_prev = change;
            memcpy(section_prev, section, sizeof section);
            const double t_done = t_sec + SETTLED_WINDOW_PERIODS * period;
            if (calm_sections >= SETTLE_CALM_SECTIONS && t_done <= t0 + s->t_end) {
                /* settled: the steady state is read over a few periods from here */
                out->t_settled = t_sec - t0;
                t_stop = t_done;
                window_init(&w, t_sec, t_stop, Omega);
                break;
            }
        }
        if (t > w.t_window)
            window_add(&w, &q, &x, &z);
        for (; k < n_samples && t0 + t_samples[k] <= t; k++) {
            double qd[3];
            hermite_state(&q, y_prev, y, t0 + t_samples[k], qd);
            sample_state(&m, x.shift, t0 + t_samples[k], qd, &xs[k], &zs[k], &x1s[k]);
        }
        if (t >= t_stop && k < n_samples)  /* settled early: on to the last sample */
            t_stop = t0 + t_samples[n_samples - 1];
    }
    for (; k < n_samples; k++)
        xs[k] = zs[k] = x1s[k] = NAN;
    st->t = t;

    if (status == ZENER_OK) {
        window_finish(&w, out);
        out->periods = (w.t_end - w.t_window) / period;
        if (!(out->X >= RESOLVED_ATOLS * s->atol))
            status = ZENER_UNRESOLVED;
    }
    if (status != ZENER_OK)
        zener_point_invalid(out, status);
    out->status = status;
    return status;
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
    zener_rest_state(&m, y0, p->X0, &st);
    const int status = zener_integrate(ws, p, s, Omega, &st, n, t, x, z, x1, out, progress);
    zener_workspaces_free(&set);
    return status;
}
