/* fuzz.h: what the fuzz harness's files share (see fuzz_harness.c): the budgets,
 * the random draws, the counters and EXPECT, and each family's entry point. */
#ifndef ZENER_TESTS_FUZZ_H
#define ZENER_TESTS_FUZZ_H

#include <pthread.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "zener.h"

#define MAX_POINTS 8              /* points of an ordinary sweep */
#define MANY_POINTS 300           /* "many": with a budget of a few steps each */
#define MAX_SAMPLES 64
#define POINT_STEPS 20000         /* step budget of one point, per point of a sweep divided by n */
#define PERIOD_STEPS 2000         /* step budget of one period map */
#define BRANCH_POINTS 6
#define BRANCH_SPECIAL 3
#define STATUS_LAST ZENER_UNSETTLED

/* ---- random numbers (splitmix64) and draws: fuzz_draw.c ---- */

typedef struct {
    uint64_t s;
    int tame;  /* a call with valid inputs only, for the invariants of real work */
} rng;

uint64_t next(rng *r);
double uniform(rng *r);                      /* [0, 1) */
int below(rng *r, int n);                    /* 0 .. n - 1 */
int chance(rng *r, double p);
int valid_choice(rng *r, double p);          /* the valid choice with probability p, always if tame */
double log_uniform(rng *r, double lo, double hi);
double any_double(rng *r);                   /* anything a double can be */
double mostly(rng *r, double valid, double p_wild);  /* mostly valid, sometimes anything */
int any_int(rng *r);
extern const int SPECIAL_INT[8];
extern const long SPECIAL_LONG[5];

zener_params random_params(rng *r);
double random_omega(rng *r);
zener_settings random_settings(rng *r, long steps);  /* steps: the budget when valid */
zener_periodic_settings random_periodic(rng *r, long steps);
const double *random_y0(rng *r, double y[3]);        /* NULL (rest) or y */
zener_progress *random_progress(rng *r, zener_progress *pr);  /* NULL or pr */
int random_threads(rng *r);
void random_guess(rng *r, double W, double y[3]);    /* an orbit's start near the linear one */

/* A cancel raised from another thread while the call runs. */
typedef struct {
    pthread_t id;
    zener_progress *progress;
    long delay_ns;
    int started;
} canceller;
/* Sometimes starts a canceller on progress (when not NULL and not cancelled already). */
void canceller_start(rng *r, canceller *c, zener_progress *progress);
void canceller_join(canceller *c);

/* The inputs of the call running, for a report (into H.inputs). */
void describe(const zener_params *p, const zener_settings *s, double W, const double *y0);
void describe_periodic(const zener_params *p, const zener_periodic_settings *s, double W,
                       const double *y0);

/* ---- the harness's own state: counts, the call being run, the first failure ---- */

enum { F_CHECKS, F_NAMES, F_SOLVE, F_SWEEP, F_SEQUENTIAL, F_SIMULATE, F_SHOOT, F_SHOOT_MANY,
       F_CONTINUE, F_HB, F_HB_MANY, F_HB_CONTINUE, F_HB_FOLD, F_ENSEMBLE, N_FAMILIES };
/* The name of a family (its row in fuzz_harness.c), "?" if none. */
const char *fuzz_family_name(int family);

typedef struct {
    uint64_t seed;
    long call;                    /* number of the call running */
    long calls[N_FAMILIES];
    double worst[N_FAMILIES];     /* longest call, seconds */
    long worst_call[N_FAMILIES];
    long returned[N_FAMILIES][STATUS_LAST + 2];  /* return codes; the last: invalid */
    int rc;                       /* the return code of the call running (-1: none) */
    long failures;
    char inputs[1024];            /* what the call running was given, for the report */
} harness;

extern harness H;                 /* read by the watchdog's signal handler */

#define EXPECT(cond)                                                                   \
    do {                                                                               \
        if (!(cond)) {                                                                 \
            H.failures++;                                                              \
            fprintf(stderr, "fuzz_zener: call %ld (%s), seed %llu: %s:%d: broken: %s\n", \
                    H.call, fuzz_family_name(family), (unsigned long long)H.seed, __FILE__,    \
                    __LINE__, #cond);                                                  \
            fprintf(stderr, "  inputs: %s\n", H.inputs);                               \
        }                                                                              \
    } while (0)

static inline int status_valid(int s)
{
    return s >= ZENER_OK && s <= STATUS_LAST;
}

static inline int same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

/* ---- the families (one call each), and invariants two of them share ---- */

void fuzz_checks(rng *r);             /* fuzz_checks.c */
void fuzz_names(rng *r);
void fuzz_solve(rng *r);              /* fuzz_integrate.c */
void fuzz_simulate(rng *r);
void fuzz_sweep(rng *r);              /* fuzz_sweep.c */
void fuzz_sweep_sequential(rng *r);
void fuzz_shoot(rng *r);              /* fuzz_shoot.c */
void fuzz_shoot_many(rng *r);
void fuzz_continue(rng *r);           /* fuzz_continue.c */
void fuzz_hb(rng *r);                 /* fuzz_hb.c */
void fuzz_hb_many(rng *r);
void fuzz_hb_continue(rng *r);
void fuzz_hb_fold(rng *r);
void fuzz_ensemble(rng *r);          /* fuzz_ensemble.c */

int integration_inputs_valid(const zener_params *p, const zener_settings *s);
/* One point's fields against its status (fuzz_integrate.c). */
void check_point(int family, const zener_point *o, const zener_settings *s, int valid);
/* What a many-frequency call (zener_shoot_many, zener_hb_solve_many) must satisfy: its
 * return code, each point's status against it and the cancel flag set before (preset), the
 * progress count (fuzz_shoot.c). */
void expect_many(int family, int rc, int inputs_valid, int preset, const zener_orbit *out,
                 size_t n, const zener_progress *progress);
/* What every trace's output must satisfy, whichever residual it continued (fuzz_continue.c). */
void expect_branch(int family, int rc, const zener_branch *b);
/* Continuation settings over a range around the Fig. 18 frequencies, mostly valid. */
zener_continuation_settings random_continuation(rng *r);

#endif
