/* test_steppers.c: the stepper table read through zener.h against the GSL step types
 * it names (the native methods' order: test_kernel.c, test_rosenbrock.c). */
#include <math.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "harness.h"
#include "model.h"  /* zener_stepper, the table's GSL step types (internal) */

static int oscillator(double t, const double y[], double f[], void *params)
{
    (void)t;
    (void)params;
    f[0] = y[1];
    f[1] = -y[0];
    return GSL_SUCCESS;
}

/* Every code before ZENER_AUTO is one row of the stepper table: named (and found by
 * its name), a GSL step type (or a native method only), an order that a fresh step reports (multistep ones start
 * lower), explicit exactly when the periodic solvers take it; one that needs no
 * Jacobian integrates y'' = -y without one.  "auto" is named but is no stepper. */
static void test_every_stepper_is_one_row_of_the_table(void)
{
    gsl_odeiv2_system sys = {oscillator, NULL, 2, NULL};
    zener_periodic_settings ps;
    zener_periodic_settings_default(&ps);
    for (int m = 0; m < ZENER_AUTO; m++) {
        const char *name = zener_method_name(m);
        const gsl_odeiv2_step_type *type = zener_stepper(m);
        CHECK(name != NULL && zener_method_from_name(name) == m &&
              (type != NULL || zener_method_native(m)));
        if (type == NULL)  /* a native-only method: test_kernel.c's */
            continue;
        CHECK(!(zener_method_explicit(m) && zener_method_needs_jacobian(m)));
        ps.method = m;
        CHECK((zener_periodic_settings_check(&ps) == ZENER_OK) == zener_method_explicit(m));
        gsl_odeiv2_step *step = gsl_odeiv2_step_alloc(type, 2);
        CHECK(step != NULL);
        if (step != NULL) {
            const int order = (int)gsl_odeiv2_step_order(step);
            CHECK(order >= 1 && order <= zener_method_order(m));
            if (zener_method_explicit(m))
                CHECK(order == zener_method_order(m));
            gsl_odeiv2_step_free(step);
        }
        if (zener_method_needs_jacobian(m))
            continue;
        gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, type, 1e-3, 1e-10, 1e-10);
        double t = 0.0, y[2] = {1.0, 0.0};
        CHECK(d != NULL && gsl_odeiv2_driver_apply(d, &t, 1.0, y) == GSL_SUCCESS &&
              fabs(y[0] - cos(1.0)) < 1e-6);
        gsl_odeiv2_driver_free(d);
    }
    CHECK(strcmp(zener_method_name(ZENER_AUTO), "auto") == 0 &&
          zener_method_from_name("auto") == ZENER_AUTO && zener_stepper(ZENER_AUTO) == NULL);
    CHECK(zener_method_order(ZENER_AUTO) == 0 && !zener_method_explicit(ZENER_AUTO) &&
          !zener_method_needs_jacobian(ZENER_AUTO) && !zener_method_native(ZENER_AUTO));
    CHECK(zener_method_name(ZENER_AUTO + 1) == NULL && zener_method_order(-1) == 0 &&
          zener_stepper(-1) == NULL);
}

int main(void)
{
    test_every_stepper_is_one_row_of_the_table();
    return harness_report("steppers");
}
