r"""Before a run allocates anything: how big it will be, how long it will take, and whether it
fits in the memory this machine has free. Shared by both engines (the CLI's ``run`` and the
study runner call it); imports neither.

- **counts** (:func:`counts`) — workpiece: :meth:`cutting.Scene.estimated_cells` (area /
  spacing² per grading band); elastic tool: its outline's area / s² (s the fine spacing), each
  times the engine's measured :data:`COUNT_FACTOR` (SPH fills both with lattices of those
  spacings, factor 1; the FE mesher makes more workpiece cells than that in the unstructured
  bands, and coarser tool cells, 1.5 s to 4 s).
- **memory** (:func:`memory_bytes`) — ``floor + bytes per particle (cell) × count``:
  :data:`MEMORY`, the intercept and slope of the peak resident memory of real runs at several
  resolutions (``benchmarks/memory_bench.py``), so it holds the arrays, the neighbour lists or
  forms, the first frame written and the libraries the engine imports.
- **time** — ``steps = ⌈duration / Δt⌉``, Δt the engine's first stable step by the engine's
  own rule applied to the scene (``sph.run.estimated_dt``, ``fem.timestep.estimated_dt``: the
  caller hands it in) times :data:`DT_FACTOR` (the measured ratio of the real first step to
  that rule on the ideal fine cell); ``wall = steps × count / rate``, :data:`RATE` the measured
  particle-steps/s or cell-steps/s on one thread.
- **the check** (:func:`check`) — refuses (:class:`cutting.errors.SceneError`, the CLI's exit
  2) when the memory estimate exceeds the available memory (:func:`available_memory`:
  ``MemAvailable`` of /proc/meminfo), naming the estimate and the largest resolution that fits
  (:func:`largest_fitting`); ``force=True`` runs it anyway.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from .errors import SceneError

GIB = 1024.0 ** 3
RESOLUTION_KEY = "resolution.cells_across_t0"
RESOLUTION_MAX = 4096  # the spec's bound of resolution.cells_across_t0

# Measured constants. Command:
#   NUMBA_NUM_THREADS=1 python -m benchmarks.memory_bench --json --resolutions 10 20 40 64 \
#       --steps 60
# (baseline scene; one fresh process a run: build, the t = 0 row and frame, 60 steps, then 60
# timed steps). Machine: the project's 2-core / 24 GiB x86-64 box (Python 3.12, numba 0.68.1,
# dolfinx 0.11), 2026-12-16, shared with other jobs (load average 7-8 on the 2 cores, so the
# rates are low and the wall-time estimate errs long). Measured:
#   resolution          10       20       40        64
#   SPH particles    3,964   15,923   63,713   163,126   peak RSS 212.1 222.4 265.0 354.7 MiB
#   FE cells         3,510   13,808   55,100   142,565   peak RSS 315.3 336.8 420.0 604.3 MiB
#   fit: SPH 208.2 MiB + 0.919 KiB × particles (max error 0.17 %),
#        FE  307.4 MiB + 2.128 KiB × cells     (max error 0.45 %)
#   rate at 64 across t0, one thread: SPH 3.92e5 particle-steps/s, FE 5.79e5 cell-steps/s
#   first step / rule on the ideal fine cell: SPH 1.000 (all four), FE 0.606, 0.710, 0.686,
#   0.670 (mean 0.668)
#   count / area estimate at 40 across t0: SPH workpiece 1.000, tool 0.999; FE workpiece
#   1.129, tool 0.257 (FE mesh alone at 16, 24, 64: 1.136, 1.157, 1.140 and 0.269, 0.268, 0.262)
#   (peak RSS then read as ru_maxrss of a child of a small parent; rerun the same day with
#   VmHWM, cutting.results.peak_rss_mb: SPH 208.2 MiB + 0.916 KiB, FE 305.5 MiB + 2.136 KiB,
#   rates SPH 3.77e5, FE 5.58e5 at 64 — the constants below are the first run's)
# SPH per particle re-measured after the step's pair-geometry buffers (issue 12: pj, pF, pW:
# (4 + 8 + 8) B × the list capacity 32 = 640 B): NUMBA_NUM_THREADS=1 python -m
# benchmarks.memory_bench --methods sph --resolutions 10 20 40 --steps 30 --json, 2026-12-16,
# load ≈ 4: 170.3, 187.6, 260.0 MiB at 3,964 / 15,923 / 63,713 particles, fit 164.0 MiB +
# 1.541 KiB × particles (max error 0.22 %); the floor kept (it is the machine's and the
# cache's, see tests/cli/test_estimate_cli.py), the slope replaced. One-thread rate there at
# 40: 1.88e6 particle-steps/s (RATE: see below).
# FE per cell re-measured after the fused pass's work arrays: NUMBA_NUM_THREADS=1 python -m
# benchmarks.memory_bench --methods fem --resolutions 10 20 40 --steps 30 --json, 2026-12-16,
# load 1.5: 250.6, 273.1, 360.6 MiB at 3,510 / 13,808 / 55,100 cells, fit 243.4 MiB + 2.180 KiB
# × cells (max error 0.12 %); the floor kept (a warm numba cache), the slope replaced; one-thread
# rate at 40 across t0: 3.18e6 cell-steps/s.
#: (floor [bytes], bytes per particle or cell) of the peak resident memory
MEMORY = {"sph": (208.2 * 1024**2, 1.541 * 1024), "fem": (307.4 * 1024**2, 2.180 * 1024)}
# One-thread rates re-measured after issue 12's speed-ups: the whole runs (driver and output
# included) of `make demo` on a fresh clone of 423f99b, 2026-12-16, two cases at a time on the 2
# cores (each capped at one thread), the medians of the complete runs' steps × count / wall:
# SPH 1.07e6 particle-steps/s (31 runs, 0.73-1.48e6; 1-5k particles), FE 2.25e6 cell-steps/s
# (8 runs, 1.83-2.46e6; 0.6-3k cells). The benchmarks' idle one-thread steps (python -m
# benchmarks sph|fem) run faster: SPH 1.7e6 at 5.7k particles, FE 3.2e6 at 5.2k cells.
#: particle-steps/s (SPH) and cell-steps/s (FE) on one thread
RATE = {"sph": 1.07e6, "fem": 2.25e6}
#: the engine's real first step over its rule applied to the ideal fine cell
DT_FACTOR = {"sph": 1.0, "fem": 0.668}
#: real count over the area estimate: (workpiece, tool)
COUNT_FACTOR = {"sph": (1.0, 1.0), "fem": (1.14, 0.26)}
#: what the engine counts
UNIT = {"sph": "particles", "fem": "cells"}


def polygon_area(p) -> float:
    """Area [m²] of the simple polygon with vertices ``p`` (m, 2) (shoelace)."""
    p = np.asarray(p, float)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def counts(scene, method: str) -> dict[str, int]:
    """Estimated particles (SPH) or cells (FE): ``{"workpiece": n, "tool": n}`` (tool 0 for a
    rigid tool), see the module doc."""
    fw, ft = COUNT_FACTOR[method]
    tool = 0.0
    if "elastic_tool" in scene.effects_for(method):
        tool = polygon_area(scene.tool.polygon(32)) / scene.fine_spacing ** 2
    return {"workpiece": int(round(fw * scene.estimated_cells())), "tool": int(round(ft * tool))}


def memory_bytes(scene, method: str) -> float:
    """Estimated peak resident memory [bytes] of a run of ``scene`` with ``method``."""
    floor, per = MEMORY[method]
    return floor + per * sum(counts(scene, method).values())


def available_memory() -> int:
    """Memory available to a new run [bytes]: ``MemAvailable`` of /proc/meminfo (what the
    kernel can hand out without swapping), else free physical pages (``os.sysconf``)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))


@dataclass(frozen=True)
class Estimate:
    """A run's size and time before it starts (see the module doc)."""

    method: str
    resolution: int
    counts: dict
    memory: float   # bytes
    dt: float       # s, first step
    steps: int
    wall_s: float   # one thread, at the measured rate

    @property
    def n(self) -> int:
        return sum(self.counts.values())

    def describe(self) -> str:
        """One line: count, memory, steps and wall time."""
        return (f"{self.n:,} {UNIT[self.method]} at {self.resolution} across t0, "
                f"{size_text(self.memory)}, {self.steps:,} steps of {self.dt:.3g} s, "
                f"about {_duration(self.wall_s)} on one thread")


def size_text(b: float) -> str:
    """Bytes as GiB (MiB below 1 GiB)."""
    return f"{b / GIB:.2f} GiB" if b >= GIB else f"{b / 1024**2:.1f} MiB"


def _duration(s: float) -> str:
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    if s < 2 * 86400:
        return f"{s / 3600:.1f} h"
    if s < 365 * 86400:
        return f"{s / 86400:.0f} days"
    return f"{s / (365.25 * 86400):,.0f} years"


def estimate(scene, method: str, dt_rule: float) -> Estimate:
    """The estimate of a run of ``scene`` with ``method``; ``dt_rule`` [s] the first step by the
    engine's own rule (``sph.run.estimated_dt(scene)``, ``fem.timestep.estimated_dt(scene)``)."""
    dt = DT_FACTOR[method] * float(dt_rule)
    c = counts(scene, method)
    steps = int(math.ceil(scene.process.duration / dt)) if dt > 0 else 0
    return Estimate(method, scene.resolution.cells_across_t0, c, memory_bytes(scene, method), dt,
                    steps, steps * sum(c.values()) / RATE[method])


def largest_fitting(scene, method: str, available: float) -> int | None:
    """The largest resolution (cells across t0) whose memory estimate is at most ``available``
    [bytes], the rest of the scene unchanged; None when not even 1 fits. The estimate grows
    with the resolution, so this is a bisection."""
    def fits(r):
        return memory_bytes(scene.with_resolution(r), method) <= available

    if not fits(1):
        return None
    lo, hi = 1, RESOLUTION_MAX
    if fits(hi):
        return hi
    while hi - lo > 1:  # fits(lo), not fits(hi)
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if fits(mid) else (lo, mid)
    return lo


def check(scene, method: str, est: Estimate, *, force: bool = False,
          available: float | None = None, share: str = "",
          override: str = "--force runs it anyway") -> None:
    """Refuse (:class:`SceneError` on the resolution key) a run whose memory estimate exceeds
    ``available`` (default :func:`available_memory`) unless ``force``; ``share`` says what part
    of the machine's memory ``available`` is (e.g. one of several parallel cases), ``override``
    how to run it all the same."""
    avail = float(available_memory() if available is None else available)
    if force or est.memory <= avail:
        return
    best = largest_fitting(scene, method, avail)
    hint = (f"the largest resolution that fits is {best}" if best is not None
            else "no resolution of this scene fits")
    raise SceneError(f"{method} run needs an estimated {size_text(est.memory)} "
                     f"({est.n:,} {UNIT[method]} at {est.resolution} across t0) but "
                     f"{size_text(avail)} is available{share}; {hint}; {override}",
                     key=RESOLUTION_KEY, file=scene.source or scene.name)
