"""FE model throughput: cell-steps per second at three mesh sizes, and the cost of one explicit
step against one bare ``dolfinx.fem.assemble_vector`` of the same internal-force form on the
same mesh (the floor an assembled explicit step can reach; target ratio ≤ 1.5).

Run: ``python -m benchmarks fem [--steps N] [--resolutions 4 8 12] [--scene NAME] [--json]``.
The scene is the report's baseline (+30° rake, elastic tool, friction, bulk viscosity, tearing
deletion), advanced into the cut before timing. Prints a table, or one JSON object
(``--json``: ``{"benchmark", "scene", "steps", "rows": [{resolution, cells, step_s, ...}]}``).
"""

from __future__ import annotations

import argparse
import sys
import time


def _time(fn, n):
    t = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t) / n


def measure_resolution(resolution: int, steps: int = 300, scene_name: str = "baseline") -> dict:
    """Time ``steps`` explicit steps and ``steps`` bare assemblies at one resolution."""
    from mpi4py import MPI  # noqa: F401  (loads libmpi before dolfinx)

    # isort: split
    from dolfinx import fem

    from cutting import scene as sc
    from fem import run as frun

    scene = sc.load(scene_name, [f"resolution.cells_across_t0={resolution}"])
    model, _ = frun.build(scene)
    # into the cut: the workpiece reaches the tool after ~ one fine spacing of travel
    t_contact = 1.5 * scene.fine_spacing / scene.process.cutting_speed
    while model.time < t_contact:
        model.step()
    for _ in range(20):  # warm caches
        model.step()
        fem.assemble_vector(model.f_form)
    t_step = _time(lambda: model.step(), steps)
    t_asm = _time(lambda: fem.assemble_vector(model.f_form), steps)
    parts = {
        "velocity_gradient": _time(model.eval_velocity_gradient, steps),
        "stress_update": _time(lambda: model.update_stress(0.0), steps),
        "internal_force": _time(model.internal_force, steps),
        "contact": _time(lambda: model.contact_forces(0.0), steps),
    }
    return {"resolution": resolution, "cells": model.nc, "step_s": t_step,
            "assemble_s": t_asm, "ratio": t_step / t_asm,
            "cell_steps_per_s": model.nc / t_step, **{f"{k}_s": v for k, v in parts.items()}}


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m benchmarks fem",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=300, help="steps timed per measurement")
    p.add_argument("--resolutions", type=int, nargs="+", default=[4, 8, 12],
                   help="cells across t0 of each mesh")
    p.add_argument("--scene", default="baseline")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    return p


def measure(args) -> dict:
    """The figures of every resolution of ``args`` (see the module doc)."""
    return {"benchmark": "fem", "scene": args.scene, "steps": args.steps,
            "rows": [measure_resolution(r, args.steps, args.scene) for r in args.resolutions]}


def show(result: dict) -> None:
    print(f"FE explicit step vs bare assemble_vector ({result['scene']}, {result['steps']} steps "
          "each)")
    print(f"{'N':>4} {'cells':>7} {'step µs':>9} {'asm µs':>8} {'ratio':>6} "
          f"{'cell-steps/s':>13}  breakdown µs (grad L, stress, force, contact)")
    for r in result["rows"]:
        print(f"{r['resolution']:>4} {r['cells']:>7} {1e6 * r['step_s']:>9.1f} "
              f"{1e6 * r['assemble_s']:>8.1f} {r['ratio']:>6.2f} {r['cell_steps_per_s']:>13.3g}  "
              f"{1e6 * r['velocity_gradient_s']:.0f}, {1e6 * r['stress_update_s']:.0f}, "
              f"{1e6 * r['internal_force_s']:.0f}, {1e6 * r['contact_s']:.0f}")


def main(argv=None) -> int:
    """``python -m benchmarks fem [OPTIONS]`` (``argv``: the options only)."""
    from benchmarks.__main__ import bench_main

    return bench_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    sys.exit(main())
