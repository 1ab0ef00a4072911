"""What the explorer (``zener explore``, :func:`zener.explore`) computes for one set of inputs.

Everything here is plain data and plain functions, with no web framework: the page
(``zener._app.explorer``) only draws what these return, so each answer can be tested
against the module it comes from without a browser.

- :func:`inputs` checks the page's seven inputs and raises :class:`InputError` naming the
  one at fault (the page shows the message next to it);
- :func:`curves`: the transmissibility ``X/X0`` and relative ``Z/X0`` against ``Omega`` by
  the linear isolator (eqs. 5-6), the single-harmonic balance (eqs. 23-24, stability by
  eq. 38) and the multi-harmonic balance (:func:`zener.hb.continuation`, stability by its
  Floquet multipliers), each split into stable and unstable polylines, with their folds;
- :func:`design`: the jump-free band of ``xi0`` (:func:`zener.design.jump_free`) and the
  optimum damping for ``X`` and for ``Z`` (:func:`zener.design.optimum_damping`); these do
  not depend on ``xi0``, so moving the damping slider reuses them;
- :func:`verify`: the engine's sweep (``method="auto"``) over the current range;
- :func:`query` / :func:`from_query`: the inputs as a URL query and back;
- :func:`to_csv`: every curve and the verified points as one table.
"""

from __future__ import annotations

import contextlib
import io
import math
import warnings
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from .._analytic import linear, single_harmonic
from .._base.params import Params
from .._solvers import engine, harmonic_balance
from .._solvers.binding import STATUS_MESSAGES
from . import design as design_maps

__all__ = [
    "DEFAULTS",
    "SLIDERS",
    "H_CHOICES",
    "GRID_POINTS",
    "VERIFY_POINTS",
    "DESIGN_H_MAX",
    "OMEGA_BOUNDS",
    "END_RTOL",
    "OPEN_BAND_END",
    "InputError",
    "Inputs",
    "Polylines",
    "Response",
    "Curves",
    "DesignAnswers",
    "inputs",
    "with_inputs",
    "design_H",
    "curves",
    "design",
    "verify",
    "query",
    "from_query",
    "to_csv",
]

#: The inputs the page opens with: the paper's Fig. 18 (a) over its frequency range.
DEFAULTS = dict(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0, Omega_min=0.1, Omega_max=100.0, H=9)
#: Slider range and scale of each numeric input (typed entries may go beyond the slider).
SLIDERS = {
    "N": (0.05, 20.0, "log"),
    "xi0": (0.005, 10.0, "log"),
    "gamma": (-1.0, 1.0, "linear"),
    "X0": (0.01, 10.0, "log"),
    "Omega_min": (0.01, 1000.0, "log"),
    "Omega_max": (0.01, 1000.0, "log"),
}
#: The multi-harmonic balance's choices: odd harmonics (the symmetric orbit's basis) or auto.
H_CHOICES = (1, 3, 5, 7, 9, 11, 13, 15, 19, 23, 27, 31, "auto")
#: Log-spaced frequencies of the linear and single-harmonic curves.
GRID_POINTS = 1500
#: Frequencies of a verification sweep (log-spaced over the range).
VERIFY_POINTS = 40
#: The design answers' balance order: the chosen H, capped here (a fold curve at H = 31
#: takes seconds; at 15 the answers agree with H = 9 to about 1e-6 on the paper's case).
DESIGN_H_MAX = 15
#: How far (relative) the balance's last point may lie from the lowest single-harmonic root
#: at Omega_max before the curve is also traced down from there (a hardening upper branch
#: that ran to Omega_max at large amplitude).
END_RTOL = 0.1
#: Where a jump-free band without an upper end (no upper cusp found) is drawn to: ten times
#: the xi0 slider's end.
OPEN_BAND_END = 10 * SLIDERS["xi0"][1]
#: The ends of the frequency range the explorer accepts.
OMEGA_BOUNDS = (1e-3, 1e4)


class InputError(ValueError):
    """An input the explorer cannot use: ``field`` names it (a key of :data:`DEFAULTS`)."""

    def __init__(self, field_name: str, message: str):
        super().__init__(message)
        self.field = field_name


@dataclass(frozen=True)
class Inputs:
    """The page's inputs, checked (:func:`inputs`)."""

    N: float
    xi0: float
    gamma: float
    X0: float
    Omega_min: float
    Omega_max: float
    H: int | str

    @property
    def params(self) -> Params:
        return Params(N=self.N, xi0=self.xi0, gamma=self.gamma, X0=self.X0)

    @property
    def Omega_range(self) -> tuple[float, float]:
        return (self.Omega_min, self.Omega_max)

    @property
    def design_key(self) -> tuple:
        """What the design answers depend on: everything but ``xi0`` and the range."""
        return (self.N, self.gamma, self.X0, design_H(self.H))


def _number(name: str, value) -> float:
    if isinstance(value, str):
        text = value.strip()
        try:
            value = float(text)
        except ValueError:
            raise InputError(name, f"{name} must be a number, got {text!r}") from None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(name, f"{name} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise InputError(name, f"{name} must be finite, got {value}")
    return value


def _harmonics(value) -> int | str:
    if isinstance(value, str) and value.strip() == "auto":
        return "auto"
    try:
        H = int(str(value).strip()) if not isinstance(value, (int, np.integer)) else int(value)
    except ValueError:
        H = 0  # no choice
    if H not in H_CHOICES:
        choices = ", ".join(str(h) for h in H_CHOICES)
        raise InputError("H", f"H must be one of {choices}, got {value!r}")
    return H


def inputs(**values) -> Inputs:
    """The explorer's inputs checked, missing ones from :data:`DEFAULTS`.

    Numbers may come as strings (typed entries, a URL's query).  Raises
    :class:`InputError` naming the first input at fault: a value that is no number,
    one :class:`zener.Params` refuses (``xi0 = 0``), a frequency range that is reversed
    or outside :data:`OMEGA_BOUNDS`, an ``H`` not in :data:`H_CHOICES`.
    """
    unknown = set(values) - set(DEFAULTS)
    if unknown:
        raise TypeError(f"unknown input(s): {', '.join(sorted(unknown))}")
    v = {**DEFAULTS, **values}
    numbers = {k: _number(k, v[k]) for k in DEFAULTS if k != "H"}
    try:
        Params(**{k: numbers[k] for k in ("N", "xi0", "gamma", "X0")})
    except ValueError as e:  # Params' messages begin with the parameter's name
        name = str(e).split(" ", 1)[0]
        raise InputError(name if name in DEFAULTS else "N", str(e)) from None
    lo, hi = numbers["Omega_min"], numbers["Omega_max"]
    for name, value in (("Omega_min", lo), ("Omega_max", hi)):
        if not OMEGA_BOUNDS[0] <= value <= OMEGA_BOUNDS[1]:
            raise InputError(
                name,
                f"{name} must be within {OMEGA_BOUNDS[0]:g} ... {OMEGA_BOUNDS[1]:g}, got {value:g}",
            )
    if not lo < hi:
        raise InputError(
            "Omega_max",
            f"the frequency range is reversed or empty: Omega_min = {lo:g} must be below "
            f"Omega_max = {hi:g}",
        )
    return Inputs(**numbers, H=_harmonics(v["H"]))


def design_H(H) -> int:
    """The balance order of the design answers for the curve's ``H`` (auto: 9)."""
    return min(9 if H == "auto" else int(H), DESIGN_H_MAX)


def query(x: Inputs) -> dict[str, str]:
    """The inputs as a URL query (shortest text that reads back to the same float)."""
    return {
        f.name: str(getattr(x, f.name)) if f.name == "H" else repr(getattr(x, f.name))
        for f in fields(x)
    }


def from_query(query_params: dict) -> tuple[Inputs, dict[str, str]]:
    """Inputs from a URL query: each known key that checks alone is taken, and each that
    does not is left at its default with its message (``{field: message}``); unknown keys
    are ignored.  If the accepted values clash (a reversed range), the range is reset."""
    taken: dict = {}
    errors: dict[str, str] = {}
    for key, value in query_params.items():
        if key not in DEFAULTS:
            continue
        if isinstance(value, (list, tuple)):
            value = value[0] if value else ""
        try:
            inputs(**{key: value})
        except InputError as e:
            errors[key] = str(e)
        else:
            taken[key] = value
    try:
        return inputs(**taken), errors
    except InputError as e:
        errors[e.field] = str(e)
        taken = {k: v for k, v in taken.items() if k not in ("Omega_min", "Omega_max")}
        return inputs(**taken), errors


@dataclass
class Polylines:
    """A curve as drawable polylines: the stable and the unstable parts, each one array
    pair with NaN between pieces (consecutive pieces share their end point)."""

    Omega_stable: np.ndarray
    Y_stable: np.ndarray
    Omega_unstable: np.ndarray
    Y_unstable: np.ndarray


def _polylines(pieces) -> Polylines:
    """Polylines of ``[(Omega, Y, stable), ...]`` runs (each drawn as one connected line)."""
    out: dict[bool, tuple[list, list]] = {True: ([], []), False: ([], [])}
    for W, Y, stable in pieces:
        stable = np.asarray(stable, bool)
        if len(W) == 0:
            continue
        edges = [int(e) for e in np.flatnonzero(np.diff(stable.astype(int))) + 1]
        start = 0
        for stop in edges + [len(W)]:
            seg = slice(start, min(stop + 1, len(W)))  # share the switch point: no gap
            xs, ys = out[bool(stable[start])]
            xs += [W[seg], [np.nan]]
            ys += [Y[seg], [np.nan]]
            start = stop

    def join(parts):
        return np.concatenate(parts) if parts else np.empty(0)

    return Polylines(
        join(out[True][0]), join(out[True][1]), join(out[False][0]), join(out[False][1])
    )


@dataclass
class Response:
    """One method's response: ``X/X0`` and ``Z/X0`` as polylines, and its folds (by
    ascending frequency)."""

    label: str
    X: Polylines
    Z: Polylines
    fold_Omega: np.ndarray
    fold_X: np.ndarray
    fold_Z: np.ndarray
    #: the rows of the CSV table: Omega, X/X0, Z/X0, stable along the curve
    table: dict = field(repr=False, default_factory=dict)


@dataclass
class Curves:
    """The three methods' curves for one set of inputs (:func:`curves`)."""

    inputs: Inputs
    linear: Response
    single_harmonic: Response
    multi_harmonic: Response | None
    #: the balance's order used (the chosen one, or where ``H="auto"`` stopped)
    H: int
    #: empty when the balance traced the whole range cleanly; otherwise what went wrong
    #: (a status other than ok) and its warnings (a fold not converged at this H)
    message: str = ""


def _response(label, pieces, fold_Omega, fold_X, fold_Z, X0) -> Response:
    """A :class:`Response` from runs ``[(Omega, X, Z, stable), ...]`` (X, Z lengths)."""
    X = _polylines([(W, x / X0, s) for W, x, _, s in pieces])
    Z = _polylines([(W, z / X0, s) for W, _, z, s in pieces])
    table = dict(
        Omega=np.concatenate([W for W, *_ in pieces]) if pieces else np.empty(0),
        X=np.concatenate([x / X0 for _, x, _, _ in pieces]) if pieces else np.empty(0),
        Z=np.concatenate([z / X0 for _, _, z, _ in pieces]) if pieces else np.empty(0),
        stable=np.concatenate([np.asarray(s, bool) for *_, s in pieces])
        if pieces
        else np.empty(0, bool),
    )
    order = np.argsort(fold_Omega)  # folds by frequency, not by their order along the curve
    return Response(
        label,
        X,
        Z,
        np.asarray(fold_Omega, float)[order],
        np.asarray(fold_X, float)[order] / X0,
        np.asarray(fold_Z, float)[order] / X0,
        table,
    )


def _linear(x: Inputs, W) -> Response:
    p = x.params
    X = linear.magnitude(W, p) * p.X0
    Z = np.abs(linear.relative_transmissibility(W, p)) * p.X0
    return _response("linear Zener (eq. 6)", [(W, X, Z, np.ones(len(W), bool))], [], [], [], p.X0)


def _single_harmonic(x: Inputs, W) -> Response:
    """Eq. 24's roots on a log grid, one run per root between changes of the root count
    (so no line crosses from one branch to another), and eq. 42's folds."""
    p = x.params
    r = single_harmonic.response(W, p)
    count = np.sum(np.isfinite(r.Z), axis=1)
    runs = np.split(np.arange(len(W)), np.flatnonzero(np.diff(count)) + 1)
    pieces = []
    for idx in runs:
        for k in range(int(count[idx[0]])):
            pieces.append((W[idx], r.X[idx, k], r.Z[idx, k], r.stable[idx, k]))
    Wf, Zf = single_harmonic.folds(p, x.Omega_range)
    Xf = single_harmonic.response_at(Wf, Zf, p).X if len(Wf) else np.empty(0)
    return _response("single-harmonic balance (eqs. 23-24)", pieces, Wf, Xf, Zf, p.X0)


def _multi_harmonic(x: Inputs, cancel=None) -> tuple[Response | None, int, str]:
    """The balance traced up from Omega_min; if it leaves the range at large amplitude
    (a hardening upper branch) before reaching Omega_max, traced down from there too."""
    p = x.params
    H_arg: Any = x.H  # an odd int or "auto", both of which continuation takes
    traced = [harmonic_balance.continuation(p, x.Omega_range, H=H_arg, cancel=cancel)]
    first = traced[0]
    # the lowest single-harmonic root at Omega_max: where the curve traced up should end
    X_end = single_harmonic.response(np.array([x.Omega_max]), p).X[0, 0]
    if (
        first.status == "ok"
        and len(first.Omega)
        and (first.Omega[-1] < x.Omega_max * (1 - 1e-9) or abs(first.X[-1] / X_end - 1) > END_RTOL)
    ):
        traced.append(
            harmonic_balance.continuation(
                p, x.Omega_range, H=H_arg, direction="down", cancel=cancel
            )
        )
    H = int(first.settings["auto"]["H_tried"][-1]) if x.H == "auto" else int(x.H)
    message = ""
    for b in traced:
        if b.status != "ok":
            message = f"multi-harmonic balance: {b.status}: {STATUS_MESSAGES[b.status]}"
    traced = [b for b in traced if len(b.Omega)]
    if not traced:
        return None, H, message or "multi-harmonic balance: no point solved"
    pieces = [(b.Omega, b.X, b.Z, b.stable) for b in traced]
    folds = [b.folds for b in traced]
    label = f"multi-harmonic balance, H = {H}" + (" (auto)" if x.H == "auto" else "")
    response = _response(
        label,
        pieces,
        np.concatenate([f.Omega for f in folds]),
        np.concatenate([f.X for f in folds]),
        np.concatenate([f.Z for f in folds]),
        p.X0,
    )
    return response, H, message


@contextlib.contextmanager
def _notes():
    """Collect the warnings raised inside (a balance's fold whose multiplier is off +1:
    raise H) into the yielded list, their texts once each: they belong on the page beside
    the answer, not in a server's log.  (``catch_warnings`` is process-wide: two answers
    computed at once in two threads may trade notes.)"""
    notes: list[str] = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        yield notes
    notes.extend(dict.fromkeys(str(w.message) for w in caught))


def curves(x: Inputs, grid_points: int = GRID_POINTS, cancel=None) -> Curves:
    """The linear, single-harmonic and multi-harmonic curves of ``x`` over its range.

    A balance that cannot be traced over the whole range (a status other than ok) is
    returned as far as it got, with :attr:`Curves.message` saying why.  ``ValueError``
    from a solver that refuses the inputs (an ``H`` too high for the C core, say) is
    raised as :class:`InputError` on ``H``.
    """
    W = np.geomspace(x.Omega_min, x.Omega_max, grid_points)
    with _notes() as notes:
        try:
            multi, H, message = _multi_harmonic(x, cancel=cancel)
        except ValueError as e:
            raise InputError("H", f"the multi-harmonic balance refused these inputs: {e}") from None
    message = " ".join([m for m in [message] if m] + notes)
    return Curves(x, _linear(x, W), _single_harmonic(x, W), multi, H, message)


@dataclass
class DesignAnswers:
    """The design answers for the inputs' N, gamma, X0 (:func:`design`): each ``None``
    where it could not be found, with the reason in ``messages`` (which also holds the
    warnings of one that was found)."""

    H: int
    jump_free: design_maps.JumpFree | None
    optimum_X: design_maps.Optimum | None
    optimum_Z: design_maps.Optimum | None
    messages: dict = field(default_factory=dict)

    def band(self, kind: str) -> tuple[float, float]:
        """The jump-free band of ``xi0`` (``kind`` "single_harmonic" or "exact"): NaN ends
        where a cusp was not found."""
        if self.jump_free is None:
            return (math.nan, math.nan)
        q = getattr(self.jump_free, kind).q
        return (float(q[0]), float(q[1]))

    def verdict(self, xi0: float) -> str:
        """Whether the response at damping ``xi0`` jumps, by the exact band."""
        lo, hi = self.band("exact")
        if self.jump_free is None or math.isnan(lo):
            return "unknown"
        if xi0 < lo:
            return "jumps (xi0 below the band)"
        if not math.isnan(hi) and xi0 > hi:
            return "jumps (xi0 above the band)"
        return "jump-free"


def design(x: Inputs) -> DesignAnswers:
    """The jump-free band of ``xi0`` and the optimum damping for ``X`` and for ``Z`` at
    the inputs' N, gamma, X0 (independent of ``xi0``), at order :func:`design_H`."""
    p, H = x.params, design_H(x.H)
    messages = {}
    answers: dict = {}
    calls = {
        "jump_free": lambda: design_maps.jump_free(p, "xi0", H=H),
        "optimum_X": lambda: design_maps.optimum_damping(p, "X", H=H),
        "optimum_Z": lambda: design_maps.optimum_damping(p, "Z", H=H),
    }
    for name, call in calls.items():
        with _notes() as notes:
            try:
                answers[name] = call()
            except (design_maps.DesignError, ValueError) as e:
                answers[name] = None
                notes.insert(0, str(e))
        if notes:
            messages[name] = " ".join(notes)
    return DesignAnswers(H, messages=messages, **answers)


def verify(x: Inputs, points: int = VERIFY_POINTS, progress=False, cancel=None):
    """The engine's sweep (``method="auto"``, from rest, the paper's 600 time units and
    last 10 %) at ``points`` log-spaced frequencies of the range: a
    :class:`zener.SweepResult` (``progress`` a bool or a callable(done, total))."""
    W = np.geomspace(x.Omega_min, x.Omega_max, points)
    return engine.sweep(W, x.params, method="auto", progress=progress, cancel=cancel)


def to_csv(c: Curves, verified=None) -> str:
    """Every curve of ``c`` (and the verified points, if given) as one CSV table:
    ``curve, Omega, X_over_X0, Z_over_X0, stable, status`` with the inputs in comments."""
    out = io.StringIO()
    x = c.inputs
    out.write("# zener explore: " + ", ".join(f"{k}={v}" for k, v in query(x).items()) + "\n")
    out.write("curve,Omega,X_over_X0,Z_over_X0,stable,status\n")
    responses = [c.linear, c.single_harmonic] + ([c.multi_harmonic] if c.multi_harmonic else [])
    for r in responses:
        t = r.table
        for W, X, Z, s in zip(t["Omega"], t["X"], t["Z"], t["stable"]):
            if np.isfinite(X):
                out.write(f'"{r.label}",{float(W)!r},{float(X)!r},{float(Z)!r},{int(s)},\n')
    if verified is not None:
        label = "engine sweep (method auto)"
        for W, X, Z, status in zip(verified.Omega, verified.X, verified.Z, verified.status):
            out.write(f'"{label}",{float(W)!r},{float(X)!r},{float(Z)!r},,{status}\n')
    return out.getvalue()


def with_inputs(x: Inputs, **changes) -> Inputs:
    """``x`` with ``changes`` applied and checked again."""
    return inputs(**{**{f.name: getattr(x, f.name) for f in fields(x)}, **changes})
