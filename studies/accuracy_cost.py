"""Study ``accuracy_cost``: what accuracy in the cutting force costs in wall time and memory.

For each method — SPH, FE (erosion) and FE-remesh, the ladder keys of
:data:`studies.fig7.KEYS` — the resolution ladder of ``fig7`` (the same cached runs): the
error of each run's steady Fc against one **common reference** — the Richardson-extrapolated Fc
of the first method in :data:`REFERENCE_ORDER` whose ladder may be fitted
(:func:`studies.fig7.fit_verdict`: FE erosion only in the asymptotic range), stated in the
report — plotted against wall time and peak memory (log–log; memory only where the problem's
own part is a quarter of the peak or more, :func:`memory_worth_plotting`; with no common
reference, the steady Fc ± 2 SE of each level against its cost instead), and a table of the wall time
needed for 10 %, 5 % and 2 % error from a power-law fit ``error = a · time^b`` through the
ladder (marked "extrapolated" outside the measured range). Against a common reference the error
of a method includes its bias (e.g. what erosion removes), not only its discretisation error.
A run that ended before the end of travel (e.g. FE-remesh ``distorted``) or without a steady
window is listed with its status and no error, and left out of the fit.
"""

from __future__ import annotations

import math

import numpy as np

from cutting.steady import conservative_se
from studies import plots
from studies.base import Study, stopped_note
from studies.fig7 import (
    KEYS,
    LABELS,
    SCENES,
    convergence_table,
    fit_verdict,
    ladder_cases,
    method_key,
    pair_label,
)

TARGETS = (0.10, 0.05, 0.02)
#: which method's extrapolated Fc is the common reference, first that may be fitted
REFERENCE_ORDER = ("sph", "fem", "fem-remesh")


def reference(done: dict) -> tuple[float | None, str]:
    """(reference Fc [N/m], how it was chosen) for the ladder runs ``done``."""
    for m in REFERENCE_ORDER:
        _, _, res, _ = convergence_table(done, m, "Fc")
        fit, _why = fit_verdict(done, m, res)
        if fit:
            label = next((pair_label(c) for c in done if method_key(c) == m), m)
            return res["f_ext"], (f"the Richardson-extrapolated Fc of {LABELS[m]} ({label}): "
                                  f"{res['f_ext'] / 1e3:.4g} N/mm")
    return None, ("none — no ladder is in the asymptotic range (see fig7's 'fit' column), so "
                  "no error is estimated; the ladder's forces, wall times and memory are listed")


def time_to_error(times, errors, target):
    """(time, 'measured'|'extrapolated'|None) for ``target`` from a log–log fit."""
    t = np.asarray(times, float)
    e = np.asarray(errors, float)
    ok = (t > 0) & (e > 0) & np.isfinite(e)
    if ok.sum() < 2:
        return None, None
    b, a = np.polyfit(np.log(t[ok]), np.log(e[ok]), 1)
    if b >= 0:
        return None, None  # error does not fall with cost: no estimate
    tt = math.exp((math.log(target) - a) / b)
    kind = "measured" if e[ok].min() <= target <= e[ok].max() else "extrapolated"
    return tt, kind


def memory_worth_plotting(ladders: dict) -> tuple[bool, str]:
    """(plot memory?, why not). Peak memory says something about a method's cost only where
    the problem's own part — count × the measured bytes per particle or cell of
    :data:`cutting.estimate.MEMORY` — is at least a quarter of the peak; below that every run
    sits at the process floor (interpreter, numba, dolfinx) and the panel would plot it.
    ``ladders``: ladder key (:data:`studies.fig7.KEYS`) → [(resolution, summary)]."""
    from cutting.estimate import MEMORY

    shares = []
    for m, runs in ladders.items():
        for _, s in runs:
            n = s.get("n_particles", s.get("n_cells"))
            if n and s.get("peak_rss_mb"):
                shares.append(n * MEMORY[KEYS.get(m, (m,))[0]][1] / 1024 ** 2
                              / s["peak_rss_mb"])
    if shares and max(shares) >= 0.25:
        return True, ""
    top = f"{100 * max(shares):.1f} %" if shares else "—"
    return False, ("Memory is not plotted: every run sits at its process floor (the problem's "
                   f"own part, count × bytes per particle or cell, is at most {top} of the "
                   "peak); the peaks are in the table.")


class AccuracyCost(Study):
    name = "accuracy_cost"
    title = "What accuracy costs: error in Fc vs wall time and memory, per method"
    methods = ("sph", "fem")
    #: the ladder keys of fig7 (:data:`studies.fig7.KEYS`): both methods and FE-remesh
    keys = ("sph", "fem", "fem-remesh")

    def cases(self, level):
        return ladder_cases(SCENES, level, self.keys)

    def write(self, rep, done, root, level):
        rows, table, headline = [], [], {}
        ref, how = reference(done)
        rep.text(f"Common reference for every method's error: {how}.")
        rep.text()
        stopped_note(rep, done)
        if any(s.get("stopped_at_steady") for s in done.values()):
            rep.text("The wall time of a run that stopped at steady is the time to its steady "
                     "Fc (what a user of the rule pays), not that of the scene's whole travel.")
            rep.text()
        ladders = {m: sorted(((c.scene.resolution.cells_across_t0, s) for c, s in done.items()
                              if method_key(c) == m and s.get("status") == "complete"
                              and s.get("steady")), key=lambda x: x[0])
                   for m in self.keys}
        mem_ok, mem_why = memory_worth_plotting(ladders)
        fig, axes = plots.figure(2 if mem_ok else 1, 1, width=4.6 if mem_ok else 6.0)
        panels = [("wall_time_s", "wall time [s]")] + (
            [("peak_rss_mb", "peak memory [MiB]")] if mem_ok else [])
        for m, runs in ladders.items():
            st = plots.METHOD_STYLE[m]
            for ax, (key, _) in zip(axes[0], panels, strict=True):
                x = [s[key] for _, s in runs]
                if ref is None:  # no error to plot: what each level yields for its cost
                    fc = [s["steady"]["Fc"] / 1e3 for _, s in runs]
                    se = [2 * (conservative_se(s["steady"], "Fc") or 0.0) / 1e3 for _, s in runs]
                    ax.errorbar(x, fc, yerr=se, capsize=3, **st)
                    ax.set_xscale("log")
                    for (n, _), xi, yi in zip(runs, x, fc, strict=True):
                        ax.annotate(f"{n}", (xi, yi), textcoords="offset points",
                                    xytext=(4, 4), fontsize=7)
                else:
                    err = [abs(s["steady"]["Fc"] - ref) / abs(ref) for _, s in runs]
                    ax.loglog(x, np.maximum(err, 1e-6), **st)
            if ref is None:  # every run of the ladder, with its status (and no error)
                rows += [[m, c.scene.resolution.cells_across_t0,
                          s.get("n_particles", s.get("n_cells")),
                          (s.get("steady") or {}).get("Fc", math.nan) / 1e3, None,
                          s.get("wall_time_s"), s.get("peak_rss_mb"),
                          s.get("status") if s.get("steady") else
                          f"{s.get('status')}: {s.get('steady_reason', 'no steady window')}"]
                         for c, s in sorted(done.items(), key=lambda kv:
                                            kv[0].scene.resolution.cells_across_t0)
                         if method_key(c) == m]
                continue
            err = [abs(s["steady"]["Fc"] - ref) / abs(ref) for _, s in runs]
            wall = [s["wall_time_s"] for _, s in runs]
            for (n, s), e in zip(runs, err, strict=True):
                rows.append([m, n, s.get("n_particles", s.get("n_cells")), s["steady"]["Fc"] / 1e3,
                             100 * e, s["wall_time_s"], s["peak_rss_mb"], s["status"]])
            # runs that ended early or found no steady window: listed, no error, not fitted
            rows += [[m, c.scene.resolution.cells_across_t0,
                      s.get("n_particles", s.get("n_cells")), None, None, s.get("wall_time_s"),
                      s.get("peak_rss_mb"), f"{s.get('status')}: not in the fit"]
                     for c, s in sorted(done.items(), key=lambda kv:
                                        kv[0].scene.resolution.cells_across_t0)
                     if method_key(c) == m and not (s.get("status") == "complete"
                                                    and s.get("steady"))]
            for target in TARGETS:
                tt, kind = time_to_error(wall, err, target)
                table.append([m, f"{100 * target:.0f} %", tt, kind or "no estimate"])
                headline[f"{m}_t{int(100 * target)}"] = tt
        for ax, (_, xl) in zip(axes[0], panels, strict=True):
            ax.set_xlabel(xl)
            ax.set_ylabel("steady Fc [N/mm]" if ref is None else "|Fc − Fc_ref| / Fc_ref")
            if ref is None:
                ax.set_title("no common reference: Fc per level (bars ±2 SE; labels: cells "
                             "across t0)", fontsize=9)
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=8)
        if not mem_ok:
            rep.text(mem_why)
            rep.text()
        caption = ("Steady Fc of each level against its wall time" if ref is None else
                   "Error in steady Fc against wall time") + (" and memory" if mem_ok else "")
        plots.save(fig, rep.figure("accuracy_cost.png", caption))
        rep.table("accuracy_cost_runs", ["method", "cells across t0", "particles / cells",
                                         "Fc N/mm", "error %", "wall s", "peak MiB", "status"], rows,
                  caption="The ladder (error against the common reference)")
        rep.table("time_to_error", ["method", "error in Fc", "wall time s", "how"], table,
                  caption="Wall time to reach a given error in Fc (power-law fit of the ladder)")
        headline["reference_Fc"] = ref
        return headline
