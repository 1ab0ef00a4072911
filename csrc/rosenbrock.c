/* rosenbrock.c: a Rosenbrock method for eq. 18's stiff points, the native kernel's
 * zener_rodas_attempt: to be registered as "rodas5p", error order 4 (the step scales by
 * err^(-1/5)), implicit, reads the analytic Jacobian.
 *
 * Rodas5P (Steinebach 2023): 8 stages, order 5, L-stable and stiffly accurate, its
 * embedded solution of order 4 (the error estimate is the last stage).  In Hairer's
 * form (rodas.f) each stage solves
 *   (I/(h gamma) - J) k_i = f(t + c_i h, y + sum_j a_ij k_j) + sum_j (C_ij / h) k_j
 *                           + h d_i df/dt,
 * with J and df/dt at (t, y), and y1 = y + sum_j a_Sj k_j + k_S (the last stage's
 * argument plus k_S).  J is eq. 18's analytic Jacobian, [0 1 0; 0 0 1; j0 j1 j2]:
 * its shifted matrix is solved in closed form (rodas_solve), no LU, no GSL.
 * Chosen over Rodas4 (6 stages, order 4, embedded 3) by measurement: over 600 time
 * units from rest at issue 21's points (alpha 15 to 15000), rtol 1e-6 and 1e-8,
 * Rodas4 took 2.6 to 31 times Rodas5P's steps, 2.5 to 8 times at equal error, at
 * 0.8 times the cost of an attempt.
 *
 * References: E. Hairer, G. Wanner, Solving Ordinary Differential Equations II,
 * 2nd ed., Springer (1996), Section IV.7; G. Steinebach, Construction of
 * Rosenbrock-Wanner method Rodas5P and numerical benchmarks within the Julia
 * Differential Equations package, BIT Numer. Math. 63, 27 (2023) (coefficients as
 * OrdinaryDiffEq.jl tabulates them). */
#include <math.h>

#include "kernel.h"

#define RODAS_STAGES 8
#define RODAS_TAIL 6  /* stages from here start at the previous argument plus its k */

static const double RODAS_GAMMA = 0.21193756319429014;
static const double RODAS_C[RODAS_STAGES] = {0.0, 0.6358126895828704, 0.4095798393397535,
                                             0.9769306725060716, 0.4288403609558664, 1.0, 1.0,
                                             1.0};
static const double RODAS_D[RODAS_STAGES] = {0.21193756319429014, -0.42387512638858027,
                                             -0.3384627126235924, 1.8046452872882734,
                                             2.325825639765069, 0.0, 0.0, 0.0};
static const double RODAS_A[RODAS_TAIL][RODAS_TAIL] = {
    {0.0},
    {3.0},
    {2.849394379747939, 0.45842242204463923},
    {-6.954028509809101, 2.489845061869568, -10.358996098473584},
    {2.8029986275628964, 0.5072464736228206, -0.3988312541770524, -0.04721187230404641},
    {-7.502846399306121, 2.561846144803919, -11.627539656261098, -0.18268767659942256,
     0.030198172008377946},
};
static const double RODAS_GC[RODAS_STAGES][RODAS_STAGES] = {
    {0.0},
    {-14.155112264123755},
    {-17.97296035885952, -2.859693295451294},
    {147.12150275711716, -1.41221402718213, 71.68940251302358},
    {165.43517024871676, -0.4592823456491126, 42.90938336958603, -5.961986721573306},
    {24.854864614690072, -3.0009227002832186, 47.4931110020768, 5.5814197821558125,
     -0.6610691825249471},
    {30.91273214028599, -3.1208243349937974, 77.79954646070892, 34.28646028294783,
     -19.097331116725623, -28.087943162872662},
    {37.80277123390563, -3.2571969029072276, 112.26918849496327, 66.9347231244047,
     -40.06618937091002, -54.66780262877968, -9.48861652309627},
};

/* k = (I/mu - J)^-1 r, mu = h gamma, for J = [0 1 0; 0 0 1; j0 j1 j2]: Gaussian
 * elimination without pivoting (the first two pivots are 1/mu > 0; the last is
 * det(I - mu J) / mu, inv = 1 / det(I - mu J)). */
static inline void rodas_solve(double mu, const double j[3], double inv, const double r[3],
                               double k[3])
{
    k[2] = mu * inv * (r[2] + mu * (j[1] * r[1] + j[0] * (r[0] + mu * r[1])));
    k[1] = mu * (r[1] + k[2]);
    k[0] = mu * (r[0] + k[1]);
}

/* Clones as zener_dop853_attempt's (kernel.c): the FMA one 10 % fewer instructions a step. */
__attribute__((target_clones("default", "avx", "fma"))) int
zener_rodas_attempt(const zener_model *m, double t, double h, double c0, double s0,
                        const double y[3], const double f0[3], double atol, double rtol,
                        double y1[3], double *err)
{
    (void)t;  /* the forcing comes as (c0, s0) */
    const int absolute = (m->coordinates == ZENER_ABSOLUTE);
    const double z = absolute ? y[0] - c0 : y[0], dz = absolute ? y[1] + m->Omega * s0 : y[1];
    double j[3];
    zener_jerk_gradient(m, z, dz, j);
    const double dfdt = zener_jerk_time_derivative(m, z, dz, c0, s0);  /* f's third component */
    const double mu = h * RODAS_GAMMA;
    const double det = 1.0 - mu * (j[2] + mu * (j[1] + mu * j[0]));  /* det(I - mu J) */
    if (!(fabs(det) > 0.0) || !isfinite(det))
        return ZENER_GSL_FAILED;
    const double inv = 1.0 / det, rh = 1.0 / h;

    double k[RODAS_STAGES][3], u[3] = {y[0], y[1], y[2]}, f[3], r[3];
    double c = c0, s = s0;
    for (int i = 0; i < RODAS_STAGES; i++) {
        if (i == 0) {
            for (int n = 0; n < 3; n++)
                f[n] = f0[n];
        } else {
            for (int n = 0; n < 3; n++) {
                if (i >= RODAS_TAIL) {
                    u[n] += k[i - 1][n];
                } else {
                    double v = y[n];
                    for (int l = 0; l < i; l++)
                        v += RODAS_A[i][l] * k[l][n];
                    u[n] = v;
                }
            }
            if (i < RODAS_TAIL)  /* the tail shares the step end's forcing (c = 1) */
                zener_rotate(c0, s0, m->Omega * RODAS_C[i] * h, &c, &s);
            zener_kernel_rhs(m, u, c, s, f);
        }
        for (int n = 0; n < 3; n++) {
            double v = 0.0;
            for (int l = 0; l < i; l++)
                v += RODAS_GC[i][l] * k[l][n];
            r[n] = f[n] + rh * v;
        }
        r[2] += h * RODAS_D[i] * dfdt;
        rodas_solve(mu, j, inv, r, k[i]);
    }
    /* the solution is the last stage's argument plus its k, which is the error estimate */
    const double *e = k[RODAS_STAGES - 1];
    for (int n = 0; n < 3; n++)
        y1[n] = u[n] + e[n];
    if (!isfinite(y1[0] + y1[1] + y1[2] + e[0] + e[1] + e[2]))
        return ZENER_GSL_FAILED;
    *err = zener_kernel_norm(e, y, y1, atol, rtol);
    return ZENER_OK;
}
