r"""The ``remesh_cost`` study's own measurement: one remesh + transfer of a cutting run, timed
and weighed at the state where the run first asks for it (issue 11, FE-remesh).

For one scene (the FE-remesh scene of :func:`studies.fig7.key_scene` at one resolution), in
this process, on one fixed engine thread:

1. the :class:`fem.run.FEEngine` steps until :func:`fem.remesh.needs_remesh` is due (the
   smallest scaled Jacobian of a live cell under the threshold), timing each step (wall and
   process CPU; a step includes the engine's own quality check) and keeping the clamp forces
   Fc, Ft of the last ``2 · window`` steps;
2. at that state the remesh + transfer (:func:`fem.remesh_scene.remesh_engine`) is run
   ``repeats`` times, the engine put back on the old model between the calls (a remesh reads
   the old model and builds a new one; it does not change the old one's state, and the old
   state is loaded again from its :meth:`state_dict` to be sure): wall time, its gmsh part, the
   transfer part (the rest) and CPU time of each call;
3. what the transfer changed (:func:`eqps_measures` of the old and the new model, the transfer
   report's energies and mass change) and the force jump (:func:`force_jump`): ``window`` steps
   on the new mesh against the same ``window`` steps on the old mesh, which is still valid at
   the trigger (the threshold is a margin, not an inversion), with remeshing off in both.

Measured results are stored per resolution under ``<root>/remesh_timing/`` keyed by the scene
hash, the FE code version and the parameters (:func:`cache_path`): a study killed between two
resolutions resumes with the next one, and a change of the FE code measures again.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from pathlib import Path

import numpy as np

from cutting import results

#: per level: resolutions (cells across t0), remesh calls timed at the trigger, force window
#: [steps], steps whose time gives the step cost (the last before the trigger), the ε̄p level
#: of the "area above" measure, and the most steps to wait for a trigger
LEVELS = {"quick": {"resolutions": (4, 6, 9), "repeats": 5, "window": 200, "step_samples": 300,
                    "eqps_level": 0.5, "max_steps": 40_000},
          "standard": {"resolutions": (10, 20, 40), "repeats": 5, "window": 200,
                       "step_samples": 300, "eqps_level": 0.5, "max_steps": 400_000},
          "full": {"resolutions": (8, 12, 18, 27), "repeats": 5, "window": 200,
                   "step_samples": 300, "eqps_level": 0.5, "max_steps": 2_000_000}}



def spread_or_empty(xs) -> dict:
    """:func:`studies.interleave.spread` of ``xs`` ({} when empty)."""
    from studies.interleave import spread

    return spread(list(xs)) or {}

def eqps_measures(eqps, dv, level: float) -> dict:
    """Measures of the ε̄p field (points ``eqps`` (nc, nq), point areas ``dv`` (nc, nq) [m² per
    m of width]): ``max``; ``integral`` ∫ε̄p dA [mm²]; ``l2`` ‖ε̄p‖₂ = (∫ε̄p² dA)^½ [mm]; ``above``
    the area where ε̄p > ``level`` [mm²]. A transfer that only moves ε̄p keeps all four; one
    that smears it keeps about the integral, lowers the peak and the L2 norm (at a fixed
    integral, spreading lowers ∫ε̄p²) and changes the area above a level."""
    e = np.asarray(eqps, float)
    a = np.asarray(dv, float)
    if e.size == 0:
        return {"max": 0.0, "integral": 0.0, "l2": 0.0, "above": 0.0}
    return {"max": float(e.max()), "integral": float(np.sum(e * a) * 1e6),
            "l2": float(np.sqrt(np.sum(e * e * a)) * 1e3),
            "above": float(np.sum(a[e > level]) * 1e6)}


def force_jump(before, after_new, after_old) -> dict:
    """The force change a remesh makes, from three equal windows of per-step forces [N/m]:
    ``before`` (the 2w steps up to the trigger), ``after_new`` (w steps on the new mesh) and
    ``after_old`` (the same w steps on the old mesh). ``jump`` = mean(after_new) −
    mean(after_old): what the remesh changed at equal time; ``first`` the same for the first
    step alone; ``noise`` = mean(last w before) − mean(the w before those): how much the
    w-step mean moves by itself over one window."""
    b = np.asarray(before, float)
    new, old = np.asarray(after_new, float), np.asarray(after_old, float)
    w = min(len(new), len(old), len(b) // 2)
    if w == 0:
        return {"jump": None, "first": None, "noise": None, "window": 0}
    return {"jump": float(new[:w].mean() - old[:w].mean()), "first": float(new[0] - old[0]),
            "noise": float(b[-w:].mean() - b[-2 * w:-w].mean()), "mean_before": float(b[-w:].mean()),
            "mean_new": float(new[:w].mean()), "mean_old": float(old[:w].mean()),
            "window": int(w)}


def _eqps_of(model, level):
    from fem import transfer as TR

    live = np.flatnonzero(model.alive)
    return eqps_measures(model.eqps[live], TR.point_volumes(model.mesh)[live], level)


def _forces(engine):
    fc, ft, _ = engine.loads()["clamp"]
    return fc, ft


def _window(engine, n):
    """``n`` steps (remeshing off) with their clamp forces; (Fc list, Ft list, status)."""
    fc, ft = [], []
    for _ in range(n):
        st = engine.step()
        if st is not None:
            return fc, ft, st
        a, b = _forces(engine)
        fc.append(a)
        ft.append(b)
    return fc, ft, None


def measure(scene, *, repeats: int, window: int, step_samples: int, eqps_level: float,
            max_steps: int, threads: int = 1) -> dict:
    """One resolution's measurement (module docstring); a run that ends before its first
    trigger gives ``{"status": <why>, ...}`` without remesh figures."""
    from mpi4py import MPI  # noqa: F401  (loads libmpi before dolfinx)

    from fem import remesh as R
    from fem.remesh_scene import remesh_engine
    from fem.run import FEEngine

    load_start = os.getloadavg()
    w0 = time.perf_counter()
    eng = FEEngine(scene)
    eng.model.threads = threads
    p = eng.remeshing
    threshold = float(p["threshold"])
    every = None if p["every"] is None else int(p["every"])
    fc, ft, wall, cpu = [], [], [], []
    status = None
    while True:
        due, q = R.needs_remesh(eng.model, threshold=threshold, every=every)
        if due or eng.steps >= max_steps:
            break
        t, c = time.perf_counter(), time.process_time()
        status = eng.step()
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
        if status is not None:
            break
        a, b = _forces(eng)
        fc, ft = (fc + [a])[-2 * window:], (ft + [b])[-2 * window:]
        wall, cpu = wall[-step_samples:], cpu[-step_samples:]
    out = {"resolution": scene.resolution.cells_across_t0, "scene_hash": scene.hash,
           "threads": threads, "steps_to_trigger": eng.steps, "time_to_trigger_s": eng.t,
           "travel_to_trigger_t0": eng.t * scene.process.cutting_speed / scene.t0,
           "advance_s": time.perf_counter() - w0, "quality_before": q,
           "step_wall_s": spread_or_empty(wall), "step_cpu_s": spread_or_empty(cpu)}
    if status is not None or not due:
        return {**out, "status": status or f"no trigger in {max_steps} steps"}
    m_old, info_old, x_old = eng.model, eng.info, eng.x_initial
    state = eng.state_dict()
    w_ext = float(m_old.energies()["external_work"])
    eq_old = _eqps_of(m_old, eqps_level)
    calls = []
    for _ in range(repeats):
        eng.model, eng.info, eng.x_initial = m_old, info_old, x_old
        eng.model.load_state(state)
        rep = remesh_engine(eng)
        calls.append({"wall_s": rep.wall_s, "gmsh_s": rep.remesh_s,
                      "transfer_s": rep.wall_s - rep.remesh_s, "cpu_s": rep.cpu_s})
    eq_new = _eqps_of(eng.model, eqps_level)
    q_new = R.needs_remesh(eng.model)[1]
    eng.remeshing = None  # the windows: no further remesh on either mesh
    fc_new, ft_new, st_new = _window(eng, window)
    eng.model, eng.info, eng.x_initial = m_old, info_old, x_old
    eng.model.load_state(state)
    kept = _eqps_of(eng.model, eqps_level) == eq_old  # the remesh calls left the old state
    fc_old, ft_old, st_old = _window(eng, window)
    timed = calls[1:] if len(calls) > 1 else calls  # the first call also warms caches up
    return {**out, "status": "ok", "quality_after": q_new, "cells_old": rep.cells_old,
            "cells_new": rep.cells_new, "calls": calls,
            "wall_s": spread_or_empty(c["wall_s"] for c in timed),
            "gmsh_s": spread_or_empty(c["gmsh_s"] for c in timed),
            "transfer_s": spread_or_empty(c["transfer_s"] for c in timed),
            "cpu_s": spread_or_empty(c["cpu_s"] for c in timed), "first_call_s": calls[0]["wall_s"],
            "transfer": rep.as_dict(), "external_work": w_ext,
            "eqps_old": eq_old, "eqps_new": eq_new, "eqps_level": eqps_level,
            "Fc": force_jump(fc, fc_new, fc_old), "Ft": force_jump(ft, ft_new, ft_old),
            "window_status": {"new": st_new, "old": st_old}, "old_state_kept": kept,
            "load_start": list(load_start), "load_end": list(os.getloadavg())}


def cache_path(root, scene, level: str, params: dict) -> Path:
    """``<root>/remesh_timing/<level>-r<N>-<16 hex>.json``, the hex over the scene hash, the FE
    code version and ``params``."""
    from studies.runner import code_version

    key = hashlib.sha256(json.dumps({"scene": scene.hash, "fem": code_version("fem"),
                                     "params": params}, sort_keys=True).encode()).hexdigest()
    return (Path(root) / "remesh_timing"
            / f"{level}-r{scene.resolution.cells_across_t0}-{key[:16]}.json")


def _params(level: str) -> dict:
    return {k: v for k, v in LEVELS[level].items() if k != "resolutions"}


def read(root, scenes: dict, level: str) -> dict:
    """{resolution: stored measurement} of those of ``scenes`` (resolution → scene) measured."""
    out = {}
    for n, s in scenes.items():
        p = cache_path(root, s, level, _params(level))
        if p.exists():
            out[n] = json.loads(p.read_text())
    return out


def cached(root, scenes: dict, level: str, measure_fn=measure) -> dict:
    """Every resolution of ``scenes`` measured (``measure_fn(scene, **params)``) unless stored,
    one after the other, each stored as soon as it is done; returns :func:`read`."""
    params = _params(level)
    for s in scenes.values():
        p = cache_path(root, s, level, params)
        if p.exists():
            continue
        data = {**measure_fn(s, **params), "level": level, "params": params,
                "machine": results.environment(),
                "written": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        p.parent.mkdir(parents=True, exist_ok=True)
        results.write_json_atomic(p, data)
    return read(root, scenes, level)
