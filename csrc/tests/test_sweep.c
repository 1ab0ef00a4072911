/* test_sweep.c: the threaded sweep: bad input per point, bitwise the same for any
 * thread count, the cancel flag. */
#include <math.h>
#include <string.h>

#include "harness.h"

static void test_sweep_rejects_bad_input_per_point(void)
{
    zener_settings s = short_run();
    const double W[3] = {1.0, 2.0, 3.0};
    zener_point out[3];
    zener_params p = PAPER;
    p.xi0 = 0.0;
    CHECK(zener_sweep(&p, &s, 3, W, NULL, 1, out, NULL) == ZENER_BAD_INPUT);
    CHECK(out[0].status == ZENER_BAD_INPUT && out[2].status == ZENER_BAD_INPUT && isnan(out[1].X));
    CHECK(zener_sweep(&PAPER, &s, 3, W, NULL, -1, out, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_sweep(&PAPER, &s, 3, NULL, NULL, 1, out, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_sweep(&PAPER, &s, 3, W, NULL, 1, NULL, NULL) == ZENER_BAD_INPUT);
    CHECK(zener_sweep(&PAPER, &s, (size_t)-1, NULL, NULL, 1, NULL, NULL) == ZENER_BAD_INPUT);
    /* more threads than points (or than SWEEP_THREADS_MAX) are not started */
    CHECK(zener_sweep(&PAPER, &s, 3, W, NULL, 2147483647, out, NULL) == ZENER_OK);
    CHECK(out[1].status == ZENER_OK && out[2].status == ZENER_OK);

    /* one bad frequency is that point's status, not the sweep's */
    const double W2[3] = {2.0, -1.0, NAN};
    CHECK(zener_sweep(&PAPER, &s, 3, W2, NULL, 2, out, NULL) == ZENER_OK);
    CHECK(out[0].status == ZENER_OK && out[1].status == ZENER_BAD_INPUT &&
          out[2].status == ZENER_BAD_INPUT);
    CHECK(isfinite(out[0].X) && out[0].X > 0.0 && out[0].steps > 0);

    const double y0_bad[3] = {0.0, NAN, 0.0};
    CHECK(zener_solve(&PAPER, &s, 2.0, y0_bad, &out[0], NULL) == ZENER_BAD_INPUT);
    CHECK(zener_sweep(&PAPER, &s, 0, NULL, NULL, 0, out, NULL) == ZENER_OK);
}

static void test_threads_give_identical_bits(void)
{
    zener_settings s = short_run();
    double W[9];
    for (int i = 0; i < 9; i++)
        W[i] = 0.3 * (i + 1);
    zener_point a[9], b[9];
    CHECK(zener_sweep(&PAPER, &s, 9, W, NULL, 1, a, NULL) == ZENER_OK);
    CHECK(zener_sweep(&PAPER, &s, 9, W, NULL, 3, b, NULL) == ZENER_OK);
    int same = 1;
    for (int i = 0; i < 9; i++)
        same &= (memcmp(&a[i].X, &b[i].X, sizeof a[i].X) == 0 && a[i].steps == b[i].steps &&
                 memcmp(&a[i].Z, &b[i].Z, sizeof a[i].Z) == 0);
    CHECK(same);
}

static void test_cancel_flag_stops_the_sweep(void)
{
    zener_settings s = short_run();
    const double W[4] = {1.0, 2.0, 3.0, 4.0};
    zener_point out[4];
    zener_progress progress = {0, 1};
    CHECK(zener_sweep(&PAPER, &s, 4, W, NULL, 2, out, &progress) == ZENER_CANCELLED);
    CHECK(out[0].status == ZENER_CANCELLED && out[3].status == ZENER_CANCELLED);
    CHECK(progress.done == 4);
}

int main(void)
{
    test_sweep_rejects_bad_input_per_point();
    test_threads_give_identical_bits();
    test_cancel_flag_stops_the_sweep();
    return harness_report("sweep");
}
