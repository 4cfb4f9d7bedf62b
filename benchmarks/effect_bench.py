"""Per-step cost of each effect, interleaved in one process (``python -m benchmarks effects``).

For each engine, the ``effect_cost`` study's variants of its scene (every effect on, then each
effect off in turn with the effects that need it) are built in this process, advanced to the
same simulated time in the cut and warmed up (numba compiles in the first steps); then blocks
of ``--block`` steps are timed interleaved across the variants (ABC, BCA, CAB, ...) for
``--rounds`` rounds (:mod:`studies.effect_timing`, :mod:`studies.interleave`). Printed per
variant: the median process CPU time and wall time per step with their quartiles, and the
cost relative to all on (paired per round) with its quartiles; the machine load
(``os.getloadavg``) at the start and the end of each engine's measurement.

    python -m benchmarks effects [--json] [--methods sph fem] [--level quick|standard|full]
        [--resolution N] [--block K] [--rounds R] [--start T0S] [--warmup W] [--effects A,B]

``--json`` prints the measurement as JSON instead of the table, in the format the study stores
(``<cache>/effect_timing/<level>-<key>.json``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from cutting import results
from studies.effect_timing import LEVELS, measure


def scene_for(method: str, level: str, resolution: int | None = None):
    """The ``effect_cost`` study's scene for ``method`` at ``level`` (and ``resolution``)."""
    from studies.base import level_scene
    from studies.effect_cost import RESOLUTION, SCENES

    return level_scene(SCENES[method], level, resolution or RESOLUTION[level])


def _fmt(s, scale=1e3, fmt="{:.3g}"):
    if not s:
        return "—"
    return (f"{fmt.format(scale * s['median'])} [{fmt.format(scale * s['q1'])}–"
            f"{fmt.format(scale * s['q3'])}]")


def _pct(s):
    if not s:
        return "—"
    return (f"{100 * (s['median'] - 1):+.1f} [{100 * (s['q1'] - 1):+.1f}, "
            f"{100 * (s['q3'] - 1):+.1f}]")


def table(m: dict) -> str:
    """The human-readable lines of one method's measurement."""
    lines = [f"{m['method']}: {m['scene']} at {m['resolution']} cells across t0, timed from "
             f"t = {1e6 * m['t_start_s']:.3g} µs; {m['rounds']} rounds × {m['block']} steps; "
             f"load {'/'.join(f'{x:.2f}' for x in m['load_start'])} at start, "
             f"{'/'.join(f'{x:.2f}' for x in m['load_end'])} at end",
             f"  {'variant':26s} {'size':>6s} {'rounds':>6s} {'CPU ms/step [IQR]':>22s} "
             f"{'CPU vs all on % [IQR]':>24s} {'wall ms/step [IQR]':>22s} "
             f"{'wall vs all on % [IQR]':>24s}  status"]
    for label, v in m["variants"].items():
        lines.append(f"  {label:26s} {v['size']:6d} {v['rounds']:6d} "
                     f"{_fmt(v.get('cpu_s_per_step')):>22s} {_pct(v.get('cpu_ratio')):>24s} "
                     f"{_fmt(v.get('s_per_step')):>22s} {_pct(v.get('ratio')):>24s}  "
                     f"{v['status'] or 'ok'}")
    return "\n".join(lines)


def parse(argv):
    p = argparse.ArgumentParser(prog="python -m benchmarks effects",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true", help="print JSON instead of the table")
    p.add_argument("--methods", nargs="+", choices=("sph", "fem"), default=["sph", "fem"])
    p.add_argument("--level", choices=tuple(LEVELS), default="quick",
                   help="the study level whose scene and timing parameters to use")
    p.add_argument("--resolution", type=int, help="cells across t0 (default: the level's)")
    p.add_argument("--block", type=int, help="steps per timed block")
    p.add_argument("--rounds", type=int, help="rounds of blocks")
    p.add_argument("--start", type=float, help="tool travel before timing, in t0")
    p.add_argument("--warmup", type=int, help="warm-up steps after the start")
    p.add_argument("--effects", help="comma-separated effects to switch off (default: each)")
    a = p.parse_args(argv)
    for k in ("block", "rounds", "resolution"):
        if getattr(a, k) is not None and getattr(a, k) < 1:
            p.error(f"--{k} must be at least 1")
    if a.start is not None and a.start < 0:
        p.error("--start must be at least 0")
    if a.warmup is not None and a.warmup < 0:
        p.error("--warmup must be at least 0")
    return a


def main(argv=None) -> dict:
    a = parse(sys.argv[1:] if argv is None else argv)
    params = dict(LEVELS[a.level])
    for key, arg in (("block", a.block), ("rounds", a.rounds), ("start_t0", a.start),
                     ("warmup", a.warmup)):
        if arg is not None:
            params[key] = arg
    only = [e.strip() for e in a.effects.split(",")] if a.effects else None
    out = {"level": a.level, "params": params, "machine": results.environment(),
           "written": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "methods": {}}
    for m in a.methods:
        scene = scene_for(m, a.level, a.resolution)
        if only:
            bad = [e for e in only if e not in scene.effects_for(m)]
            if bad:
                print(f"effect_bench: error: {m} scene has no effect {', '.join(bad)} "
                      f"(it has {', '.join(scene.effects_for(m))})", file=sys.stderr)
                raise SystemExit(2)
        out["methods"][m] = measure(scene, m, only=only, **params)
        if not a.json:
            print(table(out["methods"][m]), flush=True)
    if a.json:
        print(json.dumps(out, indent=2))
    return out


if __name__ == "__main__":
    main()
