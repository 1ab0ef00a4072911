"""The wheel's smoke test, run by tools/wheel_smoke.sh inside a fresh virtualenv with the
wheel installed, with PATH holding only that venv's bin: no compiler, no gsl-config, no
cmake.  Checks that zener and its extension come from the venv (not a source tree, not an
editable install that would rebuild), that the extension resolves GSL to the copies
auditwheel put in the wheel, then runs a sweep, an hb curve and a figure.
Argument: the PNG to write."""

import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np

import zener
import zener._core
import zener.figures
import zener.hb

site = Path(sysconfig.get_paths()["platlib"]).resolve()
for tool in ("cc", "gcc", "gsl-config", "cmake"):
    assert shutil.which(tool) is None, f"{tool} is on PATH ({shutil.which(tool)}): not a clean test"

# the installed package, not a checkout; no editable hook (which rebuilds on import)
core = Path(zener._core.__file__).resolve()
assert Path(zener.__file__).resolve().is_relative_to(site), f"zener from {zener.__file__}"
assert core.is_relative_to(site), f"zener._core from {core}"
editable = sorted(p.name for p in site.glob("_editable*zener*"))
assert not editable, f"an editable install's hooks in the venv: {editable}"

# libgsl and libgslcblas resolve to the wheel's zener.libs/, never the system's
ldd = subprocess.run(["/usr/bin/ldd", str(core)], capture_output=True, text=True, check=True)
print(ldd.stdout, end="")
gsl = [line.split() for line in ldd.stdout.splitlines() if "libgsl" in line]
assert len(gsl) == 2, f"expected libgsl and libgslcblas in ldd's output:\n{ldd.stdout}"
for fields in gsl:
    assert "not found" not in " ".join(fields), f"unresolved: {' '.join(fields)}"
    where = Path(fields[2]).resolve()
    assert where.parent == site / "zener.libs", f"{fields[0]} resolves to {where}, not the wheel's"

# a sweep of the C engine at 5 frequencies of Fig. 18 (a), away from the escapes
p = zener.figures.FIG18A_PARAMS
r = zener.sweep(np.array([0.1, 0.3, 3.0, 10.0, 100.0]), p)
assert list(r.status) == ["ok"] * 5, f"sweep statuses {list(r.status)}"
print("sweep:", r.summary())

# multi-harmonic balance through the jump region: the two folds of Fig. 18 (a)
branch = zener.hb.continuation(p, (0.5, 1.0))
assert len(branch.folds.Omega) == 2, f"hb folds at {branch.folds.Omega}"
print("hb folds at Omega =", np.round(branch.folds.Omega, 4))

# Fig. 18 on 12 frequencies, saved as PNG
out = Path(sys.argv[1])
zener.figures.figure(18, Omega=np.geomspace(0.1, 100, 12)).savefig(out)
assert out.stat().st_size > 10_000, f"{out}: {out.stat().st_size} bytes"
print(f"figure: {out} ({out.stat().st_size} bytes)")
print("wheel smoke test: ok, PATH =", os.environ["PATH"])
