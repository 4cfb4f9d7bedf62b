"""FE model throughput: cell-steps per second at three mesh sizes, and the cost of one explicit
step against one bare ``dolfinx.fem.assemble_vector`` of the same internal-force form on the
same mesh (the floor an assembled explicit step can reach; target ratio ≤ 1.5).

Run: ``.venv/bin/python -m benchmarks.fem_bench [--steps N] [--resolutions 4 8 12]``. The scene is
the report's baseline (+30° rake, elastic tool, friction, bulk viscosity, tearing deletion),
advanced a few hundred steps into the cut before timing. Prints a table and returns the rows.
"""

from __future__ import annotations

import argparse
import time


def _time(fn, n):
    t = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t) / n


def measure(resolution: int, steps: int = 300, scene_name: str = "baseline") -> dict:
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


def main(argv=None) -> list[dict]:
    p = argparse.ArgumentParser(prog="fem_bench", description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=300)
    p.add_argument("--resolutions", type=int, nargs="+", default=[4, 8, 12])
    p.add_argument("--scene", default="baseline")
    a = p.parse_args(argv)
    rows = [measure(r, a.steps, a.scene) for r in a.resolutions]
    print(f"FE explicit step vs bare assemble_vector ({a.scene}, {a.steps} steps each)")
    print(f"{'N':>4} {'cells':>7} {'step µs':>9} {'asm µs':>8} {'ratio':>6} "
          f"{'cell-steps/s':>13}  breakdown µs (grad L, stress, force, contact)")
    for r in rows:
        print(f"{r['resolution']:>4} {r['cells']:>7} {1e6 * r['step_s']:>9.1f} "
              f"{1e6 * r['assemble_s']:>8.1f} {r['ratio']:>6.2f} {r['cell_steps_per_s']:>13.3g}  "
              f"{1e6 * r['velocity_gradient_s']:.0f}, {1e6 * r['stress_update_s']:.0f}, "
              f"{1e6 * r['internal_force_s']:.0f}, {1e6 * r['contact_s']:.0f}")
    return rows


if __name__ == "__main__":
    main()
