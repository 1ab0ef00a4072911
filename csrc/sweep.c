/* sweep.c: a frequency array spread over POSIX threads.
 *
 * Threads take the next unfinished point from a shared counter, so costly
 * high-frequency points do not pile up on one thread; each thread steps
 * ZENER_LANES points at once (zener_sweep_lanes: native DOP853 chains side by side
 * keep a core busier than one).  Which thread or lane runs a point does not change
 * how it is integrated: results are bitwise the same for any thread count.
 * pthreads rather than OpenMP, whose pool is not fork-safe (Python
 * multiprocessing, Dask workers). */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>

#include "model.h"

/* Threads beyond this are not started: points are shared out one at a time,
 * so more workers than cores only cost stacks. */
#define SWEEP_THREADS_MAX 1024

typedef struct {
    const zener_params *params;
    const zener_settings *settings;
    size_t n;
    const double *Omega;
    const double *y0;
    zener_point *out;
    zener_progress *progress;
    size_t next;  /* shared: index of the next point to take */
} sweep_job;

/* One point: from rest (previous == NULL), or going on from *st, the end
 * state of the point at frequency *previous; *st is left at this point's end.
 * Its stepper is zener_method_for's, its workspace from the set. */
static int sweep_point(zener_workspaces *set, const zener_params *p, const zener_settings *s,
                       double Omega, const double *y0, const double *previous,
                       zener_point *out, zener_progress *progress, zener_state *st)
{
    zener_workspace *ws = zener_workspace_for(set, zener_method_for(p, s, Omega));
    if (ws == NULL) {
        zener_point_not_run(out, ZENER_NO_MEMORY);
        return ZENER_NO_MEMORY;
    }
    zener_model m;
    zener_model_init(&m, p, Omega, s->coordinates, s->escape_factor);
    zener_state own;
    if (st == NULL)
        st = &own;
    if (previous != NULL && zener_omega_check(Omega))
        zener_state_continue(*previous, &m, st);
    else
        zener_rest_state(&m, 0.0, y0, p->X0, st);
    return zener_integrate(ws, p, s, Omega, st, 0, NULL, NULL, NULL, NULL, out, progress);
}

/* Runs points until none is left, ZENER_LANES at a time (zener_sweep_lanes); returns ZENER_OK
 * or ZENER_NO_MEMORY. */
static int sweep_run(sweep_job *job)
{
    return zener_sweep_lanes(job->params, job->settings, job->n, job->Omega, job->y0, &job->next,
                             job->out, job->progress);
}

static void *sweep_thread(void *arg)
{
    sweep_run(arg);
    return NULL;
}

/* Checks shared by both sweeps (the sequential one runs on its caller's thread:
 * threads 0); on bad input every point says so. */
static int sweep_check(const zener_params *p, const zener_settings *s, size_t n,
                       const double *Omega, int threads, zener_point *out)
{
    if (out == NULL)
        return ZENER_BAD_INPUT;
    if (zener_params_check(p) != ZENER_OK || zener_settings_check(s) != ZENER_OK ||
        (n > 0 && Omega == NULL) || threads < 0) {
        for (size_t i = 0; i < n; i++)
            zener_point_not_run(&out[i], ZENER_BAD_INPUT);
        return ZENER_BAD_INPUT;
    }
    zener_gsl_handler_off();
    return ZENER_OK;
}

/* The sweep's return code from its points' statuses. */
static int sweep_status(size_t n, const zener_point *out)
{
    int status = ZENER_OK;
    for (size_t i = 0; i < n; i++)
        if (out[i].status == ZENER_CANCELLED || out[i].status == ZENER_NO_MEMORY)
            status = out[i].status;
    return status;
}

void zener_threads_run(int threads, size_t n, void *(*work)(void *), void *job)
{
    if (threads == 0) {
        const long cores = sysconf(_SC_NPROCESSORS_ONLN);
        threads = (cores > 0) ? (int)cores : 1;
    }
    if (threads > SWEEP_THREADS_MAX)
        threads = SWEEP_THREADS_MAX;
    if ((size_t)threads > n)
        threads = (n > 0) ? (int)n : 1;
    pthread_t *ids = calloc((size_t)threads, sizeof *ids);
    int started = 0;
    /* the calling thread is one of the workers; a thread that cannot be
     * started only means fewer workers, never lost points */
    if (ids != NULL)
        while (started < threads - 1 && pthread_create(&ids[started], NULL, work, job) == 0)
            started++;
    work(job);
    for (int i = 0; i < started; i++)
        pthread_join(ids[i], NULL);
    free(ids);
}

int zener_sweep(const zener_params *p, const zener_settings *s, size_t n, const double *Omega,
                const double *y0, int threads, zener_point *out, zener_progress *progress)
{
    if (sweep_check(p, s, n, Omega, threads, out) != ZENER_OK)
        return ZENER_BAD_INPUT;
    sweep_job job = {p, s, n, Omega, y0, out, progress, 0};
    zener_threads_run(threads, n, sweep_thread, &job);
    return sweep_status(n, out);
}

int zener_sweep_sequential(const zener_params *p, const zener_settings *s, size_t n,
                           const double *Omega, const double *y0, zener_point *out,
                           zener_progress *progress)
{
    if (sweep_check(p, s, n, Omega, 0, out) != ZENER_OK)
        return ZENER_BAD_INPUT;
    zener_workspaces set = {s->atol, s->rtol, {NULL}};
    zener_state carried;
    int carry = 0;  /* whether the previous point left an end state to go on from */
    for (size_t i = 0; i < n; i++) {
        if (zener_cancelled(progress)) {
            zener_point_not_run(&out[i], ZENER_CANCELLED);
            carry = 0;
        } else {
            const double from = (carry) ? Omega[i - 1] : NAN;
            const int status = sweep_point(&set, p, s, Omega[i], y0, carry ? &from : NULL,
                                           &out[i], progress, &carried);
            carry = (status == ZENER_OK || status == ZENER_UNRESOLVED);  /* reached t_end */
        }
        zener_progress_advance(progress);
    }
    zener_workspaces_free(&set);
    return sweep_status(n, out);
}
