/* fuzz_checks.c: the fuzz families of the checks and defaults, and of the names,
 * the messages and the stepper table's columns. */
#include <math.h>

#include "fuzz.h"

void fuzz_checks(rng *r)
{
    const int family = F_CHECKS;
    zener_settings s;
    zener_settings_default(&s);
    EXPECT(zener_settings_check(&s) == ZENER_OK);
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    EXPECT(zener_periodic_settings_check(&ps) == ZENER_OK);
    zener_continuation_settings cs;
    zener_continuation_settings_default(&cs);
    EXPECT(zener_continuation_settings_check(&cs) == ZENER_OK);
    EXPECT(zener_params_check(NULL) == ZENER_BAD_INPUT &&
           zener_settings_check(NULL) == ZENER_BAD_INPUT &&
           zener_periodic_settings_check(NULL) == ZENER_BAD_INPUT &&
           zener_continuation_settings_check(NULL) == ZENER_BAD_INPUT);

    const zener_params p = random_params(r);
    const int params_ok = isfinite(p.N) && p.N > 0.0 && isfinite(p.xi0) && p.xi0 > 0.0 &&
                          isfinite(p.gamma) && isfinite(p.X0) && p.X0 > 0.0;
    EXPECT(zener_params_check(&p) == (params_ok ? ZENER_OK : ZENER_BAD_INPUT));

    const double W = random_omega(r), W_max = zener_omega_max();
    EXPECT(W_max == 1e8 && zener_tolerance_max() == 1e-2);
    EXPECT(zener_omega_check(W) == (isfinite(W) && W > 0.0 && W <= W_max));

    s = random_settings(r, POINT_STEPS);
    const int rc = zener_settings_check(&s);
    EXPECT(rc == ZENER_OK || rc == ZENER_BAD_INPUT);
    if (rc == ZENER_OK)
        EXPECT(zener_window_check(s.t_end, s.window) && s.rtol <= zener_tolerance_max() &&
               s.atol <= zener_tolerance_max() && zener_method_name(s.method) != NULL &&
               zener_coordinates_name(s.coordinates) != NULL && s.max_steps > 0);
    if (!zener_window_check(s.t_end, s.window))
        EXPECT(rc == ZENER_BAD_INPUT);
    const double t_end = any_double(r), window = any_double(r);
    if (zener_window_check(t_end, window))
        EXPECT(isfinite(t_end) && t_end > 0.0 && window > 0.0 && window <= 1.0);

    ps = random_periodic(r, PERIOD_STEPS);
    const int prc = zener_periodic_settings_check(&ps);
    EXPECT(prc == ZENER_OK || prc == ZENER_BAD_INPUT);
    if (prc == ZENER_OK)
        EXPECT(ps.steps_per_period >= 8 && ps.max_iter > 0 && ps.max_steps > 0 &&
               ps.rtol <= zener_tolerance_max() && zener_method_explicit(ps.method));

    cs.Omega_min = random_omega(r);
    cs.Omega_max = chance(r, 0.8) ? cs.Omega_min * log_uniform(r, 1.0, 1e3) : random_omega(r);
    cs.ds = mostly(r, cs.ds, 0.3);
    cs.ds_min = mostly(r, cs.ds_min, 0.3);
    cs.ds_max = mostly(r, cs.ds_max, 0.3);
    cs.max_turn = mostly(r, cs.max_turn, 0.2);
    cs.max_iter = chance(r, 0.8) ? cs.max_iter : any_int(r);
    cs.direction = chance(r, 0.8) ? cs.direction : any_int(r);
    const int crc = zener_continuation_settings_check(&cs);
    EXPECT(crc == ZENER_OK || crc == ZENER_BAD_INPUT);
    if (crc == ZENER_OK)
        EXPECT(zener_omega_check(cs.Omega_min) && zener_omega_check(cs.Omega_max) &&
               cs.Omega_min < cs.Omega_max && cs.ds_min > 0.0 && cs.ds_min <= cs.ds &&
               cs.ds <= cs.ds_max && cs.ds_max <= zener_continuation_ds_limit() &&
               cs.max_iter > 0 && cs.direction != 0);
}

void fuzz_names(rng *r)
{
    const int family = F_NAMES;
    const int code = chance(r, 0.5) ? below(r, 12) - 1 : any_int(r);
    EXPECT(zener_status_name(code) != NULL && zener_special_name(code) != NULL);
    EXPECT((strcmp(zener_status_name(code), "unknown") != 0) == status_valid(code));
    const char *message = zener_status_message(code);
    EXPECT(message != NULL && (strcmp(message, "unknown") != 0) == status_valid(code));
    const char *method = zener_method_name(code);
    EXPECT((method != NULL) == (code >= 0 && code <= ZENER_AUTO));
    /* the stepper table's columns: an order for every stepper, no Jacobian for the
       explicit ones, nothing for "auto" and unknown codes */
    const int stepper = (code >= 0 && code < ZENER_AUTO);
    EXPECT((zener_method_order(code) > 0) == stepper);
    EXPECT(!zener_method_explicit(code) || (stepper && !zener_method_needs_jacobian(code)));
    EXPECT(!zener_method_needs_jacobian(code) || stepper);
    if (method != NULL)
        EXPECT(zener_method_from_name(method) == code);
    const char *coordinates = zener_coordinates_name(code);
    EXPECT((coordinates != NULL) == (code == ZENER_ABSOLUTE || code == ZENER_RELATIVE));
    char name[16];
    const size_t len = (size_t)below(r, (int)sizeof name);
    for (size_t i = 0; i < len; i++)
        name[i] = (char)(1 + below(r, 255));
    name[len] = '\0';
    const int m = zener_method_from_name(chance(r, 0.1) ? NULL : name);
    EXPECT(m == -1 || zener_method_name(m) != NULL);
}
