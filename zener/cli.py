"""The ``zener`` command: frequency sweeps of the C engine from the shell."""
from __future__ import annotations

import argparse
import sys

import numpy as np

from . import engine
from .params import Params

EXIT_INTERRUPTED = 130  # the shell's code for a process ended by SIGINT

DESCRIPTION = """\
zener: the nonlinear Zener vibration isolator (a mass on a main spring with
cubic stiffness k(1 + gamma z^2), in parallel with a damper in series with a
second spring N k, under base motion x0 = X0 cos(Omega tau)).

Subcommands:
  sweep    integrate eq. 18 with GSL over a frequency grid and write a CSV
           of the steady-state transmissibility, one row per frequency

Run 'zener SUBCOMMAND --help' for the options of each.
"""

SWEEP_EPILOG = """\
Output columns: Omega; X, Z = peak |x|/X0 and |z|/X0 over the window (on the
continuous solution); X_h1, beta_h1 = first-harmonic amplitude/X0 and phase of
x over the whole periods in the window; periods = forcing periods the window
holds; settling = relative change of the peak |x| between the window's halves;
t_settled = with --settle, the time a point needed to settle; steps = accepted steps; status = ok, escaped (thrown over the softening
barrier), max_steps, failed, bad_input or cancelled.  Amplitudes are empty
(nan) where the status is not ok.

Example (the paper's Fig. 18a grid):
  zener sweep --N 3 --xi0 0.1 --gamma -0.1 --X0 1 --omega 0.1:100:200 --log --out sweep.csv
"""


def parse_omega(text: str, log: bool) -> np.ndarray:
    """``START:STOP:NUM`` (linear, or geometric with ``log``), or ``A,B,C``, or one value."""
    try:
        if ":" in text:
            start, stop, num = text.split(":")
            num = int(num)
            if num < 1:
                raise ValueError
            space = np.geomspace if log else np.linspace
            return space(float(start), float(stop), num)
        return np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise ValueError(
            f"--omega must be START:STOP:NUM or a comma-separated list, got {text!r}") from None


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="zener", description=DESCRIPTION,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND")
    sub.required = True

    s = sub.add_parser("sweep", help="integrate eq. 18 over a frequency grid, write a CSV",
                       description="Integrate eq. 18 of the paper from rest with GSL at every "
                                   "frequency of a grid, in parallel threads, and write the "
                                   "steady-state response as CSV.",
                       epilog=SWEEP_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    g = s.add_argument_group("isolator")
    g.add_argument("--N", type=float, required=True, help="secondary spring ratio k2/k (> 0)")
    g.add_argument("--xi0", type=float, required=True, help="damping ratio c/(2 m omega0) (> 0)")
    g.add_argument("--gamma", type=float, default=0.0,
                   help="cubic stiffness ratio k0/k; < 0 softening (default 0)")
    g.add_argument("--X0", type=float, default=1.0, help="base amplitude (> 0, default 1)")
    g = s.add_argument_group("grid and output")
    g.add_argument("--omega", required=True,
                   help="frequency ratios: START:STOP:NUM or a comma-separated list")
    g.add_argument("--log", action="store_true", help="space START:STOP:NUM geometrically")
    g.add_argument("--out", required=True, help="CSV file to write (only once complete)")
    g = s.add_argument_group("integration (defaults: the paper's setup)")
    g.add_argument("--t-end", type=float, default=engine.T_END,
                   help="nondimensional end time (default %(default)s)")
    g.add_argument("--window", type=float, default=engine.WINDOW,
                   help="fraction of t_end kept for the steady state (default %(default)s)")
    g.add_argument("--method", choices=engine.METHODS, default="rkf45",
                   help="GSL stepper (default %(default)s)")
    g.add_argument("--rtol", type=float, default=engine.RTOL,
                   help="relative tolerance (default %(default)s)")
    g.add_argument("--atol", type=float, default=engine.ATOL,
                   help="absolute tolerance, units of X0 (default %(default)s)")
    g.add_argument("--max-steps", type=int, default=engine.MAX_STEPS,
                   help="step budget per point (default %(default)s)")
    g.add_argument("--coordinates", choices=tuple(engine.COORDINATES), default="absolute",
                   help="integrator state: (x,x',x'') or eq. 18's (z,z',z'') "
                        "(default %(default)s)")
    g.add_argument("--direction", choices=("up", "down"), default=None,
                   help="slow sweep: each frequency starts from the previous one's end state "
                        "(shows hysteresis); default: every frequency from rest, in parallel")
    g.add_argument("--settle", type=float, default=None, metavar="TOL",
                   help="stop each point once its estimated distance from the steady state "
                        "is below TOL (default: the fixed window)")
    g.add_argument("--threads", type=int, default=None,
                   help="worker threads (default: all cores)")
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(run=run_sweep)
    return parser


def run_sweep(args) -> int:
    p = Params(N=args.N, xi0=args.xi0, gamma=args.gamma, X0=args.X0)
    Omega = parse_omega(args.omega, args.log)
    r = engine.sweep(Omega, p, t_end=args.t_end, window=args.window, method=args.method,
                     rtol=args.rtol, atol=args.atol, max_steps=args.max_steps,
                     coordinates=args.coordinates, direction=args.direction,
                     settle=args.settle, threads=args.threads,
                     progress=not args.no_progress)
    r.to_csv(args.out)
    print(r.summary())
    bad = ~r.ok
    if bad.any():
        listed = ", ".join(f"{w:.4g} ({s})" for w, s in zip(r.Omega[bad][:10], r.status[bad][:10]))
        more = f" and {bad.sum() - 10} more" if bad.sum() > 10 else ""
        print(f"not ok at Omega = {listed}{more}")
    print(f"wrote {args.out}")
    return 0


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except ValueError as e:
        parser.exit(2, f"zener {args.command}: error: {e}\n")
    except KeyboardInterrupt:
        print(f"zener {args.command}: interrupted; nothing written", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
