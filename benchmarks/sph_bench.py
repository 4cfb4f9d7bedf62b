"""SPH engine throughput on the cutting problem (``python -m benchmarks sph``).

Prints, for the baseline's cutting effect set (plasticity, failure, friction, elastic tool,
Monaghan viscosity, conservative smoothing):

* particle-steps per second at ≈ 5k, 20k, 80k and 320k particles on 1 and 2 threads, and the
  cost per particle-step relative to the 5k case (flat is the target, ± 20 %);
* the time per step at ≈ 20k particles with each effect switched off in turn;
* memory per particle (the simulation's arrays, and the process's peak RSS growth).

Targets (issue 3): ≥ 2e6 particle-steps/s with all cutting effects on this 2-core machine.
"""

from __future__ import annotations

import math
import time

import numba

from cutting import results
from cutting import scene as sc

SIZES = (5_000, 20_000, 80_000, 320_000)


def scene_for(n_target: int, extra=()):
    """The baseline at the resolution whose particle count is nearest ``n_target``."""
    base = sc.load("baseline", list(extra))
    n8 = _count(base.with_resolution(8))
    res = max(2, round(8 * math.sqrt(n_target / n8)))
    return base.with_resolution(res)


def _count(scene) -> int:
    from sph.builder import tool_layout, workpiece_layout

    n = len(workpiece_layout(scene)[0])
    if "elastic_tool" in scene.effects:
        n += len(tool_layout(scene.tool, scene.fine_spacing))
    return n


def time_steps(scene, threads: int, min_seconds: float = 3.0) -> tuple[float, int, object]:
    """(seconds per step, particles, simulation) after a warm-up of 3 steps."""
    from sph.builder import build

    sim = build(scene)
    sim.threads = threads
    numba.set_num_threads(threads)
    for _ in range(3):
        sim.step()
    steps = 0
    t0 = time.perf_counter()
    while True:
        sim.step()
        steps += 1
        dt = time.perf_counter() - t0
        if dt > min_seconds and steps >= 10:
            return dt / steps, sim.n, sim


def main():
    max_threads = min(2, numba.config.NUMBA_NUM_THREADS)
    print("SPH cutting throughput (baseline effect set), particle-steps per second")
    print(f"{'particles':>10s} {'res':>4s} " + " ".join(f"{f'{t} thread(s)':>14s}" for t in
                                                        range(1, max_threads + 1))
          + "   cost/particle-step vs 5k (1 thread, 2 threads)")
    ref = {}
    for n_target in SIZES:
        s = scene_for(n_target)
        row, rel = [], []
        n = None
        for t in range(1, max_threads + 1):
            tps, n, sim = time_steps(s, t)
            rate = n / tps
            row.append(rate)
            ref.setdefault(t, rate)
            rel.append(ref[t] / rate)
            mem = sim.memory_bytes() / n
        print(f"{n:10d} {s.resolution.cells_across_t0:4d} "
              + " ".join(f"{r:14.3g}" for r in row)
              + "   " + ", ".join(f"{x:.2f}" for x in rel) + f"   ({mem:.0f} B/particle)")
    print()
    print("Time per step at ≈ 20k particles with each effect off (2 threads)")
    base = scene_for(20_000)
    tps0, n0, _ = time_steps(base, max_threads)
    print(f"  {'all on':28s} {1e3 * tps0:8.2f} ms/step  ({n0} particles)")
    for name in base.effects_for("sph"):
        s = base.without_effect("sph", name)
        tps, n, _ = time_steps(s, max_threads, min_seconds=2.0)
        print(f"  {'no ' + name:28s} {1e3 * tps:8.2f} ms/step  ({100 * (tps - tps0) / tps0:+.0f} %, "
              f"{n} particles)")
    rss0 = results.peak_rss_mb()
    s = scene_for(320_000)
    _, n, sim = time_steps(s, max_threads, min_seconds=1.0)
    print()
    print(f"Memory: {sim.memory_bytes() / n:.0f} B/particle in the simulation's arrays; "
          f"peak RSS {results.peak_rss_mb():.0f} MiB after the {n}-particle case "
          f"({(results.peak_rss_mb() - rss0) * 2**20 / n:.0f} B/particle above the earlier peak)")


if __name__ == "__main__":
    main()
