r"""Run one cutting scene with the SPH engine into a result folder (:mod:`cutting.results`).

``run(scene, out, *, resume=False, progress=True) -> dict`` is the entry point the CLI and the
study runner call (:mod:`studies.run`). The run writes ``history.csv`` (Fc, Ft, M averaged over
each sample interval, the energy terms and the balance error, plus ``max_speed`` and ``n_failed``),
VTK frames (ε̄p, T, σ, velocity, body id, failed flag), a checkpoint ``checkpoint.npz`` with each
frame (``resume=True`` continues from it, truncating history and frames to its time) and
``summary.json`` last.

Threads: ``CUTBENCH_THREADS`` (default: all numba threads) caps the threads; small problems
(< 8000 particles a thread) use fewer, since a parallel region costs more than it saves there.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numba
import numpy as np

from cutting.progress import Progress
from cutting.results import RunFolder, peak_rss_mb, read_history, tool_loads, versions
from cutting.steady import steady_state

from .builder import build, chip_measures

EXTRA_COLUMNS = ("max_speed", "n_failed")
#: a run is stopped as unstable when a particle moves faster than this multiple of V
SPEED_LIMIT = 20.0


def _frame(rf, sim):
    n = sim.n
    zeros = np.zeros(n)
    rf.frame(sim.t, sim.x, point_data={
        "eqps": sim.eqps if sim.eqps is not None else zeros,
        "T": sim.T if sim.T is not None else zeros,
        "stress": sim.sig,
        "velocity": sim.v,
        "body": sim.body.astype(float),
        "failed": sim.failed.astype(float) if sim.failed is not None else zeros,
    })


def _save_checkpoint(path: Path, sim, aux: dict):
    tmp = path.with_suffix(".tmp.npz")
    np.savez(tmp, **sim.state_dict(), **{f"aux_{k}": v for k, v in aux.items()})
    os.replace(tmp, path)


def run(scene, out, *, resume: bool = False, progress: bool = True) -> dict:
    """Run ``scene`` with SPH into ``out``; returns the summary written to summary.json."""
    wall0 = time.perf_counter()
    out = Path(out)
    sim = build(scene)
    duration = scene.process.duration
    V = scene.process.cutting_speed
    n_rows = scene.outputs.history_samples
    n_frames = scene.outputs.frames
    ckpt = out / "checkpoint.npz"
    rf = RunFolder(out)
    aux = {"row": 0, "frame": 0, "wall": 0.0, "acc_n": 0, "acc_F": np.zeros(3)}
    if resume and ckpt.exists():
        with np.load(ckpt) as d:
            sim.load_state(d)
            for k in aux:
                aux[k] = d[f"aux_{k}"].copy() if k == "acc_F" else d[f"aux_{k}"].item()
        rf.start(scene, "sph", extra_columns=EXTRA_COLUMNS, resume_time=sim.t)
    else:
        rf.start(scene, "sph", extra_columns=EXTRA_COLUMNS)
    bar = Progress(duration, label=f"{scene.name} sph", enabled=progress, t_start=sim.t,
                   steps_start=sim.steps)
    # loads are sampled every few steps and averaged over each history interval
    steps_total = duration / sim.dt
    load_every = max(1, int(steps_total / n_rows / 20))
    status, error = "complete", None
    wall_prev = float(aux["wall"])
    t_run = time.perf_counter()

    def row(t):
        F = aux["acc_F"] / max(aux["acc_n"], 1)
        e = sim.energies()
        rf.history_row({"time": t, "Fc": F[0], "Ft": F[1], "M": F[2], **e,
                        "max_speed": sim.max_speed(),
                        "n_failed": int(sim.failed.sum()) if sim.failed is not None else 0})
        aux["acc_F"] = np.zeros(3)
        aux["acc_n"] = 0

    try:
        if aux["frame"] == 0 and aux["row"] == 0:
            row(0.0)
            _frame(rf, sim)
            aux["frame"] = 1
        while sim.t < duration * (1.0 - 1e-12):
            sim.step()
            if sim.steps % load_every == 0:
                aux["acc_F"] += np.array(tool_loads(*sim.tool_forces()))
                aux["acc_n"] += 1
            if sim.t >= duration * (aux["row"] + 1) / n_rows * (1 - 1e-12):
                if not sim.finite():
                    raise FloatingPointError(f"non-finite state at t = {sim.t:.6g} s")
                vmax = sim.max_speed()
                if vmax > SPEED_LIMIT * V:
                    raise FloatingPointError(f"particle speed {vmax:.4g} m/s exceeds "
                                             f"{SPEED_LIMIT:g} V at t = {sim.t:.6g} s")
                aux["row"] += 1
                row(sim.t)
            if sim.t >= duration * aux["frame"] / n_frames * (1 - 1e-12):
                _frame(rf, sim)
                aux["frame"] += 1
                aux["wall"] = wall_prev + time.perf_counter() - t_run
                _save_checkpoint(ckpt, sim, aux)
            bar.update(sim.t, sim.steps)
    except FloatingPointError as exc:
        status, error = "failed", str(exc)
    bar.close(status)
    wall = wall_prev + time.perf_counter() - wall0
    hist = read_history(out / "history.csv")
    steady = None
    if len(hist["time"]) > 8:
        steady = steady_state(hist["time"], {k: hist[k] for k in ("Fc", "Ft", "M")})
    energy = sim.energies()
    total = max(abs(energy["external_work"]), 1e-300)
    mat = scene.material
    summary = {
        "status": status,
        "method": "sph",
        "scene": scene.name,
        "scene_hash": scene.hash,
        "steps": sim.steps,
        "time": sim.t,
        "wall_time_s": wall,
        "peak_rss_mb": peak_rss_mb(),
        "n_particles": sim.n,
        "n_tool_particles": int((sim.body == sim.tool).sum()) if sim.tool >= 0 else 0,
        "steady": steady,
        "energy": energy,
        "max_balance_error": float(np.max(np.abs(hist["balance_error"][1:]))) if len(
            hist["time"]) > 1 else 0.0,
        "kinetic_share": energy["kinetic"] / total,
        "quasi_static_measure": sim.mass_factor * mat.density * V**2 / mat.yield_stress
        if mat.plastic else None,
        "mass_scaling_factor": sim.mass_factor,
        "mass_lost_fraction": 0.0,
        "max_speed_over_V": sim.max_speed() / V if sim.finite() else None,
        "n_failed": int(sim.failed.sum()) if sim.failed is not None else 0,
        "kernels": sim.kernels,
        "threads": numba.get_num_threads(),
        "particle_steps_per_s": sim.n * sim.steps / max(wall, 1e-9),
        "neighbour_builds": sim.nl.builds,
        "versions": versions(),
    }
    if sim.finite():
        summary.update(chip_measures(sim, scene))
    if error:
        summary["error"] = error
    if not math.isfinite(summary["particle_steps_per_s"]):
        summary["particle_steps_per_s"] = None
    return rf.finish(summary)
