"""SPH engine throughput on the cutting problem (``python -m benchmarks sph``).

Prints, for the baseline's cutting effect set (plasticity, failure, friction, elastic tool,
Monaghan viscosity, conservative smoothing):

* particle-steps per second at ≈ 5k, 20k, 80k and 320k particles on 1 and 2 threads, and the
  cost per particle-step relative to the 5k case (flat is the target, ± 20 %);
* the time per step at ≈ 20k particles with each effect switched off in turn;
* memory per particle (the simulation's arrays, and the process's peak RSS growth);
* the real cutting scene (:mod:`benchmarks.sph_cutting`): the baseline at 12 and 16 across t0
  after the first contact, a few hundred steps on 1 and 2 threads, ms per step of each phase,
  wall and CPU time, the load average, and the thread count the engine itself chose there.

Targets (issue 3): ≥ 2e6 particle-steps/s with all cutting effects on this 2-core machine;
(issue 12) ≥ 4e6 on the real cutting scene from 5k particles up, 2 cores, idle.

Options (``python -m benchmarks sph --help``) set the sizes, threads and timing, skip the
effect-off table or the memory figure (``--effects-at 0``, ``--memory-at 0``); ``--json``
prints one JSON object (``{"benchmark", "threads", "throughput": [...], "effects_off",
"memory", "cutting": [...], "load", "machine"}``) instead of the table; ``--cutting 0`` skips
the cutting scene. The block cases fix the thread count (``sim.threads``): the engine's own
choice (:mod:`cutting.threads`) is reported in the cutting rows (``auto_threads``).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numba

from benchmarks.sph_cutting import measure_cutting, show_cutting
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


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m benchmarks sph",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", type=int, nargs="+", default=list(SIZES), metavar="N",
                   help="target particle counts of the throughput table")
    p.add_argument("--threads", type=int, nargs="+", metavar="T",
                   help="thread counts (default 1 and 2, capped by NUMBA_NUM_THREADS)")
    p.add_argument("--min-seconds", type=float, default=3.0,
                   help="timing per measurement (at least 10 steps)")
    p.add_argument("--effects-at", type=int, default=20_000, metavar="N",
                   help="particles of the effect-off table (0: skip it)")
    p.add_argument("--memory-at", type=int, default=320_000, metavar="N",
                   help="particles of the memory figure (0: skip it)")
    p.add_argument("--cutting", type=int, nargs="+", default=[12, 16], metavar="RES",
                   help="resolutions (cells across t0) of the real cutting scene (0: skip)")
    p.add_argument("--cutting-steps", type=int, default=300, metavar="S",
                   help="timed steps of the cutting scene per thread count")
    p.add_argument("--cutting-travel", type=float, default=2.0, metavar="K",
                   help="fine spacings the workpiece moves before the cutting scene is timed")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    return p


def measure(args) -> dict:
    """The figures of the module doc as one JSON-ready dict."""
    cap = numba.config.NUMBA_NUM_THREADS
    threads = sorted({min(t, cap) for t in (args.threads or range(1, min(2, cap) + 1))})
    out = {"benchmark": "sph", "threads": threads, "throughput": [], "effects_off": None,
           "memory": None, "cutting": [], "load": {"before": os.getloadavg()},
           "machine": results.environment()}
    res = [r for r in args.cutting if r > 0]
    if res:
        out["cutting"] = measure_cutting(res, threads, steps=args.cutting_steps,
                                         block=min(50, args.cutting_steps),
                                         travel=args.cutting_travel)
    ref = {}
    for n_target in args.sizes:
        s = scene_for(n_target)
        for t in threads:
            tps, n, sim = time_steps(s, t, args.min_seconds)
            rate = n / tps
            ref.setdefault(t, rate)
            out["throughput"].append({"particles": n, "resolution": s.resolution.cells_across_t0,
                                      "threads": t, "particle_steps_per_s": rate,
                                      "cost_vs_first": ref[t] / rate,
                                      "bytes_per_particle": sim.memory_bytes() / n})
    if args.effects_at:
        base = scene_for(args.effects_at)
        tps0, n0, _ = time_steps(base, threads[-1], args.min_seconds)
        rows = [{"effect_off": None, "particles": n0, "ms_per_step": 1e3 * tps0}]
        for name in base.effects_for("sph"):
            tps, n, _ = time_steps(base.without_effect("sph", name), threads[-1],
                                   min_seconds=2 / 3 * args.min_seconds)
            rows.append({"effect_off": name, "particles": n, "ms_per_step": 1e3 * tps,
                         "change_percent": 100 * (tps - tps0) / tps0})
        out["effects_off"] = {"threads": threads[-1], "rows": rows}
    if args.memory_at:
        rss0 = results.peak_rss_mb()
        _, n, sim = time_steps(scene_for(args.memory_at), threads[-1],
                               min_seconds=args.min_seconds / 3)
        out["memory"] = {"particles": n, "bytes_per_particle": sim.memory_bytes() / n,
                         "peak_rss_mb": results.peak_rss_mb(),
                         "rss_growth_bytes_per_particle":
                             (results.peak_rss_mb() - rss0) * 2**20 / n}
    out["load"]["after"] = os.getloadavg()
    return out


def show(r: dict) -> None:
    threads = r["threads"]
    show_cutting(r["cutting"])
    print(f"load average (1, 5, 15 min) before {r['load']['before']}, after "
          f"{r['load']['after']}")
    print()
    print("SPH cutting throughput (baseline effect set), particle-steps per second")
    print(f"{'particles':>10s} {'res':>4s} " + " ".join(f"{f'{t} thread(s)':>14s}" for t in threads)
          + "   cost/particle-step vs the first size (" + ", ".join(
              f"{t} thread(s)" for t in threads) + ")")
    rows = r["throughput"]
    for k in range(0, len(rows), len(threads)):
        g = rows[k:k + len(threads)]
        print(f"{g[0]['particles']:10d} {g[0]['resolution']:4d} "
              + " ".join(f"{x['particle_steps_per_s']:14.3g}" for x in g)
              + "   " + ", ".join(f"{x['cost_vs_first']:.2f}" for x in g)
              + f"   ({g[-1]['bytes_per_particle']:.0f} B/particle)")
    if r["effects_off"]:
        eo = r["effects_off"]
        print()
        print(f"Time per step at ≈ {eo['rows'][0]['particles']} particles with each effect off "
              f"({eo['threads']} thread(s))")
        for x in eo["rows"]:
            if x["effect_off"] is None:
                print(f"  {'all on':28s} {x['ms_per_step']:8.2f} ms/step  ({x['particles']} "
                      "particles)")
            else:
                print(f"  {'no ' + x['effect_off']:28s} {x['ms_per_step']:8.2f} ms/step  "
                      f"({x['change_percent']:+.0f} %, {x['particles']} particles)")
    if r["memory"]:
        m = r["memory"]
        print()
        print(f"Memory: {m['bytes_per_particle']:.0f} B/particle in the simulation's arrays; "
              f"peak RSS {m['peak_rss_mb']:.0f} MiB after the {m['particles']}-particle case "
              f"({m['rss_growth_bytes_per_particle']:.0f} B/particle above the earlier peak)")


def main(argv=None) -> int:
    """``python -m benchmarks sph [OPTIONS]`` (``argv``: the options only)."""
    from benchmarks.__main__ import bench_main

    return bench_main(sys.modules[__name__], argv)


if __name__ == "__main__":
    sys.exit(main())
