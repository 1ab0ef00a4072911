/* hb.h: the multi-harmonic balance residual of eq. 18 (internal, see hb.c). */
#ifndef ZENER_HB_H
#define ZENER_HB_H

#include "continue.h"
#include "flow.h"

/* Largest samples per period zener_hb_settings takes (bounded work per evaluation). */
#define ZENER_HB_MAX_SAMPLES 4096

/* One harmonic-balance problem: the basis tabulated at the AFT samples. */
typedef struct {
    zener_model m;          /* eq. 18's coefficients (m.Omega of the last evaluation) */
    const zener_params *p;
    int H, full_basis, M;   /* highest harmonic, basis, samples per period */
    size_t dim;             /* unknowns (Fourier coefficients of z/X0) */
    int *k;                 /* harmonic of each unknown (0: the constant) */
    int *is_sin;            /* 1: the unknown is a sine coefficient */
    double *B;              /* basis at the samples, M x dim, row-major */
    double *z, *d;          /* z and 3 z^2 at the samples */
    double *Q, *dQ;         /* projection of z^3 (dim) and its Jacobian (dim x dim) */
    double v[ZENER_CONTINUE_MAX_DIM];  /* the last evaluated point */
    zener_flow *flow;       /* for the Floquet multipliers */
    zener_periodic_settings ps;
} zener_hb;

/* samples: the AFT samples per period, >= 1 here (the public settings insist on
 * >= 4 H + 1, which this internal allocator does not, so that tests can show aliasing);
 * max_steps: the stability integration's step budget per period. */
zener_hb *zener_hb_alloc(const zener_params *p, int H, int full_basis, int samples,
                         long max_steps);
void zener_hb_free(zener_hb *h);
/* F (dim) and, unless J is NULL, J (dim x (dim + 1), the last column d/dln Omega) at
 * (v, Omega); returns max |F_i|. */
double zener_hb_evaluate(zener_hb *h, double Omega, const double *v, double *F, double *J);
/* The orbit of coefficients v at Omega (multipliers by the variational flow). */
int zener_hb_orbit(zener_hb *h, double Omega, const double *v, zener_orbit *out);

#endif
