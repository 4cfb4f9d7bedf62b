"""The SPH engine on the real cutting scene, per phase (part of ``python -m benchmarks sph``).

The baseline scene at a resolution (cells across t0) is built and stepped until the workpiece
has travelled ``travel`` fine spacings (the chip root is then in contact with the elastic
tool: contact, friction, plasticity and the tearing locus all do work), with the engine's own
thread choice (:mod:`cutting.threads`). Then ``steps`` steps are timed on each thread count, in
interleaved blocks of ``block`` steps (a drift of the machine's load hits every count alike),
each compiled phase timed by a wrapper around its call (:func:`phase_timers`); ``other`` is
the step's Python between the calls. ``output_ms_per_row`` is what the run driver adds per
history row (both load readings, the energy terms, the stability check).

Wall and CPU time (``time.process_time``) are both given: on a shared machine the CPU time of a
1-thread run is the steadier figure, and the load average (``os.getloadavg``) goes beside them.
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from collections import defaultdict

import numba

#: (module, attribute, phase) of the timed calls; the engine looks each up at call time
PHASES = (
    ("sph.neighbors", "NeighbourList.build", "neighbour_build"),
    ("sph.physics", "velocity_gradient", "velocity_gradient"),
    ("sph.physics", "update_stress", "continuity_stress_update"),
    ("sph.effects", "conservative_smoothing", "conservative_smoothing"),
    ("sph.effects", "tearing_failure", "tearing"),
    ("sph.physics", "stress_matrix", "stress_matrix"),
    ("sph.physics", "internal_force", "internal_force"),
    ("sph.contact", "body_contact", "contact"),
    ("sph.contact", "body_contact_reaction", "contact"),
    ("sph.contact", "rigid_contact", "contact"),
    ("sph.physics", "kick", "kick"),
    ("sph.physics", "drift", "drift"),
)

#: the phases in step order, as the rows name them
PHASE_NAMES = tuple(dict.fromkeys(name for _, _, name in PHASES))


@contextlib.contextmanager
def phase_timers():
    """Within the block, the calls of :data:`PHASES` add their wall time [s] to the yielded
    ``{phase: seconds}``; the originals are put back on exit."""
    import importlib

    acc = defaultdict(float)
    saved = []

    def timed(f, name):
        def g(*a, **k):
            t0 = time.perf_counter()
            try:
                return f(*a, **k)
            finally:
                acc[name] += time.perf_counter() - t0
        return g

    for mod, attr, name in PHASES:
        owner = importlib.import_module(mod)
        *path, last = attr.split(".")
        for p in path:
            owner = getattr(owner, p)
        f = getattr(owner, last)
        saved.append((owner, last, f))
        setattr(owner, last, timed(f, name))
    try:
        yield acc
    finally:
        for owner, last, f in reversed(saved):
            setattr(owner, last, f)


def cutting_state(resolution: int, travel: float = 2.0):
    """(scene, simulation) of the baseline at ``resolution`` after the workpiece has moved
    ``travel`` fine spacings (auto threads)."""
    from cutting import scene as sc
    from sph.builder import build

    scene = sc.load("baseline", []).with_resolution(resolution)
    sim = build(scene)
    t_end = travel * scene.fine_spacing / scene.process.cutting_speed
    while sim.t < t_end:
        sim.step()
    return scene, sim


def output_cost(sim) -> float:
    """Seconds of the driver's work per history row (loads of both readings, energies,
    the stability check), the mean of 20."""
    from cutting.results import tool_loads

    t0 = time.perf_counter()
    for _ in range(20):
        for r in ("clamp", "contact"):
            tool_loads(*sim.tool_forces(r))
        sim.energies()
        sim.finite()
        sim.max_speed()
    return (time.perf_counter() - t0) / 20


def measure_cutting(resolutions, threads, steps: int = 300, block: int = 50,
                    travel: float = 2.0) -> list[dict]:
    """One row per (resolution, thread count): particles, steps, wall and CPU seconds,
    particle-steps per second, ms per step of each phase, neighbour builds, the engine's own
    thread choice at that state and the load average."""
    rows = []
    for res in resolutions:
        scene, sim = cutting_state(res, travel)
        auto = sim.thread_report()
        acc = {t: {"wall": 0.0, "cpu": 0.0, "steps": 0, "builds": 0,
                   "phases": defaultdict(float)} for t in threads}
        load0 = os.getloadavg()[0]
        nblocks = max(1, math.ceil(steps / block))
        for t in threads:  # warm the thread count (pool start, caches)
            sim.threads = t
            for _ in range(3):
                sim.step()
        for _ in range(nblocks):
            for t in threads:
                sim.threads = t
                numba.set_num_threads(t)
                b0 = sim.nl.builds
                with phase_timers() as ph:
                    w0, c0 = time.perf_counter(), time.process_time()
                    for _ in range(block):
                        sim.step()
                    w1, c1 = time.perf_counter(), time.process_time()
                a = acc[t]
                a["wall"] += w1 - w0
                a["cpu"] += c1 - c0
                a["steps"] += block
                a["builds"] += sim.nl.builds - b0
                for k, v in ph.items():
                    a["phases"][k] += v
        out_s = output_cost(sim)
        for t in threads:
            a = acc[t]
            ms = {k: 1e3 * a["phases"].get(k, 0.0) / a["steps"] for k in PHASE_NAMES}
            ms["other"] = 1e3 * a["wall"] / a["steps"] - sum(ms.values())
            rows.append({"resolution": res, "particles": sim.n, "threads": t,
                         "steps": a["steps"], "wall_s": a["wall"], "cpu_s": a["cpu"],
                         "particle_steps_per_s": sim.n * a["steps"] / a["wall"],
                         "ms_per_step": ms, "neighbour_builds": a["builds"],
                         "output_ms_per_row": 1e3 * out_s, "simulated_time_s": sim.t,
                         "auto_threads": auto, "load_before": load0,
                         "load_after": os.getloadavg()[0]})
    return rows


def show_cutting(rows) -> None:
    """The table of :func:`measure_cutting`'s rows."""
    if not rows:
        return
    phases = list(rows[0]["ms_per_step"])
    print("Real cutting scene (baseline after the first contact), ms per step by phase")
    print(f"{'res':>4s} {'particles':>9s} {'thr':>3s} {'p-steps/s':>10s} {'cpu/wall':>8s} "
          f"{'load':>5s}  " + " ".join(f"{p[:10]:>10s}" for p in phases))
    for r in rows:
        print(f"{r['resolution']:4d} {r['particles']:9d} {r['threads']:3d} "
              f"{r['particle_steps_per_s']:10.3g} {r['cpu_s'] / r['wall_s']:8.2f} "
              f"{r['load_before']:5.2f}  "
              + " ".join(f"{r['ms_per_step'][p]:10.3f}" for p in phases))
    for r in rows:
        if r["threads"] == rows[0]["threads"]:
            a = r["auto_threads"]
            print(f"  {r['resolution']} across t0: the engine chose {a['chosen']} thread(s) "
                  f"(ms/step {', '.join(f'{k}: {v:.2f}' for k, v in a['ms_per_step'].items())});"
                  f" driver output {r['output_ms_per_row']:.2f} ms per history row")
