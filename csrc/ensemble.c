/* ensemble.c: many starts at one frequency (zener_ensemble), each stepped by the native
 * kernel until it escapes or its stroboscopic map recurs, the starts shared over the
 * sweeps' threads (zener_threads_run). */
#include <math.h>
#include <string.h>

#include "kernel.h"
#include "model.h"

/* See zener_ensemble_period_max in zener.h. */
#define PERIOD_MAX 32

void zener_ensemble_settings_default(zener_ensemble_settings *s)
{
    /* dop853: the fastest of the native explicit steppers (the only other native one,
       rodas5p, is implicit: it pays off only where the damper is stiff, zener_method_for) */
    s->method = ZENER_DOP853;
    s->rtol = 1e-9;
    s->atol = 1e-9;
    s->max_periods = 400;
    s->max_period = 8;
    s->recurrence_tol = 1e-6;
    s->confirm = 3;
    s->max_steps = 1000000;
    s->escape_factor = 2.0;
    s->coordinates = ZENER_ABSOLUTE;
}

int zener_ensemble_settings_check(const zener_ensemble_settings *s)
{
    if (s == NULL)
        return ZENER_BAD_INPUT;
    if (!zener_integration_valid(s->method, s->rtol, s->atol, s->escape_factor, s->coordinates) ||
        !zener_method_native(s->method) || s->max_periods < 1 || s->max_period < 1 ||
        s->max_period > PERIOD_MAX || !(s->recurrence_tol > 0.0 && s->recurrence_tol < 1.0) ||
        s->confirm < 1 || s->max_steps < 1)
        return ZENER_BAD_INPUT;
    return ZENER_OK;
}

int zener_ensemble_period_max(void)
{
    return PERIOD_MAX;
}

typedef struct {
    const zener_params *params;
    const zener_ensemble_settings *settings;
    double Omega, tau0;
    size_t n;
    const double *starts;
    zener_start *out;
    double *orbit;
    zener_progress *progress;
    size_t next;  /* shared: index of the next start to take */
} ensemble_job;

/* A start without results (the status given; steps and periods kept). */
static void start_invalid(zener_start *o, double *orbit, int max_period, int status)
{
    o->section[0] = o->section[1] = o->section[2] = NAN;
    o->t_escape = o->t_settled = NAN;
    o->period = 0;
    o->status = status;
    for (int i = 0; orbit != NULL && i < 3 * max_period; i++)
        orbit[i] = NAN;
}

static void start_not_run(zener_start *o, double *orbit, int max_period, int status)
{
    o->periods = o->steps = 0;
    start_invalid(o, orbit, max_period, status);
}

/* One accepted step towards the section t_stop (zener_kernel_apply's loop, in its parts):
 * a step cut short to end on the section keeps the step it was cut from, as GSL's evolve
 * does, since the next period starts with the same solution.  ZENER_OK or GSL_FAILED. */
static int ensemble_step(zener_kernel *k, zener_model *m, double *t, double t_stop, double *h,
                         double y[3])
{
    zener_kernel_begin(k, m, *t, y);
    const double h_from = *h;
    int rejected = 0;
    for (;;) {
        double step, y1[3], err;
        int last;
        if (zener_kernel_propose(*t, t_stop, *h, &step, &last) != ZENER_OK)
            return ZENER_GSL_FAILED;
        if (k->method->attempt(m, *t, step, k->c, k->s, y, k->f, k->atol, k->rtol, y1, &err) !=
            ZENER_OK)
            err = NAN;
        if (zener_kernel_take(k, m, step, last, err, &rejected, t, t_stop, h, y, y1)) {
            if (last && !rejected && step < h_from && *h < h_from)
                *h = h_from;
            return ZENER_OK;
        }
    }
}

/* The recurrence of section m (ring of P + 1 sections): the smallest k <= kmax whose
 * section k periods back is within tol, if the sections between are distinct from it
 * (changes above sqrt(tol): a transient decaying with a multiplier near -1 recurs over
 * 2 periods long before over 1, and is not a period-2 orbit); 0 if none. */
static int recurrence(double ring[][3], int P, long m, int kmax, double tol, double Omega)
{
    const double *now = ring[m % (P + 1)];
    const double distinct = sqrt(tol);
    for (int k = 1; k <= kmax; k++) {
        const double d = zener_section_change(now, ring[(m - k) % (P + 1)], Omega);
        if (d <= tol)
            return k;
        if (d <= distinct)
            return 0;
    }
    return 0;
}

/* One start y0, stepped with the kernel k (reset here) to its fate in *o and orbit. */
static int run_start(const ensemble_job *job, zener_kernel *k, const double y0[3], zener_start *o,
                     double *orbit)
{
    const zener_ensemble_settings *s = job->settings;
    const int P = s->max_period;
    const double Omega = job->Omega, X0 = job->params->X0, T = 2.0 * M_PI / Omega;
    o->periods = o->steps = 0;
    if (!(isfinite(y0[0]) && isfinite(y0[1]) && isfinite(y0[2]))) {
        start_invalid(o, orbit, P, ZENER_BAD_INPUT);
        return ZENER_BAD_INPUT;
    }
    zener_model m;
    zener_model_init(&m, job->params, Omega, s->coordinates, s->escape_factor);
    zener_state st;
    zener_rest_state(&m, job->tau0, y0, X0, &st);
    zener_kernel_reset(k);
    zener_kernel_begin(k, &m, st.t, st.y);
    double h = fmin(1e-2, 1e-2 * T);  /* the sweeps' first step */
    const double h_max = T / ZENER_STEPS_PER_PERIOD_MIN;
    double ring[PERIOD_MAX + 1][3];
    zener_length_state_at(&m, k->c, k->s, st.y, X0, ring[0]);
    int run_k = 0, run = 0;  /* the recurrence of the last sections, how many in a row */
    int status = ZENER_UNSETTLED;
    for (long sec = 1; sec <= s->max_periods && status == ZENER_UNSETTLED; sec++) {
        const double t_sec = job->tau0 + sec * T;
        while (st.t < t_sec) {
            if (o->steps >= s->max_steps || zener_cancelled(job->progress)) {
                status = (o->steps >= s->max_steps) ? ZENER_MAX_STEPS : ZENER_CANCELLED;
                start_invalid(o, orbit, P, status);
                return status;
            }
            h = fmin(h, h_max);
            const int rc = ensemble_step(k, &m, &st.t, t_sec, &h, st.y);
            double c = k->c, sn;
            if (!(k->have_f && k->t == st.t))
                zener_forcing(&m, st.t, &c, &sn);
            o->steps += (rc == ZENER_OK);
            /* as the sweeps' point_step_end: a failed step that has escaped is an escape */
            if (zener_escaped(&m, c, st.y, 3) || rc != ZENER_OK) {
                status = zener_escaped(&m, c, st.y, 3) ? ZENER_ESCAPED : ZENER_GSL_FAILED;
                start_invalid(o, orbit, P, status);
                if (status == ZENER_ESCAPED)
                    o->t_escape = st.t - job->tau0;
                return status;
            }
        }
        double *section = ring[sec % (P + 1)];
        zener_length_state_at(&m, k->c, k->s, st.y, X0, section);
        o->periods = sec;
        const int kmax = (sec < P) ? (int)sec : P;
        const int kk = recurrence(ring, P, sec, kmax, s->recurrence_tol, Omega);
        run = (kk > 0 && kk == run_k) ? run + 1 : (kk > 0);
        run_k = kk;
        if (run >= s->confirm) {
            status = ZENER_OK;
            o->period = kk;
            o->t_settled = (sec - run + 1) * T;
        }
    }
    const long last = o->periods;
    memcpy(o->section, ring[last % (P + 1)], sizeof o->section);
    o->t_escape = NAN;
    o->status = status;
    if (status != ZENER_OK) {
        o->period = 0;
        o->t_settled = NAN;
    }
    for (int j = 0; orbit != NULL && j < P; j++)
        for (int i = 0; i < 3; i++)
            orbit[3 * j + i] = NAN;
    for (long sec = last - o->period + 1; orbit != NULL && sec <= last; sec++)
        memcpy(&orbit[3 * (sec % o->period)], ring[sec % (P + 1)], 3 * sizeof(double));
    return status;
}

static void *ensemble_thread(void *arg)
{
    ensemble_job *job = arg;
    const int P = job->settings->max_period;
    zener_kernel k;
    zener_kernel_init(&k, zener_stepper_native(job->settings->method), job->settings->atol,
                      job->settings->rtol);
    for (;;) {
        const size_t i = __atomic_fetch_add(&job->next, 1, __ATOMIC_RELAXED);
        if (i >= job->n)
            return NULL;
        double *orbit = (job->orbit != NULL) ? &job->orbit[3 * (size_t)P * i] : NULL;
        if (zener_cancelled(job->progress))
            start_not_run(&job->out[i], orbit, P, ZENER_CANCELLED);
        else
            run_start(job, &k, &job->starts[3 * i], &job->out[i], orbit);
        zener_progress_advance(job->progress);
    }
}

int zener_ensemble(const zener_params *p, const zener_ensemble_settings *s, double Omega,
                   double phase, size_t n, const double *starts, int threads, zener_start *out,
                   double *orbit, zener_progress *progress)
{
    if (out == NULL)
        return ZENER_BAD_INPUT;
    if (zener_params_check(p) != ZENER_OK || zener_ensemble_settings_check(s) != ZENER_OK ||
        !zener_omega_check(Omega) || !isfinite(phase) || !isfinite(phase / Omega) ||
        (n > 0 && starts == NULL) || threads < 0) {
        const int P = (s != NULL && s->max_period >= 1 && s->max_period <= PERIOD_MAX)
                          ? s->max_period : 0;
        for (size_t i = 0; i < n; i++)
            start_not_run(&out[i], (orbit != NULL) ? &orbit[3 * (size_t)P * i] : NULL, P,
                          ZENER_BAD_INPUT);
        return ZENER_BAD_INPUT;
    }
    ensemble_job job = {p, s, Omega, phase / Omega, n, starts, out, orbit, progress, 0};
    zener_threads_run(threads, n, ensemble_thread, &job);
    int status = ZENER_OK;
    for (size_t i = 0; i < n; i++)
        if (out[i].status == ZENER_CANCELLED)
            status = ZENER_CANCELLED;
    return status;
}
