/* dense.h: dense output on one accepted step (internal, not part of the public surface).
 *
 * The state carries a displacement q and its first two time derivatives, so a
 * quintic Hermite interpolant of q on a step needs no extra right-hand-side
 * calls; a septic one needs the right-hand side (the third derivative) at the ends.  On it: the peak of |q + shift cos(Omega t)| found by safeguarded
 * Newton iteration on the slope, a bound on it that lets a step below the peak held go
 * unscanned, and 5-point Gauss-Legendre nodes for Fourier integrals.  The peak is
 * a maximum of the continuous solution, not of the step points the controller
 * happened to accept. */
#ifndef ZENER_DENSE_H
#define ZENER_DENSE_H

#include <float.h>
#include <math.h>

#include "model.h"  /* zener_rotate */

/* Extremum search: each step is scanned in pieces no longer than this
 * fraction of a forcing period, so harmonics up to about the 8th are seen. */
#define DENSE_SCAN_PER_PERIOD 16
/* The callers keep their steps within a period / 8 (the flow's smallest
 * steps_per_period, and integrate.c's bound), two pieces; whatever reaches the
 * scan, it does no more than this many. */
#define DENSE_SCAN_MAX_PIECES 4
/* Newton steps on the slope, kept inside the sign-change bracket (bisection
 * when a step would leave it); converges in 3-5 steps, quadratically. */
#define DENSE_ROOT_ITER 40

/* Hermite interpolant of q on [t0, t0 + h] in s = (t - t0) / h: quintic from q, q',
 * q'' at both ends (dense_hermite_fit5; error O(h^6), below the O(h^5) local error
 * of rkf45), or septic from q to its third derivative (dense_hermite_fit7; error
 * O(h^8), for steppers of higher order or longer steps: over a step of a period / 8
 * the quintic's peak is about 5e-6 off). */
typedef struct {
    double t0, h, c[8];
} dense_hermite;

static inline void dense_hermite_fit5(dense_hermite *q, double t0, const double y0[3],
                                      double t1, const double y1[3])
{
    const double h = t1 - t0;
    const double p0 = y0[0], v0 = h * y0[1], a0 = h * h * y0[2];
    const double p1 = y1[0], v1 = h * y1[1], a1 = h * h * y1[2];
    q->t0 = t0;
    q->h = h;
    q->c[0] = p0;
    q->c[1] = v0;
    q->c[2] = 0.5 * a0;
    q->c[3] = -10.0 * p0 - 6.0 * v0 - 1.5 * a0 + 0.5 * a1 - 4.0 * v1 + 10.0 * p1;
    q->c[4] = 15.0 * p0 + 8.0 * v0 + 1.5 * a0 - a1 + 7.0 * v1 - 15.0 * p1;
    q->c[5] = -6.0 * p0 - 3.0 * v0 - 0.5 * a0 + 0.5 * a1 - 3.0 * v1 + 6.0 * p1;
    q->c[6] = q->c[7] = 0.0;
}

/* j0, j1: the third derivative of q at the two ends. */
static inline void dense_hermite_fit7(dense_hermite *q, double t0, const double y0[3], double j0,
                                      double t1, const double y1[3], double j1)
{
    const double h = t1 - t0;
    const double p0 = y0[0], v0 = h * y0[1], a0 = h * h * y0[2], k0 = h * h * h * j0;
    const double p1 = y1[0], v1 = h * y1[1], a1 = h * h * y1[2], k1 = h * h * h * j1;
    const double dp = p1 - p0;
    q->t0 = t0;
    q->h = h;
    q->c[0] = p0;
    q->c[1] = v0;
    q->c[2] = 0.5 * a0;
    q->c[3] = k0 / 6.0;
    q->c[4] = 35.0 * dp - 20.0 * v0 - 15.0 * v1 - 5.0 * a0 + 2.5 * a1 - k0 / 1.5 - k1 / 6.0;
    q->c[5] = -84.0 * dp + 45.0 * v0 + 39.0 * v1 + 10.0 * a0 - 7.0 * a1 + k0 + 0.5 * k1;
    q->c[6] = 70.0 * dp - 36.0 * v0 - 34.0 * v1 - 7.5 * a0 + 6.5 * a1 - k0 / 1.5 - 0.5 * k1;
    q->c[7] = -20.0 * dp + 10.0 * v0 + 10.0 * v1 + 2.0 * a0 - 2.0 * a1 + k0 / 6.0 + k1 / 6.0;
}

/* 0 when the fit overflowed: a state near DBL_MAX, or a step beyond 1e154 time
 * units (Omega and t_end both astronomically far from 1); nothing can be read off it. */
static inline int dense_hermite_finite(const dense_hermite *q)
{
    int finite = isfinite(q->h);
    for (int i = 0; i < 8; i++)
        finite &= isfinite(q->c[i]);
    return finite;
}

static inline double dense_hermite_value(const dense_hermite *q, double s)
{
    const double *c = q->c;
    return c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * (c[5] + s * (c[6] +
           s * c[7]))))));
}

static inline double dense_hermite_slope(const dense_hermite *q, double s)  /* dq/ds */
{
    const double *c = q->c;
    return c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * (5.0 * c[5] +
           s * (6.0 * c[6] + s * 7.0 * c[7])))));
}

static inline double dense_hermite_curvature(const dense_hermite *q, double s)  /* d2q/ds2 */
{
    const double *c = q->c;
    return 2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * (20.0 * c[5] + s * (30.0 * c[6] +
           s * 42.0 * c[7]))));
}

/* A displacement seen through the interpolant: q + shift cos(Omega t), shift
 * 0, +1 or -1 (x = z + x0 and z = x - x0, lengths in units of X0).  rotate: the
 * forcing inside the step is zener_rotate's from (c0, s0), the forcing at q->t0
 * (the native kernel's steps, Omega h <= pi/4; no libm in the peak search), else
 * libm's cos and sin of Omega t (the GSL steppers' results stay what they were). */
typedef struct {
    const dense_hermite *q;
    double shift, Omega;
    int rotate;
    double c0, s0;
} dense_signal;

/* (cos, sin)(Omega t) at t = q->t0 + s q->h. */
static inline void dense_signal_forcing(const dense_signal *g, double s, double *c, double *sn)
{
    if (g->rotate) {
        zener_rotate(g->c0, g->s0, g->Omega * (s * g->q->h), c, sn);
    } else {
        *c = cos(g->Omega * (g->q->t0 + s * g->q->h));
        *sn = sin(g->Omega * (g->q->t0 + s * g->q->h));
    }
}

/* The shift == 0 tests skip the trigonometry for the state's own displacement. */
static inline double dense_signal_value(const dense_signal *g, double s)
{
    const double v = dense_hermite_value(g->q, s);
    if (g->shift == 0.0)
        return v;
    if (!g->rotate)
        return v + g->shift * cos(g->Omega * (g->q->t0 + s * g->q->h));
    double c, sn;
    dense_signal_forcing(g, s, &c, &sn);
    return v + g->shift * c;
}

static inline double dense_signal_slope(const dense_signal *g, double s)  /* d/ds */
{
    const double v = dense_hermite_slope(g->q, s);
    if (g->shift == 0.0)
        return v;
    if (!g->rotate)
        return v - g->shift * g->Omega * g->q->h * sin(g->Omega * (g->q->t0 + s * g->q->h));
    double c, sn;
    dense_signal_forcing(g, s, &c, &sn);
    return v - g->shift * g->Omega * g->q->h * sn;
}

static inline double dense_signal_curvature(const dense_signal *g, double s)  /* d2/ds2 */
{
    const double v = dense_hermite_curvature(g->q, s), wh = g->Omega * g->q->h;
    if (g->shift == 0.0)
        return v;
    if (!g->rotate)
        return v - g->shift * wh * wh * cos(g->Omega * (g->q->t0 + s * g->q->h));
    double c, sn;
    dense_signal_forcing(g, s, &c, &sn);
    return v - g->shift * wh * wh * c;
}

/* The zero of the slope in [a, b], where it changes sign (da: slope at a). */
static inline double dense_slope_root(const dense_signal *g, double a, double b, double da)
{
    double m = 0.5 * (a + b);
    for (int i = 0; i < DENSE_ROOT_ITER; i++) {
        const double dm = dense_signal_slope(g, m);
        if ((dm < 0.0) == (da < 0.0)) {
            a = m;
            da = dm;
        } else {
            b = m;
        }
        const double c = dense_signal_curvature(g, m);
        double next = (c != 0.0) ? m - dm / c : 0.5 * (a + b);
        if (!(next > a && next < b))
            next = 0.5 * (a + b);
        const int done = fabs(next - m) <= 4.0 * DBL_EPSILON;
        m = next;
        if (done)
            break;
    }
    return m;
}

/* Largest |signal| on [sa, sb]: the ends and every interior extremum. */
static inline double dense_scan_peak(const dense_signal *g, double sa, double sb, double period)
{
    double peak = fmax(fabs(dense_signal_value(g, sa)), fabs(dense_signal_value(g, sb)));
    /* counted in double: the conversion to int stays defined (NaN gives one piece) */
    const double span = (sb - sa) * g->q->h * DENSE_SCAN_PER_PERIOD / period;
    const int pieces = !(span > 1.0) ? 1
                       : (span < DENSE_SCAN_MAX_PIECES) ? (int)ceil(span) : DENSE_SCAN_MAX_PIECES;
    double s_lo = sa, d_lo = dense_signal_slope(g, sa);
    for (int k = 1; k <= pieces; k++) {
        const double s_hi = (k == pieces) ? sb : sa + (sb - sa) * k / pieces;
        const double d_hi = dense_signal_slope(g, s_hi);
        if ((d_lo < 0.0) != (d_hi < 0.0))
            peak = fmax(peak, fabs(dense_signal_value(g, dense_slope_root(g, s_lo, s_hi, d_lo))));
        peak = fmax(peak, fabs(dense_signal_value(g, s_hi)));
        s_lo = s_hi;
        d_lo = d_hi;
    }
    return peak;
}

/* dense_signal_bounds' rounding allowance, of the magnitudes involved (thousands of
 * ulps), and its largest forcing step Omega h (the callers' steps are at most a
 * period / 8, pi/4, where zener_rotate is within an ulp of cos and sin). */
#define DENSE_BOUND_MARGIN 1e-12
#define DENSE_BOUND_PHI_MAX 0.8

typedef double dense_pair __attribute__((vector_size(16)));  /* x's and z's, side by side */

/* Upper bounds on every |x| and |z| dense_scan_peak can compute on the step (s in
 * [0, 1]), x and z two signals on one fit and one forcing: where a bound is within
 * the peak held, the scan cannot raise it and need not run.  A polynomial lies
 * within the hull of its Bernstein coefficients, max |p| <= max |b_i|, b_i = sum_k
 * C(i, k) / C(7, k) p_k; the forcing, c0 cos(phi s) - s0 sin(phi s) with phi =
 * Omega h, enters as its Taylor polynomial of degree 7, off by at most phi^8 / 8!.
 * The margin covers the rounding here, in the scan's Horner sums (14 ulps of sum
 * |c_k|), in zener_rotate and in libm's cos(Omega t) (ulps of Omega t).  INFINITY
 * for a shifted signal over a forcing step beyond DENSE_BOUND_PHI_MAX, or for a fit
 * too large to sum or not finite.  (Unrolled: the loops are the whole cost.) */
static inline void dense_signal_bounds(const dense_signal *x, const dense_signal *z,
                                       double *bound_x, double *bound_z)
{
    static const double inv_binom[8] = {1.0, 1.0 / 7.0, 1.0 / 21.0, 1.0 / 35.0,
                                        1.0 / 35.0, 1.0 / 21.0, 1.0 / 7.0, 1.0};
    static const double inv_k[8] = {1.0, 1.0 / 2.0, 1.0 / 3.0, 1.0 / 4.0,
                                    1.0 / 5.0, 1.0 / 6.0, 1.0 / 7.0, 1.0 / 8.0};
    const dense_hermite *q = x->q;
    const int near = (x->Omega * q->h <= DENSE_BOUND_PHI_MAX);
    const double phi = near ? x->Omega * q->h : 0.0;
    const double c0 = !near ? 0.0 : x->rotate ? x->c0 : cos(x->Omega * q->t0);
    const double s0 = !near ? 0.0 : x->rotate ? x->s0 : sin(x->Omega * q->t0);
    const double cycle[4] = {c0, -s0, -c0, s0};  /* the forcing's derivatives at s = 0 */
    const dense_pair shift = {x->shift, z->shift};
    double mag = 0.0, tk = 1.0;                  /* tk: phi^k / k! */
    dense_pair b[8];
#pragma GCC unroll 8
    for (int k = 0; k < 8; k++) {
        mag += fabs(q->c[k]);
        b[k] = (q->c[k] + shift * (tk * cycle[k & 3])) * inv_binom[k];
        tk *= phi * inv_k[k];
    }
#pragma GCC unroll 8
    for (int j = 1; j < 8; j++)  /* b_i = sum_k C(i, k) b_k, by Pascal's rule */
#pragma GCC unroll 8
        for (int i = 7; i >= j; i--)
            b[i] += b[i - 1];
    double top_x = 0.0, top_z = 0.0;
#pragma GCC unroll 8
    for (int i = 0; i < 8; i++) {
        top_x = (fabs(b[i][0]) > top_x) ? fabs(b[i][0]) : top_x;
        top_z = (fabs(b[i][1]) > top_z) ? fabs(b[i][1]) : top_z;
    }
    /* NaN anywhere (also in the unshifted lane, from 0 NaN) gives INFINITY */
    const double slack_q =
        (mag + fabs(c0) + fabs(s0) < 1e300) ? DENSE_BOUND_MARGIN * mag : INFINITY;
    const double slack_f = !near ? INFINITY
                                 : tk + DENSE_BOUND_MARGIN * (4.0 + fabs(c0) + fabs(s0) +
                                                              x->Omega * (fabs(q->t0) + q->h));
    *bound_x = top_x + slack_q + ((x->shift == 0.0) ? 0.0 : fabs(x->shift) * slack_f);
    *bound_z = top_z + slack_q + ((z->shift == 0.0) ? 0.0 : fabs(z->shift) * slack_f);
}

/* 5-point Gauss-Legendre on [-1, 1]: exact to degree 9. */
static const double DENSE_GL_X[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                     0.5384693101056831, 0.9061798459386640};
static const double DENSE_GL_W[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                     0.4786286704993665, 0.2369268850561891};

#endif
