/* sweep.c: a frequency array spread over POSIX threads.
 *
 * Threads take the next unfinished point from a shared counter, so costly
 * high-frequency points do not pile up on one thread.  Which thread runs a
 * point does not change how it is integrated: results are bitwise the same
 * for any thread count.  pthreads rather than OpenMP, whose pool is not
 * fork-safe (Python multiprocessing, Dask workers). */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

#include "model.h"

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

static int cancelled(const zener_progress *progress)
{
    return progress != NULL && __atomic_load_n(&progress->cancel, __ATOMIC_RELAXED);
}

/* Runs points until none is left; returns ZENER_OK or ZENER_NO_MEMORY. */
static int sweep_run(sweep_job *job)
{
    zener_workspace *ws = zener_workspace_alloc(job->settings);
    for (;;) {
        const size_t i = __atomic_fetch_add(&job->next, 1, __ATOMIC_RELAXED);
        if (i >= job->n)
            break;
        zener_point *out = &job->out[i];
        if (ws == NULL)
            zener_point_not_run(out, ZENER_NO_MEMORY);
        else if (cancelled(job->progress))
            zener_point_not_run(out, ZENER_CANCELLED);
        else
            zener_integrate(ws, job->params, job->settings, job->Omega[i], job->y0, 0, NULL,
                            NULL, NULL, NULL, out, job->progress);
        if (job->progress != NULL)
            __atomic_fetch_add(&job->progress->done, 1, __ATOMIC_RELAXED);
    }
    const int status = (ws == NULL) ? ZENER_NO_MEMORY : ZENER_OK;
    zener_workspace_free(ws);
    return status;
}

static void *sweep_thread(void *arg)
{
    sweep_run(arg);
    return NULL;
}

int zener_sweep(const zener_params *p, const zener_settings *s, size_t n, const double *Omega,
                const double *y0, int threads, zener_point *out, zener_progress *progress)
{
    if (out == NULL)
        return ZENER_BAD_INPUT;
    if (zener_params_check(p) != ZENER_OK || zener_settings_check(s) != ZENER_OK ||
        (n > 0 && Omega == NULL) || threads < 0) {
        for (size_t i = 0; i < n; i++)
            zener_point_not_run(&out[i], ZENER_BAD_INPUT);
        return ZENER_BAD_INPUT;
    }
    gsl_set_error_handler_off();  /* GSL's default handler aborts the process */

    if (threads == 0) {
        const long cores = sysconf(_SC_NPROCESSORS_ONLN);
        threads = (cores > 0) ? (int)cores : 1;
    }
    if ((size_t)threads > n)
        threads = (n > 0) ? (int)n : 1;

    sweep_job job = {p, s, n, Omega, y0, out, progress, 0};
    pthread_t *ids = calloc((size_t)threads, sizeof *ids);
    int started = 0;
    /* the calling thread is one of the workers; a thread that cannot be
     * started only means fewer workers, never lost points */
    if (ids != NULL)
        while (started < threads - 1 && pthread_create(&ids[started], NULL, sweep_thread, &job) == 0)
            started++;
    int status = sweep_run(&job);
    for (int i = 0; i < started; i++)
        pthread_join(ids[i], NULL);
    free(ids);

    if (status == ZENER_OK) {
        for (size_t i = 0; i < n; i++)
            if (out[i].status == ZENER_CANCELLED)
                status = ZENER_CANCELLED;
            else if (out[i].status == ZENER_NO_MEMORY)
                status = ZENER_NO_MEMORY;
    }
    return status;
}
