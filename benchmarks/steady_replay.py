"""What stop-at-steady would save, replayed on finished runs (no simulation).

``python -m benchmarks.steady_replay RUN_DIR [RUN_DIR ...] [--window T0] [--tol F] [--json]``

Each RUN_DIR is a finished result folder (``history.csv``, ``scene.toml``, ``summary.json``),
or a folder holding such folders (a study cache, searched recursively). The rule of
:mod:`cutting.stop` is applied row by row to the run's history exactly as the run driver
applies it, with the scene's own options or ``--window`` / ``--tol`` in their place; for each
run: the row it would stop at, the travel saved (m and share of the scene's travel), the wall
time saved (the run's wall time × the share of its steps after that row, from the row times and
the summary's step count, assuming a constant step), and the steady Fc of the stopped history
(its batch-means standard error) beside that of the full history, with their difference in
units of the stopped value's standard error.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from cutting import results
from cutting import scene as sc
from cutting.steady import steady_forces
from cutting.stop import StopAtSteady


def replay(folder: Path, *, window_t0=None, tol=None) -> dict:
    """The replayed stop of one finished run (module doc)."""
    sets = ["outputs.stop_at_steady=true"]
    if window_t0 is not None:
        sets.append(f"outputs.steady_travel_t0={float(window_t0)}")
    if tol is not None:
        sets.append(f"outputs.steady_tolerance={float(tol)}")
    scene = sc.load(str(folder / "scene.toml"), sets)
    h = results.read_history(folder / "history.csv")
    s = results.read_summary(folder) or {}
    rule = StopAtSteady(scene)
    n = len(h["time"])
    stop_at = None
    for k in range(n):
        if rule.add(h["time"][k], h["Fc"][k], h["Ft"][k]) and k < n - 1:
            stop_at = k
            break
    full = steady_forces(h)
    out = {"run": folder.name, "status": s.get("status"), "rows": n,
           "travel_t0": scene.process.travel / scene.t0,
           "chip_formed_t0": rule.chip_travel / scene.t0,
           "full_Fc": full and full["Fc"], "full_Fc_se": full and full["Fc_se"],
           "wall_s": s.get("wall_time_s"), "why": rule.why}
    if stop_at is None:
        return {**out, "stop_t0": None, "saved_fraction": 0.0, "wall_saved_s": 0.0}
    cut = {k: v[:stop_at + 1] for k, v in h.items()}
    st = steady_forces(cut)
    t_stop, t_end = h["time"][stop_at], h["time"][-1]
    done = scene.process.cutting_speed * t_stop
    frac = max(scene.process.travel - done, 0.0) / scene.process.travel
    wall = s.get("wall_time_s") or math.nan
    out.update(stop_t0=done / scene.t0, saved_fraction=frac,
               wall_saved_s=wall * (1 - t_stop / t_end) if t_end > 0 else 0.0,
               stop_Fc=st["Fc"], stop_Fc_se=st["Fc_se"])
    if full:
        out["diff_in_se"] = (st["Fc"] - full["Fc"]) / st["Fc_se"]
    return out


def _runs(paths) -> list[Path]:
    out = []
    for p in map(Path, paths):
        out += sorted(q.parent for q in p.rglob("summary.json")) if p.is_dir() else []
    return [q for q in out if (q / "history.csv").exists() and (q / "scene.toml").exists()]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="+")
    ap.add_argument("--window", type=float, default=None, help="steady_travel_t0")
    ap.add_argument("--tol", type=float, default=None, help="steady_tolerance")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    rows = [replay(f, window_t0=a.window, tol=a.tol) for f in _runs(a.paths)]
    if a.json:
        print(json.dumps(rows, indent=1))
        return 0
    print(f"{'run':46s} {'travel':>6s} {'chip':>5s} {'stop':>5s} {'saved':>6s} {'wall':>6s} "
          f"{'saved':>6s} {'Fc full':>14s} {'Fc stopped':>14s} {'Δ/se':>5s}")
    for r in rows:
        def fc(v, e):
            return "—" if v is None else f"{v / 1e3:7.2f}±{(e or 0) / 1e3:5.2f}"
        stop = "—" if r["stop_t0"] is None else f"{r['stop_t0']:5.2f}"
        d = r.get("diff_in_se")
        print(f"{r['run'][:46]:46s} {r['travel_t0']:6.2f} {r['chip_formed_t0']:5.2f} {stop:>5s} "
              f"{100 * r['saved_fraction']:5.1f}% {r['wall_s'] or 0:6.0f} "
              f"{r['wall_saved_s']:6.1f} {fc(r['full_Fc'], r['full_Fc_se']):>14s} "
              f"{fc(r.get('stop_Fc'), r.get('stop_Fc_se')):>14s} "
              f"{'' if d is None else f'{d:+5.2f}':>5s}")
    tot = sum(r["wall_s"] or 0 for r in rows)
    saved = sum(r["wall_saved_s"] for r in rows if np.isfinite(r["wall_saved_s"]))
    print(f"total wall {tot:.0f} s, saved {saved:.0f} s ({100 * saved / max(tot, 1e-9):.0f} %)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
