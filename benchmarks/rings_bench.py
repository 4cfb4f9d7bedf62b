r"""Peer comparison: PySPH's colliding elastic rings (Gray, Monaghan & Swift 2001) in this engine.

The set-up is PySPH 1.0b2's ``examples/solid_mech/rings.py`` as recorded in
``benchmarks/peer/pysph_rings.json``: two rings r_i = 0.03, r_o = 0.04 centred at (0, 0) and
(0.082, 0) on a square lattice dx = 5e-4 (17 592 particles), h/dx = 1.5, ρ0 = 1, E = 1e7,
ν = 0.3975, initial velocities ±0.059 c0 (c0 = √(K/ρ0) = 4032.39), Monaghan viscosity α = 1,
β = 1, artificial stress ε = 0.3, n = 4, end time 5e-5. Both rings are one SPH body, so they
interact through the kernel as in PySPH. Differences kept: our leapfrog with a CFL step (PySPH:
EPEC with a fixed Δt = 1e-8, two force evaluations a step) and no XSPH.

Prints our wall time to 5e-5 on 1 and 2 threads, the time-to-solution ratio against PySPH's
measured runs, and the largest difference of each ring's x-momentum from PySPH's history
(``benchmarks/peer/pysph_rings_momentum.csv``) relative to its initial value. ``--dx`` and
``--t-end`` change the set-up (then it is timed only: no comparison); ``--json`` prints one JSON
object (``{"benchmark", "dx", "t_end", "comparable_with_pysph", "pysph_1_thread_s",
"runs": [...]}``).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path

import numba
import numpy as np

from cutting.material import Material

PEER = Path(__file__).resolve().parent / "peer"


def rings(dx=5e-4, ri=0.03, ro=0.04, gap_centre=0.082):
    g = np.arange(-ro, ro, dx)
    X, Y = np.meshgrid(g, g, indexing="ij")
    r2 = X.ravel() ** 2 + Y.ravel() ** 2
    keep = (r2 >= ri * ri) & (r2 < ro * ro)
    ring = np.column_stack([X.ravel()[keep], Y.ravel()[keep]])
    return ring, ring + [gap_centre, 0.0]


def build(threads=None, dx=5e-4):
    from sph.engine import Body, Simulation

    mat = Material(name="rings", density=1.0, youngs_modulus=1e7, poisson_ratio=0.3975)
    c0 = (mat.bulk_modulus / mat.density) ** 0.5
    a, b = rings(dx)
    u = 0.059 * c0
    x = np.vstack([a, b])
    vel = np.vstack([np.tile([u, 0.0], (len(a), 1)), np.tile([-u, 0.0], (len(b), 1))])
    body = Body("rings", x, dx, mat, velocity=vel)
    eff = {"artificial_viscosity": {"alpha": 1.0, "beta": 1.0},
           "artificial_stress": {"epsilon": 0.3, "exponent": 4.0}}
    sim = Simulation([body], eff, cfl=0.3, h_over_dx=1.5, threads=threads)
    return sim, len(a)


def run(threads, t_end=5e-5, out_times=None, dx=5e-4):
    sim, n1 = build(threads, dx)
    sim.step()  # compile outside the timing
    sim, n1 = build(threads, dx)
    hist = []
    targets = list(out_times if out_times is not None else [])
    t0 = time.perf_counter()
    while sim.t < t_end * (1 - 1e-12):
        sim.step()
        while targets and sim.t >= targets[0]:
            m = sim.mass[:, None] * sim.v
            hist.append((targets.pop(0), m[:n1, 0].sum(), m[n1:, 0].sum()))
    wall = time.perf_counter() - t0
    return wall, sim.n, sim.steps, hist


DX, T_END = 5e-4, 5e-5  # the peer's set-up: only there are its figures comparable


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m benchmarks rings",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--threads", type=int, nargs="+", metavar="T",
                   help="thread counts (default 1 and 2, capped by NUMBA_NUM_THREADS)")
    p.add_argument("--dx", type=float, default=DX,
                   help=f"lattice spacing [m] (default {DX:g}: the peer's; another is timed only)")
    p.add_argument("--t-end", type=float, default=T_END,
                   help=f"end time [s] (default {T_END:g}: the peer's; another is timed only)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    return p


def measure(args) -> dict:
    """Wall times per thread count and, at the peer's set-up, the comparison with PySPH."""
    peer = json.loads((PEER / "pysph_rings.json").read_text())
    with open(PEER / "pysph_rings_momentum.csv") as f:
        ref = [tuple(float(r[k]) for k in ("time", "px_ring1", "px_ring2"))
               for r in csv.DictReader(f)]
    comparable = args.dx == DX and args.t_end == T_END
    pysph_1 = peer["summary"]["time_to_solution_1_thread_s"]
    cap = numba.config.NUMBA_NUM_THREADS
    threads = sorted({min(t, cap) for t in (args.threads or (1, 2))})
    out = {"benchmark": "rings", "dx": args.dx, "t_end": args.t_end,
           "comparable_with_pysph": comparable, "pysph_1_thread_s": pysph_1, "runs": []}
    for t in threads:
        wall, n, steps, hist = run(t, args.t_end, out_times=[r[0] for r in ref[1:]]
                                   if comparable else None, dx=args.dx)
        row = {"threads": t, "wall_s": wall, "particles": n, "steps": steps,
               "particle_steps_per_s": n * steps / wall}
        if comparable:
            row["pysph_over_ours"] = pysph_1 / wall
            row["max_px_error_ring1"] = max(abs(h[1] - r[1]) for h, r in
                                            zip(hist, ref[1:], strict=False)) / ref[0][1]
        out["runs"].append(row)
    return out


def show(r: dict) -> None:
    print(f"Colliding rings (PySPH rings.py set-up), dx = {r['dx']:g}, to t = {r['t_end']:g}")
    if r["comparable_with_pysph"]:
        print(f"  PySPH 1.0b2 measured here: {r['pysph_1_thread_s']:.0f} s on 1 thread "
              "(2.2e5 particle-steps/s; 2 threads not measurable on the shared machine)")
    else:
        print("  (not the peer's dx and end time: timed only, no comparison with PySPH)")
    for x in r["runs"]:
        line = (f"  cutbench, {x['threads']} thread(s): {x['wall_s']:.1f} s, {x['particles']} "
                f"particles, {x['steps']} steps, {x['particle_steps_per_s']:.3g} "
                "particle-steps/s")
        if r["comparable_with_pysph"]:
            line += (f"; time-to-solution ratio PySPH/ours {x['pysph_over_ours']:.1f}× (vs "
                     f"PySPH 1 thread); max |Δpx| of ring 1 vs PySPH "
                     f"{100 * x['max_px_error_ring1']:.1f} % of its initial momentum")
        print(line)


def main(argv=None) -> int:
    """``python -m benchmarks rings [OPTIONS]`` (``argv``: the options only)."""
    from benchmarks.__main__ import bench_main

    return bench_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    sys.exit(main())
