r"""Stand-ins for the ``remesh_cost`` study (:mod:`studies.remesh_cost`).

:func:`measure` — a manufactured remesh measurement at N cells across t0 with
``c = 100 N²`` cells: step CPU ``1e-7 c`` s, gmsh ``1e-5 c`` s, transfer ``2e-7 c^1.5`` s,
remesh CPU = gmsh + transfer, wall = CPU; peak ε̄p 1.0 → 0.6, ∫ε̄p dA kept (0.01 mm²), ‖ε̄p‖₂
0.05 → 0.045 mm; elastic energy 0.5 → 0.49 J/m; Fc jump 1 kN/m on a 100 kN/m mean.

:func:`run` — a frequency case: R remeshes (the scene's travel in steps of 1e-8 s divided by
``every``, or 3 on quality only), each with peak ε̄p 1.0 → 0.6 and −0.001 J/m; Fc constant
``1e5 − 10 R`` N/m, Ft = 0.3 Fc, 40 history rows; wall time ``1 + 0.01 R`` s of which
``0.01 R`` s remeshing.
"""

from pathlib import Path

from cutting import results


def _spread(v):
    return {"median": v, "q1": v, "q3": v, "min": v, "max": v, "n": 4}


def measure(scene, *, repeats, window, step_samples, eqps_level, max_steps, threads=1):
    n = scene.resolution.cells_across_t0
    c = 100 * n * n
    step, gmsh, tr = 1e-7 * c, 1e-5 * c, 2e-7 * c ** 1.5
    calls = [{"wall_s": gmsh + tr, "gmsh_s": gmsh, "transfer_s": tr, "cpu_s": gmsh + tr}
             ] * repeats
    return {"resolution": n, "scene_hash": scene.hash, "threads": threads,
            "steps_to_trigger": 1000, "time_to_trigger_s": 1e-5, "travel_to_trigger_t0": 0.4,
            "advance_s": 1.0, "quality_before": 0.19, "step_wall_s": _spread(step),
            "step_cpu_s": _spread(step), "status": "ok", "quality_after": 0.5,
            "cells_old": c, "cells_new": c, "calls": calls, "wall_s": _spread(gmsh + tr),
            "gmsh_s": _spread(gmsh), "transfer_s": _spread(tr), "cpu_s": _spread(gmsh + tr),
            "first_call_s": 2 * (gmsh + tr),
            "transfer": {"elastic_old": 0.5, "elastic_new": 0.49, "kinetic_old": 10.0,
                         "kinetic_new": 10.0, "energy_lost": 0.01, "mass_change": 1e-6,
                         "eqps_max_old": 1.0, "eqps_max_new": 0.6},
            "external_work": 10.0,
            "eqps_old": {"max": 1.0, "integral": 0.01, "l2": 0.05, "above": 0.001},
            "eqps_new": {"max": 0.6, "integral": 0.01, "l2": 0.045, "above": 0.002},
            "eqps_level": eqps_level,
            "Fc": {"jump": 1e3, "first": 0.0, "noise": 2e3, "mean_before": 1e5, "window": 50},
            "Ft": {"jump": 0.0, "first": 0.0, "noise": 0.0, "mean_before": 3e4, "window": 50},
            "window_status": {"new": None, "old": None}, "load_start": [0.0, 0.0, 0.0],
            "load_end": [0.0, 0.0, 0.0]}


def remeshes(scene) -> int:
    every = scene.effects_for("fem")["remeshing"]["every"]
    steps = scene.process.duration / 1e-8
    return 3 if every is None else int(steps // every)


def run(scene, method, out, *, resume=False, progress=False):
    out = Path(out)
    folder = results.RunFolder(out).start(scene, method)
    r = remeshes(scene)
    fc = 1e5 - 10 * r
    for k in range(40):
        folder.history_row({"time": scene.process.duration * k / 39, "Fc": fc, "Ft": 0.3 * fc})
    folder.close()
    ev = [{"step": 100 * (k + 1), "time": scene.process.duration * (k + 1) / (r + 1),
           "cells_old": 100, "cells_new": 100, "quality_before": 0.19, "quality_after": 0.5,
           "wall_s": 0.01, "remesh_s": 0.005, "eqps_max_old": 1.0, "eqps_max_new": 0.6,
           "energy_lost": -0.001, "mass_change": 1e-6} for k in range(r)]
    every = scene.effects_for("fem")["remeshing"]["every"]
    summary = dict(status="complete", method=method, scene=scene.name, scene_hash=scene.hash,
                   steps=100, wall_time_s=1.0 + 0.01 * r, n_cells=100, steady=None,
                   energy={"balance_error": 0.0}, mass_lost_fraction=0.0,
                   versions=results.versions(), peak_rss_mb=1.0, git_commit="test",
                   travel_done=scene.process.travel,
                   remeshing={"remeshes": r, "wall_s": 0.01 * r, "gmsh_s": 0.005 * r,
                              "transfer_energy": -0.001 * r, "transfer_energy_share": -1e-4 * r,
                              "mass_change_max": 1e-6, "mass_change_sum": 1e-6 * r,
                              "threshold": 0.2, "every": every or 0, "events": ev})
    results.write_json_atomic(out / "summary.json", summary)
    return summary
