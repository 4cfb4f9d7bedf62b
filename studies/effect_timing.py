"""The per-step cost of each effect, measured as a benchmark: every variant in one process.

For one method and one scene, the *variants* are the scene with every effect on (``all on``) and
the scene with each effect switched off in turn (:func:`variants`: the effect and everything
that needs it, :meth:`cutting.scene.Scene.without_effect` — the cases of the ``effect_cost``
study). :func:`measure` builds all of them in this process, advances each to the same simulated
time ``t_start`` (the tool in the cut), warms each up (numba's compilation is done by the
first steps), then times short blocks of steps interleaved across the variants and repeated
(:func:`studies.interleave.interleave`), and reports per variant the median and the spread of
s/step and of the cost relative to ``all on`` (paired per round), with the machine load
(``os.getloadavg``, 1/5/15-minute) at the start and the end.

A variant that stops before or while it is timed (an FE step that inverts a cell returns
``distorted``; a non-finite SPH state raises ``FloatingPointError``, recorded as ``failed``)
keeps the rounds it completed and its status.

:func:`cached` is the study's entry: the measurement of a level, stored as JSON in the study
cache under a key of the scenes, code versions and timing parameters, so a report is written
from it without timing anything (``cutbench study effect_cost --report-only``).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from pathlib import Path

from cutting import results
from studies.interleave import interleave, summarise

#: timing parameters per study level: steps a block, rounds, travel before timing [t0],
#: warm-up steps after it. A quarter of t0 (1.5 fine spacings at the quick level's 6 across
#: t0) puts the tool in contact; starting later costs advance steps (the quick benchmark's
#: largest share, five times more without mass scaling) and loses variants that stop early
#: (quick FE without element deletion: a cell inverts at 0.36 t0 of travel).
#: 300 timed steps a variant at quick (~0.5 s idle), in 30 rounds for a median that stands
#: the block-scale noise of a shared machine.
LEVELS = {"quick": {"block": 10, "rounds": 30, "start_t0": 0.25, "warmup": 10, "threads": 1},
          "standard": {"block": 10, "rounds": 30, "start_t0": 0.25, "warmup": 10, "threads": 1},
          "full": {"block": 5, "rounds": 30, "start_t0": 0.25, "warmup": 10, "threads": 1}}
REF = "all on"


def variants(scene, method: str, only=None) -> list[tuple[str, object]]:
    """``[("all on", scene), ("no NAME", scene without NAME), ...]`` for ``method``'s effects
    (``only``: for those effects only)."""
    return [(REF, scene)] + [(f"no {n}", scene.without_effect(method, n))
                             for n in scene.effects_for(method) if only is None or n in only]


def build_engine(scene, method: str):
    """The driver adapter of ``method`` for ``scene`` (FE behind the import wall)."""
    if method == "sph":
        from sph.run import SPHEngine

        return SPHEngine(scene)
    from mpi4py import MPI  # noqa: F401  (loads libmpi before dolfinx)

    from fem.run import FEEngine

    return FEEngine(scene)


def _engine_core(engine):
    """The stepping object of an adapter: the SPH ``Simulation`` or the FE ``ExplicitModel``
    (None for an adapter with neither, e.g. a test's stand-in)."""
    return getattr(engine, "sim", None) or getattr(engine, "model", None)


def _size(engine) -> int:
    """Particles (SPH) or cells (FE) of an adapter."""
    return int(engine.sim.n) if hasattr(engine, "sim") else int(engine.model.nc)


def stepper(engine):
    """One step of ``engine``: None, or the status that stops it (``distorted``, ``failed``)."""
    def step():
        try:
            return engine.step()
        except FloatingPointError as exc:
            return f"failed ({exc})"
    return step


def advance(step, engine, t_end: float, extra: int = 0):
    """Step until the simulated time reaches ``t_end``, then ``extra`` more steps; the stop
    status, or None."""
    while engine.t < t_end:
        st = step()
        if st is not None:
            return st
    for _ in range(extra):
        st = step()
        if st is not None:
            return st
    return None


def measure(scene, method: str, *, block: int, rounds: int, start_t0: float, warmup: int,
            only=None, build=build_engine, clock=time.perf_counter,
            cpu_clock=time.process_time, threads: int = 1) -> dict:
    """Interleaved per-step cost of every variant of ``scene`` for ``method`` (see module;
    ``only``: switch off only these effects; ``build(scene, method)``: the adapter; the clocks
    of :func:`studies.interleave.interleave`). Every variant steps on the same fixed
    ``threads`` (an engine left to measure its own, :mod:`cutting.threads`, could choose
    differently per variant and time its calibration steps into the blocks)."""
    load_start = os.getloadavg()
    t_start = start_t0 * scene.t0 / scene.process.cutting_speed
    labels, engines, steppers, prep = [], {}, {}, {}
    for label, s in variants(scene, method, only):
        w0 = time.perf_counter()
        eng = build(s, method)
        if hasattr(_engine_core(eng), "threads"):
            _engine_core(eng).threads = threads
        w1 = time.perf_counter()
        step = stepper(eng)
        st = advance(step, eng, t_start, warmup)
        prep[label] = {"scene_hash": s.hash, "size": _size(eng), "build_s": w1 - w0,
                       "advance_s": time.perf_counter() - w1, "advance_steps": eng.steps,
                       "stopped_before_timing": st}
        labels.append(label)
        engines[label] = eng
        if st is None:
            steppers[label] = step
    samples = (interleave(steppers, block, rounds, clock=clock, cpu_clock=cpu_clock)
               if REF in steppers else {})
    stats = summarise(samples, REF) if samples else {}
    out = {}
    for label in labels:
        rec = {**prep[label], **stats.get(label, {"rounds": 0, "status": None})}
        if prep[label]["stopped_before_timing"]:
            rec["status"] = prep[label]["stopped_before_timing"]
        rec["threads"] = getattr(_engine_core(engines[label]), "threads", 1)
        out[label] = rec
    return {"method": method, "scene": scene.name, "resolution": scene.resolution.cells_across_t0,
            "block": block, "rounds": rounds, "start_t0": start_t0, "warmup": warmup,
            "t_start_s": t_start, "load_start": list(load_start),
            "load_end": list(os.getloadavg()), "variants": out}


def cache_key(scenes: dict, level: str, params: dict) -> str:
    """16 hex digits over the methods' scene hashes, code versions and timing parameters."""
    from studies.runner import code_version

    h = hashlib.sha256(json.dumps(
        {"level": level, "params": params,
         "scenes": {m: [s.hash for _, s in variants(sc, m)] for m, sc in scenes.items()},
         "code": {m: code_version(m) for m in scenes}}, sort_keys=True).encode())
    return h.hexdigest()[:16]


def cache_path(root, scenes: dict, level: str, params: dict | None = None) -> Path:
    params = params or LEVELS[level]
    return Path(root) / "effect_timing" / f"{level}-{cache_key(scenes, level, params)}.json"


def read(root, scenes: dict, level: str) -> dict | None:
    """The stored measurement of ``level`` for these scenes and this code, or None."""
    p = cache_path(root, scenes, level)
    return json.loads(p.read_text()) if p.exists() else None


def cached(root, scenes: dict, level: str, measure_fn=measure) -> dict:
    """The measurement for ``scenes`` (method → scene) at ``level``: read from the cache, or
    measured one method after the other and stored."""
    got = read(root, scenes, level)
    if got is not None:
        return got
    params = LEVELS[level]
    data = {"level": level, "params": params, "machine": results.environment(),
            "written": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "methods": {m: measure_fn(sc, m, **params) for m, sc in scenes.items()}}
    p = cache_path(root, scenes, level)
    p.parent.mkdir(parents=True, exist_ok=True)
    results.write_json_atomic(p, data)
    return data
