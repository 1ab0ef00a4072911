/* flow.h: the period map of eq. 18 with its variational equations (internal, see flow.c). */
#ifndef ZENER_FLOW_H
#define ZENER_FLOW_H

#include <gsl/gsl_eigen.h>

#include "model.h"

#define ZENER_N_HARMONICS 5
#define ZENER_DIM_MONODROMY 14    /* state, monodromy, forcing */
#define ZENER_DIM_SENSITIVITY 17  /* state, monodromy, dy/dOmega, forcing */

/* Eq. 18 at one frequency, with what the flow integrates and how it weighs the state. */
typedef struct {
    zener_model m;
    size_t dim;              /* ZENER_DIM_MONODROMY or ZENER_DIM_SENSITIVITY */
    double scale[3];         /* sizes of the state components, see zener_flow_model_init */
} zener_flow_model;

void zener_flow_model_init(zener_flow_model *fm, const zener_params *p,
                           const zener_periodic_settings *s, double Omega, size_t dim);

/* Peak and Fourier sums over one period, from the dense output of each step. */
typedef struct {
    double X, Z;
    double z_sum;  /* of z/X0 over the span (its mean times the span's length) */
    double xa[ZENER_N_HARMONICS], xb[ZENER_N_HARMONICS];
    double za[ZENER_N_HARMONICS], zb[ZENER_N_HARMONICS];
} zener_orbit_stats;

/* One period map from y0 (the integrator's coordinates). */
typedef struct {
    double y[3];        /* phi_T(y0) */
    double M[9];        /* monodromy dphi_T/dy0, row-major */
    double dW[3];       /* dphi_T/dOmega, T = 2 pi / Omega included (ZENER_DIM_SENSITIVITY only) */
    zener_orbit_stats stats;
    long steps;
} zener_period_map;

/* The flow's stepping objects, reused from period map to period map. */
typedef struct {
    int native;                         /* method dop853: flow.c's own loop, no GSL objects */
    zener_workspace *ws;                /* the other methods' (NULL if native); dim fixed */
    double scale[ZENER_DIM_SENSITIVITY]; /* the step control's component sizes, per frequency */
    double control_Omega;               /* frequency scale (and ws's control) is for (NaN: none) */
    gsl_eigen_nonsymm_workspace *eigen; /* for the Floquet multipliers */
    const zener_progress *progress;     /* the caller's cancel flag, read every step (NULL: none) */
} zener_flow;

/* dim: ZENER_DIM_MONODROMY or ZENER_DIM_SENSITIVITY, as the flow models it will serve. */
zener_flow *zener_flow_alloc(const zener_periodic_settings *s, size_t dim);
void zener_flow_free(zener_flow *f);

/* Integrate one period from y0.  Returns ZENER_OK, ESCAPED, MAX_STEPS (s->max_steps),
 * GSL_FAILED, NO_MEMORY or CANCELLED (f->progress). */
int zener_flow_period(zener_flow *f, zener_flow_model *fm, const zener_periodic_settings *s,
                      const double y0[3], zener_period_map *pm);

/* Span k of K (0 <= k < K) of a period from y0, the state at tau = k T / K, as
 * zener_flow_period: pm then holds the map to tau = (k + 1) T / K, its Jacobian dy/dy0 and
 * d/dOmega with y0 held at phase k / K (stats over the span, harmonics' sums in the
 * forcing's time, so that the K spans' sums add to the period's).  (0, 1) is the period
 * map, (0, 2) the half-period one; the same arithmetic as theirs, bit for bit. */
int zener_flow_span(zener_flow *f, zener_flow_model *fm, const zener_periodic_settings *s, int k,
                    int K, const double y0[3], zener_period_map *pm);

/* The symmetry's half-period map G(y) = -phi_{T/2}(y) at y (integrator coordinates):
 * pm its span (zener_flow_span), *residual = zener_flow_residual of phi_{T/2}(y) + y (0 on
 * a symmetric orbit), M_h = -dphi_{T/2}/dy row-major (M_h^2 = M on a symmetric orbit) and
 * its eigenvalues (|mu| descending).  Statuses as zener_flow_period's, or GSL_FAILED
 * (eigensolver). */
int zener_flow_half_map(zener_flow *f, zener_flow_model *fm, const zener_periodic_settings *s,
                        const double y[3], zener_period_map *pm, double *residual, double M_h[9],
                        double re[3], double im[3]);

/* The Newton residual max_i |r_i| / (scale_i + |y_i|) of r = phi_T(y) - y. */
double zener_flow_residual(const double r[3], const double y[3], const zener_flow_model *fm);

/* The eigensolver of zener_multipliers (free with gsl_eigen_nonsymm_free). */
gsl_eigen_nonsymm_workspace *zener_multipliers_alloc(void);
/* Floquet multipliers: the eigenvalues of the 3 x 3 monodromy M (row-major), |mu|
 * descending.  Returns ZENER_OK or GSL_FAILED. */
int zener_multipliers(gsl_eigen_nonsymm_workspace *eigen, const double M[9], double re[3],
                      double im[3]);

/* first := second after first (second starting where first ends): the map's end y, its
 * Jacobian M2 M1, dphi/dOmega M2 dW1 + dW2, the steps, the peaks over both and the sums
 * of the stats added (harmonics' sums in the forcing's time: spans of one period add to
 * the period's). */
void zener_period_map_append(zener_period_map *first, const zener_period_map *second);

/* An orbit with no results yet: NaN, no iterations or steps, the status given. */
void zener_orbit_clear(zener_orbit *out, double Omega, int status);
/* The orbit through y (integrator coordinates) from its period map: start, peaks,
 * harmonics, multipliers, stability, into an orbit zener_orbit_clear cleared.
 * Returns ZENER_OK or GSL_FAILED (eigensolver; the amplitudes then stay NaN). */
int zener_orbit_fill(zener_flow *f, const zener_flow_model *fm, double X0, const double y[3],
                     const zener_period_map *pm, zener_orbit *out);

#endif
