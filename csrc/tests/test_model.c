/* test_model.c: the model: eq. 18's forcing and Jacobian against libm and differences,
 * the input checks, the names and the messages. */
#include <float.h>
#include <math.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_version.h>

#include "harness.h"
#include "model.h"  /* zener_forcing and the system of eq. 18 (internal) */

static void test_omega_bound_is_one_for_every_entry_point(void)
{
    const double W_max = zener_omega_max();
    CHECK(W_max == 1e8);
    CHECK(zener_omega_check(W_max) && zener_omega_check(1e-300));
    CHECK(!zener_omega_check(nextafter(W_max, INFINITY)) && !zener_omega_check(0.0) &&
          !zener_omega_check(-1.0) && !zener_omega_check(NAN) && !zener_omega_check(INFINITY));
    zener_settings s = short_run();
    zener_point pt;
    CHECK(zener_solve(&PAPER, &s, 2.0 * W_max, NULL, &pt, NULL) == ZENER_BAD_INPUT);
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    zener_orbit o;
    const double y0[3] = {0.0, 0.0, 0.0};
    CHECK(zener_shoot(&PAPER, &ps, 2.0 * W_max, y0, &o) == ZENER_BAD_INPUT);
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    cs.Omega_max = 2.0 * W_max;
    CHECK(zener_continuation_settings_check(&cs) == ZENER_BAD_INPUT);
}

static void test_params_are_checked(void)
{
    CHECK(zener_params_check(&PAPER) == ZENER_OK);
    CHECK(zener_params_check(NULL) == ZENER_BAD_INPUT);
    REJECTED(zener_params, zener_params_check, PAPER, N, 0.0);
    REJECTED(zener_params, zener_params_check, PAPER, xi0, -1.0);
    REJECTED(zener_params, zener_params_check, PAPER, gamma, NAN);
    REJECTED(zener_params, zener_params_check, PAPER, X0, INFINITY);
}

static void test_settings_are_checked(void)
{
    zener_settings s;
    zener_settings_default(&s);
    CHECK(zener_settings_check(&s) == ZENER_OK);
    CHECK(s.t_end == 600.0 && s.window == 0.1 && s.method == ZENER_RKF45);
    CHECK(zener_settings_check(NULL) == ZENER_BAD_INPUT);
    REJECTED(zener_settings, zener_settings_check, s, t_end, 0.0);
    REJECTED(zener_settings, zener_settings_check, s, window, 1.5);
    REJECTED(zener_settings, zener_settings_check, s, window, 0.0);
    REJECTED(zener_settings, zener_settings_check, s, method, 42);
    REJECTED(zener_settings, zener_settings_check, s, rtol, 0.0);
    REJECTED(zener_settings, zener_settings_check, s, atol, -1.0);
    REJECTED(zener_settings, zener_settings_check, s, max_steps, 0);
    REJECTED(zener_settings, zener_settings_check, s, escape_factor, 0.5);
    REJECTED(zener_settings, zener_settings_check, s, coordinates, 7);
    REJECTED(zener_settings, zener_settings_check, s, settle_tol, -1.0);
}

static void test_tolerances_are_bounded(void)
{
    const double tol_max = zener_tolerance_max();
    CHECK(tol_max == 1e-2);
    zener_settings s = short_run();
    s.rtol = s.atol = tol_max;
    CHECK(zener_settings_check(&s) == ZENER_OK);
    REJECTED(zener_settings, zener_settings_check, s, rtol, nextafter(tol_max, 1.0));
    REJECTED(zener_settings, zener_settings_check, s, atol, 1e20);
    REJECTED(zener_settings, zener_settings_check, s, atol, INFINITY);
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    REJECTED(zener_periodic_settings, zener_periodic_settings_check, ps, rtol, 1e10);
    REJECTED(zener_periodic_settings, zener_periodic_settings_check, ps, atol, 0.5);
}

static void test_names(void)
{
    CHECK(zener_method_from_name("rkf45") == ZENER_RKF45);
    CHECK(zener_method_from_name("rk8pd") == ZENER_RK8PD);
    CHECK(zener_method_from_name("euler") == -1);
    CHECK(zener_method_from_name(NULL) == -1);
    CHECK(strcmp(zener_method_name(ZENER_RK2), "rk2") == 0);
    CHECK(zener_method_name(-1) == NULL);
    CHECK(strcmp(zener_coordinates_name(ZENER_RELATIVE), "relative") == 0);
    CHECK(zener_coordinates_name(2) == NULL);
    CHECK(strcmp(zener_status_name(ZENER_ESCAPED), "escaped") == 0);
    CHECK(strcmp(zener_status_name(ZENER_GSL_FAILED), "failed") == 0);
    CHECK(strcmp(zener_status_name(ZENER_NOT_CONVERGED), "not_converged") == 0);
    CHECK(strcmp(zener_status_name(ZENER_FULL), "full") == 0);
    CHECK(strcmp(zener_status_name(ZENER_UNSETTLED + 1), "unknown") == 0);
    CHECK(strcmp(zener_status_name(-1), "unknown") == 0);
    CHECK(strcmp(zener_special_name(ZENER_FOLD), "fold") == 0);
    CHECK(strcmp(zener_special_name(42), "unknown") == 0);
}

/* zener_forcing against libm's cos and sin of Omega t along integrator-like times
 * (steps of up to a period / 8, stages going back within a step), at every
 * frequency scale: within 4 ulps of the size of Omega t, the rounding of Omega t
 * itself; fewer sincos than steps; and the same bits whatever was evaluated before. */
static void test_forcing_matches_cos_and_sin(void)
{
    const zener_params p = {3.0, 0.1, -0.1, 1.0};
    const double omegas[] = {1e-3, 0.1, 1.0, 37.3, 1e5, 1e8};
    for (size_t i = 0; i < sizeof omegas / sizeof omegas[0]; i++) {
        zener_model m, fresh;
        zener_model_init(&m, &p, omegas[i], ZENER_ABSOLUTE, 2.0);
        const double T = 2.0 * M_PI / omegas[i];
        double t = 0.0, worst = 0.0;
        int sincos_calls = 0, same_bits = 1;
        for (int k = 0; k < 20000; k++) {
            const double stages[5] = {0.0, 0.3, 0.8, 1.0, 0.5};
            const double h = T / 8.0 * (0.2 + 0.8 * (k % 7) / 6.0);
            for (int j = 0; j < 5; j++) {
                double c, s, c1, s1;
                const double tj = t + stages[j] * h, newer = m.cell[m.newer];
                zener_forcing(&m, tj, &c, &s);
                sincos_calls += (m.cell[m.newer] != newer);
                const double tol = 4.0 * DBL_EPSILON * (1.0 + fabs(omegas[i] * tj));
                worst = fmax(worst, fmax(fabs(c - cos(omegas[i] * tj)),
                                         fabs(s - sin(omegas[i] * tj))) / tol);
                if (k % 97 == 0) {  /* a model that saw nothing before */
                    zener_model_init(&fresh, &p, omegas[i], ZENER_ABSOLUTE, 2.0);
                    zener_forcing(&fresh, tj, &c1, &s1);
                    same_bits &= (c1 == c && s1 == s);
                }
            }
            t += h;
        }
        CHECK(worst <= 1.0);
        CHECK(sincos_calls < 20000);  /* fewer than steps: 5 stages a step */
        CHECK(same_bits);
    }
}

/* The analytic Jacobian and df/dt of eq. 18 (model.c, for the implicit steppers)
 * against central differences of the right-hand side, in both coordinates. */
static void test_jacobian_is_the_derivative_of_the_rhs(void)
{
    const zener_params p = {3.0, 0.1, -0.1, 1.3};
    const double states[3][3] = {{0.4, -1.1, 2.5}, {-1.7, 0.3, -0.8}, {2.2, 3.1, 0.05}};
    for (int coordinates = 0; coordinates < 2; coordinates++)
        for (int k = 0; k < 3; k++) {
            zener_model m;
            zener_model_init(&m, &p, 1.7, coordinates, 2.0);
            gsl_odeiv2_system sys = zener_model_system(&m);
            const double t = 0.37 + 2.9 * k;
            double dfdy[9], dfdt[3], fp[3], fm[3], y[3];
            CHECK(sys.jacobian(t, states[k], dfdy, dfdt, sys.params) == GSL_SUCCESS);
            double worst = 0.0;
            for (int j = 0; j < 4; j++) {  /* j < 3: d/dy_j; j = 3: d/dt */
                const double e = 1e-6;
                memcpy(y, states[k], sizeof y);
                if (j < 3)
                    y[j] += e;
                sys.function(j < 3 ? t : t + e, y, fp, sys.params);
                if (j < 3)
                    y[j] -= 2.0 * e;
                sys.function(j < 3 ? t : t - e, y, fm, sys.params);
                for (int i = 0; i < 3; i++) {
                    const double fd = (fp[i] - fm[i]) / (2.0 * e);
                    const double exact = (j < 3) ? dfdy[3 * i + j] : dfdt[i];
                    worst = fmax(worst, fabs(fd - exact) / (1.0 + fabs(exact)));
                }
            }
            CHECK(worst < 1e-8);
        }
}

/* A sentence for every status, which users read (summary(), the CLI): one line of
 * plain ASCII, not empty; "unknown" past the end, as the names. */
static void test_every_status_has_a_message(void)
{
    for (int k = ZENER_OK; k <= ZENER_UNSETTLED; k++) {
        const char *m = zener_status_message(k);
        CHECK(m != NULL && m[0] != '\0' && strcmp(m, "unknown") != 0);
        int ascii = (m != NULL);
        for (const char *c = m; ascii && *c; c++)
            ascii = (*c >= ' ' && *c <= '~');
        CHECK(ascii);
    }
    CHECK(strcmp(zener_status_message(ZENER_UNSETTLED + 1), "unknown") == 0);
    CHECK(strcmp(zener_status_message(-1), "unknown") == 0);
    CHECK(strstr(zener_status_message(ZENER_MAX_STEPS), "max_steps") != NULL);
    CHECK(strstr(zener_status_message(ZENER_UNRESOLVED), "atol") != NULL);
}

static void test_version_names_the_core_hash_and_gsl(void)
{
    const char *v = zener_version();
    CHECK(strncmp(v, "core ", 5) == 0 && strlen(v) > 5 + 16);
    CHECK(strspn(v + 5, "0123456789abcdef") == 16 && strncmp(v + 21, " gsl ", 5) == 0);
    CHECK(strcmp(v + 26, GSL_VERSION) == 0);
}

int main(void)
{
    test_forcing_matches_cos_and_sin();
    test_jacobian_is_the_derivative_of_the_rhs();
    test_omega_bound_is_one_for_every_entry_point();
    test_params_are_checked();
    test_settings_are_checked();
    test_tolerances_are_bounded();
    test_names();
    test_every_status_has_a_message();
    test_version_names_the_core_hash_and_gsl();
    return harness_report("model");
}
