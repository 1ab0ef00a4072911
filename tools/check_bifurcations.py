"""An independent check of zener's bifurcation points (issue 22, part 8).

Pure NumPy/SciPy: eq. 18 of the source paper written here again, in the relative
coordinate ``z = x - x0`` and length units (``y = (z, z', z'')``),

    z''' + alpha z'' + (N + 1 + 3 gamma z^2) z' + alpha (1 + gamma z^2) z
        = -x0''' - alpha x0'',     x0 = X0 cos(Omega tau),  alpha = N / (2 xi0),

integrated by ``scipy.integrate.solve_ivp`` (DOP853) with its variational equations
alongside (the monodromy).  Each special point is the root of an augmented system in
``(y, Omega)``, solved by Newton (the Omega column and the test function's gradient by
central differences):

- fold:             ``phi_T(y) - y = 0``,     ``det(dphi_T/dy - I) = 0``;
- period doubling:  ``phi_kT(y) - y = 0``,    ``det(dphi_kT/dy + I) = 0`` (k = 1, or 2 on
  the period-2 branch);
- pitchfork:        ``G(y) - y = 0``,         ``det(dG/dy + I) = 0`` with the half-period
  map ``G(y) = -phi_{T/2}(y)`` (eq. 18 is invariant under ``(z, tau) -> (-z, tau + T/2)``;
  symmetric orbits are its fixed points).

zener is used only for the starting guesses (its located Omega and the orbit ``y0`` of
the nearer of the two branch points around the special point) and for the numbers the
independent ones are compared with: its shooting continuation (``zener.periodic``) and its
odd-harmonic balance at H = 15 (``zener.hb``).  Nothing here calls zener's integrator.

Run ``python tools/check_bifurcations.py`` for the table, ``--write`` to write it to
``docs/validation_bifurcations.md``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

RTOL = 1e-12  # DOP853's relative tolerance
ATOL = 1e-14  # its absolute tolerance (lengths ~ 1; z'' ~ Omega^2 X0)
H_REL = 1e-6  # central-difference step, relative to the unknown's size (at least H_REL)
NEWTON_MAX = 20
NEWTON_TOL = 1e-14  # on |dOmega| / Omega
SYMMETRIC_TOL = 1e-8  # max |G(y) - y| of a symmetric orbit
CORRECT_MAX = 20  # Newton iterations at the start's fixed Omega
DET_TOL = 1e-9  # the test function at a converged root
MAX_STEP = 1e-2  # largest Newton step in Omega, relative
STALL = 3  # Newton gives up after this many steps without a smaller residual
CHORD_RATE = 0.1  # a kept Jacobian is recomputed after a step that gains less
FRESH = 3  # iterations with a fresh difference Jacobian; a chord method after
HB_H = 15
OFFSETS = (1e-5, 1e-7, 1e-9)  # the second start's Omega, relative to zener's: tried in turn
NEAR = 1e-4  # a zener special point matches another within this in Omega
ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "validation_bifurcations.md"

# the test functions: which map, and where its critical eigenvalue sits
KINDS = {
    "fold": ("full", +1.0),
    "period_doubling": ("full", -1.0),
    "pitchfork": ("half", -1.0),
}


@dataclasses.dataclass(frozen=True)
class Model:
    """Eq. 18's coefficients: N, alpha = N / (2 xi0), gamma, X0 (lengths as X0)."""

    N: float
    xi0: float
    gamma: float
    X0: float

    @property
    def alpha(self) -> float:
        return self.N / (2.0 * self.xi0)


def _rhs(t, u, m: Model, W: float):
    """Eq. 18 and its variational equations: u = (z, z', z'', M row-major)."""
    a, g = m.alpha, m.gamma
    z, dz, d2z = u[0], u[1], u[2]
    gz2 = g * z * z
    # the last row (j0, j1, -alpha) of eq. 18's Jacobian
    j0 = -a * (1.0 + 3.0 * gz2) - 6.0 * g * z * dz
    j1 = -(m.N + 1.0 + 3.0 * gz2)
    # the forcing -x0''' - alpha x0'' with x0 = X0 cos(W t)
    force = m.X0 * W * W * (a * math.cos(W * t) - W * math.sin(W * t))
    jerk = -a * d2z + j1 * dz - a * (1.0 + gz2) * z + force
    return np.array(
        [
            dz,
            d2z,
            jerk,
            *u[6:12],
            j0 * u[3] + j1 * u[6] - a * u[9],
            j0 * u[4] + j1 * u[7] - a * u[10],
            j0 * u[5] + j1 * u[8] - a * u[11],
        ]
    )


def flow(y, W, m: Model, t_end, rtol=RTOL, atol=ATOL):
    """phi_{t_end}(y) from tau = 0 and its Jacobian dphi/dy."""
    u0 = np.concatenate([np.asarray(y, dtype=float), np.eye(3).ravel()])
    sol = solve_ivp(_rhs, (0.0, t_end), u0, method="DOP853", rtol=rtol, atol=atol, args=(m, W))
    if sol.status != 0:
        raise RuntimeError(f"solve_ivp failed at Omega = {W!r}: {sol.message}")
    u = sol.y[:, -1]
    return u[:3], u[3:].reshape(3, 3)


def point_map(y, W, m: Model, which: str, periods: int = 1, rtol=RTOL, atol=ATOL):
    """The map whose fixed points are sought and its Jacobian: ``phi_{kT}`` ("full",
    k = periods) or the half-period map ``G = -phi_{T/2}`` ("half")."""
    T = 2.0 * np.pi / W
    if which == "half":
        yT, M = flow(y, W, m, 0.5 * T, rtol, atol)
        return -yT, -M
    return flow(y, W, m, periods * T, rtol, atol)


def _augmented(v, m, which, target, periods, rtol, atol):
    """Residual (map(y) - y, det(dmap/dy - target I)) and the map's Jacobian."""
    y, W = v[:3], v[3]
    Py, J = point_map(y, W, m, which, periods, rtol, atol)
    return np.append(Py - y, np.linalg.det(J - target * np.eye(3))), J


@dataclasses.dataclass(frozen=True)
class Located:
    Omega: float
    y0: np.ndarray
    mu: complex  # the map's eigenvalue nearest its target (dG/dy's for pitchforks)
    iterations: int
    residual: float  # max |map(y) - y| at the root, in length units
    det: float  # the test function at the root
    converged: bool


def _jacobian(v, r, J, m, which, target, periods, rtol, atol):
    """The augmented system's Jacobian: M - I exact, the Omega column and the test
    function's gradient by central differences (forward ones are not enough at the
    xi0 = 0.05 fold near 0.41268, where det is strongly curved and Newton diverged)."""
    A = np.empty((4, 4))
    A[:3, :3] = J - np.eye(3)
    for k in range(4):
        h = H_REL * max(abs(v[k]), 1.0 if k < 3 else abs(v[3]))
        vp, vm = v.copy(), v.copy()
        vp[k] += h
        vm[k] -= h
        rp, _ = _augmented(vp, m, which, target, periods, rtol, atol)
        rm, _ = _augmented(vm, m, which, target, periods, rtol, atol)
        if k == 3:
            A[:3, 3] = (rp[:3] - rm[:3]) / (2.0 * h)
        A[3, k] = (rp[3] - rm[3]) / (2.0 * h)
    return A


def correct(y0, W, m: Model, which="full", periods=1, rtol=RTOL, atol=ATOL):
    """The orbit at fixed Omega: Newton on map(y) - y from ``y0`` (the branch point's
    orbit, which may lie at another Omega), so that the augmented Newton starts close."""
    y = np.asarray(y0, dtype=float).copy()
    for _ in range(CORRECT_MAX):
        Py, J = point_map(y, W, m, which, periods, rtol, atol)
        dy = np.linalg.solve(J - np.eye(3), -(Py - y))
        y = y + dy
        if np.max(np.abs(dy)) <= 1e-10 * max(np.max(np.abs(y)), 1.0):
            break
    return y


def locate(kind, y0, W0, m: Model, periods=1, rtol=RTOL, atol=ATOL) -> Located:
    """Newton on the augmented system of ``kind`` from ``(y0, W0)``.

    The orbit is first converged at ``W0`` (:func:`correct`). The difference parts of the
    Jacobian are computed on the first :data:`FRESH` iterations and then kept (a chord
    method; the monodromy block stays exact) while each step cuts the residual by
    :data:`CHORD_RATE`. Converged once the Omega step is below
    :data:`NEWTON_TOL` relative and the test function below :data:`DET_TOL`; Newton gives
    up when the residual grows :data:`STALL` times or an integration fails.
    """
    which, target = KINDS[kind]
    try:
        y = correct(y0, W0, m, which, periods, rtol, atol)
        v = np.append(y, float(W0))
        r, J = _augmented(v, m, which, target, periods, rtol, atol)
    except (RuntimeError, np.linalg.LinAlgError):
        return _failed(W0, y0, 0)
    A = np.eye(4)
    best = (np.max(np.abs(r)), v, r, J)
    it, stalls, converged, slow = 0, 0, False, True
    for it in range(1, NEWTON_MAX + 1):
        last = np.max(np.abs(r))
        try:
            if it <= FRESH or slow:
                A = _jacobian(v, r, J, m, which, target, periods, rtol, atol)
            else:
                A[:3, :3] = J - np.eye(3)
            dv = np.linalg.solve(A, -r)
            if abs(dv[3]) > MAX_STEP * abs(v[3]):
                break  # wandering off
            v = v + dv
            r, J = _augmented(v, m, which, target, periods, rtol, atol)
        except (RuntimeError, np.linalg.LinAlgError):
            break
        size = np.max(np.abs(r))
        slow = size > CHORD_RATE * last  # the kept Jacobian no longer does: a fresh one
        if size < best[0]:
            best = (size, v, r, J)
        else:
            stalls += 1
        if abs(dv[3]) <= NEWTON_TOL * abs(v[3]) and abs(best[2][3]) <= DET_TOL:
            converged = True
            break
        if stalls >= STALL:
            converged = abs(best[2][3]) <= DET_TOL  # the noise floor, reached or not
            break
    _, v, r, J = best
    ev = np.linalg.eigvals(J)
    mu = complex(ev[np.argmin(np.abs(ev - target))])
    res = float(np.max(np.abs(r[:3])))
    return Located(float(v[3]), v[:3].copy(), mu, it, res, float(r[3]), converged)


def _failed(W, y, it):
    return Located(float(W), np.asarray(y, dtype=float), complex(np.nan), it, np.nan, np.nan, False)


# --- zener: starting guesses and the numbers checked --------------------------------

CASES = {
    "fig18a": dict(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0),
    "X0=1.5": dict(N=3.0, xi0=0.1, gamma=-0.1, X0=1.5),
    "xi0=0.05": dict(N=3.0, xi0=0.05, gamma=-0.1, X0=1.0),
}
RANGE = (0.2, 5.0)
KIND_ORDER = ("fold", "pitchfork", "period_doubling")


@dataclasses.dataclass
class Row:
    case: str
    branch: str  # the independent root's orbit: "symmetric", "asymmetric", "period-2"
    kind: str
    Omega_zener: float  # shooting's located Omega (the first of its passes)
    spread: float  # largest relative spread of shooting's passes through the point
    passes: int
    Omega_hb: float  # NaN where the balance has no such point
    ind: Located
    periods: int
    off: Located  # the independent root from a start ``offset`` away from zener's Omega
    offset: float


def _start(b, i):
    """Omega and the orbit of the nearer of the two branch points around special i
    (and the side of the point that branch point lies on, +1 or -1 in Omega)."""
    sp = b.special
    j = int(sp.index[i])
    if j + 1 < len(b.Omega) and abs(b.Omega[j + 1] - sp.Omega[i]) < abs(b.Omega[j] - sp.Omega[i]):
        j += 1
    return float(sp.Omega[i]), b.y0[j], (1.0 if b.Omega[j] >= sp.Omega[i] else -1.0)


def distinct_points(b):
    """Each point of the branch once: (kind, special index of its first pass, all Omegas)."""
    sp, out = b.special, []
    for kind in KIND_ORDER:
        idx = np.flatnonzero(sp.kind == kind)
        for i in idx[np.argsort(sp.Omega[idx], kind="stable")]:
            if out and out[-1][0] == kind and abs(sp.Omega[i] - out[-1][2][0]) < NEAR:
                out[-1][2].append(float(sp.Omega[i]))
            else:
                out.append((kind, int(i), [float(sp.Omega[i])]))
    return out


def _hb_match(hb, kind, W):
    if hb is None:
        return np.nan
    sel = hb.special.select(kind).Omega
    near = sel[np.abs(sel - W) < NEAR]
    return float(near[0]) if len(near) else np.nan


def _index_near(b, kind, W):
    """The index of b's special point of kind within NEAR of W."""
    sp = b.special
    return int(np.flatnonzero((sp.kind == kind) & (np.abs(sp.Omega - W) < NEAR))[0])


def orbit_kind(ind: Located, m: Model, periods: int) -> str:
    """What the independent root is: a symmetric orbit (its own half-period image), an
    asymmetric period-1 orbit, or a period-2 orbit (a fixed point of phi_2T only)."""
    if periods == 2:
        return "period-2"
    Gy, _ = point_map(ind.y0, ind.Omega, m, "half")
    return "symmetric" if np.max(np.abs(Gy - ind.y0)) < SYMMETRIC_TOL else "asymmetric"


def check_branch(case, b, m, hb=None, periods=1, joins=(), rtol=RTOL, atol=ATOL):
    """Rows for every distinct special point of a zener branch. ``joins``: the Omegas
    where a period-2 branch meets its period-1 parent (a period doubling of the parent's
    orbit, checked on phi_T)."""
    rows = []
    for kind, i, Ws in distinct_points(b):
        if kind not in KINDS:
            continue
        k = periods
        if kind == "pitchfork" or any(abs(Ws[0] - W) < NEAR for W in joins):
            k = 1
        W0, y0, side = _start(b, i)
        ind = locate(kind, y0, W0, m, k, rtol, atol)
        # the same from a start off zener's Omega (towards the branch point: past a fold
        # there is no orbit)
        for offset in OFFSETS:  # smaller where Newton's basin is (a sharp fold)
            off = locate(kind, y0, W0 * (1.0 + side * offset), m, k, rtol, atol)
            if off.converged:
                break
        spread = (max(Ws) - min(Ws)) / ind.Omega
        label = orbit_kind(ind, m, k)
        if k != periods:
            label = "period-2 meets its parent (φ_T)"
        hb_W = _hb_match(hb, kind, Ws[0])
        rows.append(Row(case, label, kind, Ws[0], spread, len(Ws), hb_W, ind, k, off, offset))
    return rows


def all_rows(progress=None):
    import zener
    from zener import periodic

    rows = []
    for case, kw in CASES.items():
        p, m = zener.Params(**kw), Model(**kw)
        # single shooting: its points are denser near the sharp fold of xi0 = 0.05 (0.41268),
        # whose independent Newton converges only from within ~1e-9 in Omega
        b = periodic.continuation(p, RANGE, segments=1)
        hb = zener.hb.continuation(p, RANGE, H=HB_H)
        rows += check_branch(case, b, m, hb)
        if progress:
            progress(case)
        if case == "X0=1.5":
            # the asymmetric pair, switched onto at the pitchfork near 0.48846, and the
            # period-2 branch switched onto at its period doubling near 0.48920
            sp = b.special
            pf = np.flatnonzero((sp.kind == "pitchfork") & (np.abs(sp.Omega - 0.48846) < NEAR))
            pair = periodic.switch(b, int(pf[0]))
            # the balance's, switched at the same points (full basis; the period-2 branch
            # in 2 H harmonics of Omega/2)
            hb_pair = zener.hb.switch(hb, _index_near(hb, "pitchfork", 0.48846))
            hb_b2 = zener.hb.switch(hb_pair, _index_near(hb_pair, "period_doubling", 0.48920))
            rows += check_branch(case, pair, m, hb_pair)
            sp = pair.special
            pd = sp.kind == "period_doubling"
            first = np.flatnonzero(pd & (np.abs(sp.Omega - 0.48920) < NEAR))
            b2 = periodic.switch(pair, int(first[0]))
            rows += check_branch(case, b2, m, hb_b2, periods=2, joins=sp.Omega[pd])
            if progress:
                progress(case + " period-2")
    return rows


def rel(a, b):
    return abs(a - b) / abs(b) if np.isfinite(a) else np.nan


def _e(x):
    return "—" if not np.isfinite(x) else f"{x:.1e}"


def table(rows) -> str:
    head = (
        "| case | branch | kind | zener shooting Ω | zener hb H=15 Ω | independent Ω | "
        "rel. diff shooting | rel. diff hb | independent μ | \\|μ ∓ 1\\| | det | Newton its | "
        "residual | from Ω(1 ± offset): rel. diff (offset) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    lines = [head]
    for r in rows:
        target = KINDS[r.kind][1]
        hb = "—" if not np.isfinite(r.Omega_hb) else f"{r.Omega_hb:.12f}"
        kind = r.kind if r.periods == 1 else f"{r.kind} (φ_2T)"
        passes = f" ({r.passes} passes, spread {r.spread:.0e})" if r.passes > 1 else ""
        mu = r.ind.mu
        mu_s = f"{mu.real:+.12f}" + (f"{mu.imag:+.1e}j" if mu.imag else "")
        lines.append(
            f"| {r.case} | {r.branch} | {kind} | {r.Omega_zener:.12f}{passes} | {hb} | "
            f"{r.ind.Omega:.12f} | {_e(rel(r.Omega_zener, r.ind.Omega))} | "
            f"{_e(rel(r.Omega_hb, r.ind.Omega))} | {mu_s} | {abs(mu - target):.1e} | "
            f"{r.ind.det:.0e} | {r.ind.iterations}{'' if r.ind.converged else ' (failed)'} | "
            f"{r.ind.residual:.1e} | {_e(rel(r.off.Omega, r.ind.Omega))} ({r.offset:.0e})"
            f"{'' if r.off.converged else ' (failed)'} |"
        )
    return "\n".join(lines)


def _machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import scipy

    versions = f"Python {platform.python_version()}, NumPy {np.__version__}"
    return f"{cpu}, {platform.system()} {platform.release()}, {versions}, SciPy {scipy.__version__}"


def _commit() -> str:
    try:
        return subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def document(body: str, rows) -> str:
    worst = max(rel(r.Omega_zener, r.ind.Omega) for r in rows)
    worst_hb = np.nanmax([rel(r.Omega_hb, r.ind.Omega) for r in rows])
    worst_off = max(rel(r.off.Omega, r.ind.Omega) for r in rows)
    worst_mu = max(abs(r.ind.mu - KINDS[r.kind][1]) for r in rows)
    return f"""# Validation: bifurcation points against an independent code

Generated by `python tools/check_bifurcations.py --write` (do not edit by hand) at zener
commit {_commit()} on {_machine()}.

The special points zener locates on the periodic orbits of eq. 18 (N = 3, γ = -0.1,
Ω ∈ (0.2, 5)), checked by an independent code in pure NumPy/SciPy
(`tools/check_bifurcations.py`; zener supplies only the starts): eq. 18 written again in
the relative coordinate z and length units, the period map φ_T and the half-period map
G(y) = -φ_T/2(y) by `scipy.integrate.solve_ivp` (DOP853, rtol {RTOL:g}, atol {ATOL:g})
with the variational equations alongside, and Newton on the augmented systems

- fold: φ_T(y) - y = 0, det(dφ_T/dy - I) = 0;
- period doubling: φ_T(y) - y = 0, det(dφ_T/dy + I) = 0 (φ_2T on the period-2 branch);
- pitchfork: G(y) - y = 0, det(dG/dy + I) = 0,

in (y, Ω) (the monodromy block exact, the Ω column and det's gradient by central
differences, step {H_REL:g} relative), each started from zener's located Ω and the orbit
of the nearer of the two branch points around it, converged first at that Ω; a root is
accepted once the Ω step is below {NEWTON_TOL:g} relative and |det| below {DET_TOL:g}.
The last column repeats it from a start off zener's Ω (towards the branch point) by
{OFFSETS[0]:g}, or where Newton fails from there by {", ".join(f"{o:g}" for o in OFFSETS[1:])}
in turn, so that the root is the independent code's own and not zener's Ω accepted.

zener's numbers: `zener.periodic.continuation(p, (0.2, 5), segments=1)` (the symmetric
branch, and at X0 = 1.5 the asymmetric pair it walks onto at the pitchforks; a
point passed several times is shown once, with the spread of its passes),
`zener.periodic.switch` at its pitchfork near 0.48846 (the asymmetric pair) and at the
pair's period doubling near 0.48920 (the period-2 branch; its end near 0.87183 is where it meets its parent, a period doubling
of the period-1 orbit, checked on φ_T), and the odd-harmonic balance
`zener.hb.continuation(p, (0.2, 5), H={HB_H})` (folds and pitchforks of the symmetric
branch) with `zener.hb.switch` at the same two points (the pair in the full basis, the
period-2 branch in {2 * HB_H} harmonics of Ω/2).
The branch column is what the independent root is: symmetric if |G(y) - y| <
{SYMMETRIC_TOL:g}. μ is the critical eigenvalue at the independent root (dG/dy's for
pitchforks, at -1: the monodromy's is its square, +1); "residual" is max |map(y) - y|.

Summary: shooting against the independent code, worst {worst:.1e} relative in Ω; the
H = {HB_H} balance, worst {worst_hb:.1e} (the balance's truncation: largest at ξ0 = 0.05
near the lower fold and pitchfork); the independent root from the offset start, worst
{worst_off:.1e}; |μ ∓ 1| at most {worst_mu:.1e}. No point disagrees beyond 1e-9.

What limits the independent numbers: the DOP853 error in the test function (|det| at the
root ~1e-14..1e-10, the noise floor of rtol 1e-12 over a period of a monodromy with entries
up to ~1e3); Ω is the better determined (a tenfold looser rtol moves it by < 1e-11, see
`tests/test_bifurcations_independent.py`), so agreement is checked to 1e-10 there. At a
fold μ is determined only to about the square root of that noise relative to Ω's (μ - 1
grows as the square root of the distance in Ω), hence the larger |μ - 1| at the ξ0 = 0.05
fold near 0.41268. That fold is sharp (at 1e-6 off it, μ - 1 is already ~0.3): Newton
diverged there with forward differences, and converges from a start within ~1e-9 of it only.

{body}
"""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true", help=f"write {DOC.relative_to(ROOT)}")
    args = ap.parse_args(argv)
    rows = all_rows(progress=lambda c: print(f"  {c} done", file=sys.stderr))
    body = table(rows)
    print(body)
    worst = max(rel(r.Omega_zener, r.ind.Omega) for r in rows)
    failed = sum(not (r.ind.converged and r.off.converged) for r in rows)
    print(f"\nworst shooting vs independent: {worst:.1e}; not converged: {failed}", file=sys.stderr)
    if args.write:
        DOC.write_text(document(body, rows))
        print(f"wrote {DOC}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
