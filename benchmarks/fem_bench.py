"""FE model throughput: cell-steps per second of the explicit step by the fused pass
(:mod:`fem.fused`) and by the dolfinx reference path, and the cost of a step against one bare
``dolfinx.fem.assemble_vector`` of the same internal-force form on the same mesh (the floor an
assembled explicit step can reach; issue 12's targets: ≥ 6e6 cell-steps/s, step ≤ 1.5× bare).

Run: ``python -m benchmarks fem [--steps N] [--rounds R] [--resolutions 12 16] [--scene NAME]
[--block NX NY] [--threads 1 2] [--json]``.

Cases: a block (``--block``: NX × NY cells of 2 mm × 1 mm, interior nodes moved by up to 20 %
of the spacing, Al 6061-T6 with plasticity, sheared by its top edge at 10 m/s, no contact) and
the cutting scene (``--scene``, default the report's baseline: +30° rake, elastic tool,
friction, bulk viscosity, deletion; quick-level mass scaling ×25) at each resolution, advanced
into the cut before timing. Each case is timed on one model, switching it between the paths:
``R`` rounds of ``N`` steps by the fused pass (on each thread count), ``N`` by the reference
path and ``N`` bare assemblies; per quantity the fastest round is kept (the machine may be
shared: wall AND CPU time, ``time.process_time``, are given, with the load average before and
after). Then each phase of a step alone, ``N`` calls (their sum is the step less Python glue).

Prints a table, or one JSON object (``--json``: ``{"benchmark", "scene", "steps", "rounds",
"load_before", "load_after", "cpus", "threads", "rows": [{case, resolution (None: the block),
cells, assemble_s, assemble_cpu_s, "fused_t<k>": {step_s, step_cpu_s, cell_steps_per_s,
cell_steps_per_cpu_s, ratio, ratio_cpu, phases}, "reference": {...}}]}``; ``ratio`` = step /
bare assembly).
"""

from __future__ import annotations

import argparse
import os
import sys
import time


def _time(fn, n):
    """(wall, CPU) seconds per call of ``fn`` over ``n`` calls."""
    t, c = time.perf_counter(), time.process_time()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t) / n, (time.process_time() - c) / n


def _block_model(nx: int, ny: int):
    """The sheared block of the module doc (bottom fixed, top driven at 10 m/s in x)."""
    import numpy as np

    from cutting import material
    from cutting.laws import material_row
    from fem.mesh import block_mesh
    from fem.model import ExplicitModel

    lx, ly, V = 2e-3, 1e-3, 10.0
    msh = block_mesh(nx, ny, lx, ly, perturb=0.2, seed=1)
    nc = msh.topology.index_map(2).size_local
    m = ExplicitModel(msh, np.zeros(nc, dtype=np.int64),
                      [material_row(material.AL6061_T6, plastic=True)], {"plasticity": {}})
    m.v[:, 0] = V * m.x[:, 1] / ly
    bottom = m.nodes_where(lambda x, y: y < 1e-9 * ly)
    top = m.nodes_where(lambda x, y: y > ly * (1 - 1e-9))
    m.prescribe(bottom, (0, 1), (0.0, 0.0))
    m.prescribe(top, (0, 1), (V, 0.0))
    m.driven = [top]
    m.initialise()
    return m


def _scene_model(scene_name: str, resolution: int):
    from cutting import scene as sc
    from fem import run as frun

    scene = sc.load(scene_name, ["effects.mass_scaling={factor = 25}",
                                 f"resolution.cells_across_t0={resolution}"])
    model, _ = frun.build(scene)
    # into the cut: the workpiece reaches the tool after ~ one fine spacing of travel
    t_contact = 1.5 * scene.fine_spacing / scene.process.cutting_speed
    while model.time < t_contact:
        assert model.step()
    return model


def _phases(model, steps: int) -> dict:
    """Each phase of the model's step alone, per call [s] (wall, CPU); Δt = 0 where the
    phase takes one (the state is left as it was)."""
    from fem import fused as F
    from fem import kernels as K

    m = model
    common = {
        "advance": lambda: K.advance(m.v, m.a, m.f_int, m.f_c, m.mass, m.free, m._own8, 0.0, 0.0, m.x,
                                     m._ke),
        "inspect": m.inspect,
        "contact": lambda: m.contact_forces(0.0),
        "reactions_power": lambda: (m._reactions(), m._external_power()),
    }
    if m.fused:
        own = {"keep_geometry": lambda: F.keep_geometry(m.x, m.x_half),
               "fused_pass": lambda: m.stress_and_force(0.0)}
    else:
        own = {"velocity_gradient": m.eval_velocity_gradient,
               "stress_update": lambda: m.update_stress(0.0),
               "internal_force": m.internal_force}
    out = {}
    for name, fn in {**common, **own}.items():
        if name == "contact" and m.contact is None:
            continue
        w, c = _time(fn, steps)
        out[f"{name}_s"], out[f"{name}_cpu_s"] = w, c
    return out


def measure_case(name: str, model, steps: int = 300, rounds: int = 3,
                 threads=(1,), resolution: int | None = None) -> dict:
    """Time the fused step (per thread count), the reference step and the bare assembly on
    ``model`` (see the module doc)."""
    from mpi4py import MPI  # noqa: F401  (loads libmpi before dolfinx)

    # isort: split
    from dolfinx import fem

    m = model
    variants = [(f"fused_t{t}", True, t) for t in threads] + [("reference", False, 1)]
    best = {k: [float("inf"), float("inf")] for k, _, _ in variants}
    asm = [float("inf"), float("inf")]
    for _key, fused, t in variants:  # warm-up: compile, caches
        m.fused, m.threads = fused, t
        for _ in range(10):
            m.step()
    for _ in range(rounds):
        for key, fused, t in variants:
            m.fused, m.threads = fused, t
            w, c = _time(m.step, steps)
            best[key] = [min(best[key][0], w), min(best[key][1], c)]
        w, c = _time(lambda: fem.assemble_vector(m.f_form), steps)
        asm = [min(asm[0], w), min(asm[1], c)]
    row = {"case": name, "resolution": resolution, "cells": m.nc, "assemble_s": asm[0],
           "assemble_cpu_s": asm[1]}
    for key, fused, t in variants:
        m.fused, m.threads = fused, t
        w, c = best[key]
        row[key] = {"step_s": w, "step_cpu_s": c, "cell_steps_per_s": m.nc / w,
                    "cell_steps_per_cpu_s": m.nc / c, "ratio": w / asm[0],
                    "ratio_cpu": c / asm[1], "phases": _phases(m, steps)}
    m.fused, m.threads = True, 1
    return row


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m benchmarks fem",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=300, help="steps timed per round")
    p.add_argument("--rounds", type=int, default=3, help="rounds (the fastest is kept)")
    p.add_argument("--resolutions", type=int, nargs="*", default=[12, 16],
                   help="cells across t0 of each cutting mesh")
    p.add_argument("--scene", default="baseline")
    p.add_argument("--block", type=int, nargs=2, default=[100, 50], metavar=("NX", "NY"),
                   help="cells of the block case (0 0: no block)")
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2],
                   help="numba thread counts of the fused pass")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    return p


def measure(args) -> dict:
    """The figures of every case of ``args`` (see the module doc)."""
    import numba

    threads = [t for t in args.threads if t <= numba.config.NUMBA_NUM_THREADS]
    out = {"benchmark": "fem", "scene": args.scene, "steps": args.steps,
           "rounds": args.rounds, "cpus": os.cpu_count(), "threads": threads,
           "load_before": list(os.getloadavg()), "rows": []}
    nx, ny = args.block
    if nx > 0 and ny > 0:
        out["rows"].append(measure_case(f"block {nx}x{ny}", _block_model(nx, ny), args.steps,
                                        args.rounds, threads))
    for r in args.resolutions:
        out["rows"].append(measure_case(f"{args.scene} N={r}", _scene_model(args.scene, r),
                                        args.steps, args.rounds, threads, r))
    out["load_after"] = list(os.getloadavg())
    return out


def show(result: dict) -> None:
    print(f"FE explicit step: fused pass vs dolfinx reference vs bare assemble_vector "
          f"({result['steps']} steps, best of {result['rounds']} rounds; load "
          f"{result['load_before'][0]:.2f} -> {result['load_after'][0]:.2f} on "
          f"{result['cpus']} CPUs); wall / CPU")
    print(f"{'case':>16} {'cells':>6} {'path':>10} {'step µs':>15} {'asm µs':>13} "
          f"{'ratio':>11} {'Mcell-steps/s':>13}  phases µs (CPU)")
    for r in result["rows"]:
        for key in [k for k in r if k.startswith("fused") or k == "reference"]:
            v = r[key]
            ph = ", ".join(f"{k[:-6]} {1e6 * x:.0f}" for k, x in v["phases"].items()
                           if k.endswith("_cpu_s"))
            print(f"{r['case']:>16} {r['cells']:>6} {key:>10} "
                  f"{1e6 * v['step_s']:>7.0f}/{1e6 * v['step_cpu_s']:<7.0f} "
                  f"{1e6 * r['assemble_s']:>6.0f}/{1e6 * r['assemble_cpu_s']:<6.0f} "
                  f"{v['ratio']:>5.2f}/{v['ratio_cpu']:<5.2f} "
                  f"{1e-6 * v['cell_steps_per_s']:>6.2f}/{1e-6 * v['cell_steps_per_cpu_s']:<6.2f}"
                  f"  {ph}")


def main(argv=None) -> int:
    """``python -m benchmarks fem [OPTIONS]`` (``argv``: the options only)."""
    from benchmarks.__main__ import bench_main

    return bench_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    sys.exit(main())
