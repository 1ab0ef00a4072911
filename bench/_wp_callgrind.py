"""``bench_steppers.py --callgrind``: instructions per step and per right-hand-side
evaluation of the engine's explicit methods and numbalsoda's dop853, by valgrind's callgrind.

One point: Fig. 18 (a)'s isolator at Omega = 2, rtol 1e-8, atol 1e-11, 600 time units.
The engine runs bench/profile_point.c (CMake's Release build with symbols), counted
inside ``zener_solve``; numbalsoda runs in Python with the numba cfunc of _common.py,
counted inside ``dop853_wrapper`` (its output sampling at 256 per period included, as the
engine's window analysis is).  Evaluations: the calls of the engine's ``rhs`` (model.c)
and of numbalsoda's Fortran ``rhs`` trampoline as callgrind counts them; a native kernel
with the right-hand side inlined has none, and its row says so.  Needs valgrind
(``apt-get install -y valgrind``) and CMake.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

from _common import REPO_DIR

OMEGA, RTOL = 2.0, 1e-8
BUILD = REPO_DIR / "build" / "profile"
NUMBALSODA = f"""
import sys; sys.path.insert(0, {str(REPO_DIR / 'bench')!r})
import numpy as np, numbalsoda, zener
from _common import eq18_cfunc, eq18_coefficients
from _wp_peers import window_times
te = window_times({OMEGA})
data = np.array(eq18_coefficients(zener.Params(3.0, 0.1, -0.1), {OMEGA}) + (0.0,))
numbalsoda.dop853(eq18_cfunc().address, np.array([1.0, 0.0, 0.0]), te, data=data,
                  rtol={RTOL}, atol={RTOL * 1e-3}, mxstep=10**9)
"""


def callgrind(cmd, collect, outfile):
    """(instructions inside ``collect``, {function: calls}) of one run of ``cmd``."""
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={outfile}",
                    "--collect-atstart=no", f"--toggle-collect={collect}"] + cmd,
                   check=True, capture_output=True, text=True)
    total, calls, names, cfn = 0, {}, {}, None
    with open(outfile, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith(("summary:", "totals:")):
                total = max(total, int(line.split()[1]))
            elif line.startswith(("cfn=", "fn=")):  # a name is given once, at its first id
                m = re.match(r"c?fn=\((\d+)\)(?: (.*))?", line.strip())
                if m:
                    if m.group(2):
                        names[m.group(1)] = m.group(2)
                    cfn = names.get(m.group(1)) if line.startswith("cfn=") else None
            elif line.startswith("calls=") and cfn:
                calls[cfn] = calls.get(cfn, 0) + int(line.split("=")[1].split()[0])
    return total, calls


def main(outdir) -> int:
    if not shutil.which("valgrind"):
        print("valgrind not found: apt-get install -y valgrind", file=sys.stderr)
        return 1
    subprocess.run(["cmake", "-S", str(REPO_DIR), "-B", str(BUILD), "-DZENER_BENCH=ON",
                    "-DBUILD_TESTING=OFF", "-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_C_FLAGS=-g"],
                   check=True, capture_output=True)
    subprocess.run(["cmake", "--build", str(BUILD), "--target", "profile_point"], check=True,
                   capture_output=True)
    from zener._solvers.binding import STEPPERS
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for m in [m for m, row in STEPPERS.items()
                  if row["native"] or (row["explicit"] and row["order"] >= 5)]:
            out = subprocess.run([str(BUILD / "profile_point"), m, str(OMEGA), str(RTOL)],
                                 capture_output=True, text=True).stdout
            steps = int(re.search(r"steps (\d+)", out).group(1))
            ir, calls = callgrind([str(BUILD / "profile_point"), m, str(OMEGA), str(RTOL)],
                                  "zener_solve", os.path.join(tmp, f"cg.{m}"))
            nfev = calls.get("rhs")
            rows.append(dict(contender=f"engine {m}", steps=steps, instructions=ir, nfev=nfev,
                             note="" if nfev else "right-hand side inlined: no call to count"))
            print(rows[-1], flush=True)
        ir, calls = callgrind([sys.executable, "-c", NUMBALSODA], "dop853_wrapper",
                              os.path.join(tmp, "cg.nb"))
        nfev = next((v for k, v in calls.items() if "c_interface_MOD_rhs" in k), None)
        # Hairer's DOP853: 11 new stages per attempt, 3 more for the dense output of each
        # accepted step, 2 to start; rejections (few here) counted as accepted
        steps = round((nfev - 2) / 14) if nfev else None
        rows.append(dict(contender="numbalsoda dop853", steps=steps, instructions=ir, nfev=nfev,
                         note="steps = (evaluations - 2) / 14"))
        print(rows[-1], flush=True)
    md = [f"Fig. 18 (a)'s isolator at Omega = {OMEGA:g}, rtol {RTOL:g}, atol 1e-3 rtol, 600 "
          "time units (`python bench/bench_steppers.py --callgrind`).", "",
          "| contender | steps | f evaluations | instructions | per step | per f evaluation "
          "| note |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        per_f = f"{r['instructions'] / r['nfev']:,.0f}" if r["nfev"] else "–"
        per_step = f"{r['instructions'] / r['steps']:,.0f}" if r["steps"] else "–"
        md.append(f"| {r['contender']} | {r['steps'] or '–'} | {r['nfev'] or '–'} | "
                  f"{r['instructions']:,} | {per_step} | {per_f} | {r['note']} |")
    result = {"omega": OMEGA, "rtol": RTOL, "rows": rows, "md": md}
    os.makedirs(outdir, exist_ok=True)
    with open(os.path.join(outdir, "steppers_callgrind.json"), "w", encoding="utf-8") as f:
        json.dump(result, f, indent=2)
        f.write("\n")
    print("\n".join(md))
    return 0
