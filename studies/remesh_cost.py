r"""Study ``remesh_cost``: what FE-remesh costs and what it loses (issue 11), the two objections
of SAND97-1961 to "aggressive re-meshing" measured: "there is a substantial cost associated
with re-meshing and there is uncertainty in preserving material state variables in the
re-mapping process".

Two parts, both on the FE-remesh scene of fig7 (:func:`studies.fig7.key_scene`: the
``baseline`` with remeshing, no deletion, ``cut_line``):

* **one remesh vs resolution** (the study's own measurement, :mod:`studies.remesh_timing`,
  cached per resolution under ``<root>/remesh_timing/``): at each resolution of
  :data:`studies.remesh_timing.LEVELS` the run is taken to its first quality trigger, one
  remesh + transfer is timed several times (gmsh part, transfer part, CPU), against the median
  step at that mesh ("one remesh costs N steps"), with power-law fits against the cell count;
  and what that transfer changed: elastic and kinetic energy, the mass before the per-body
  correction, peak ε̄p, ∫ε̄p dA, ‖ε̄p‖₂ and the area above a level (diffusion), and the
  force jump (the new mesh against the old one continued over the same steps);
* **vs remesh frequency** (cases, cached by the runner): the same scene at
  :data:`FREQ_RESOLUTION` over the first :data:`FREQ_TRAVEL_T0` t0 of travel, remeshing on
  quality only and also every :data:`EVERY` steps: Fc and Ft mean ± batch-means SE over the
  second half of that travel, the number of remeshes, the cumulative loss of peak ε̄p
  (Σ over the transfers of peak before − peak after), the cumulative transfer energy and the
  share of the wall time spent remeshing (every case runs to its end: a ``distorted`` one is
  listed with its status and travel).
"""

from __future__ import annotations

import math

import numpy as np

from cutting import results
from cutting.steady import batch_means_se
from studies import plots
from studies import remesh_timing as rt
from studies.base import Study, level_scene
from studies.fig7 import KEYS, SCENES, key_scene
from studies.remesh_verdict import _pct, events_table, verdict
from studies.runner import Case

FREQ_RESOLUTION = {"quick": 6, "standard": 10, "full": 16}
FREQ_TRAVEL_T0 = 2.0
#: the remesh intervals [steps] beside remeshing on quality only
EVERY = (1000, 300, 100)


def power_fit(x, y) -> float | None:
    """Exponent b of ``y = a x^b`` by least squares in log–log (None with < 2 positive points)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = (x > 0) & (y > 0)
    if ok.sum() < 2:
        return None
    return float(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0])


def window_stats(history: dict, t0: float, speed: float, start_t0: float) -> dict:
    """Fc and Ft mean and batch-means SE [N/m] over the history rows at travel ≥
    ``start_t0`` t0."""
    travel = history["time"] * speed / t0
    sel = travel >= start_t0
    out = {}
    for q in ("Fc", "Ft"):
        f = history[q][sel]
        out[q] = float(f.mean()) if len(f) else None
        out[f"{q}_se"] = batch_means_se(f)
    return out


def freq_summary(summary: dict) -> dict:
    """The remeshing figures of one frequency run: count, cumulative peak-ε̄p loss, transfer
    energy [J/m] and its share of W_ext, largest mass change, remesh share of the wall time."""
    rm = summary.get("remeshing") or {}
    ev = rm.get("events", [])
    wall = summary.get("wall_time_s")
    return {"remeshes": rm.get("remeshes", 0),
            "peak_loss": float(sum(e["eqps_max_old"] - e["eqps_max_new"] for e in ev)),
            "transfer_energy": rm.get("transfer_energy"),
            "transfer_share": rm.get("transfer_energy_share"),
            "mass_change_max": rm.get("mass_change_max"),
            "wall_share": rm["wall_s"] / wall if rm and wall else None}


def _ms(s, key="median"):
    return None if not s else 1e3 * s[key]


class RemeshCost(Study):
    name = "remesh_cost"
    title = "What FE-remesh costs and what a transfer loses (the report's two objections)"
    methods = ("fem",)
    #: built by ``cutbench study remesh_cost`` only (its cases and measurement took 134 s of
    #: CPU, 257 s wall on the loaded 2-core machine: more than the demo's budget leaves)
    in_report = False

    def __init__(self, measure_fn=rt.measure):
        self.measure_fn = measure_fn

    def timing_scenes(self, level) -> dict:
        return {n: key_scene("fem-remesh", level, n) for n in rt.LEVELS[level]["resolutions"]}

    def cases(self, level):
        n = FREQ_RESOLUTION[level]
        t0 = level_scene(SCENES["fem-remesh"], level, n).t0
        extra = (*KEYS["fem-remesh"][1], f'process.travel="{FREQ_TRAVEL_T0 * t0!r} m"')
        out = [Case(level_scene(SCENES["fem-remesh"], level, n, extra, stop_at_steady=False),
                    "fem", "quality only")]
        for e in EVERY:
            s = level_scene(SCENES["fem-remesh"], level, n,
                            (*extra, f"fem.effects.remeshing={{every = {e}}}"),
                            stop_at_steady=False)
            out.append(Case(s, "fem", f"every {e} steps"))
        return out

    def measure(self, level, root):
        rt.cached(root, self.timing_scenes(level), level, self.measure_fn)

    def write(self, rep, done, root, level):
        timing = rt.read(root, self.timing_scenes(level), level)
        head = {}
        rep.text("The report (SAND97-1961): “aggressive re-meshing may be used to circumvent "
                 "severe mesh distortion [Marusich]. However, there is a substantial cost "
                 "associated with re-meshing and there is uncertainty in preserving material "
                 "state variables in the re-mapping process.” Both measured here on FE-remesh "
                 "(the baseline, +30° rake, t0 = 0.01 in; remesh when the smallest scaled "
                 "Jacobian of a live cell falls below 0.2; no element deletion; tearing only in "
                 "the parting row), at the level's mass scaling. Built by `cutbench study "
                 f"remesh_cost --level {level}` (not by `cutbench report`); the remesh "
                 "measurement is stored per resolution under `<cache>/remesh_timing/` and "
                 "remeasured when the FE code changes, the frequency runs are cached cases.")
        rep.text()
        if not timing:
            rep.text("No remesh timing in the cache (run `cutbench study remesh_cost` without "
                     "`--report-only`): the first two tables are empty.")
            rep.text()
        ok = {n: d for n, d in sorted(timing.items()) if d.get("status") == "ok"}
        for n, d in sorted(timing.items()):
            if d.get("status") != "ok":
                rep.text(f"At {n} across t0 no remesh was measured: {d.get('status')} after "
                         f"{d.get('steps_to_trigger')} steps.")
                rep.text()
        head.update(self._cost(rep, ok))
        head.update(self._loss(rep, ok))
        head.update(self._frequency(rep, done, root, level))
        verdict(rep, ok, head, FREQ_TRAVEL_T0, EVERY)
        return head

    def _cost(self, rep, ok):
        if ok:
            d0 = next(iter(ok.values()))
            rep.text(f"**Cost of one remesh + transfer.** Each run stepped (one engine thread) to "
                     f"its first quality trigger; there the remesh + transfer was called "
                     f"{len(d0['calls'])} times on the same state (the engine put back on the "
                     f"old model between calls), medians over the calls after the first (the "
                     f"first, which also warms caches, is its own column); the step time is "
                     f"the median of the last {d0['step_wall_s']['n']} steps before the "
                     f"trigger. The old model's ε̄p measures after the calls equal those "
                     f"before them: {_kept(ok)}. Times on a shared 2-core machine (load average "
                     f"{d0['load_start'][0]:.1f} at the start): the process CPU time is the "
                     "figure to compare (wall time includes other processes' slices); not a "
                     "speed claim.")
            rep.text()
        rows, head = [], {}
        for n, d in ok.items():
            steps_cpu = d["cpu_s"]["median"] / d["step_cpu_s"]["median"]
            steps_wall = d["wall_s"]["median"] / d["step_wall_s"]["median"]
            rows.append([n, d["cells_old"], d["cells_new"], d["steps_to_trigger"],
                         d["travel_to_trigger_t0"], _ms(d["step_cpu_s"]), _ms(d["step_wall_s"]),
                         _ms(d["cpu_s"]), _ms(d["wall_s"]),
                         f"{_ms(d['wall_s'], 'min'):.4g}–{_ms(d['wall_s'], 'max'):.4g}",
                         _ms(d["gmsh_s"]), _ms(d["transfer_s"]), 1e3 * d["first_call_s"],
                         steps_cpu, steps_wall])
            head[f"steps_per_remesh_cpu_r{n}"] = steps_cpu
        rep.table("remesh_cost", ["cells across t0", "cells before", "cells after",
                                  "steps to trigger", "travel to trigger t0",
                                  "step CPU ms", "step wall ms", "remesh CPU ms",
                                  "remesh wall ms", "remesh wall range ms", "gmsh wall ms",
                                  "transfer wall ms", "first call wall ms",
                                  "remesh = steps (CPU)", "remesh = steps (wall)"], rows,
                  caption="One remesh + transfer against the step it replaces (medians; "
                          "'remesh = steps': remesh time / step time)")
        cells = [d["cells_old"] for d in ok.values()]
        fits = []
        for label, key in (("step (CPU)", "step_cpu_s"), ("remesh + transfer (CPU)", "cpu_s"),
                           ("remesh + transfer (wall)", "wall_s"), ("gmsh (wall)", "gmsh_s"),
                           ("transfer (wall)", "transfer_s")):
            b = power_fit(cells, [d[key]["median"] for d in ok.values()])
            fits.append([label, b, len(cells)])
            head[f"exponent_{key}"] = b
        rep.table("remesh_cost_fit", ["time", "exponent b in t ∝ cells^b", "points"], fits,
                  caption="Power-law fits against the cell count before the remesh (log–log "
                          "least squares)")
        if ok:
            fig, axes = plots.figure(2, 1, width=4.6)
            ax = axes[0, 0]
            for label, key, mk in (("remesh + transfer, CPU", "cpu_s", "o"),
                                   ("gmsh part, wall", "gmsh_s", "s"),
                                   ("transfer part, wall", "transfer_s", "^"),
                                   ("one step, CPU", "step_cpu_s", "v")):
                ax.loglog(cells, [d[key]["median"] for d in ok.values()], marker=mk,
                          label=label)
            ax.set_xlabel("cells before the remesh")
            ax.set_ylabel("time [s]")
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=7)
            ax = axes[0, 1]
            ax.plot(cells, [r[-2] for r in rows], "o-", label="CPU")
            ax.plot(cells, [r[-1] for r in rows], "s--", label="wall")
            for n, c, r in zip(ok, cells, rows, strict=True):
                ax.annotate(f"{n} across t0", (c, r[-2]), textcoords="offset points",
                            xytext=(4, 4), fontsize=7)
            ax.set_xscale("log")
            ax.set_xlabel("cells before the remesh")
            ax.set_ylabel("one remesh + transfer = N steps")
            ax.set_ylim(bottom=0)
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=7)
            plots.save(fig, rep.figure("remesh_cost.png", "One remesh + transfer vs cells: its "
                                       "parts and the step (left), what it costs in steps "
                                       "(right)"))
        return head

    def _loss(self, rep, ok):
        rows, head = [], {}
        for n, d in ok.items():
            tr, eo, en = d["transfer"], d["eqps_old"], d["eqps_new"]
            fc, ft = d["Fc"], d["Ft"]
            fc0 = fc.get("mean_before")
            rows.append([n, tr["elastic_old"], tr["elastic_new"],
                         _pct(tr["elastic_new"], tr["elastic_old"]), tr["energy_lost"],
                         (100 * tr["energy_lost"] / d["external_work"]
                          if d["external_work"] else None),
                         1e6 * tr["mass_change"], eo["max"], en["max"],
                         _pct(en["max"], eo["max"]), _pct(en["integral"], eo["integral"]),
                         _pct(en["l2"], eo["l2"]), eo["above"], en["above"],
                         None if fc["jump"] is None else fc["jump"] / 1e3,
                         None if fc["jump"] is None or not fc0 else 100 * fc["jump"] / fc0,
                         None if fc["noise"] is None else fc["noise"] / 1e3,
                         None if ft["jump"] is None else ft["jump"] / 1e3, fc["window"],
                         d["window_status"]["old"] or "ran"])
            head[f"peak_eqps_change_percent_r{n}"] = _pct(en["max"], eo["max"])
            head[f"l2_eqps_change_percent_r{n}"] = _pct(en["l2"], eo["l2"])
        lvl = next(iter(ok.values()))["eqps_level"] if ok else 0.5
        rep.table("remesh_loss", ["cells across t0", "E_el before J/m", "E_el after J/m",
                                  "ΔE_el %", "energy lost (K + E_el) J/m", "lost % of W_ext",
                                  "mass change before correction ppm", "peak ε̄p before",
                                  "peak ε̄p after", "Δ peak %", "Δ ∫ε̄p dA %", "Δ ‖ε̄p‖₂ %",
                                  f"area ε̄p > {lvl:g} before mm²",
                                  f"area ε̄p > {lvl:g} after mm²", "Fc jump N/mm",
                                  "Fc jump % of Fc", "Fc window-to-window change N/mm",
                                  "Ft jump N/mm", "window steps", "old mesh over the window"],
                  rows,
                  caption="What one transfer changes (at the first trigger). Energy lost: "
                          "(K + E_el) before − after (fem.restart), W_ext the external work "
                          "so far; the mass error of the interpolated density before the "
                          "per-body correction restores it; ε̄p over the live cells (∫ε̄p dA in "
                          "mm² per unit width, ‖ε̄p‖₂ = (∫ε̄p² dA)^½ — at a kept integral a "
                          "drop is smearing); Fc/Ft jump: the mean over the window on the new "
                          "mesh − the same steps on the old mesh continued (remeshing off in "
                          "both; the window ends where the old mesh inverts), beside the "
                          "change of the window mean over the window before the trigger")
        return head

    def _frequency(self, rep, done, root, level):
        cases = [c for c in self.cases(level) if c in done]
        start = FREQ_TRAVEL_T0 / 2
        rows, head, hists = [], {}, []
        for c in cases:
            s = done[c]
            fs = freq_summary(s)
            h = results.read_history(c.folder(root) / "history.csv")
            w = window_stats(h, c.scene.t0, c.scene.process.cutting_speed, start)
            td = s.get("travel_done")
            every = (s.get("remeshing") or {}).get("every") or None
            rows.append([c.label, every, s.get("status"),
                         None if td is None else td / c.scene.t0, fs["remeshes"],
                         _k(w["Fc"]), _k(w["Fc_se"]), _k(w["Ft"]), _k(w["Ft_se"]),
                         fs["peak_loss"], fs["transfer_energy"],
                         None if fs["transfer_share"] is None else 100 * fs["transfer_share"],
                         None if fs["mass_change_max"] is None else 1e6 * fs["mass_change_max"],
                         None if fs["wall_share"] is None else 100 * fs["wall_share"],
                         s.get("wall_time_s")])
            head[c.label] = {"status": s.get("status"), "remeshes": fs["remeshes"],
                             "Fc": w["Fc"], "peak_loss": fs["peak_loss"],
                             "wall_share": fs["wall_share"]}
            hists.append((c, h, fs))
        n = FREQ_RESOLUTION[level]
        rep.text(f"**Remesh frequency.** The same scene at {n} across t0 over the first "
                 f"{FREQ_TRAVEL_T0:g} t0 of travel, remeshing on quality only and also every "
                 f"{', '.join(map(str, EVERY))} steps; forces over {start:g}–"
                 f"{FREQ_TRAVEL_T0:g} t0 (mean ± batch-means SE of the history rows: the chip "
                 "is still forming, so these compare the runs with each other, not with a "
                 "steady cut; a run that ended early: over the travel it reached). Whole runs, "
                 "several side by side in the study pool: their wall shares compare only "
                 "roughly.")
        rep.text()
        rep.table("remesh_frequency", ["case", "every steps", "status", "travel t0",
                                       "remeshes", "Fc N/mm", "Fc SE N/mm", "Ft N/mm",
                                       "Ft SE N/mm", "Σ peak-ε̄p loss", "transfer energy J/m",
                                       "transfer energy % of W_ext",
                                       "largest mass change ppm", "remesh % of wall",
                                       "wall s"], rows,
                  caption="Remesh frequency: cumulative peak-ε̄p loss = Σ over the transfers of "
                          "(peak before − peak after), signed (a transfer may also raise the "
                          "peak); transfer energy = Σ (K + E_el) lost (negative: gained)")
        if cases and cases[0] in done:
            events_table(rep, cases[0], done[cases[0]])
        if hists:
            fig, axes = plots.figure(2, 1, width=4.6)
            for c, h, fs in hists:
                x = h["time"] * c.scene.process.cutting_speed / c.scene.t0
                plots.history(axes[0, 0], x, h["Fc"] / 1e3,
                              f"{c.label} ({fs['remeshes']} remeshes)", width=0.25)
                ev = (done[c].get("remeshing") or {}).get("events", [])
                xt = [e["time"] * c.scene.process.cutting_speed / c.scene.t0 for e in ev]
                axes[0, 1].plot(xt, np.cumsum([e["eqps_max_old"] - e["eqps_max_new"]
                                               for e in ev]), drawstyle="steps-post",
                                label=c.label)
            axes[0, 0].set_xlabel("tool travel / t0")
            axes[0, 0].set_ylabel("Fc [N/mm]")
            axes[0, 1].set_xlabel("tool travel / t0")
            axes[0, 1].set_ylabel("cumulative peak-ε̄p loss Σ(before − after)")
            for ax in axes[0]:
                ax.grid(alpha=0.3)
                ax.legend(fontsize=7)
            plots.save(fig, rep.figure("remesh_frequency.png",
                                       "Remesh frequency: Fc histories (thin: samples, bold: "
                                       "moving average over 0.25 t0) and the cumulative, signed "
                                       "loss of peak ε̄p over the transfers"))
        return head


def _kept(ok: dict) -> str:
    """'yes' / 'no at N …' / 'not recorded' for the measurements' ``old_state_kept``."""
    vals = {n: d.get("old_state_kept") for n, d in ok.items()}
    if any(v is None for v in vals.values()):
        return "not recorded"
    bad = [str(n) for n, v in vals.items() if not v]
    return "yes, at every resolution" if not bad else f"no, at {', '.join(bad)} across t0"


def _k(v):
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else v / 1e3
