"""FE on MPI: cell-steps per second of the explicit FE step serially and on R ranks
(``mpiexec -n R``, :mod:`fem.parallel`), and the speed-up.

Run: ``python -m benchmarks mpi [--ranks 2] [--resolution 28] [--steps 500] [--warmup 200]
[--into-cut] [--scene NAME] [--set KEY=VALUE ...] [--json]`` (or ``python -m
benchmarks.mpi_bench ...``).

The scene (default the report's baseline: +30° rake, elastic tool, friction, bulk viscosity,
deletion) at ``--resolution`` cells across t0 (28: 27,817 cells; the issue asks for ≥ 20k) is
built once per run — serially, then under ``mpiexec -n R`` (the ``mpiexec`` beside
``sys.executable``) — each a fresh process with one numba thread per process
(``CUTBENCH_THREADS=1``, so the serial run is one core and R ranks are R cores). Each
advances ``--warmup`` steps (compilation, caches; ``--into-cut``: then on until the tool
carries a load, the workpiece starting one fine spacing away), then times ``--steps`` steps
of :meth:`fem.run.FEEngine.step`: wall time from a barrier to the slowest rank's end, and each
rank's CPU time. Set-up, output and the run driver are not timed.

``cell_steps_per_s`` = cells (all ranks) × steps / wall; ``speedup`` = the R-rank figure over
the serial one. Timings on a shared machine mean little: the load average before and after is
printed; run it on an idle machine for the figure.

``--json``: one object ``{"benchmark": "mpi", "scene", "resolution", "steps", "warmup",
"into_cut", "cpus", "load_before", "load_after", "runs": [{"ranks", "cells", "steps",
"wall_s", "cpu_s" (per rank), "step_s", "cell_steps_per_s", "fc"}], "speedup"}`` (``fc``:
the clamp Fc [N/m] after the timed steps, the same on every rank count up to round-off).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

TAG = "MPI_BENCH "


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m benchmarks mpi", description=__doc__.split(
        "\n\n")[0])
    p.add_argument("--ranks", type=int, default=2, help="MPI ranks to compare with serial")
    p.add_argument("--resolution", type=int, default=28, help="cells across t0 (28: ≥ 20k cells)")
    p.add_argument("--steps", type=int, default=500, help="steps timed")
    p.add_argument("--warmup", type=int, default=200, help="steps before timing")
    p.add_argument("--into-cut", action="store_true",
                   help="after the warm-up, step on until the tool carries a load")
    p.add_argument("--scene", default="baseline")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="scene override (repeatable)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    return p


def _worker(args) -> None:
    """One timed run in this process (under mpiexec: one rank of it); rank 0 prints TAG+JSON."""
    from mpi4py import MPI

    from cutting import scene as sc
    from fem.run import FEEngine

    scene = sc.load(args.scene, overrides=[f"resolution.cells_across_t0={args.resolution}",
                                           *args.set])
    eng = FEEngine(scene)
    comm = eng.model.comm
    for _ in range(args.warmup):
        eng.step()
    if args.into_cut:
        while eng.loads()["clamp"][0] == 0.0 and eng.step() is None:
            pass
    comm.barrier()
    t, c = time.perf_counter(), time.process_time()
    done = 0
    for _ in range(args.steps):
        if eng.step() is not None:
            break
        done += 1
    wall = comm.allreduce(time.perf_counter() - t, op=MPI.MAX)
    cpu = comm.gather(time.process_time() - c, root=0)
    cells = int(comm.allreduce(eng.model.nc_owned, op=MPI.SUM))
    fc = eng.loads()["clamp"][0]
    if comm.rank == 0:
        print(TAG + json.dumps({"ranks": comm.size, "cells": cells, "steps": done,
                                "wall_s": wall, "cpu_s": cpu, "step_s": wall / max(done, 1),
                                "cell_steps_per_s": cells * done / wall if wall > 0 else 0.0,
                                "fc": fc}), flush=True)


def _launch(args, ranks: int) -> dict:
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, CUTBENCH_THREADS="1", NUMBA_NUM_THREADS="1",
               PYTHONPATH=str(root) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    cmd = [sys.executable, "-m", "benchmarks.mpi_bench", "--worker", "--scene", args.scene,
           "--resolution", str(args.resolution), "--steps", str(args.steps),
           "--warmup", str(args.warmup), *sum((["--set", s] for s in args.set), [])]
    if args.into_cut:
        cmd.append("--into-cut")
    if ranks > 1:
        mpiexec = Path(sys.executable).parent / "mpiexec"
        cmd = [str(mpiexec), "-n", str(ranks), *cmd]
    r = subprocess.run(cmd, cwd=root, env=env, capture_output=True, text=True)
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith(TAG)]
    if r.returncode != 0 or not lines:
        raise SystemExit(f"benchmarks mpi: the {ranks}-rank run failed (exit {r.returncode}):"
                         f"\n{r.stderr[-3000:]}")
    return json.loads(lines[-1][len(TAG):])


def measure(args) -> dict:
    load_before = os.getloadavg()[0]
    runs = [_launch(args, 1), _launch(args, args.ranks)]
    s, p = runs[0]["cell_steps_per_s"], runs[1]["cell_steps_per_s"]
    return {"benchmark": "mpi", "scene": args.scene, "resolution": args.resolution,
            "steps": args.steps, "warmup": args.warmup, "into_cut": bool(args.into_cut),
            "cpus": os.cpu_count(), "load_before": load_before,
            "load_after": os.getloadavg()[0], "runs": runs,
            "speedup": p / s if s > 0 else None}


def show(res: dict) -> None:
    print(f"FE on MPI: {res['scene']} at {res['resolution']} cells across t0, "
          f"{res['steps']} steps after {res['warmup']} (into the cut: {res['into_cut']}); "
          f"{res['cpus']} CPUs, load {res['load_before']:.2f} -> {res['load_after']:.2f}")
    print(f"{'ranks':>5} {'cells':>7} {'steps':>6} {'wall s':>8} {'ms/step':>8} "
          f"{'cell-steps/s':>13} {'Fc N/m':>12}")
    for r in res["runs"]:
        print(f"{r['ranks']:>5} {r['cells']:>7} {r['steps']:>6} {r['wall_s']:>8.2f} "
              f"{1e3 * r['step_s']:>8.3f} {r['cell_steps_per_s']:>13.4g} {r['fc']:>12.5g}")
    if res["runs"][0]["cells"] < 20000:
        print("note: fewer than 20k cells (the issue's size for the figure)")
    sp = res["speedup"]
    print(f"speed-up on {res['runs'][1]['ranks']} ranks: "
          + (f"{sp:.2f}x" if sp is not None else "n/a"))


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    if args.worker:
        _worker(args)
        return 0
    from benchmarks.__main__ import bench_main

    return bench_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    sys.exit(main())
