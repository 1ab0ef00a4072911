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

/* A thread's starts ZENER_LANES at a time, in lockstep (as the sweeps' zener_sweep_lanes):
 * each lane one start, stepped an attempt at a time so that the lanes' DOP853 attempts run
 * as one (zener_dop853_attempt_lanes, each lane bitwise the lone attempt): a start's result
 * does not depend on its lane, its neighbours or the thread count. */
typedef struct {
    zener_kernel k;
    zener_model m;
    zener_state st;
    zener_start *o;
    double *orbit;
    double T, h_max, h, h_from;  /* h_from: the step proposed at the step's start */
    double step;                 /* the pending attempt's */
    int last, rejected, busy, in_step;
    long sec;                    /* the section being stepped to, at t_sec */
    double t_sec;
    double ring[PERIOD_MAX + 1][3];
    int run_k, run;              /* the recurrence of the last sections, how many in a row */
} lane;

/* The lane's start ends with status (its fields as zener_start says). */
static void lane_close(const ensemble_job *job, lane *L, int status)
{
    const int P = job->settings->max_period;
    zener_start *o = L->o;
    L->busy = 0;
    zener_progress_advance(job->progress);
    if (status != ZENER_OK && status != ZENER_UNSETTLED) {
        start_invalid(o, L->orbit, P, status);
        if (status == ZENER_ESCAPED)
            o->t_escape = L->st.t - job->tau0;
        return;
    }
    const long last = o->periods;
    memcpy(o->section, L->ring[last % (P + 1)], sizeof o->section);
    o->t_escape = NAN;
    o->status = status;
    if (status != ZENER_OK) {
        o->period = 0;
        o->t_settled = NAN;
    }
    for (int j = 0; L->orbit != NULL && j < P; j++)
        for (int i = 0; i < 3; i++)
            L->orbit[3 * j + i] = NAN;
    for (long sec = last - o->period + 1; L->orbit != NULL && sec <= last; sec++)
        memcpy(&L->orbit[3 * (sec % o->period)], L->ring[sec % (P + 1)], 3 * sizeof(double));
}

/* Start i into the idle lane: 1, or 0 if it ended at once (cancelled, not finite). */
static int lane_open(const ensemble_job *job, lane *L, size_t i)
{
    const zener_ensemble_settings *s = job->settings;
    const int P = s->max_period;
    const double *y0 = &job->starts[3 * i];
    L->o = &job->out[i];
    L->orbit = (job->orbit != NULL) ? &job->orbit[3 * (size_t)P * i] : NULL;
    L->o->periods = L->o->steps = 0;
    if (zener_cancelled(job->progress) ||
        !(isfinite(y0[0]) && isfinite(y0[1]) && isfinite(y0[2]))) {
        start_invalid(L->o, L->orbit, P,
                      zener_cancelled(job->progress) ? ZENER_CANCELLED : ZENER_BAD_INPUT);
        zener_progress_advance(job->progress);
        return 0;
    }
    zener_model_init(&L->m, job->params, job->Omega, s->coordinates, s->escape_factor);
    zener_rest_state(&L->m, job->tau0, y0, job->params->X0, &L->st);
    zener_kernel_reset(&L->k);
    zener_kernel_begin(&L->k, &L->m, L->st.t, L->st.y);
    L->T = 2.0 * M_PI / job->Omega;
    L->h = fmin(1e-2, 1e-2 * L->T);  /* the sweeps' first step */
    L->h_max = L->T / ZENER_STEPS_PER_PERIOD_MIN;
    zener_length_state_at(&L->m, L->k.c, L->k.s, L->st.y, job->params->X0, L->ring[0]);
    L->run_k = L->run = 0;
    L->sec = 1;
    L->t_sec = job->tau0 + L->T;
    L->busy = 1;
    L->in_step = 0;
    return 1;
}

/* Readies the lane's next attempt (zener_kernel_apply's loop in its parts, towards the
 * section): 1, or 0 when no start is left. */
static int lane_ready(ensemble_job *job, lane *L)
{
    const zener_ensemble_settings *s = job->settings;
    for (;;) {
        if (!L->busy) {
            const size_t i = __atomic_fetch_add(&job->next, 1, __ATOMIC_RELAXED);
            if (i >= job->n)
                return 0;
            if (!lane_open(job, L, i))
                continue;
        }
        if (!L->in_step) {
            if (L->o->steps >= s->max_steps || zener_cancelled(job->progress)) {
                lane_close(job, L,
                           (L->o->steps >= s->max_steps) ? ZENER_MAX_STEPS : ZENER_CANCELLED);
                continue;
            }
            zener_kernel_begin(&L->k, &L->m, L->st.t, L->st.y);
            L->h = fmin(L->h, L->h_max);
            L->h_from = L->h;
            L->rejected = 0;
            L->in_step = 1;
        }
        if (zener_kernel_propose(L->st.t, L->t_sec, L->h, &L->step, &L->last) == ZENER_OK)
            return 1;
        /* the step no longer advances t: as the sweeps' point_step_end, an escape if the
           state has escaped */
        L->in_step = 0;
        lane_close(job, L,
                   zener_escaped(&L->m, L->k.c, L->st.y, 3) ? ZENER_ESCAPED : ZENER_GSL_FAILED);
    }
}

/* The lane's attempt gave (y1, err): the step taken or retried, then the escape test and,
 * on a section, the recurrence. */
static void lane_finish(const ensemble_job *job, lane *L, const double y1[3], double err)
{
    const zener_ensemble_settings *s = job->settings;
    const int P = s->max_period;
    if (!zener_kernel_take(&L->k, &L->m, L->step, L->last, err, &L->rejected, &L->st.t,
                           L->t_sec, &L->h, L->st.y, y1))
        return;  /* rejected: lane_ready retries with the smaller step */
    /* a step cut short to end on the section keeps the step it was cut from, as GSL's
       evolve does: the next period goes on with the same solution */
    if (L->last && !L->rejected && L->step < L->h_from && L->h < L->h_from)
        L->h = L->h_from;
    L->in_step = 0;
    L->o->steps++;
    if (zener_escaped(&L->m, L->k.c, L->st.y, 3)) {
        lane_close(job, L, ZENER_ESCAPED);
        return;
    }
    if (L->st.t < L->t_sec)
        return;
    const long sec = L->sec;
    zener_length_state_at(&L->m, L->k.c, L->k.s, L->st.y, job->params->X0,
                          L->ring[sec % (P + 1)]);
    L->o->periods = sec;
    const int kmax = (sec < P) ? (int)sec : P;
    const int kk = recurrence(L->ring, P, sec, kmax, s->recurrence_tol, job->Omega);
    L->run = (kk > 0 && kk == L->run_k) ? L->run + 1 : (kk > 0);
    L->run_k = kk;
    if (L->run >= s->confirm) {
        L->o->period = kk;
        L->o->t_settled = (sec - L->run + 1) * L->T;
        lane_close(job, L, ZENER_OK);
    } else if (sec >= s->max_periods) {
        lane_close(job, L, ZENER_UNSETTLED);
    } else {
        L->sec = sec + 1;
        L->t_sec = job->tau0 + L->sec * L->T;
    }
}

static void *ensemble_thread(void *arg)
{
    ensemble_job *job = arg;
    const zener_ensemble_settings *s = job->settings;
    const zener_kernel_method *method = zener_stepper_native(s->method);
    lane lanes[ZENER_LANES];
    for (int l = 0; l < ZENER_LANES; l++) {
        zener_kernel_init(&lanes[l].k, method, s->atol, s->rtol);
        lanes[l].busy = 0;
    }
    for (;;) {
        int ready[ZENER_LANES], any = 0;
        for (int l = 0; l < ZENER_LANES; l++)
            any |= ready[l] = lane_ready(job, &lanes[l]);
        if (!any)
            return NULL;
        double y1[ZENER_LANES][3], err[ZENER_LANES];
        if (s->method == ZENER_DOP853) {  /* the ready lanes in one call */
            const zener_model *m[ZENER_LANES];
            const double *y[ZENER_LANES], *f0[ZENER_LANES];
            double h[ZENER_LANES], c0[ZENER_LANES], s0[ZENER_LANES], e[ZENER_LANES];
            double *y1p[ZENER_LANES];
            int packed[ZENER_LANES], np = 0;
            for (int l = 0; l < ZENER_LANES; l++)
                if (ready[l]) {
                    const lane *L = &lanes[l];
                    m[np] = &L->m;
                    h[np] = L->step;
                    c0[np] = L->k.c;
                    s0[np] = L->k.s;
                    y[np] = L->st.y;
                    f0[np] = L->k.f;
                    y1p[np] = y1[l];
                    packed[np++] = l;
                }
            const int rc =
                zener_dop853_attempt_lanes(np, m, h, c0, s0, y, f0, s->atol, s->rtol, y1p, e);
            for (int j = 0; j < np; j++)  /* not made: failed, as a lone attempt's */
                err[packed[j]] = (rc == ZENER_OK) ? e[j] : NAN;
        } else {
            for (int l = 0; l < ZENER_LANES; l++) {
                lane *L = &lanes[l];
                if (ready[l] && method->attempt(&L->m, L->st.t, L->step, L->k.c, L->k.s, L->st.y,
                                                L->k.f, s->atol, s->rtol, y1[l],
                                                &err[l]) != ZENER_OK)
                    err[l] = NAN;
            }
        }
        for (int l = 0; l < ZENER_LANES; l++)
            if (ready[l])
                lane_finish(job, &lanes[l], y1[l], err[l]);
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
