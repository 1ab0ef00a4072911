/* profile_point.c: one frequency point through the public API, for instruction counts.
 *
 *   cmake -S . -B build/profile -DZENER_BENCH=ON -DBUILD_TESTING=OFF -DCMAKE_C_FLAGS=-g
 *   cmake --build build/profile --target profile_point
 *   valgrind --tool=callgrind build/profile/profile_point dop853 2.0 1e-8
 *
 * (CMake's Release build, -O3 -DNDEBUG, with symbols; the library from its one source
 * list, ZENER_SOURCES in CMakeLists.txt.)
 *
 * Fig. 18 (a)'s isolator (N = 3, xi0 = 0.1, gamma = -0.1, X0 = 1) at Omega (argv 2), the
 * stepper of argv 1, rtol argv 3 (atol 1e-3 rtol), the paper's 600 time units; prints the
 * peak X and the steps, so instructions per step follow from callgrind's total. */
#include <stdio.h>
#include <stdlib.h>

#include "zener.h"

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: %s METHOD OMEGA RTOL\n", argv[0]);
        return 2;
    }
    const zener_params p = {3.0, 0.1, -0.1, 1.0};
    zener_settings s;
    zener_settings_default(&s);
    s.method = zener_method_from_name(argv[1]);
    s.rtol = atof(argv[3]);
    s.atol = 1e-3 * s.rtol;
    s.max_steps = 1000000000L;
    zener_point out;
    const int rc = zener_solve(&p, &s, atof(argv[2]), NULL, &out, NULL);
    printf("X %.15g steps %ld status %s\n", out.X, out.steps, zener_status_name(rc));
    return rc == ZENER_OK ? 0 : 1;
}
