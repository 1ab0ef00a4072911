/* multishoot.h: multiple shooting for zener_continue (internal, see multishoot.c). */
#ifndef ZENER_MULTISHOOT_H
#define ZENER_MULTISHOOT_H

#include "continue.h"
#include "flow.h"

/* zener_continue's trace from u0 = (y0_0, y0_1 / Omega, y0_2 / Omega^2, ln Omega) with
 * s->segments segments (0: chosen along the branch), single being single shooting's
 * residual on the flow f (ZENER_DIM_SENSITIVITY), whose classify hook and stop_at_crossing
 * the multiple-shooting residual takes over.  v NULL: the first point at u0's Omega; else
 * (a branch switched onto, segments 0) leaving u0 along v as zener_trace_from.  Statuses
 * and output as zener_continue's; each branch point's segments set, its unknowns (if
 * kept) single shooting's. */
int zener_multishoot_continue(zener_flow *f, const zener_residual *single, const zener_params *p,
                              const zener_periodic_settings *s,
                              const zener_continuation_settings *cs, const double u0[4],
                              const double *v, zener_branch *branch, zener_progress *progress);

#endif
