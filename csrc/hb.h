/* hb.h: the multi-harmonic balance residual of eq. 18 (internal, see hb.c). */
#ifndef ZENER_HB_H
#define ZENER_HB_H

#include "continue.h"
#include "flow.h"

/* Largest samples per period zener_hb_settings takes (bounded work per evaluation). */
#define ZENER_HB_MAX_SAMPLES 4096
/* Highest harmonic of any basis within ZENER_CONTINUE_MAX_DIM unknowns. */
#define ZENER_HB_MAX_HARMONIC (2 * ZENER_CONTINUE_MAX_DIM)

/* One harmonic-balance problem: the basis tabulated at the AFT samples. */
typedef struct {
    zener_model m;          /* eq. 18's coefficients (m.Omega of the last evaluation) */
    const zener_params *p;
    int H, full_basis, M;   /* highest harmonic, basis, samples per period */
    int period;             /* the basis's period over T: 1, or 2 (harmonics of Omega / 2) */
    size_t dim;             /* unknowns (Fourier coefficients of z/X0) */
    int *k;                 /* harmonic of each unknown (0: the constant) */
    int *is_sin;            /* 1: the unknown is a sine coefficient */
    double *B;              /* basis at the samples, M x dim, row-major */
    double *z, *d;          /* z and 3 z^2 at the samples */
    double *Q, *dQ;         /* projection of z^3 (dim) and its Jacobian (dim x dim) */
    int n_grid;             /* points per period of the peak search */
    double *B_grid;         /* the basis there, n_grid x dim */
    double *cos_grid;       /* cos(theta) there (the base motion x0/X0) */
    double *z_grid, *x_grid;  /* z/X0 and x/X0 there */
    double v[ZENER_CONTINUE_MAX_DIM];  /* the last evaluated point */
    /* The orbit's z/X0 by harmonic (cosine, sine), for the variational equations */
    double zc[ZENER_HB_MAX_HARMONIC + 1], zs[ZENER_HB_MAX_HARMONIC + 1];
    gsl_eigen_nonsymm_workspace *eigen;
    long max_steps;         /* their step budget */
    double tol;             /* Newton's (the settings'): a pitchfork's location converged */
    const zener_progress *progress;  /* the caller's cancel flag (NULL: none) */
} zener_hb;

/* samples: the AFT samples per period of the basis, >= 1 here (the public settings insist
 * on >= 4 H + 1, which this internal allocator does not, so that tests can show aliasing);
 * max_steps: the stability integration's step budget per period.  The basis is of period
 * 1 (harmonics of Omega): a caller of another sets h->period (2) after. */
zener_hb *zener_hb_alloc(const zener_params *p, int H, int full_basis, int samples,
                         long max_steps);
void zener_hb_free(zener_hb *h);
/* The AFT samples per period of valid settings (their samples, or 4 H + 1 for 0). */
int zener_hb_samples(const zener_hb_settings *settings);
/* F (dim) and, unless J is NULL, J (dim x (dim + 1), the last column d/dln Omega) at
 * (v, Omega); returns max |F_i|. */
double zener_hb_evaluate(zener_hb *h, double Omega, const double *v, double *F, double *J);
/* The orbit of coefficients v at Omega; the multipliers are those of the variational
 * equations along the series (integrated over half a period in the odd basis). */
int zener_hb_orbit(zener_hb *h, double Omega, const double *v, zener_orbit *out);

#endif
