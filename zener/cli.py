"""The ``zener`` command: frequency sweeps of the C engine from the shell."""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import time
import warnings

import numpy as np

from ._base import checks
from ._base.params import Params
from ._output import files
from ._output.files import Terminated
from ._solvers import binding, engine
from ._studies.explorer import DEFAULTS as EXPLORE_DEFAULTS

EXIT_USAGE = 2  # bad arguments or an unusable output path: nothing was done
EXIT_NO_MEMORY = 71  # EX_OSERR: out of memory (a MemoryError) after the checks
EXIT_IO = 74  # EX_IOERR: an output could not be written (disk full, I/O error)
EXIT_BUSY = 75  # EX_TEMPFAIL: the grid store is being written by another run
EXIT_INTERRUPTED = 130  # the shell's code for a process ended by SIGINT (128 + 2)
EXIT_TERMINATED = 143  # ... and by SIGTERM (128 + 15)

DESCRIPTION = """\
zener: the nonlinear Zener vibration isolator (a mass on a main spring with
cubic stiffness k(1 + gamma z^2), in parallel with a damper in series with a
second spring N k, under base motion x0 = X0 cos(Omega tau)).

Subcommands:
  sweep    integrate eq. 18 with GSL over a frequency grid and write a CSV
           of the steady-state transmissibility, one row per frequency
  figure   draw one of the paper's figures (2-18) to a PNG, PDF or SVG file
  figures  draw all of them into a directory
  grid     sweep the product of frequencies and parameter ranges, locally or
           on a Dask cluster, into a resumable Zarr store
  hb       trace the response curve by multi-harmonic balance through its
           folds, with stability, and write it as CSV
  design   design maps from the converged orbit beside single-harmonic
           balance: the jump-free band of damping, or the optimum damping,
           against the base amplitude or the nonlinearity, as CSV
  basin    basins of attraction over a plane of starts of one frequency,
           with the attractors and integrity measures, as CSV, netCDF or PNG
  escape   the smallest base amplitude X0 that throws the mass over its
           softening barrier, per frequency, from rest or at the worst
           forcing phase, as a bracket (CSV, netCDF or a figure)

Run 'zener SUBCOMMAND --help' for the options of each.  Benchmarks run from a
source checkout with 'make bench' (see bench/README.md there).

Output: every path is checked before any work starts (its directory must
exist and be writable; a file path must not be a directory; its name must fit
the file system, PC_NAME_MAX, usually 255 bytes, and for a grid store with
room for '.lock').  So is the memory a request needs (frequencies x
parameter sets), against half the physical memory.  Every file is
written to a temporary file beside it and renamed into place only once
complete, so an output is either complete or untouched, never truncated.

Exit status:
    0  done
    1  zener hb: the curve stopped before the end of the range (its status is
       printed; the CSV holds what was traced); zener design: some row failed
       (each is printed with its status; the CSV holds every row, with it)
    2  bad arguments, an unusable output path (a name too long for its file
       system included), a request beyond the memory bound, or a grid store
       that is not this grid's (nothing was computed or written)
   71  out of memory: the request fitted the memory bound checked before the
       work (half the physical memory; see the options named) but the memory
       ran out anyway
   74  an I/O error: an output could not be written (disk full, ...), or another
       file operation failed; the path and the reason are printed, the old
       file, if any, is kept and no partial file is left; zener grid keeps
       every finished task for a rerun to resume
   75  zener grid: the store is being written by another run (its pid is named)
  130  interrupted by Ctrl-C (SIGINT)
  143  stopped by SIGTERM
  On 130 and 143 the computation stops within a fraction of a second and no
  partial file is left behind; the message says which files, if any, were
  completed; zener grid keeps every finished task for a rerun to resume.
"""

SWEEP_EPILOG = f"""\
Output columns: Omega; X, Z = peak |x|/X0 and |z|/X0 over the window (on the
continuous solution); X_h1, beta_h1 = first-harmonic amplitude/X0 and phase of
x over the whole periods in the window; periods = forcing periods the window
holds; settling = relative change of the peak |x| between the window's halves;
t_settled = with --settle, the time a point needed to settle; steps = accepted
steps; status = ok, escaped (thrown over the softening barrier), max_steps,
failed, bad_input or cancelled; method = the stepper used (with --method auto,
the one chosen for that point); unsettled = 1 where the point is ok but
settling * max(1, X/Z) > {engine.UNSETTLED:g} with at least {engine.UNSETTLED_PERIODS:g} periods
in the window: the transient had not died out, X and Z are kept but may be off
the steady state (the summary counts them; try a longer --t-end, --settle 1e-8,
or the periodic orbit, zener.periodic.solve).  Amplitudes are nan where the
status is not ok.

Example (the paper's Fig. 18a grid):
  zener sweep --N 3 --xi0 0.1 --gamma -0.1 --X0 1 --omega 0.1:100:200 --log --out sweep.csv
"""


def parse_omega(text: str, log: bool, option: str = "--omega") -> np.ndarray:
    """``START:STOP:NUM`` (linear, or geometric with ``log``), or ``A,B,C``, or one value;
    NUM within the memory bound at a sweep point's bytes each (checked before the array is
    made: a range costs at least that much in every command)."""
    bad = f"{option} must be START:STOP:NUM or a comma-separated list, got {text!r}"
    if ":" not in text:
        try:
            return np.array([float(v) for v in text.split(",")])
        except ValueError:
            raise ValueError(bad) from None
    try:
        start, stop, count = text.split(":")
        low, high, num = float(start), float(stop), int(count)
    except ValueError:
        raise ValueError(bad) from None
    if num < 1:
        raise ValueError(bad)
    checks.memory(option, num, binding.SWEEP_POINT_BYTES, "values")
    try:
        return (np.geomspace if log else np.linspace)(low, high, num)
    except ValueError:
        raise ValueError(bad) from None


def add_isolator_options(s) -> None:
    """The parameters of one isolator, shared by ``zener sweep`` and ``zener hb``."""
    g = s.add_argument_group("isolator")
    g.add_argument("--N", type=float, required=True, help="secondary spring ratio k2/k (> 0)")
    g.add_argument("--xi0", type=float, required=True, help="damping ratio c/(2 m omega0) (> 0)")
    g.add_argument(
        "--gamma",
        type=float,
        default=0.0,
        help="cubic stiffness ratio k0/k; < 0 softening (default 0)",
    )
    g.add_argument("--X0", type=float, default=1.0, help="base amplitude (> 0, default 1)")


def add_integration_options(s) -> argparse._ArgumentGroup:
    """The integration settings shared by ``zener sweep`` and ``zener grid``; returns their
    group."""
    g = s.add_argument_group("integration (defaults: the paper's setup)")
    g.add_argument(
        "--t-end",
        type=float,
        default=engine.T_END,
        help="nondimensional end time (default %(default)s)",
    )
    g.add_argument(
        "--window",
        type=float,
        default=engine.WINDOW,
        help="fraction of t_end kept for the steady state (default %(default)s)",
    )
    g.add_argument(
        "--method",
        choices=engine.METHODS,
        default="rkf45",
        help="stepper, a row of the C core's table, or auto: the native dop853, or rodas5p "
        f"where the damper is stiff (N / (2 xi0) > {engine.AUTO_STIFFNESS:g} Omega); "
        "default %(default)s, the paper's",
    )
    g.add_argument(
        "--rtol", type=float, default=engine.RTOL, help="relative tolerance (default %(default)s)"
    )
    g.add_argument(
        "--atol",
        type=float,
        default=engine.ATOL,
        help="absolute tolerance, units of X0 (default %(default)s)",
    )
    g.add_argument(
        "--max-steps",
        type=int,
        default=engine.MAX_STEPS,
        help="step budget per point (default %(default)s)",
    )
    g.add_argument(
        "--coordinates",
        choices=tuple(engine.COORDINATES),
        default="absolute",
        help="integrator state: (x,x',x'') or eq. 18's (z,z',z'') (default %(default)s)",
    )
    g.add_argument(
        "--settle",
        type=float,
        default=None,
        metavar="TOL",
        help="stop each point once its estimated distance from the steady state "
        "is below TOL (default: the fixed window)",
    )
    return g


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="zener", description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"zener {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND")
    sub.required = True

    s = sub.add_parser(
        "sweep",
        help="integrate eq. 18 over a frequency grid, write a CSV",
        description="Integrate eq. 18 of the paper from rest with the C engine at every "
        "frequency of a grid, in parallel threads, and write the "
        "steady-state response as CSV.",
        epilog=SWEEP_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_isolator_options(s)
    g = s.add_argument_group("grid and output")
    g.add_argument(
        "--omega", required=True, help="frequency ratios: START:STOP:NUM or a comma-separated list"
    )
    g.add_argument("--log", action="store_true", help="space START:STOP:NUM geometrically")
    g.add_argument(
        "--out",
        required=True,
        help="CSV file to write; checked before the sweep, written only once "
        "complete (its directory must exist)",
    )
    g = add_integration_options(s)
    g.add_argument(
        "--direction",
        choices=("up", "down"),
        default=None,
        help="slow sweep: each frequency starts from the previous one's end state "
        "(shows hysteresis); default: every frequency from rest, in parallel",
    )
    g.add_argument("--threads", type=int, default=None, help="worker threads (default: all cores)")
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(run=run_sweep)
    add_figure_parsers(sub)
    add_grid_parser(sub)
    add_hb_parser(sub)
    add_periodic_parser(sub)
    add_design_parser(sub)
    add_basin_parser(sub)
    add_escape_parser(sub)
    add_explore_parser(sub)
    return parser


def run_sweep(args) -> int:
    p = Params(N=args.N, xi0=args.xi0, gamma=args.gamma, X0=args.X0)
    Omega = parse_omega(args.omega, args.log)
    out = files.check_file("--out", args.out)
    r = engine.sweep(
        Omega,
        p,
        t_end=args.t_end,
        window=args.window,
        method=args.method,
        rtol=args.rtol,
        atol=args.atol,
        max_steps=args.max_steps,
        coordinates=args.coordinates,
        direction=args.direction,
        settle=args.settle,
        threads=args.threads,
        progress=not args.no_progress,
    )
    write_csv(args, r, out)
    print(r.summary())
    bad = ~r.ok
    if bad.any():
        listed = ", ".join(f"{w:.4g} ({s})" for w, s in zip(r.Omega[bad][:10], r.status[bad][:10]))
        more = f" and {bad.sum() - 10} more" if bad.sum() > 10 else ""
        print(f"not ok at Omega = {listed}{more}")
    loose = r.unsettled
    if loose.any():
        listed = ", ".join(f"{w:.4g}" for w in r.Omega[loose][:10])
        more = f" and {loose.sum() - 10} more" if loose.sum() > 10 else ""
        print(f"unsettled at Omega = {listed}{more}")
    print(f"wrote {args.out}")
    return 0


# ---------------------------------------------------------------- zener hb

HB_EPILOG = """\
By default every branch in the range (zener.hb.branches: started from each root
of the single-harmonic cubic and from the sweeps, deduplicated, and the
asymmetric pair born at each pitchfork with its mirror image, in the full
basis, and the period-2 branch born at each period doubling, in harmonics of
Omega/2 if --H <= 15), one row per point with the branch id in a first column,
branch; --one-branch (implied by --branch and by --H auto) traces the one curve
from the low end instead (zener.hb.continuation), without that column.
Output columns: [branch;] Omega; X, Z = peak |x|/X0 and |z|/X0 of the balanced
orbit over a period (two on a period-2 branch); X_h1 = first-harmonic
amplitude of x/X0; stable = 1 when
every Floquet multiplier has |mu| < 1; mu_abs, mu_re, mu_im = the largest
multiplier; s = arclength along the curve; dOmega_ds = its slope (changes sign
at each fold); iterations, residual = the corrector's.  The folds (jump
frequencies) are '#' comment lines before the header ('# branch K: fold at ...'
for a set, with each branch's origin and the special points two branches share),
and are printed; a fold whose multiplier is far from +1 (more than 1e-6) is
marked suspect: the balance is not converged there, raise --H.  A curve that
stopped before the end of the range (or a set that reached its bound on
branches) prints its status and what it means, and the command exits 1.

Examples (the paper's Fig. 18a, one branch with both folds, nine harmonics; a
hardening isolator whose low orbit above Omega = 1.4 is a detached branch):
  zener hb --N 3 --xi0 0.1 --gamma -0.1 --omega 0.1:100 --H 9 --out curve.csv
  zener hb --N 3 --xi0 0.1 --gamma 0.05 --omega 0.2:20 --out branches.csv
"""


def parse_harmonics(text: str):
    """``--H``: a positive odd or any integer, or ``auto``."""
    if text == "auto":
        return text
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"an integer or 'auto', got {text!r}") from None


def add_hb_parser(sub) -> None:
    from ._solvers import harmonic_balance

    s = sub.add_parser(
        "hb",
        help="trace every branch of the response by multi-harmonic balance, write a CSV",
        description="Trace every branch of periodic orbits of eq. 18 in the range by "
        "multi-harmonic balance (zener.hb.branches; or one curve, zener.hb.continuation) "
        "through its folds, with the Floquet multipliers of every point, "
        "and write them as CSV.",
        epilog=HB_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_isolator_options(s)
    g = s.add_argument_group("curve and output")
    g.add_argument(
        "--omega",
        default="0.1:100",
        metavar="LOW:HIGH",
        help="frequency range to trace (default %(default)s)",
    )
    g.add_argument(
        "--H",
        type=parse_harmonics,
        default=harmonic_balance.H,
        help="highest harmonic, or 'auto' (raise H until the curve stops "
        "changing; default %(default)s)",
    )
    g.add_argument(
        "--full-basis",
        action="store_true",
        help="the constant and every harmonic (default: the odd ones)",
    )
    g.add_argument(
        "--one-branch",
        action="store_true",
        help="trace one curve from the low end (default: every branch in the range)",
    )
    g.add_argument(
        "--branch",
        choices=("lower", "middle", "upper"),
        default=None,
        help="single-harmonic branch to start the one curve from at the low end "
        "(implies --one-branch; default lower)",
    )
    g.add_argument(
        "--out",
        required=True,
        help="CSV file to write; checked before the work, written only once "
        "complete (its directory must exist)",
    )
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(run=run_hb)


def run_hb(args) -> int:
    from ._solvers import harmonic_balance

    p = Params(N=args.N, xi0=args.xi0, gamma=args.gamma, X0=args.X0)
    Omega_range = parse_bounds(args.omega)
    out = files.check_file("--out", args.out)
    if not (args.one_branch or args.branch is not None or args.H == "auto"):
        return _run_hb_branches(args, p, Omega_range, out)
    start = time.perf_counter()
    with warnings.catch_warnings():  # the suspect folds are marked below
        warnings.filterwarnings("ignore", message=harmonic_balance.SUSPECT_WARNING)
        b = harmonic_balance.continuation(
            p,
            Omega_range,
            H=args.H,
            branch=args.branch or "lower",
            full_basis=args.full_basis,
            progress=not args.no_progress,
        )
    wall = time.perf_counter() - start
    b.to_csv(out)
    wrote(args, out)
    auto = b.settings.get("auto")
    chosen = f" (auto: estimate {auto['estimate']:.2g}, tried {auto['H_tried']})" if auto else ""
    print(f"H = {b.settings['H']}{chosen}: {len(b.Omega)} points, status {b.status}, {wall:.3g} s")
    f = b.folds
    for w, x, mu, bad in zip(f.Omega, f.X, f.mu, f.suspect):
        note = "  (suspect: mu far from +1, raise --H)" if bad else ""
        print(f"fold at Omega = {w:.8f}  X = {x:.6f}  mu = {mu.real:.6f}{note}")
    if b.status != "ok":  # a curve not traced to the end says nothing of the folds beyond
        print(f"{b.status}: {engine.STATUS_MESSAGES[b.status]}")
    elif not len(f.Omega):
        print("no folds: the response does not jump")
    print(f"wrote {args.out}")
    return 0 if b.status == "ok" else 1


def parse_bounds(text: str) -> tuple:
    """``--omega LOW:HIGH`` as two floats (checked further by the solver)."""
    try:
        Omega_range = tuple(float(v) for v in text.split(":"))
    except ValueError:
        Omega_range = ()
    if len(Omega_range) != 2:
        raise ValueError(f"--omega must be LOW:HIGH, got {text!r}")
    return Omega_range


def _run_hb_branches(args, p, Omega_range, out) -> int:
    """``zener hb`` without --one-branch: every branch (zener.hb.branches) to one CSV."""
    from ._solvers import harmonic_balance

    with warnings.catch_warnings():  # the suspect folds are marked below
        warnings.filterwarnings("ignore", message=harmonic_balance.SUSPECT_WARNING)
        bs = harmonic_balance.branches(
            p, Omega_range, H=args.H, full_basis=args.full_basis, progress=not args.no_progress
        )
    return _report_branch_set(args, bs, out, "raise --H")


def _report_branch_set(args, bs, out, remedy: str) -> int:
    """Write a BranchSet, print its summary and every special point; the exit code."""
    from ._solvers import branch_set

    bs.to_csv(out)
    wrote(args, out)
    print(bs.summary())
    sp = bs.special
    for kind, k, w, x, mu, bad in zip(sp.kind, sp.branch, sp.Omega, sp.X, sp.mu, sp.suspect):
        note = f"  (suspect: mu far from +1, {remedy})" if bad else ""
        print(f"{kind} at Omega = {w:.8f}  X = {x:.6f}  mu = {mu.real:.6f}  (branch {k}){note}")
    f = bs.folds
    failed = {b.status for b in bs if b.status != "ok"}
    if not len(bs):  # why no start converged
        failed |= set(bs.settings["start_statuses"]) - {"ok", "no_branch"}
    for status in sorted(failed):
        print(f"{status}: {engine.STATUS_MESSAGES[status]}")
    if bs.status != "ok":
        print(f"{bs.status}: {branch_set.SET_STATUS_MESSAGES[bs.status]}")
    elif not failed and not len(f.Omega):
        print("no folds: the response does not jump")
    print(f"wrote {args.out}")
    return 0 if bs.status == "ok" and not failed else 1


# ---------------------------------------------------------------- zener periodic

PERIODIC_EPILOG = """\
Every branch of periodic orbits in the range by shooting (zener.periodic.branches:
started from each root of the single-harmonic cubic and from the sweeps,
deduplicated), and to --switch-depth the branches born at their special points
(zener.periodic.switch): at a symmetry-breaking pitchfork the asymmetric pair and
its mirror image (depth 1, the default), at their period doublings the period-2
branches (depth 2; their X, Z are the peaks over two periods).  One row per point
with its branch id; the columns as zener hb's, and segments (the shooting
segments of the point).  Each branch's origin, every special point (fold,
pitchfork, period_doubling, neimark_sacker, branch_point: its Omega, peaks and
critical multiplier) and where two branches meet are '#' comment lines before
the header, and the special points are printed.  A branch that stopped before
the end of the range, or a set that reached its bound on branches, prints its
status and what it means, and the command exits 1.

Example (X0 = 1.5: the symmetric branch, its two pitchforks, the asymmetric pair
between them and its period doublings, and the period-2 branch):
  zener periodic --N 3 --xi0 0.1 --gamma -0.1 --X0 1.5 --omega 0.2:5 \\
      --switch-depth 2 --out branches.csv
"""


def add_periodic_parser(sub) -> None:
    from ._solvers import branch_set

    s = sub.add_parser(
        "periodic",
        help="every branch of periodic orbits by shooting, with the branches born at "
        "pitchforks and period doublings, as CSV",
        description="Trace every branch of periodic orbits of eq. 18 in the range by "
        "shooting (zener.periodic.branches), through folds, pitchforks and period "
        "doublings, switching onto the branches born there, with the Floquet "
        "multipliers of every point, and write them as CSV.",
        epilog=PERIODIC_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_isolator_options(s)
    g = s.add_argument_group("branches and output")
    g.add_argument(
        "--omega",
        default="0.1:100",
        metavar="LOW:HIGH",
        help="frequency range (default %(default)s)",
    )
    g.add_argument(
        "--switch-depth",
        type=int,
        default=branch_set.SWITCH_DEPTH,
        help="depth of the tree of switched branches: 0 none, 1 the asymmetric pairs, "
        "2 their period-2 branches too (default %(default)s)",
    )
    g.add_argument(
        "--out",
        required=True,
        help="CSV file to write; checked before the work, written only once "
        "complete (its directory must exist)",
    )
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(run=run_periodic)


def run_periodic(args) -> int:
    from ._solvers import shooting

    p = Params(N=args.N, xi0=args.xi0, gamma=args.gamma, X0=args.X0)
    Omega_range = parse_bounds(args.omega)
    out = files.check_file("--out", args.out)
    bs = shooting.branches(
        p, Omega_range, switch_depth=args.switch_depth, progress=not args.no_progress
    )
    return _report_branch_set(args, bs, out, "integrate more tightly")


# ---------------------------------------------------------------- zener basin

BASIN_FORMATS = (".csv", ".nc", ".png", ".pdf", ".svg")  # by extension: table, Dataset, figure
BASIN_RANGES = ("--x-range", "--v-range")  # negative values may follow them directly

BASIN_EPILOG = """\
The plane of starts: --plane x,v (default) is the mass's displacement and
velocity relative to the base, z/X0 and z'/X0 (z' = dz/dtau), with the second
spring unstretched (eq. 11 gives z''): x = v = 0 at phase 0 is the engine's
rest start; --plane x_abs,v_abs the absolute ones.  Every grid point is
integrated until it escapes or its stroboscopic map recurs (period k <= 8,
1e-6, three periods in a row), at most --max-periods forcing periods.

Output by the extension of --out: .csv one row per start (x, v, label,
t_escape, t_settled, period; the attractors' table and the settings as '#'
comments), .nc the xarray Dataset (zener.basins.basin), .png/.pdf/.svg the
basin figure.  label: the attractor's index (printed, ascending in peak X),
-1 escaped, -2 unsettled (no recurrence within the budget), -3 failed, -4
cancelled.  The attractors, the safe area (GIM), each attractor's local
integrity measure (LIM) and the integrity factor (IF) are printed; the radii
are in the plane scaled to [-1, 1] x [-1, 1] (zener.basins.integrity).

Example (Fig. 18 (a) at Omega = 0.8, where the rest start escapes):
  zener basin --N 3 --xi0 0.1 --gamma -0.1 --X0 1 --omega 0.8 --resolution 101 --out basin.png
"""


def parse_pair(option: str, text: str, kind=float) -> tuple:
    """``LOW:HIGH`` (or ``NX:NV``, ``N`` for both with ``kind=int``) as a pair."""
    parts = text.split(":")
    if kind is int and len(parts) == 1:
        parts = parts * 2
    try:
        pair = tuple(kind(v) for v in parts)
    except ValueError:
        pair = ()
    if len(pair) != 2:
        form = "N or NX:NV (integers)" if kind is int else "LOW:HIGH"
        raise ValueError(f"{option} must be {form}, got {text!r}")
    return pair


def add_basin_parser(sub) -> None:
    from ._studies import basins

    s = sub.add_parser(
        "basin",
        help="basins of attraction over a plane of starts, with integrity measures",
        description="Classify a grid of starts of one (Omega, p) by the attractor each "
        "settles onto, or escape (zener.basins.basin), and print the attractors and "
        "the integrity measures; write the basin as CSV, netCDF or a figure.",
        epilog=BASIN_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_isolator_options(s)
    g = s.add_argument_group("plane and output")
    g.add_argument("--omega", type=float, required=True, help="frequency ratio (> 0)")
    lo, hi = basins.DEFAULT_RANGE
    g.add_argument(
        "--x-range",
        default=f"{lo:g}:{hi:g}",
        metavar="LOW:HIGH",
        help="displacement range, units of X0 (default %(default)s)",
    )
    g.add_argument(
        "--v-range",
        default=f"{lo:g}:{hi:g}",
        metavar="LOW:HIGH",
        help="velocity range, units of X0 (default %(default)s)",
    )
    g.add_argument(
        "--resolution",
        default="101",
        metavar="N|NX:NV",
        help=f"grid points per axis, 2 to {basins.MAX_RESOLUTION} (default %(default)s)",
    )
    g.add_argument(
        "--phase", type=float, default=0.0, help="forcing phase of the starts, radians (default 0)"
    )
    g.add_argument(
        "--plane",
        choices=[",".join(k) for k in basins.PLANES],
        default="x,v",
        help="the plane's axes (default %(default)s)",
    )
    g.add_argument(
        "--max-periods",
        type=int,
        default=basins.MAX_PERIODS,
        help="forcing periods per start before it is unsettled (default %(default)s)",
    )
    g.add_argument(
        "--out",
        required=True,
        help="output file: .csv, .nc or .png/.pdf/.svg; checked before the work, written "
        "only once complete (its directory must exist)",
    )
    g.add_argument("--threads", type=int, default=None, help="worker threads (default: all cores)")
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(run=run_basin)


def format_integrity(m) -> str:
    """The integrity measures of a basin, as text."""
    lim = ", ".join(f"{k}: {v:.4g}" for k, v in enumerate(m.lim)) or "none"
    return (
        f"safe area (GIM) {m.gim:.4g} of the plane; integrity factor {m.integrity_factor:.4g} "
        f"at {m.integrity_centre}; LIM {lim} (plane scaled to [-1, 1]^2, cell {m.cell:.3g})"
    )


def run_basin(args) -> int:
    from ._plot.backend import pyplot
    from ._studies import basins

    p = Params(N=args.N, xi0=args.xi0, gamma=args.gamma, X0=args.X0)
    out = files.check_file("--out", args.out, BASIN_FORMATS)
    ds = basins.basin(
        args.omega,
        p,
        parse_pair("--x-range", args.x_range),
        parse_pair("--v-range", args.v_range),
        parse_pair("--resolution", args.resolution, int),
        args.phase,
        tuple(args.plane.split(",")),
        max_periods=args.max_periods,
        threads=args.threads,
        progress=not args.no_progress,
    )
    ext = os.path.splitext(out)[1].lower()
    if ext == ".csv":
        basins.to_csv(ds, out)
    elif ext == ".nc":
        basins.to_netcdf(ds, out)
    else:
        from ._plot.basins import figbasin

        plt = pyplot()
        fig = figbasin(data=ds)
        try:
            with files.atomic_path(out, "--out", FIGURE_FORMATS) as tmp:
                fig.savefig(tmp, dpi=FIGURE_DPI, format=ext[1:])
        finally:
            plt.close(fig)
    wrote(args, out)
    X = np.atleast_1d(ds.attrs["attractor_X"])
    for k, (per, x, n) in enumerate(
        zip(
            np.atleast_1d(ds.attrs["attractor_period"]),
            X,
            np.atleast_1d(ds.attrs["attractor_count"]),
        )
    ):
        print(f"attractor {k}: period {per}, X/X0 = {x:.6g}, {n} starts")
    print(
        ", ".join(f"{ds.attrs[f'n_{name}']} {name}" for name in basins.LABELS)
        + f" of {ds['label'].size} starts"
    )
    print(format_integrity(basins.integrity(ds)))
    print(f"wrote {args.out}")
    return 0


# ---------------------------------------------------------------- zener design

DESIGN_EPILOG = """\
Maps (one of --X0 and --gamma a list or START:STOP:NUM, the other one value):
  jumps    the ends of the jump-free band of xi0: columns xi0_low_exact,
           xi0_low_single (below: jumps near the first resonance),
           xi0_high_exact, xi0_high_single (above: jumps near sqrt(N+1))
  optimum  the optimum damping for the peak of Z and of X: columns
           xi0_Z_exact, xi0_Z_single, xi0_Z_paper (eq. 48), peak_Z_exact,
           peak_Z_single, and the same for X (xi0_X_paper: eq. 8, linear)
exact: the balance with --H harmonics (the cusps of its fold curves; the saddle
of its peak map; --H at most 62 for jumps, 64 for optimum); single:
single-harmonic balance (closed form; H = 1).  NaN: none (the single-harmonic
side has none either), or the row failed.  status (the last column): ok, or
what stopped the search at that value: no_cusp (the fold curves traced left
their range without one), no_optimum (the optimum lies at a jump, which this
does not handle), or the status of the solver that failed there; each failed
row is printed with its status's sentence.

Exit status: 0 every row ok; 1 some row failed (the CSV holds every row, with
its status); 2 bad arguments or values (nothing was computed or written).

Examples:
  zener design jumps --N 3 --gamma -0.1 --X0 0.2:3:15 --log --out jumps.csv
  zener design optimum --N 3 --X0 1 --gamma -0.3:0.2:21 --out optimum.csv
"""


def add_design_parser(sub) -> None:
    from ._solvers import harmonic_balance

    s = sub.add_parser(
        "design",
        help="design maps (jump-free band, optimum damping), exact and single-harmonic, as CSV",
        description="Design maps of the isolator (zener.design.jump_map, "
        "optimum_map): each quantity from the multi-harmonic "
        "balance, which converges to the exact orbit, beside "
        "single-harmonic balance, against X0 or gamma.",
        epilog=DESIGN_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    s.add_argument("map", choices=("jumps", "optimum"), help="which map")
    g = s.add_argument_group("isolator")
    g.add_argument("--N", type=float, required=True, help="secondary spring ratio k2/k (> 0)")
    g.add_argument(
        "--gamma",
        default="-0.1",
        metavar="VALUES",
        help="cubic stiffness ratio: one value, A,B,C or START:STOP:NUM (default %(default)s)",
    )
    g.add_argument(
        "--X0",
        default="1",
        metavar="VALUES",
        help="base amplitude: one value, A,B,C or START:STOP:NUM (default 1)",
    )
    g.add_argument("--log", action="store_true", help="space START:STOP:NUM geometrically")
    g = s.add_argument_group("balance and output")
    g.add_argument(
        "--H",
        type=int,
        default=harmonic_balance.H,
        help="highest harmonic of the exact side (default %(default)s)",
    )
    g.add_argument(
        "--out",
        required=True,
        help="CSV file to write; checked before the work, written only once "
        "complete (its directory must exist)",
    )
    s.set_defaults(run=run_design)


def run_design(args) -> int:
    from ._studies import design

    values = {
        name: parse_omega(getattr(args, name), args.log, f"--{name}") for name in ("X0", "gamma")
    }
    scanned = [name for name, v in values.items() if len(v) > 1]
    if len(scanned) != 1:
        raise ValueError(
            f"exactly one of --X0 and --gamma must hold several values, got "
            f"--X0 {args.X0!r} --gamma {args.gamma!r}"
        )
    over = scanned[0]
    fixed = {name: float(v[0]) for name, v in values.items() if name != over}
    p = Params(N=args.N, xi0=0.1, **fixed, **{over: float(values[over][0])})
    out = files.check_file("--out", args.out)
    run = design.jump_map if args.map == "jumps" else design.optimum_map
    m = run(p, over, values[over], args.H)
    m.to_csv(out)
    wrote(args, out)
    names = list(m.columns)
    print(f"{over:>10} " + " ".join(f"{n:>16}" for n in names) + "  status")
    for i, v in enumerate(m.values):
        print(
            f"{v:10.4g} " + " ".join(f"{m.columns[n][i]:16.6g}" for n in names) + f"  {m.status[i]}"
        )
    for line in m.advice():
        print(line)
    failed = int(np.count_nonzero(~m.ok))
    print(
        f"{len(m.values)} values in {m.wall_time:.3g} s"
        + (f", {failed} failed" if failed else "")
        + f"; wrote {args.out}"
    )
    return 1 if failed else 0


# ---------------------------------------------------------------- zener figure / figures

FIGURE_FORMATS = (".png", ".pdf", ".svg")
FIGURE_DPI = 150


def figure_name(text: str):
    """A figure number as an int, a named figure (EXTRA_FIGURES) as itself."""
    return int(text) if text.isdigit() else text


def add_figure_parsers(sub) -> None:
    """The ``zener figure N`` and ``zener figures`` subcommands."""
    from ._plot.figures import EXTRA_FIGURES, FIGURES

    numbers = f"{min(FIGURES)}-{max(FIGURES)}"
    extras = ", ".join(EXTRA_FIGURES)
    s = sub.add_parser(
        "figure",
        help=f"draw figure N ({numbers}, {extras}) of the paper",
        description=f"Draw figure N ({numbers}) of the paper with the parameters "
        "of its caption. Fig. 18 runs the C engine (two 200-point "
        "sweeps, a few seconds) and prints how it agrees with HBM "
        "by frequency band.  'hb': multi-harmonic balance "
        "converging to the exact orbit in Fig. 18 (a)'s jump "
        "region (zener.figures.fighb); 'design': the jump-free band "
        "of damping and the optimum damping from the exact orbit "
        "beside single-harmonic balance (zener.figures.figdesign, "
        "about 5 s).",
    )
    s.add_argument(
        "number",
        type=figure_name,
        choices=sorted(FIGURES) + list(EXTRA_FIGURES),
        metavar="N",
        help=f"figure number, {numbers}, or {extras}",
    )
    s.add_argument(
        "--out",
        required=True,
        help="output file; format from the extension (.png, .pdf, .svg); its directory must exist",
    )
    s.add_argument(
        "--csv",
        metavar="PREFIX",
        default=None,
        help="Fig. 18 only: also write each panel's engine sweep to "
        "PREFIX_gammaG.csv, G each panel's gamma (the columns of "
        "'zener sweep'); the paths are checked before the work starts",
    )
    s.add_argument(
        "--exact",
        action="store_true",
        help="Fig. 18 only: add the exact periodic solution (shooting and "
        "continuation, unstable part dashed, folds marked) and the up/down "
        "hysteresis sweeps, and print the fold frequencies by each method",
    )
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(run=run_figure)
    s = sub.add_parser(
        "figures",
        help="draw all the figures into a directory",
        description=f"Draw figures {numbers} of the paper and {extras} into "
        "DIR as figN.FORMAT, with the time each took.",
    )
    s.add_argument(
        "--outdir", required=True, help="directory (created if missing; its parent must exist)"
    )
    s.add_argument(
        "--format",
        choices=[f[1:] for f in FIGURE_FORMATS],
        default="png",
        help="file format (default %(default)s)",
    )
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(run=run_figures)


def wrote(args, path) -> None:
    """Record a completed output file (for the message if the run is then interrupted)."""
    args.written.append(os.fspath(path))


def write_csv(args, result, path) -> None:
    """A sweep's CSV, written atomically (:meth:`zener.SweepResult.to_csv`), then recorded."""
    result.to_csv(path)
    wrote(args, path)


def fig18_csv_paths(prefix: str) -> list:
    """The CSV files ``--csv PREFIX`` of Fig. 18 writes, one per panel, in panel order."""
    from ._studies.compare import FIG18_PARAMS

    return [f"{prefix}_gamma{p.gamma:g}.csv" for p in FIG18_PARAMS]


def _draw(
    args, number: int | str, out: str, progress: bool, exact: bool = False, csv_paths=None
) -> None:
    """Draw one figure to ``out`` (written atomically); Fig. 18 reports agreement and,
    with ``csv_paths`` (checked ones, one per panel), writes its sweeps."""
    from ._plot import figures
    from ._plot.backend import pyplot
    from ._studies import compare

    plt = pyplot()
    if number == 18:
        data = [compare.fig18_data(p, progress=progress, exact=exact) for p in compare.FIG18_PARAMS]
        fig = figures.fig18(data=data)
        for i, d in enumerate(data):
            print(format_agreement(d))
            if exact:
                print(format_folds(d))
            if csv_paths is not None:
                write_csv(args, d.sweep, csv_paths[i])
                print(f"  wrote {csv_paths[i]}")
    else:
        fig = figures.figure(number)
    try:
        with files.atomic_path(out, "--out", FIGURE_FORMATS) as tmp:
            fig.savefig(tmp, dpi=FIGURE_DPI, format=os.path.splitext(out)[1][1:].lower())
    finally:
        plt.close(fig)
    wrote(args, out)


def format_agreement(data) -> str:
    """Fig. 18 panel: engine against HBM by frequency band, as text."""
    from ._studies.compare import fig18_agreement

    r, p = data.sweep, data.params
    lines = [
        f"Fig. 18, gamma = {p.gamma:g}: {r.summary()}",
        "  |X_rkf45 / X_HBM - 1| where HBM is single-valued:",
    ]
    for row in fig18_agreement(data):
        lo, hi = row["band"]
        lines.append(
            f"    Omega {lo:g}-{hi:g}: n = {row['n']}, median {row['median']:.2e}, "
            f"worst {row['worst']:.2e} at Omega = {row['Omega_worst']:.4g}"
        )
    return "\n".join(lines)


def format_folds(data) -> str:
    """Extended Fig. 18 panel: jump frequencies by shooting, HBM and the up/down sweeps."""
    from ._analytic import single_harmonic
    from ._studies.compare import hysteresis_range

    W = data.sweep.Omega
    exact = ", ".join(f"{w:.6g}" for w in data.exact.folds.Omega) or "none"
    hb = (
        ", ".join(f"{w:.6g}" for w in single_harmonic.folds(data.params, (W.min(), W.max()))[0])
        or "none"
    )
    apart = hysteresis_range(data)
    sweeps = (
        (
            f"up and down differ on Omega {apart.min():.4g}-{apart.max():.4g} "
            f"({apart.size} grid points)"
        )
        if apart.size
        else "up and down agree everywhere"
    )
    return (
        f"  folds: shooting {exact}; HBM {hb}; sweeps: {sweeps}; "
        f"up: {data.up.summary()}; down: {data.down.summary()}"
    )


def run_figure(args) -> int:
    for flag, value in (("--exact", args.exact), ("--csv", args.csv)):
        if value and args.number != 18:
            raise ValueError(f"{flag} is for figure 18 only, got figure {args.number}")
    out = files.check_file("--out", args.out, FIGURE_FORMATS)
    csv_paths = None
    if args.csv is not None:
        csv_paths = fig18_csv_paths(args.csv)
        if out in [files.check_file("--csv", path) for path in csv_paths]:
            raise ValueError(f"--csv {args.csv!r} would overwrite the figure {args.out!r}")
    _draw(
        args,
        args.number,
        args.out,
        progress=not args.no_progress,
        exact=args.exact,
        csv_paths=csv_paths,
    )
    print(f"wrote {args.out}")
    return 0


def run_figures(args) -> int:
    import time

    from ._plot.figures import EXTRA_FIGURES, FIGURES

    outdir = files.check_directory("--outdir", args.outdir)
    outs = {
        n: os.path.join(args.outdir, f"fig{n}.{args.format}")
        for n in sorted(FIGURES) + list(EXTRA_FIGURES)
    }
    for out in outs.values():
        if os.path.isdir(out):
            raise ValueError(f"--outdir: {out!r} is a directory, not a file")
    os.makedirs(outdir, exist_ok=True)  # its parent exists: check_directory made sure
    total = time.perf_counter()
    for n, out in outs.items():
        start = time.perf_counter()
        _draw(args, n, out, progress=not args.no_progress)
        print(f"wrote {out} ({time.perf_counter() - start:.1f} s)")
    print(f"{len(outs)} figures in {time.perf_counter() - total:.1f} s")
    return 0


# ---------------------------------------------------------------- zener escape

ESCAPE_FORMATS = (".csv", ".nc") + FIGURE_FORMATS

ESCAPE_EPILOG = """\
The threshold is a bracket: bounded (from rest: zener.sweep's status ok) at
X0_lo, escaped at X0_hi, found by a log-spaced scan of --scan values over
--X0-range and a bisection of the scan's first bounded-to-escaped step to
--tol (X0_hi / X0_lo - 1).  The escaping set need not be an interval in X0:
alternations counts the changes between bounded and escaped along the scan,
interval = 0 where there is more than one.  X0 is given to the digits the
bracket supports.  Status: ok, above_range (no escape up to the range's top),
below_range (escaped at its bottom already), no_barrier (gamma >= 0: nothing
escapes, nothing is integrated), failed, cancelled.  Beside it: X0_hbm, the X0
at which the single-harmonic balance's largest |z| reaches the barrier
1/sqrt(-gamma); Z_hbm, Z_hb, the largest |z| of the single- and multi-harmonic
balance at X0_lo.  --phase worst: the worst of 16 forcing phases (rest-plane
start x = v = 0 at each); slower.

Output by extension: .csv (one row per frequency), .nc (netCDF, needs xarray),
.png/.pdf/.svg (the threshold curve beside the balance and the barrier).

Example (Fig. 18 (a)'s isolator):
  zener escape --N 3 --xi0 0.1 --gamma -0.1 --omega 0.5:1.5:41 --X0-range 0.3,3 --out escape.csv
"""


def add_escape_parser(sub) -> None:
    from ._studies import escape

    s = sub.add_parser(
        "escape",
        help="the escape threshold in X0 per frequency, as a bracket",
        description="The smallest base amplitude X0 at which the motion escapes over the "
        "softening barrier, per frequency: from the engine's rest start, or in the worst "
        "case over the forcing phase.",
        epilog=ESCAPE_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    g = s.add_argument_group("isolator (X0 is what is sought)")
    g.add_argument("--N", type=float, required=True, help="secondary spring ratio k2/k (> 0)")
    g.add_argument("--xi0", type=float, required=True, help="damping ratio (> 0)")
    g.add_argument(
        "--gamma", type=float, required=True, help="cubic stiffness ratio; < 0 softening"
    )
    g = s.add_argument_group("search and output")
    g.add_argument(
        "--omega", required=True, help="frequency ratios: START:STOP:NUM or a comma-separated list"
    )
    g.add_argument("--log", action="store_true", help="space START:STOP:NUM geometrically")
    g.add_argument(
        "--X0-range",
        default=",".join(f"{v:g}" for v in escape.X0_RANGE),
        metavar="LO,HI",
        help="search range of X0 (default %(default)s)",
    )
    g.add_argument(
        "--scan",
        type=int,
        default=escape.SCAN,
        help="X0 values of the first, log-spaced scan (default %(default)s)",
    )
    g.add_argument(
        "--tol",
        type=float,
        default=escape.TOL,
        help="relative bracket width X0_hi / X0_lo - 1 (default %(default)s)",
    )
    g.add_argument(
        "--phase",
        default="rest",
        metavar="rest|worst|COUNT",
        help="rest: from the engine's rest start (default); worst: the worst of "
        f"{escape.PHASES} forcing phases; COUNT: of that many",
    )
    g.add_argument(
        "--out",
        required=True,
        help="output: .csv, .nc (netCDF) or .png/.pdf/.svg (the figure); checked first",
    )
    g.add_argument("--t-end", type=float, default=engine.T_END, help="from rest: end time")
    g.add_argument("--threads", type=int, default=None, help="worker threads (default: all cores)")
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(run=run_escape)


def _escape_phase(text: str):
    if text == "rest":
        return None
    if text == "worst":
        return "worst"
    try:
        return int(text)
    except ValueError:
        raise ValueError(
            f"--phase must be rest, worst or a count of phases, got {text!r}"
        ) from None


def _x0_range(text: str) -> tuple:
    try:
        lo, hi = (float(v) for v in text.split(","))
    except ValueError:
        raise ValueError(f"--X0-range must be LO,HI (two numbers), got {text!r}") from None
    return lo, hi


def run_escape(args) -> int:
    from ._studies import escape

    p = Params(N=args.N, xi0=args.xi0, gamma=args.gamma, X0=1.0)
    Omega = parse_omega(args.omega, args.log)
    out = files.check_file("--out", args.out, ESCAPE_FORMATS)
    kind = os.path.splitext(out)[1].lower()
    phase = _escape_phase(args.phase)
    options = dict(
        scan=args.scan, tol=args.tol, threads=args.threads, progress=not args.no_progress
    )
    X0_range = _x0_range(args.X0_range)
    rest_settings = dict(t_end=args.t_end)
    if phase is None or kind in FIGURE_FORMATS:
        rest = escape.threshold(Omega, p, X0_range, **options, **rest_settings)
    worst = None if phase is None else escape.threshold(Omega, p, X0_range, phase=phase, **options)
    r = rest if worst is None else worst
    if kind == ".csv":
        r.to_csv(out)
    elif kind == ".nc":
        from ._output.tables import netcdf_attributes

        ds = r.to_xarray()
        ds.attrs = netcdf_attributes(ds.attrs)
        with files.atomic_path(out, "--out", (".nc",)) as tmp:
            ds.to_netcdf(tmp)
    else:
        from ._plot.backend import pyplot
        from ._plot.escape_curves import figescape

        fig = figescape(results=(rest, worst))
        try:
            with files.atomic_path(out, "--out", FIGURE_FORMATS) as tmp:
                fig.savefig(tmp, dpi=FIGURE_DPI, format=kind[1:])
        finally:
            pyplot().close(fig)
    wrote(args, out)
    print(r.table())
    counts = {s: int(np.count_nonzero(r.status == s)) for s in escape.STATUSES}
    summary = ", ".join(f"{n} {s}" for s, n in counts.items() if n)
    print(f"{len(r.Omega)} frequencies: {summary}; {r.wall_time:.3g} s; wrote {args.out}")
    return 0


# ---------------------------------------------------------------- zener grid

GRID_RANGES = {
    "--omega": "omega",
    "--N": "N",
    "--xi0": "xi0",
    "--gamma": "gamma",
    "--X0": "X0",
}  # range options of `zener grid`, and their dests

EXPLORE_EPILOG = """\
examples:
  zener explore                                  # Fig. 18 (a), opens a browser tab
  zener explore --xi0 0.2 --gamma -0.2 --no-show # serve only, print the address
  zener explore --port 8080 --address 0.0.0.0    # reachable from other machines

In a notebook: `zener.explore(xi0=0.2)` in a cell shows the same page.
"""

GRID_EPILOG = """\
Ranges: START:STOP:NUM (linear), or a comma-separated list, or one value.  A
--log makes the range option just before it geometric, so each range can have
its own: '--omega 0.1:100:200 --log --xi0 0.001:100:50 --log' is geometric in
both, '--omega 1:3:3 --xi0 0.01:1:3 --log' only in xi0.  Negative values may
follow the option directly ('--gamma -0.1,0.01').

Every finished task (one parameter set x --block frequencies) is written to the
Zarr store --out as it completes (the parent directory of --out must exist).
Rerunning the same command after an interruption computes only the missing
tasks; a store made with other ranges or settings is refused and left as it is.
Every chunk carries a CRC32C checksum and every task a digest of its values:
a stored task that fails either is named in a warning and computed again.
One run writes a store at a time (flock on the file OUT.lock beside it, which
the kernel releases when the run ends, however it ends): a second run exits
with status 75, naming the first one's pid.  A store whose creation was
interrupted is created again.  Statuses: ok, escaped, max_steps, failed,
bad_input, cancelled.

Example (damping x frequency maps for two cubic stiffnesses, on a cluster):
  zener grid --omega 0.1:100:200 --log --xi0 0.001:100:50 --log --N 3 \\
      --gamma -0.1,0.01 --out grid.zarr --scheduler tcp://host:8786
"""


def attach_dash_values(argv: list) -> list:
    """``--gamma -0.1,0.01`` -> ``--gamma=-0.1,0.01`` for the range options.

    argparse reads a value that starts with '-' and is not a plain number as
    an option; attached with '=' it is the option's value.
    """
    out, i = [], 0
    while i < len(argv):
        ranges = argv[i] in GRID_RANGES or argv[i] in BASIN_RANGES
        if ranges and i + 1 < len(argv) and _starts_negative(argv[i + 1]):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def _starts_negative(text: str) -> bool:
    return len(text) > 1 and text[0] == "-" and (text[1].isdigit() or text[1] == ".")


class _RangeAction(argparse.Action):
    """Store a range option; a ``--log`` that follows applies to it."""

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, values)
        namespace.last_range = self.dest


class _LogAction(argparse.Action):
    """``--log``: make the range option just before it geometric."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=(), **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        if namespace.last_range is None:
            parser.error("--log must follow a range option (" + ", ".join(GRID_RANGES) + ")")
        setattr(namespace, self.dest, getattr(namespace, self.dest) + (namespace.last_range,))


def parse_range(option: str, text: str, log: bool) -> np.ndarray:
    """:func:`parse_omega` for any range option, naming ``option`` in the error."""
    return parse_omega(text, log, option)


def add_grid_parser(sub) -> None:
    """The ``zener grid`` subcommand."""
    from ._studies.grid import BLOCK, RETRIES

    s = sub.add_parser(
        "grid",
        help="sweep frequencies x parameter ranges into a Zarr store",
        description="Integrate eq. 18 over the Cartesian product of "
        "frequency and parameter ranges,\nin tasks of one parameter "
        "set x a block of frequencies, here or on a\nDask cluster, "
        "writing each finished task to a resumable Zarr store.",
        epilog=GRID_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    g = s.add_argument_group(
        "ranges (START:STOP:NUM, A,B,C or one value; --log after one makes it geometric)"
    )
    g.add_argument("--omega", required=True, action=_RangeAction, help="frequency ratios")
    g.add_argument(
        "--N", required=True, action=_RangeAction, help="secondary spring ratios k2/k (> 0)"
    )
    g.add_argument(
        "--xi0", required=True, action=_RangeAction, help="damping ratios c/(2 m omega0) (> 0)"
    )
    g.add_argument(
        "--gamma", default="0", action=_RangeAction, help="cubic stiffness ratios k0/k (default 0)"
    )
    g.add_argument(
        "--X0", default="1", action=_RangeAction, help="base amplitudes (> 0, default 1)"
    )
    g.add_argument(
        "--log",
        dest="log_ranges",
        action=_LogAction,
        help="space the range option just before it geometrically",
    )
    g = s.add_argument_group("run and output")
    g.add_argument(
        "--out", required=True, help="Zarr store (directory) to write, or to resume if it exists"
    )
    g.add_argument(
        "--scheduler",
        default=None,
        help="address of a Dask scheduler, e.g. tcp://host:8786 (default: run here)",
    )
    g.add_argument(
        "--block", type=int, default=BLOCK, help="frequencies per task (default %(default)s)"
    )
    g.add_argument(
        "--retries",
        type=int,
        default=RETRIES,
        help="extra attempts for a task that fails on a worker (default %(default)s)",
    )
    g.add_argument(
        "--threads",
        type=int,
        default=None,
        help="C threads per task (default: all cores here, 1 on a cluster)",
    )
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_integration_options(s)
    s.set_defaults(run=run_grid, last_range=None)


def add_explore_parser(sub) -> None:
    s = sub.add_parser(
        "explore",
        help="the designer's workbench: a local web page of live curves and design answers",
        description="Serve the explorer (a Panel page) at http://ADDRESS:PORT/: sliders and "
        "typed entries for N, xi0,\ngamma, X0, the frequency range and H; the linear, "
        "single- and multi-harmonic\ncurves with their folds; the jump-free band and the "
        "optimum damping; a\ncancellable verification sweep; CSV, PNG and SVG export.  "
        "The options below\nset where the page opens (its URL carries the state).  Ctrl-C "
        "stops the server.",
        epilog=EXPLORE_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    g = s.add_argument_group("where the page opens (default: the paper's Fig. 18 (a))")
    for name in ("N", "xi0", "gamma", "X0", "Omega_min", "Omega_max"):
        g.add_argument(
            f"--{name.replace('_', '-')}",
            dest=name,
            default=None,
            help=f"{name} (default {EXPLORE_DEFAULTS[name]:g})",
        )
    g.add_argument("--H", default=None, help="harmonics of the balance: odd or 'auto' (default 9)")
    g = s.add_argument_group("server")
    g.add_argument("--port", type=int, default=5006, help="port (default %(default)s)")
    g.add_argument("--address", default="localhost", help="address (default %(default)s)")
    g.add_argument("--no-show", action="store_true", help="do not open a browser tab")
    s.set_defaults(run=run_explore)


def run_explore(args) -> int:
    """Serve the explorer until Ctrl-C (KeyboardInterrupt, handled by main)."""
    if not 0 <= args.port <= 65535:
        raise ValueError(f"--port must be within 0 ... 65535, got {args.port}")
    try:
        from ._app import explorer
    except ImportError as e:
        raise ValueError(f"the explorer needs Panel ({e}): pip install 'zener[explore]'") from None
    inputs = {k: getattr(args, k) for k in EXPLORE_DEFAULTS if getattr(args, k) is not None}
    explorer.serve(port=args.port, address=args.address, show=not args.no_show, **inputs)
    return 0


def _connect(address: str):
    from distributed import Client

    try:
        return Client(address)
    except (OSError, TimeoutError) as e:
        raise ValueError(f"--scheduler: cannot connect to {address!r}: {e}") from None


@contextlib.contextmanager
def _warnings_to_stderr(command: str, category):
    """Show warnings of ``category`` as ``zener COMMAND: warning: ...`` lines, each one."""

    def show(message, cat, filename, lineno, file=None, line=None):
        print(f"zener {command}: warning: {message}", file=sys.stderr)

    with warnings.catch_warnings():
        warnings.simplefilter("always", category)
        warnings.showwarning = show
        yield


def run_grid(args) -> int:
    from ._studies.grid import STATUS_NAMES, StoreDamageWarning, check, grid, store_path

    axes = {
        dest: parse_range(option, getattr(args, dest), dest in args.log_ranges)
        for option, dest in GRID_RANGES.items()
    }
    kwargs = dict(
        N=axes["N"],
        xi0=axes["xi0"],
        gamma=axes["gamma"],
        X0=axes["X0"],
        store=args.out,
        block=args.block,
        retries=args.retries,
        threads=args.threads,
        progress=not args.no_progress,
        t_end=args.t_end,
        window=args.window,
        method=args.method,
        rtol=args.rtol,
        atol=args.atol,
        max_steps=args.max_steps,
        coordinates=args.coordinates,
        settle=args.settle,
    )
    store_path(args.out, "--out")
    check(axes["omega"], **kwargs)  # everything, before connecting or creating anything
    client = None if args.scheduler is None else _connect(args.scheduler)
    args.grid_store = args.out
    try:
        with _warnings_to_stderr("grid", StoreDamageWarning):
            ds = grid(axes["omega"], client=client, **kwargs)
    finally:
        if client is not None:
            client.close()
    status, a = ds.status.values, ds.attrs
    counts = ", ".join(
        f"{np.count_nonzero(status == s)} {s}" for s in STATUS_NAMES if np.any(status == s)
    )
    damaged = (
        f" ({a['tasks_damaged']} of them found damaged in the store)" if a["tasks_damaged"] else ""
    )
    print(
        f"{a['tasks']} tasks: {a['tasks_run']} run{damaged}, {a['tasks_reused']} already "
        f"stored; {status.size} points: {counts}; {a['wall_time']:.2f} s"
    )
    for s in STATUS_NAMES:
        if s != "ok" and s in engine.STATUS_MESSAGES and np.any(status == s):
            print(f"  {s}: {engine.STATUS_MESSAGES[s]}")
    loose = int(ds.unsettled.sum()) if "unsettled" in ds else 0
    if loose:
        print(f"  unsettled ({loose}): {engine.UNSETTLED_ADVICE}")
    print(f"wrote {args.out}")
    return 0


def _after_interrupt(args) -> str:
    """What an interrupted command leaves behind, for its last message."""
    store = getattr(args, "grid_store", None)
    if store is not None and os.path.isdir(store):
        return f"the finished tasks are in {store}: rerun the same command to compute only the rest"
    if not args.written:
        return "nothing written"
    return f"wrote only {', '.join(args.written)} (complete); no partial file left"


#: The options that set how much memory each command needs, for an out-of-memory message.
SIZE_OPTIONS = {
    "sweep": "--omega",
    "grid": ", ".join(GRID_RANGES),
    "hb": "--omega, --H",
    "design": "--X0, --gamma, --H",
    "basin": "--resolution",
    "escape": "--omega, --scan",
}


def _os_error(e: OSError) -> str:
    """An OSError as one line: what could not be done to which path, and why."""
    if isinstance(e, files.OutputError):
        return f"error: {e}"
    reason = e.strerror or str(e)
    return f"error: {e.filename!r}: {reason}" if e.filename else f"error: {reason}"


def _raise_terminated(signum, frame):
    """SIGTERM handler: stop as on Ctrl-C (a second SIGTERM kills at once)."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    raise Terminated()


@contextlib.contextmanager
def _sigterm_as_exception():
    """SIGTERM raises :class:`zener._output.files.Terminated` (a KeyboardInterrupt) while inside,
    unless SIGTERM is ignored, or this is not the main thread (where handlers live)."""
    import threading

    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGTERM) == signal.SIG_IGN
    ):
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(attach_dash_values(sys.argv[1:] if argv is None else argv))
    args.written = []  # output files completed so far
    from ._studies.grid import StoreLockedError

    try:
        with _sigterm_as_exception():
            return args.run(args)
    except ValueError as e:
        parser.exit(EXIT_USAGE, f"zener {args.command}: error: {e}\n")
    except StoreLockedError as e:
        parser.exit(EXIT_BUSY, f"zener {args.command}: error: {e}\n")
    except OSError as e:
        parser.exit(EXIT_IO, f"zener {args.command}: {_os_error(e)}; {_after_interrupt(args)}\n")
    except MemoryError:
        options = SIZE_OPTIONS.get(args.command)
        fewer = f": ask for fewer points ({options})" if options else ""
        parser.exit(
            EXIT_NO_MEMORY,
            f"zener {args.command}: error: out of memory{fewer}; {_after_interrupt(args)}\n",
        )
    except KeyboardInterrupt as e:
        terminated = isinstance(e, Terminated)
        print(
            f"zener {args.command}: {'terminated (SIGTERM)' if terminated else 'interrupted'}"
            f"; {_after_interrupt(args)}",
            file=sys.stderr,
        )
        return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
