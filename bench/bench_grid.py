"""Dask overhead of zener.grid: a LocalCluster of 2 one-thread workers vs the local threaded run.

The same grid (>= 40 tasks, the paper's t_end = 600) runs three ways:
``local`` (tasks one after another, each on all cores of the C core),
``cluster`` (LocalCluster, 2 worker processes x 1 thread, tasks as futures,
1 C thread each) and ``cluster+store`` (the same, every task written to a
Zarr store as it arrives).  Throughput is tasks/s and points/s over the run;
the target is cluster >= 80 % of local.  Cluster start-up is reported apart.

Usage::

    .venv/bin/python bench/bench_grid.py [--quick] [--repeat 2] [--out bench/results]
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time

import numpy as np

from _common import write_results
from zener.grid import grid

TARGET = 0.80        # cluster throughput / local throughput
N_WORKERS = 2
GRID = dict(Omega=np.geomspace(0.1, 100.0, 100), N=3.0, xi0=np.geomspace(0.01, 1.0, 6),
            gamma=[-0.1, 0.01], t_end=600.0, block=25)      # 4 blocks x 12 sets = 48 tasks
QUICK = dict(GRID, t_end=100.0)                             # same tasks, 1/6 of the time


def measure(label: str, run) -> tuple:
    """Run one grid; (row of throughput numbers, its Dataset)."""
    start = time.perf_counter()
    ds = run()
    wall = time.perf_counter() - start
    tasks, points = ds.attrs["tasks_run"], int(ds.status.size)
    row = dict(mode=label, tasks=tasks, points=points, wall_s=round(wall, 3),
               tasks_per_s=round(tasks / wall, 3), points_per_s=round(points / wall, 2),
               statuses={str(s): int(n) for s, n in
                         zip(*np.unique(ds.status.values, return_counts=True))})
    print(f"{label:14s} {tasks} tasks, {points} points in {wall:.2f} s: "
          f"{row['tasks_per_s']:.2f} tasks/s, {row['points_per_s']:.1f} points/s", flush=True)
    return row, ds


def data_only(ds):
    """The Dataset without its attributes (which include the run's wall time)."""
    out = ds.copy()
    out.attrs = {}
    return out


def markdown(result: dict) -> str:
    lines = ["# zener.grid: Dask overhead on this machine", "",
             f"Command: `{result['command']}`", "",
             f"Grid: {result['grid']}; {result['cores']} cores, Python {result['python']}.",
             f"LocalCluster start-up (2 worker processes, not in the times below): "
             f"{result['cluster_startup_s']:.2f} s.", "",
             f"Best of {result['repeat']} alternated runs per mode (all walls, s: "
             f"{result['all_wall_s']}).", "",
             "| mode | tasks | points | wall (s) | tasks/s | points/s | vs local |",
             "|---|---|---|---|---|---|---|"]
    local = result["runs"][0]["points_per_s"]
    for r in result["runs"]:
        lines.append(f"| {r['mode']} | {r['tasks']} | {r['points']} | {r['wall_s']:.2f} | "
                     f"{r['tasks_per_s']:.2f} | {r['points_per_s']:.1f} | "
                     f"{r['points_per_s'] / local:.0%} |")
    verdict = "meets" if result["ratio"] >= TARGET else "misses"
    lines += ["", f"Cluster / local throughput: **{result['ratio']:.0%}** "
              f"(target {TARGET:.0%}: {verdict} it).  With the store: "
              f"{result['ratio_store']:.0%}.  Cluster results equal the local ones value for "
              f"value: {result['identical']}.", "",
              f"The machine is shared with other jobs (1/5/15-min load average before and "
              f"after: {result['load_average_before_after']}), so the ratios carry noise of "
              f"some 10 %.", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="t_end = 100 instead of 600")
    ap.add_argument("--repeat", type=int, default=2,
                    help="runs of local and cluster, alternated; the best of each counts "
                         "(default %(default)s)")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "results"),
                    help="directory for grid.json and grid.md (default %(default)s)")
    args = ap.parse_args(argv)
    settings = QUICK if args.quick else GRID

    from distributed import Client, LocalCluster
    load_before = [round(x, 2) for x in os.getloadavg()]
    start = time.perf_counter()
    cluster = LocalCluster(n_workers=N_WORKERS, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    client = Client(cluster)
    client.run(lambda: __import__("zener.grid"))   # workers import the package once
    startup = time.perf_counter() - start
    runs = {"local": [], "cluster": [], "cluster+store": []}
    try:
        for i in range(args.repeat):   # alternated, so both modes see the same machine load
            runs["local"].append(measure("local", lambda: grid(**settings)))
            runs["cluster"].append(measure("cluster", lambda: grid(**settings, client=client)))
        with tempfile.TemporaryDirectory() as tmp:
            runs["cluster+store"].append(measure("cluster+store", lambda: grid(
                **settings, client=client, store=os.path.join(tmp, "grid.zarr"))))
    finally:
        client.close()
        cluster.close()

    (local, ds_local), (on_cluster, ds_cluster), (stored, _) = (
        max(rows, key=lambda r: r[0]["points_per_s"]) for rows in runs.values())
    ratio = on_cluster["points_per_s"] / local["points_per_s"]
    result = dict(
        command=" ".join([".venv/bin/python bench/bench_grid.py",
                          *(sys.argv[1:] if argv is None else argv)]),
        load_average_before_after=[load_before, [round(x, 2) for x in os.getloadavg()]],
        grid=(f"{len(settings['Omega'])} Omega x {len(settings['xi0'])} xi0 x "
              f"{len(settings['gamma'])} gamma, N = {settings['N']}, block = "
              f"{settings['block']}, t_end = {settings['t_end']}"),
        cores=os.cpu_count(), python=platform.python_version(),
        cluster_startup_s=round(startup, 3), repeat=args.repeat,
        runs=[local, on_cluster, stored],
        all_wall_s={mode: [r["wall_s"] for r, _ in rows] for mode, rows in runs.items()},
        ratio=round(ratio, 3), ratio_store=round(stored["points_per_s"] / local["points_per_s"],
                                                 3),
        target=TARGET, meets_target=bool(ratio >= TARGET),
        identical=bool(data_only(ds_local).identical(data_only(ds_cluster))))
    write_results(args.out, "grid", result, markdown(result))
    print(f"cluster / local = {ratio:.0%} (target {TARGET:.0%}); wrote {args.out}/grid.json, "
          f"grid.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
