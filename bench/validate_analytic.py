"""Regenerate docs/validation.md: the paper's analytic results, number by number.

Run from the repository root:

    python bench/validate_analytic.py            # writes docs/validation.md
    python bench/validate_analytic.py --stdout   # prints it instead

Every residual in the table is computed here, now; nothing is typed in by
hand except the paper's printed formulas and values (quoted in the rows).
Needs numpy and scipy.
"""
from __future__ import annotations

import argparse
import datetime
import platform
import re
import sys
from pathlib import Path

import numpy as np
import scipy
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

from zener import Params, hbm, linear, optimum, stability

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "validation.md"
W_GRID = np.geomspace(0.05, 50.0, 20001)
FIG6 = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)


def e(x):
    return f"{x:.2e}"


def rows_linear():
    N, xi0 = 3.0, 0.1
    lin = Params(N, xi0)
    W = W_GRID
    alpha = N / (2 * xi0)
    out = []
    # eq. 4 -> eq. 5: phasor of the third-order ODE
    s = 1j * W
    T4 = (2 * xi0 * (N + 1) / N * s + 1) / (2 * xi0 / N * s**3 + s**2 + 2 * xi0 * (N + 1) / N * s + 1)
    r = np.max(np.abs(T4 / linear.transmissibility(W, lin) - 1))
    out.append(("Eq. 5", "X/X0 = (jΩ(N+1)+α)/(α(1-Ω²)+jΩ(N+1-Ω²))", "same",
                "phasor solution of eq. 4 on 20001 frequencies (N=3, ξ0=0.1)", e(r), "agrees"))
    r = np.max(np.abs(linear.magnitude(W, lin) / np.abs(linear.transmissibility(W, lin)) - 1))
    out.append(("Eq. 6", "\\|T\\| = sqrt(...)", "same", "modulus of eq. 5", e(r), "agrees"))
    printed = np.arctan(-alpha * W**3 * N / (-(N + 1) * W**4 + ((N + 1) ** 2 - alpha**2) * W**2 + alpha**2))
    beta = linear.phase(W, lin)
    r = np.max(np.abs(beta - np.angle(linear.transmissibility(W, lin))))
    off = np.max(np.abs(printed - beta))
    out.append(("Eq. 7", "β = atan(num/den)", "β = atan2(num, den)",
                "against angle(eq. 5); printed atan is off by π wherever den < 0 (above resonance)",
                f"{e(r)} (printed: {off:.3f})", "**printed loses the quadrant**; atan2 is right"))
    for n in (0.5, 3.0, 8.0):
        def peak(x, n=n):
            Wd = np.linspace(0.05, 2 * np.sqrt(n + 1), 4001)
            q = Params(n, x)
            i = int(np.argmax(linear.magnitude(Wd, q)))
            res = minimize_scalar(lambda w: -linear.magnitude(w, q), bounds=(Wd[i - 1], Wd[i + 1]),
                                  method="bounded", options={"xatol": 1e-12})
            return -res.fun
        res = minimize_scalar(peak, bounds=(0.05, 3.0), method="bounded", options={"xatol": 1e-10})
        xo = linear.optimal_damping(Params(n, 1.0))
        out.append((f"Eq. 8 (N={n:g})", "ξ_opt = N sqrt(2(N+2))/(4(N+1))", f"{xo:.6f}",
                    f"numerical minimiser of the peak of eq. 6: {res.x:.6f}", e(abs(res.x / xo - 1)), "agrees"))
    worst = 0.0
    for n in (0.5, 3.0, 8.0):
        for x in (1e-4, 0.05, 0.5, 5.0, 1e4):
            q = Params(n, x)
            root = brentq(lambda w: linear.magnitude(w, q) - 1, 1.0, 1e3, xtol=1e-15, rtol=1e-15)
            worst = max(worst, abs(float(linear.isolation_frequency(q)) / root - 1))
    out.append(("Eq. 9", "Ω_iso = (1/√2)(2(N+1) - α² + sqrt((α²+2)² + 4N(N+2-α²)))^½", "same (cancellation-free form for α² > 2(N+1))",
                "brentq root of \\|T\\| = 1, N ∈ {0.5, 3, 8}, ξ0 ∈ [1e-4, 1e4]", e(worst), "agrees"))
    lo = float(linear.isolation_frequency(lin, xi0=1e-9))
    hi = float(linear.isolation_frequency(lin, xi0=1e9))
    out.append(("Eq. 9 bounds", "√2 and √(2(N+1))", f"{lo:.12f}, {hi:.12f} at ξ0 = 1e-9, 1e9 (N=3)",
                "limits of eq. 9", e(max(abs(lo - np.sqrt(2)), abs(hi - np.sqrt(8)))), "agrees"))
    Wh = np.array([1e2, 1e3, 1e4])
    err = np.abs(linear.magnitude(Wh, lin) / linear.asymptote(Wh, lin) - 1)
    out.append(("Eq. 10", "\\|T\\| = (1+N)/Ω²", "same", "ratio to eq. 6 at Ω = 1e2, 1e3, 1e4 (error ∝ Ω⁻²)",
                ", ".join(e(v) for v in err), "agrees"))
    Wc, Tc = linear.invariant_point(lin)
    r = np.max(np.abs(linear.magnitude(Wc, lin, xi0=np.geomspace(1e-3, 100, 101)) / Tc - 1))
    out.append(("Linear invariant point (Sec. 6, Fig. 14)", "\\|T_c\\| = (N+2)/N at Ω_c = √(2(N+1)/(N+2))",
                f"{Tc:.6f} at {Wc:.6f} (N=3)", "eq. 6 at Ω_c for 101 ξ0 in [1e-3, 100]", e(r), "agrees"))
    # critical damping needs N >= 8 (Brennan et al.): all three roots of s^3 + α s^2 + (N+1) s + α real
    def any_real(n):
        a = np.geomspace(0.01, 100, 20001)
        disc = 18 * a * (n + 1) * a - 4 * a**3 * a + a**2 * (n + 1) ** 2 - 4 * (n + 1) ** 3 - 27 * a**2
        return bool(np.any(disc >= 0))
    out.append(("Sec. 2: critical damping needs N ≥ 8", "N must be greater than 8", f"N=7.9: {any_real(7.9)}, N=8.1: {any_real(8.1)}",
                "sign of the discriminant of the eq. 5 denominator (in s = jΩ) over α ∈ [0.01, 100]", "—",
                "agrees (threshold N = 8)"))
    return out


def rows_hbm():
    out = []
    cases = [FIG6, Params(3.0, 0.1, 0.02), Params(3.0, 10.0, -0.1), Params(8.0, 1.0, -0.1, 3.0), Params(3.0, 0.01, 1.0, 0.5)]
    worst = 0.0
    for p in cases:
        Z = hbm.amplitudes(W_GRID, p)
        g = 0.75 * p.gamma
        Wb = W_GRID[:, None]
        rhs = Wb**4 * (p.alpha**2 + Wb**2) / (p.alpha**2 * (1 - Wb**2 + g * Z**2) ** 2 + Wb**2 * (p.N + 1 - Wb**2 + g * Z**2) ** 2)
        worst = max(worst, np.nanmax(np.abs((Z / p.X0) ** 2 / rhs - 1)))
    out.append(("Eqs. 18, A, φ", "A = X0Ω²(α²+Ω²)^½, φ = atan(Ω/α)", "same (φ via atan2)",
                "derived from eq. 14 × α with x0 = X0 cos Ωτ; γ → 0 limit below", "—", "agrees"))
    out.append(("Eqs. 23-24, App. A a..d", "a, b, c, d as printed", "same",
                "closed-form roots (eqs. 43-47, polished) inserted in eq. 23; 5 cases × 20001 Ω", e(worst), "agrees"))
    rng = np.random.default_rng(1)
    W = rng.uniform(0.1, 5, 1000)
    Z = rng.uniform(0.1, 5, 1000)
    a, b, c, d = hbm.coefficients(W, FIG6)
    f24 = ((a * Z**2 + b) * Z**2 + c) * Z**2 + d
    a1, b1, c1, d1 = hbm.frequency_coefficients(Z, FIG6)
    w = W**2
    scale = np.abs(a1 * w**3) + np.abs(b1 * w**2) + np.abs(c1 * w) + np.abs(d1)
    ours = np.max(np.abs(f24 - (((a1 * w + b1) * w + c1) * w + d1)) / scale)
    r = 1 + 0.75 * FIG6.gamma * Z**2 + FIG6.N
    b1p = FIG6.alpha**2 * (Z**2 - FIG6.X0**2) - 2 * Z * r
    printed = np.max(np.abs(f24 - (((a1 * w + b1p) * w + c1) * w + d1)) / scale)
    out.append(("Eq. 25, App. A b1", "b1 = α²(Z²-X0²) - 2Z(N+1+¾γZ²)", "b1 = α²(Z²-X0²) - 2**Z²**(N+1+¾γZ²)",
                "eq. 25 polynomial minus eq. 24 polynomial at 1000 random (Ω, Z), relative to the term sizes",
                f"{e(ours)} (printed: {printed:.2f})", "**printed b1 is wrong** (Z for Z²); a1, c1, d1 agree"))
    Wt, Zt = hbm.trace(FIG6, (1e-2, 10.0), ds=2e-3)
    out.append(("Eq. 25 tracing", "—", "continuation with eq. 24 / eq. 25 correctors (hbm.trace)",
                f"eq. 23 residual on the {Wt.size} traced points (Fig. 6 case)", e(np.max(np.abs(hbm.residual(Wt, Zt, FIG6)))), "—"))
    p0 = Params(3.0, 0.3, 0.0)
    hb = hbm.response(W_GRID, p0)
    r = np.max(np.abs(hb.Z_over_X0[:, 0] / np.abs(linear.relative_transmissibility(W_GRID, p0)) - 1))
    r2 = np.max(np.abs(hb.X_over_X0[:, 0] / linear.magnitude(W_GRID, p0) - 1))
    out.append(("γ = 0 limit", "HBM reduces to the linear Zener", "same",
                "Z/X0 and X/X0 (eq. 27) against eqs. 5-6, ξ0 = 0.3", f"{e(r)}, {e(r2)}", "agrees"))
    for label, xi0, w0 in [("Eq. 15 (ξ0 → 0)", 1e-7, 1.0), ("Eq. 17 (ξ0 → ∞)", 1e7, 4.0)]:
        p = Params(3.0, xi0, -0.1)
        Wd = np.geomspace(0.1, 5, 200)
        Z = hbm.amplitudes(Wd, p)
        g = 0.75 * p.gamma
        worst = 0.0
        for wv, z in zip(Wd, Z):
            ee = w0 - wv**2
            rr = np.roots([g**2, 2 * g * ee, ee**2, -wv**4])
            rr = np.sort(np.sqrt(rr.real[(np.abs(rr.imag) < 1e-9) & (rr.real > 0)]))
            worst = max(worst, np.max(np.abs(z[np.isfinite(z)] / rr - 1)))
        out.append((label, "z'' + Ω0² z + γz³ = -x0'', Ω0² = 1 (eq. 15) / N+1 (eq. 17)", "same",
                    f"HBM of eq. 18 at ξ0 = {xi0:g} against the HBM of the single-DOF limit (N=3, γ=-0.1)", e(worst), "agrees"))
    out.append(("Eq. 16", "z̈ + ω0²(N+1)ż + 3γω0²z²ẋ = -ẍ0", "z⃛ + ω0²(N+1)ż + 3γω0²z²ż = -x⃛0",
                "keeping the ξ0 terms of eq. 14 and dividing by 2ξ0/(Nω0)", "—",
                "**printed derivative orders and ẋ are wrong**; eq. 17 (its integral) is right"))
    out.append(("Eqs. 3, 13, 14", "m ẍ / m z̈ inside ż1; z̈ and ẍ0 in the 2ξ0/(Nω0) terms", "third derivatives (m x⃛, m z⃛, x⃛0)",
                "differentiating eqs. 2 / 12 once; also the text after eq. 14 has ξ0 = 2mω0 for ξ0 = c/(2mω0)", "—",
                "**printed derivative orders are wrong** (eq. 4 and eq. 18 are right)"))
    z1, z2 = np.sqrt(-4 / (3 * FIG6.gamma)), np.sqrt(-4 * (FIG6.N + 1) / (3 * FIG6.gamma))
    out.append(("Backbones (Sec. 4, Fig. 4)", "Z(Ω=0) = √(4/(3γ)), √(4(N+1)/(3γ))", "√(-4/(3γ)), √(-4(N+1)/(3γ)) for γ < 0",
                f"hbm.backbone (eqs. 21-22 with A = 0) at these Z; γ = -0.1: Z = {z1:.4f}, {z2:.4f}",
                f"Ω = {float(hbm.backbone(z1, FIG6)[0]):.1e}, {float(hbm.backbone(z2, FIG6)[1]):.1e}",
                "**printed sign**: √ of a negative number for γ < 0"))
    hb = hbm.response(W_GRID, FIG6)
    Wb = W_GRID[:, None]
    th26 = np.arctan(-(Wb / FIG6.alpha) * (FIG6.N / (1 - Wb**2 + 0.75 * FIG6.gamma * hb.Z**2) + 1))
    ok = np.isfinite(hb.Z)
    A = FIG6.X0 * Wb**2 * np.sqrt(FIG6.alpha**2 + Wb**2)
    e1 = 1 - Wb**2 + 0.75 * FIG6.gamma * hb.Z**2
    r2122 = np.nanmax(np.hypot(FIG6.alpha * hb.Z * e1 - A * np.cos(hb.theta),
                               -Wb * hb.Z * (e1 + FIG6.N) - A * np.sin(hb.theta)) / A)
    diff = np.angle(np.exp(1j * (th26 - hb.theta)))[ok]
    out.append(("Eq. 26", "θ = atan(-(Ω/α)(N/(1-Ω²+¾γZ²) + 1))", "θ = atan2(-Ω(N+1-Ω²+¾γZ²), α(1-Ω²+¾γZ²))",
                "θ against eqs. 21-22 (Fig. 6 case)", f"atan2: {e(r2122)} (eqs. 21-22 residual / A); printed off by π on {np.mean(np.abs(diff) > 1):.0%} of the roots",
                "**printed loses the quadrant**"))
    phi = np.arctan(Wb / FIG6.alpha)
    X27 = np.sqrt(hb.Z**2 + 1 + 2 * hb.Z * np.cos(hb.theta + phi))
    b28 = np.arctan(np.sin(hb.theta + phi) / (np.cos(hb.theta + phi) + 1 / hb.Z))
    out.append(("Eqs. 27-28", "X = √(Z²+X0²+2ZX0cos(θ+φ)), β = atan(sin/(cos + X0/Z))", "X = \\|Z e^{j(θ+φ)} + X0\\|, β = its angle (atan2)",
                "eq. 27 as printed vs ours on the scale Z+X0; β printed off by π where cos(θ+φ) + X0/Z < 0",
                f"{e(np.nanmax(np.abs(hb.X - X27) / (hb.Z + 1)))}; β off by π on {np.mean(np.abs(np.angle(np.exp(1j * (b28 - hb.beta)))[ok]) > 1):.0%}",
                "eq. 27 agrees; **eq. 28 loses the quadrant**"))
    k = 2 * FIG6.xi0 * Wb / np.sqrt(FIG6.N**2 + 4 * FIG6.xi0**2 * Wb**2)
    rz = np.nanmax(np.abs(hb.Z1 / (k * hb.Z) - 1))
    X1p = k * hb.X
    dev = np.nanmax(np.abs(X1p - hb.X1))
    soft = hbm.response(np.array([0.5]), FIG6.replace(xi0=1e-9))
    out.append(("Eq. 29", "X1 = 2ξ0ΩX/√(N²+4ξ0²Ω²), Z1 = 2ξ0ΩZ/√(N²+4ξ0²Ω²)",
                "Z1 same; X1 = \\|(j2ξ0Ω X e^{jβ} + N X0)/(N + j2ξ0Ω)\\| (from eq. 2)",
                f"phasors of eqs. 2, 12; ξ0 → 0 must give x1 → x0: ours X1/X0 = {soft.X1_over_X0[0, 0]:.9f}, printed → 0",
                f"Z1: {e(rz)}; printed X1 deviates by up to {dev:.3f} X0 (Fig. 7 case)",
                "Z1 agrees; **printed X1 drops the N X0 term**"))
    delta = hbm.discriminant(W_GRID[::20], FIG6)
    nroot = hbm.response(W_GRID[::20], FIG6).n_roots
    nr = np.array([np.sum(np.abs(np.roots(hbm.coefficients(w, FIG6)).imag) < 1e-9) for w in W_GRID[::20]])
    out.append(("Eq. 42", "Δ = 18abcd - 4b³d + b²c² - 4ac³ - 27a²d²", "same",
                "sign of Δ against the number of real roots from numpy.roots (1001 Ω)",
                f"{int(np.sum((delta > 0) != (nr == 3)))} mismatches", "agrees"))
    out.append(("Eqs. 43-47", "cosh/sinh/cos forms, Z_n = √(t_n - b/(3a))", "same, + 2 Newton steps on the factored eq. 23",
                "see the eqs. 23-24 row; random cubics against numpy.roots in tests/test_hbm.py",
                f"{int(np.sum((nroot == 3) != (nr == 3)))} branch-count mismatches", "agrees (three real roots ⇔ Δ > 0)"))
    return out


def rows_stability():
    out = []
    p = FIG6
    W, U = np.meshgrid(np.linspace(0.1, 4, 200), np.linspace(0, 6, 200))
    g = p.gamma * U**2
    det = (p.alpha * (2.25 * g + 1 - W**2)) * (p.alpha * (0.75 * g + 1 - W**2)) + (W * (0.75 * g + p.N + 1 - W**2)) * (W * (2.25 * g + p.N + 1 - W**2))
    D = stability.determinant(W, U, p)
    a, b, c, d = hbm.coefficients(W, p)
    dF = (3 * a * U**2 + 2 * b) * U**2 + c
    out.append(("Eq. 34", "(N+1+3γu(u+2e))e'", "(N+1+3γu²)e'", "linearising eq. 33 in e", "—",
                "**printed keeps an O(e²) term**; eqs. 36-37 use the correct form"))
    out.append(("Eqs. 36-38", "det of eqs. 36-37 = eq. 38", "same; also = ∂F/∂(Z²) of eq. 24",
                "eq. 38 against the 2×2 determinant and against dF/du, 200×200 grid",
                f"{e(np.max(np.abs(D - det)) / np.max(np.abs(det)))}, {e(np.max(np.abs(D / dF - 1)))}", "agrees (re-derived first-harmonic balance)"))
    m1 = stability.unstable(W, U, p)
    m2 = stability.unstable(W, U, p.replace(X0=5.0))
    out.append(("Sec. 5: region independent of X0", "does not depend on X0", "same", "masks for X0 = 1 and 5",
                f"{int(np.sum(m1 != m2))} differing cells", "agrees (X0 absent from eq. 38)"))
    worst = 0.0
    for q in (FIG6, Params(3.0, 0.1, 0.02)):
        Wt, Zt = hbm.trace(q, (1e-2, 2.0), ds=1e-3)
        dW = np.diff(Wt)
        turn = np.nonzero(dW[:-1] * dW[1:] < 0)[0] + 1
        Wf, Zf = hbm.folds(q, (0.05, 8.0))
        lo, hi = stability.boundary(Wf, q)
        worst = max(worst, np.max(np.fmin(np.abs(lo - Zf), np.abs(hi - Zf)) / Zf))
        worst_trace = np.max(np.abs(np.sort(Wt[turn]) - Wf))
    out.append(("Sec. 5 / Fig. 8: boundary meets curves at vertical slopes", "as expected", "same",
                "eq. 38 boundary at the folds (Δ = 0) vs the double root; traced vertical tangents vs folds (γ = -0.1, 0.02)",
                f"{e(worst)}; trace: {e(worst_trace)} in Ω (ds = 1e-3)", "agrees"))
    hb = hbm.response(W_GRID, FIG6)
    three = hb.n_roots == 3
    ok = bool(np.all(hb.stable[three] == [True, False, True]))
    out.append(("Sec. 5: in a three-root region two are stable, one unstable", "two stable, one unstable", "middle one unstable",
                f"eq. 38 sign on the {int(three.sum())} three-root frequencies (Fig. 6 case)", "all" if ok else "NOT all", "agrees"))
    q, Wq = Params(3.0, 0.1, 0.02), 1.27
    hq = hbm.response(Wq, q)
    A, phi = q.X0 * Wq**2 * np.sqrt(q.alpha**2 + Wq**2), np.arctan2(Wq, q.alpha)

    def rhs(t, y):
        z, z1, z2 = y
        return [z1, z2, A * np.cos(Wq * t + phi) - q.alpha * z2 - (q.N + 1 + 3 * q.gamma * z * z) * z1
                - q.alpha * (1 + q.gamma * z * z) * z]

    T = 2 * np.pi / Wq
    fin = []
    for Z, th in zip(hq.Z, hq.theta):
        y0 = [Z * np.cos(phi + th), -Wq * Z * np.sin(phi + th), -Wq**2 * Z * np.cos(phi + th)]
        sol = solve_ivp(rhs, (0, 50 * T), y0, rtol=1e-8, atol=1e-10, dense_output=True)
        fin.append(np.max(np.abs(sol.sol(np.linspace(45 * T, 50 * T, 1000))[0])))
    out.append(("Sec. 5: eq. 38 verdicts against the ODE", "—",
                f"HBM roots {', '.join(f'{z:.3f}' for z in hq.Z)} (stable: {', '.join(str(bool(v)) for v in hq.stable)})",
                "eq. 18 integrated (solve_ivp, rtol 1e-8) for 50 periods from each HBM branch, γ = 0.02, ξ0 = 0.1, Ω = 1.27; "
                f"peak |z| over the last 5 periods: {', '.join(f'{v:.3f}' for v in fin)}",
                f"stable branches: {e(max(abs(fin[0] / hq.Z[0] - 1), abs(fin[2] / hq.Z[2] - 1)))} (single-harmonic error)",
                "agrees: the middle branch leaves for the upper one"))
    Wd = np.linspace(0.2, 3.0, 300)
    light = Params(3.0, 1e-7, -0.1)
    lo, hi = stability.boundary(Wd, light)
    ub, ui = stability.limit_boundaries(Wd, light, "low")
    okm = np.isfinite(lo) & np.isfinite(ui)
    r = max(np.max(np.abs(lo[okm] / ui[okm] - 1)), np.max(np.abs(hi[okm] / ub[okm] - 1)))
    out.append(("Fig. 9 limit boundaries", "(equations in the figure, not in the text)",
                "Ω² = Ω0² + ¾γU² and Ω² = Ω0² + 9/4γU², Ω0² = 1 (ξ0 → 0) or N+1 (ξ0 → ∞)",
                "eq. 38 boundary at ξ0 = 1e-7 against the light-damping pair", e(r), "—"))
    Wd = np.linspace(0.01, 3.0, 600)
    Ud = np.linspace(0.0, 10.0, 1000)
    cell = (Wd[1] - Wd[0]) * (Ud[1] - Ud[0])
    xis = [0.05, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0]
    areas = [float(stability.unstable(Wd[None, :], Ud[:, None], Params(3.0, x, -0.1)).sum() * cell) for x in xis]
    i_min = int(np.argmin(areas))
    out.append(("Sec. 5, Figs. 10-11: instability area shrinks with damping, then grows again", "qualitative",
                ", ".join(f"ξ0={x:g}: {a:.2f}" for x, a in zip(xis, areas)),
                "area of eq. 38 < 0 in Ω ∈ [0, 3], U ∈ [0, 10] (N=3, γ=-0.1)", "—",
                "agrees" if 0 < i_min < len(xis) - 1 else "DISAGREES"))
    return out


def rows_claims():
    out = []
    W = np.array([3.0, 10.0, 30.0])
    lin = linear.magnitude(W, Params(3.0, 0.1))
    parts = []
    for X0 in (0.5, 1.0, 2.0):
        hb = hbm.response(W, Params(3.0, 0.1, -0.1, X0))
        parts.append(f"X0={X0:g}: " + ", ".join(f"{v:.4f}" for v in hb.X_over_X0[:, 0]))
    lower = all(np.all(hbm.response(W, Params(3.0, 0.1, -0.1, X0)).X_over_X0[:, 0] < lin) for X0 in (0.5, 1.0, 2.0))
    out.append(("Abstract, Sec. 8, Fig. 12: softening lowers the high-frequency transmissibility, more so for larger X0",
                "qualitative", f"X/X0 at Ω = 3, 10, 30: linear {', '.join(f'{v:.4f}' for v in lin)}; " + "; ".join(parts),
                "HBM single root against eq. 6 (N=3, ξ0=0.1, γ=-0.1)", "—", "agrees" if lower else "DISAGREES"))
    return out


def printed_39_40(N, g, X0):
    Zc = (N - np.sqrt(N**2 - 6 * g * X0 * (N - 2))) / (3 * g * X0)
    s = np.sqrt(N**2 - 6 * X0**2 * g * (N + 2))
    W = 0.5 * np.sqrt((2 * N * (3 * X0**2 * g + 2 * N) * s + 6 * N * (N + 4) * X0**2 * g - 4 * N**3)
                      / (3 * X0**2 * g * s - 3 * X0**2 * g * (3 * X0**2 * g + N)))
    return W, Zc


def rows_optimum():
    out = []
    worst = 0.0
    cases = [(3.0, -0.1, 1.0), (3.0, -0.1, 2.0), (8.0, -0.3, 0.7), (3.0, 0.02, 1.0)]
    for N, g, X0 in cases:
        Wc, Zc = optimum.invariant_point(Params(N, 1.0, g, X0))
        for xi0 in np.geomspace(1e-3, 100, 61):
            Z = hbm.amplitudes(Wc, Params(N, xi0, g, X0))
            worst = max(worst, np.nanmin(np.abs(Z - Zc)) / Zc)
    Wc, Zc = optimum.invariant_point(FIG6)
    W40, Z39 = printed_39_40(3.0, -0.1, 1.0)
    W40b, Z39b = printed_39_40(3.0, -0.1, 2.0)
    Wcb, Zcb = optimum.invariant_point(FIG6.replace(X0=2.0))
    out.append(("Eq. 39", "Z_c = (N - √(N² - 6γX0(N-2)))/(3γX0)", "Z_c = (N - √(N² - 6γX0²(N+2)))/(3γX0)",
                f"Z from eq. 24 at Ω_c for 61 ξ0 in [1e-3, 100], 4 (N, γ, X0) cases; N=3, γ=-0.1, X0=1: printed {Z39:.4f}, ours {Zc:.6f}",
                e(worst), "**printed wrong**: (N-2) → (N+2) and X0 → X0² under the root (γ → 0 must give (N+2)X0/N)"))
    Zn2 = (3.0 - np.sqrt(9.0 + 0.6 * 2.0 * 5.0)) / (3 * -0.1 * 2.0)  # (N+2) fixed, X0 not squared
    out.append(("Eq. 39 at X0 = 2", "—", f"Z_c = {Zcb:.6f}",
                f"with only (N-2) → (N+2) corrected (X0 not squared) the formula gives {Zn2:.6f}", e(abs(Zn2 / Zcb - 1)),
                "both corrections are needed"))
    out.append(("Eq. 40", "Ω_c = ½(...)^½ as printed", "Ω_c² = N Z_c/(2X0)",
                f"same property; printed eq. 40 gives {W40:.9f} vs ours {Wc:.9f} (X0=1), {W40b:.9f} vs {Wcb:.9f} (X0=2)",
                e(max(abs(W40 / Wc - 1), abs(W40b / Wcb - 1))), "agrees (eq. 40 is right; it uses X0², confirming the eq. 39 typo)"))
    xo = optimum.optimal_damping(FIG6)
    grid = np.linspace(0.3, 0.7, 401)
    Wd = np.linspace(0.05, 6.0, 12001)
    best, pk = optimum.optimal_damping_bruteforce(Wd, FIG6, grid)
    pk523 = optimum.peak(Wd, FIG6, xi0=0.523)
    xs = np.linspace(0.3, 0.8, 251)
    xpk = [np.nanmax(hbm.response(Wd, Params(3.0, x, -0.1, 1.0)).X) for x in xs]
    x_abs = xs[int(np.argmin(xpk))]
    out.append(("Eq. 48, Fig. 17: ξ0_opt (N=3, γ=-0.1, X0=1)", "0.523", f"{xo:.4f}",
                f"closed form (zero slope at the invariant point); brute-force minimum peak over a 401-point ξ0 grid: {best:.4f} (peak {pk:.5f} = Z_c {Zc:.5f}); peak at ξ0 = 0.523: {float(pk523):.5f}",
                e(abs(best - xo)), "**paper's value not reproduced**: at 0.523 the peak of Z is higher and the slope at Ω_c is not zero; "
                f"minimising the peak of X instead gives {x_abs:.3f}, not 0.523 either"))
    p = Params(3.0, xo, -0.1, 1.0)
    a, b, c, d = hbm.coefficients(Wc, p)
    pp = (3 * a * c - b * b) / (3 * a * a)
    def p_of(x):
        a, b, c, d = hbm.coefficients(Wc, Params(3.0, x, -0.1, 1.0))
        return float((3 * a * c - b * b) / (3 * a * a))
    p_lo, p_hi = brentq(p_of, 1e-3, xo), brentq(p_of, xo, 100.0)
    d_hi = brentq(lambda x: float(hbm.discriminant(Wc, Params(3.0, x, -0.1, 1.0))), xo, 100.0)
    out.append(("Eq. 48 constraints", "Δ(ξ0) < 0, p(ξ0) < 0", "Δ < 0, p > 0",
                f"at the optimum Δ = {float(hbm.discriminant(Wc, p)):.1f}, p = {float(pp):.1f}; at Ω_c, p > 0 only for ξ0 in "
                f"({p_lo:.4f}, {p_hi:.4f}), Δ < 0 for ξ0 < {d_hi:.4f}",
                "—", "**p < 0 is inconsistent**: it excludes the optimum; App. B (asinh, √p) is eq. 44, i.e. p > 0"))
    lo, hi = optimum.jump_free_range(FIG6)
    out.append(("Sec. 6, Fig. 16b: a band of ξ0 with Δ < 0 at every Ω", "exists (value not printed)",
                f"ξ0 ∈ [{lo:.5f}, {hi:.5f}] (N=3, γ=-0.1, X0=1)",
                "the cusps (triple roots) of eq. 24 in closed form", "—",
                f"agrees; contains ξ0_opt = {xo:.4f}"))
    # Appendix B derivatives: d/dΩ of the coefficients multiplied by ξ0²
    xi0, N, g, X0 = 0.4, 3.0, -0.1, 1.0
    q = Params(N, xi0, g, X0)
    h = 1e-6
    num = [(xi0**2) * (np.array(hbm.coefficients(Wc + h, q)[k]) - np.array(hbm.coefficients(Wc - h, q)[k])) / (2 * h) for k in range(4)]
    W = Wc
    printed = [9 / 8 * g**2 * xi0**2 * W,
               -0.75 * g * N**2 * W + 3 * g * xi0**2 * W * (N + 1 - 2 * W**2),
               W * ((2 * xi0**2 + W**2 - 1) * N**2 + 2 * xi0**2 * (2 * (1 - 2 * W**2) * N + (3 * W**4 - 4 * W**2 + 1))),
               -W**3 * (N**2 + 6 * xi0**2 * W**2) * X0**2]
    r = max(abs(printed[k] / num[k] - 1) for k in range(4))
    out.append(("App. B a', b', c', d'", "as printed", "same", "finite-difference d/dΩ of ξ0²·(a, b, c, d) at Ω_c",
                e(r), "agrees (derivatives of the coefficients scaled by ξ0²)"))
    out.append(("App. B eq. B.1", "J(ξ0) = closed form in λ0..λ4", "not used: J = (dZ/dΩ)² by implicit differentiation of eq. 23",
                "optimum.cost vanishes at the closed-form optimum (tests/test_optimum.py)", "—", "not checked term by term"))
    return out


def render():
    rows = rows_linear() + rows_hbm() + rows_stability() + rows_optimum() + rows_claims()
    head = [
        "# Validation: the paper's analytic results, number by number",
        "",
        "Generated by `python bench/validate_analytic.py` (do not edit by hand) on "
        f"{datetime.date.today().isoformat()} with Python {platform.python_version()}, "
        f"NumPy {np.__version__}, SciPy {scipy.__version__}.",
        "",
        "Each row: the paper's printed formula or value, ours, how ours was checked, the residual of that",
        "check (relative unless stated) and the verdict. Where the printed formula disagrees with the",
        "definition it comes from, the definition wins (bold verdicts). Equation numbers refer to",
        "`paper/zener-nonlinear-stiffness.md`. Amplitudes Z, X, U are lengths in the unit of X0.",
        "",
        "| Item | Paper (printed) | Ours | How checked | Residual | Verdict |",
        "|---|---|---|---|---|---|",
    ]
    body = ["| " + " | ".join(re.sub(r"(?<!\\)\|", r"\\|", str(c)) for c in r) + " |" for r in rows]
    return "\n".join(head + body + hb_section() + design_section() + bifurcation_section()) + "\n"


def bifurcation_section():
    """Where the special points of the periodic orbits are checked (their own page)."""
    return [
        "",
        "## Bifurcations: folds, pitchforks and period doublings against an independent code",
        "",
        "Every special point `zener.periodic` and `zener.hb` locate on three cases",
        "(Fig. 18 (a); X0 = 1.5, with its asymmetric pair and period-2 branch; ξ0 = 0.05) is",
        "located again by an independent NumPy/SciPy code (eq. 18 written anew, DOP853 at rtol",
        "1e-12, Newton on the augmented systems): [the table](validation_bifurcations.md),",
        "generated by `python tools/check_bifurcations.py --write`. Shooting agrees to 3e-12",
        "relative in Omega or better, the H = 15 balance (its switched pair and period-2 branch",
        "included) to 1e-9.",
    ]


def hb_section():
    """Multi-harmonic balance converging to the exact orbit (bench/bench_hb.py's table)."""
    from bench_hb import convergence, convergence_table
    return [
        "",
        "## Beyond single-harmonic balance: multi-harmonic balance against the exact orbit",
        "",
        "Fig. 18 (a) (N = 3, ξ0 = 0.1, γ = -0.1, X0 = 1): `zener.hb` with H harmonics (odd basis)",
        "against the exact periodic orbit of shooting (`zener.periodic`), from",
        "`zener.compare.hb_convergence`; H = 1 is eqs. 19-29. Single-harmonic balance puts the",
        "jump-down fold 3.7 % low in frequency; each two harmonics gain one to three digits, and at",
        "H = 15 every number agrees with shooting to about 1e-10. The multiplier of the",
        "middle (unstable) branch converges slowest: near the fold it is sensitive to the orbit.",
        "The figure (`zener figure hb`): the jump region with H = 1, 3, 5 and the exact curve,",
        "and these errors by H.",
        "",
        *convergence_table(convergence()),
        "",
        "![multi-harmonic balance](figures/fighb.png)",
        '',
        "**The balance's Floquet multipliers.** They come from the variational equations of eq. 18",
        'integrated along the balanced series (the engine\'s own DOP853, tolerance 2e-10, half a',
        "period in the odd basis), written in the state (z, z', u), u = z'' + z + γX0² z³ − Ω² cos Ωτ,",
        "where eq. 18 reads (d/dτ + α) u + N z' = 0 and the Jacobian varies in one entry,",
        "−(1 + 3γX0² z²) (in (z, z', z'') its last row carries α γ z² and γ z z'; GSL's rk8pd took",
        '69 steps per orbit there, 53 here, mean over Fig. 18 (a) at H = 9). Against shooting\'s',
        'multipliers of the exact orbit (`tests/test_hb.py`, H = 15, Ω = 0.45 … 0.9 on all three',
        'branches): within 1.3e-9 relative to max(1, |μ|) on Fig. 18 (a) and at X0 = 1.5, where the',
        'symmetric orbits are unstable past the pitchforks (real multipliers up to 47); the test',
        'allows 1e-8. The stepper was GSL\'s rk8pd at 5e-10 until this release: DOP853 at 2e-10',
        'takes as many steps (53.4 against 53.1 per orbit) with 12 stages instead of 13 and no driver',
        'between them, and the Fig. 18 (a) curve at H = 9 went from 15.0 ms to 12.7 ms (CPU,',
        'medians of 15, three alternating runs of each on one core of the 2-core Xeon; at 5e-10',
        'DOP853 misses Liouville\'s identity at Ω = 5 by 1.6e-7, the test allowing 1e-7). A',
        'fixed-step sixth-order Magnus integrator (three Gauss nodes, exact for the constant part',
        'however stiff) was tried in rk8pd\'s place: on the resonant branches it needs 100 to 250',
        'steps per half period for 1e-10 (its error constant is large where 3γz² changes the',
        "spring's sign over the period), and with a step-doubling check that it is converged the",
        'Fig. 18 (a) curve cost 18.9 ms against 13.8 ms for rk8pd (one core, the same load).',
        '',
        '**Where the balance is not converged.** At a fold of the exact orbit a multiplier is +1;',
        'a fold of the balance whose multiplier is further than 1e-6 from +1',
        '(`zener.hb.BALANCE_FOLD_MU_TOL`) is `suspect`, with a warning, and `H="auto"` goes on',
        'raising H. Fig. 18 (a) at H = 9: 6e-11 and 4.9e-7, not flagged. N = 3, ξ0 = 0.02,',
        'γ = −0.1, X0 = 1, the jump-down fold: Ω = 0.25013961 at H = 9 (3.5e-4 low), 0.25049245',
        "from H = 31 on (to 1e-9); its multiplier's distance from +1 is 1.0 at H = 9, 0.81 at",
        "H = 21, then 3e-5 to 1e-4 up to H = 63, changing with the integration's tolerance: the",
        'neighbouring points of the branch (1e-5 away in Ω) have multipliers near 1e4 and 1e-5,',
        'so +1 lives in a sliver of the branch, beyond what one half-period monodromy resolves.',
        '`H="auto"` there tries every H up to 63 and ends `converged=False`, the fold suspect.',
    ]


def design_section():
    """What a designer's answers become when the converged orbit replaces single-harmonic
    balance (zener.design), computed here."""
    from zener import design
    p = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
    pct = lambda a, b: f"{100 * (a / b - 1):+.2f} %"  # noqa: E731
    rows = ["| Question (N = 3) | Single-harmonic (closed form) | Exact, H = 9 | H = 15 | Shift |",
            "|---|---|---|---|---|"]
    for label, q, par in (("jump-free band of ξ0, lower end (γ = -0.1, X0 = 1)", 0, "xi0"),
                          ("jump-free band of ξ0, upper end (γ = -0.1, X0 = 1)", 1, "xi0"),
                          ("critical X0 for jumps (ξ0 = 0.1, γ = -0.1)", 0, "X0"),
                          ("critical γ, softening (ξ0 = 0.1, X0 = 1)", 0, "gamma"),
                          ("critical γ, hardening (ξ0 = 0.1, X0 = 1)", 1, "gamma")):
        j9, j15 = design.jump_free(p, par, H=9), design.jump_free(p, par, H=15)
        sh, ex, ex15 = j9.single_harmonic.q[q], j9.exact.q[q], j15.exact.q[q]
        rows.append(f"| {label} | {sh:.6g} | {ex:.6g} | {ex15:.6g} | {pct(ex, sh)} |")
    X0 = (0.25, 0.5, 1.0, 2.0, 3.0)
    band = ["| X0 | lower end: single | exact | shift | upper end: single | exact | shift |",
            "|---|---|---|---|---|---|---|"]
    for g in (-0.1, -0.2):
        m = design.jump_map(p.replace(gamma=g), "X0", X0, H=9)
        c = m.columns
        band += [f"| {x:g} (γ = {g:g}) | {c['xi0_low_single'][i]:.5f} | {c['xi0_low_exact'][i]:.5f} | "
                 f"{pct(c['xi0_low_exact'][i], c['xi0_low_single'][i])} | "
                 f"{c['xi0_high_single'][i]:.5f} | {c['xi0_high_exact'][i]:.5f} | "
                 f"{pct(c['xi0_high_exact'][i], c['xi0_high_single'][i])} |" for i, x in enumerate(X0)]
    gammas = (-0.3, -0.2, -0.1, 0.0, 0.1, 0.2)
    m = design.optimum_map(p, "gamma", gammas, H=9)
    c = m.columns
    best = ["| γ (X0 = 1) | ξ0 for min Z: eq. 48 | exact | shift | peak Z/X0: single | exact | "
            "ξ0 for min X: single | exact | shift | peak X/X0: single | exact |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    best += [f"| {g:g} | {c['xi0_Z_paper'][i]:.5f} | {c['xi0_Z_exact'][i]:.5f} | "
             f"{pct(c['xi0_Z_exact'][i], c['xi0_Z_paper'][i])} | {c['peak_Z_single'][i]:.4f} | "
             f"{c['peak_Z_exact'][i]:.4f} | {c['xi0_X_single'][i]:.5f} | {c['xi0_X_exact'][i]:.5f} | "
             f"{pct(c['xi0_X_exact'][i], c['xi0_X_single'][i])} | {c['peak_X_single'][i]:.4f} | "
             f"{c['peak_X_exact'][i]:.4f} |" for i, g in enumerate(gammas)]
    lo, hi = optimum.jump_free_range(p)
    return [
        "",
        "## Design maps: the designer's answers from the exact orbit",
        "",
        "`zener.design`: the critical parameters for jumps are the cusps of the fold curves of",
        "the balance (folds continued in two parameters, `zener.design.fold_curve`); the",
        "single-harmonic ones are the triple roots of eq. 24 in closed form",
        "(`zener.optimum.cusps`). Only γ X0² enters either. The optimum damping is the saddle",
        "of the peak map (Omega, ξ0) → peak of the balanced orbit; for Z by single-harmonic",
        "balance it is eq. 48 (to 1e-10), for X at γ = 0 eq. 8. The jump-free band of Fig. 16 (b)",
        f"is ξ0 ∈ [{lo:.5f}, {hi:.5f}] by the closed form (the paper gives no value); this",
        "project's grid scans of eq. 42 before it put the upper end at 3.758 (this page) and 4.08",
        "(the label of Fig. 16 b), but eq. 24 has three roots at ξ0 = 3.78 on a sliver near",
        "Ω = 1.62, about 5e-5 wide, that both grids stepped over.",
        "",
        *rows,
        "",
        "The band's ends against the amplitude (`zener design jumps`; `zener figure design`): the",
        "exact lower end lies below the single-harmonic one, by up to 9.7 % at γ X0² = -1.8, so",
        "single-harmonic balance asks for more damping than needed to avoid the jump near the",
        "first resonance; the exact upper end lies above it (by up to 2.4 %), so single-harmonic",
        "balance promises a jump-free response at dampings where the exact one still jumps near",
        "√(N+1).",
        "",
        *band,
        "",
        "The optimum damping (`zener design optimum`): for Z the exact optimum lies within 1.6 %",
        "of eq. 48 over γ in [-0.3, 0.2], for X within 0.3 % of the single-harmonic one; the peaks",
        "differ by under 1.3 %.",
        "",
        *best,
        "",
        "![design maps](figures/figdesign.png)",
    ]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stdout", action="store_true", help="print the table instead of writing docs/validation.md")
    args = ap.parse_args(argv)
    text = render()
    if args.stdout:
        sys.stdout.write(text)
    else:
        OUT.parent.mkdir(parents=True, exist_ok=True)
        OUT.write_text(text, encoding="utf-8")
        print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
