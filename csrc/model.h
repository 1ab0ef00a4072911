/* model.h: internal declarations shared by the C core's files (not part of the public surface). */
#ifndef ZENER_MODEL_H
#define ZENER_MODEL_H

#include <gsl/gsl_odeiv2.h>

#include "zener.h"

/* Eq. 18 coefficients for one frequency, lengths in units of X0. */
typedef struct {
    double alpha;         /* N / (2 xi0) */
    double N;
    double g;             /* gamma X0^2 */
    double Omega;
    int coordinates;      /* enum zener_coordinates */
    double escape_bound;  /* on |z|/X0; INFINITY when gamma >= 0 */
} zener_model;

void zener_model_init(zener_model *m, const zener_params *p, const zener_settings *s, double Omega);
gsl_odeiv2_system zener_model_system(zener_model *m);
/* The integrator's state at tau = 0 from (z, z', z'') in length units, or the rest state if NULL. */
void zener_initial_state(const zener_model *m, const double *y0_length, double X0, double y[3]);
const gsl_odeiv2_step_type *zener_stepper(int method);

/* A point without results: amplitudes NaN, the status given (steps and periods kept). */
void zener_point_invalid(zener_point *out, int status);
/* Likewise for a point never integrated: no steps, periods NaN. */
void zener_point_not_run(zener_point *out, int status);

/* GSL objects for one thread, reused from point to point (reset before each). */
typedef struct {
    gsl_odeiv2_step *step;
    gsl_odeiv2_control *control;
    gsl_odeiv2_evolve *evolve;
} zener_workspace;

zener_workspace *zener_workspace_alloc(const zener_settings *s);
void zener_workspace_free(zener_workspace *w);

/* The integrator's state y at time t (the forcing is cos(Omega t) in absolute time). */
typedef struct {
    double t;
    double y[3];
} zener_state;

/* The start of an independent point: t = 0, y from (z, z', z'') in length units or rest if NULL. */
void zener_rest_state(const zener_model *m, const double *y0_length, double X0, zener_state *st);

/* Go on at frequency to->Omega from *st, the end state at Omega_from: time moves to
 * where the new base motion has the same phase, and the absolute state carries over. */
void zener_state_continue(double Omega_from, const zener_model *to, zener_state *st);

/* Integrate one point with workspace w from *st over t_end; *st is left at the
 * end state.  Optional sampling as in zener_simulate (times counted from st->t). */
int zener_integrate(zener_workspace *w, const zener_params *p, const zener_settings *s,
                    double Omega, zener_state *st, size_t n_samples, const double *t_samples,
                    double *x, double *z, double *x1, zener_point *out, zener_progress *progress);

#endif
