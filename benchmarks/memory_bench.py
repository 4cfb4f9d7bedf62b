"""Peak memory, step rate, first step and counts of real runs: the constants of
:mod:`cutting.estimate` (``python -m benchmarks.memory_bench [--json]``).

For each method and resolution (default: the baseline at 10, 20 and 40 cells across t0) one
fresh process runs the real driver (:func:`cutting.driver.drive`: build, the t = 0 history
row and frame, ``--steps`` steps) into a temporary folder, then times ``--steps`` more steps,
and reports its peak resident memory (:func:`cutting.results.peak_rss_mb`, ``VmHWM``), the particle or
cell count, the first stable step and the rate. The parent fits ``peak RSS = floor + bytes per
unit × count`` (least squares) and compares the counts and the first step with
:mod:`cutting.estimate`'s. Set ``NUMBA_NUM_THREADS=1`` for the one-thread rate the estimate
uses.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np


def child(method: str, resolution: int, steps: int, scene_name: str) -> dict:
    """One run in this process (see the module doc)."""
    if method == "fem":
        from mpi4py import MPI  # noqa: F401  (loads libmpi before dolfinx)
    from cutting import estimate as est
    from cutting import scene as sc
    from cutting.driver import drive
    from cutting.results import peak_rss_mb

    scene = sc.load(scene_name).with_resolution(resolution)
    if method == "sph":
        from sph.run import SPHEngine as Engine
        from sph.run import estimated_dt
    else:
        from fem.run import FEEngine as Engine
        from fem.timestep import estimated_dt
    held = {}

    def make(s):
        e = held["engine"] = Engine(s)
        held["dt0"] = e.dt
        return e

    with tempfile.TemporaryDirectory() as tmp:
        drive(scene, tmp, make, progress=False, max_steps=steps)
    e = held["engine"]
    t = time.perf_counter()
    for _ in range(steps):
        e.step()
    wall = time.perf_counter() - t
    if method == "sph":
        n, n_tool = e.sim.n, int((e.sim.body == e.sim.tool).sum()) if e.sim.tool >= 0 else 0
    else:
        from fem.mesh import TOOL

        n, n_tool = e.model.nc, int(np.count_nonzero(e.info["body"] == TOOL))
    c = est.counts(scene, method)
    return {"method": method, "resolution": resolution, "n": n, "n_tool": n_tool,
            "est_workpiece": c["workpiece"], "est_tool": c["tool"],
            "peak_rss_mib": peak_rss_mb(),
            "dt0": held["dt0"], "dt_rule": estimated_dt(scene),
            "rate": n * steps / wall, "threads": int(os.environ.get("NUMBA_NUM_THREADS", "0"))}


def fit(rows: list[dict]) -> dict:
    """Least-squares ``peak RSS = floor + per-unit × n`` over ``rows`` of one method."""
    n = np.array([r["n"] for r in rows], float)
    rss = np.array([r["peak_rss_mib"] for r in rows], float)
    per, floor = np.polyfit(n, rss, 1)
    err = np.max(np.abs(floor + per * n - rss) / rss)
    return {"floor_mib": float(floor), "kib_per_unit": float(per * 1024.0),
            "max_rel_error": float(err), "rate_at_largest": rows[-1]["rate"],
            "dt_factor": float(np.mean([r["dt0"] / r["dt_rule"] for r in rows]))}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m benchmarks.memory_bench",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--methods", nargs="+", default=["sph", "fem"], choices=["sph", "fem"])
    p.add_argument("--resolutions", nargs="+", type=int, default=[10, 20, 40])
    p.add_argument("--steps", type=int, default=30)
    p.add_argument("--scene", default="baseline")
    p.add_argument("--json", action="store_true", help="print the rows and fits as JSON")
    p.add_argument("--child", nargs=2, metavar=("METHOD", "RES"), help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.child:
        print(json.dumps(child(a.child[0], int(a.child[1]), a.steps, a.scene)))
        return 0
    out = {"rows": [], "fits": {}}
    for m in a.methods:
        rows = []
        for r in a.resolutions:
            cmd = [sys.executable, "-m", "benchmarks.memory_bench", "--child", m, str(r),
                   "--steps", str(a.steps), "--scene", a.scene]
            res = subprocess.run(cmd, capture_output=True, text=True, check=True)
            rows.append(json.loads(res.stdout.strip().splitlines()[-1]))
            if not a.json:
                x = rows[-1]
                print(f"{m} r{r:<4d} n {x['n']:>8,} (tool {x['n_tool']:,}; estimate "
                      f"{x['est_workpiece']:,} + {x['est_tool']:,})  peak RSS "
                      f"{x['peak_rss_mib']:8.1f} MiB  dt0 {x['dt0']:.4g} s (rule "
                      f"{x['dt_rule']:.4g})  {x['rate']:.3g} units-steps/s", flush=True)
        out["rows"] += rows
        out["fits"][m] = f = fit(rows) if len(rows) > 1 else {}
        if not a.json and f:
            print(f"{m}: peak RSS = {f['floor_mib']:.1f} MiB + {f['kib_per_unit']:.3f} KiB × n "
                  f"(max error {100 * f['max_rel_error']:.1f} %); first step / rule "
                  f"{f['dt_factor']:.3f}")
    if a.json:
        print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
