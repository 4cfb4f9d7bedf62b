"""Study ``effect_cost``: the time per step of each effect and what it changes in Fc.

The ``baseline`` at one resolution, per method: every effect on, then each effect switched off
in turn, with the effects that need it (:meth:`cutting.scene.Scene.without_effect`: switching
off ``plasticity`` also drops ``failure`` and ``element_deletion``;
:func:`studies.effect_timing.variants`).

Two measurements, each where it is reliable:

* **the change in Fc** comes from whole runs of every variant (the study's cases): the steady
  Fc against all-on's. A run that ended before the end of travel (``failed``, ``distorted``)
  shows the mean of the window before it stopped, marked. Without plasticity the workpiece is
  linear elastic: the tool compresses it to tens of GPa and no chip forms, so that run ends
  (SPH: particles pair up under the compression and are thrown out, the speed guard stops the
  run; FE: a cell inverts) — its Fc is the elastic rise until then, not a cut;
* **the cost per step** comes from a benchmark run after the cases
  (:func:`studies.effect_timing.cached`): all variants of a method in one process, advanced to
  the same tool position, timed in short blocks interleaved across the variants and repeated,
  so that a change of machine load falls on all of them alike. Wall times of whole runs made
  side by side (``--jobs 2``, other work on the machine) do not compare: on a loaded machine
  "no plasticity" once ran 27 % slower than all on. The table and the plot give the process
  CPU time per step (the headline: on a shared machine the wall time of a 10-step block also
  holds the other processes' time slices) and the wall time, medians and quartiles over the
  rounds, and the load average at the start and the end.

The benchmark is measured inside the study, at its level, and stored in the study cache under
the scenes' hashes, the code versions and the timing parameters: it is remeasured exactly when
the code it times changes, and ``--report-only`` reads it. ``python -m benchmarks effects``
runs the same measurement by hand.
"""

from __future__ import annotations

from studies import effect_timing as et
from studies import plots
from studies.base import Study, dissipation, level_scene, stopped_note
from studies.fig7 import SCENES
from studies.runner import Case

RESOLUTION = {"quick": 6, "standard": 10, "full": 16}


def _ms(s):
    """The median of a spread of s/step, in ms (None without one)."""
    return None if not s else 1e3 * s["median"]


def _rel(r):
    """(median change %, 'q1, q3' change %) of a spread of cost ratios."""
    if not r:
        return None, None
    return 100 * (r["median"] - 1), f"{100 * (r['q1'] - 1):+.3g}, {100 * (r['q3'] - 1):+.3g}"


class EffectCost(Study):
    name = "effect_cost"
    title = "What each effect costs per step, and what it changes in Fc"
    methods = ("sph", "fem")

    def __init__(self, measure_fn=et.measure):
        self.measure_fn = measure_fn

    def scenes(self, level) -> dict:
        return {m: level_scene(SCENES[m], level, RESOLUTION[level]) for m in self.methods}

    def cases(self, level):
        return [Case(s, m, label) for m, base in self.scenes(level).items()
                for label, s in et.variants(base, m)]

    def measure(self, level, root):
        et.cached(root, self.scenes(level), level, self.measure_fn)

    def write(self, rep, done, root, level):
        timing = et.read(root, self.scenes(level), level)
        stopped_note(rep, done)
        rows, headline = [], {}
        fig, axes = plots.figure(2, 1, width=5.5, height=4.4)
        if timing is None:
            rep.text("No per-step timing in the cache (run `cutbench study effect_cost` without "
                     "`--report-only`): the cost columns are empty.")
            rep.text()
        else:
            p = timing["params"]
            threads = sorted({v.get("threads") for t in timing["methods"].values()
                              for v in t["variants"].values()} - {None})
            rep.text(f"Cost per step: all variants of a method in one process, advanced to "
                     f"{p['start_t0']:g} t0 of travel plus {p['warmup']} warm-up steps, then "
                     f"{p['rounds']} rounds of {p['block']}-step blocks interleaved across the "
                     f"variants; median and quartiles over the rounds, the cost against all on "
                     f"taken per round. The process CPU time is the figure to compare on a "
                     f"shared machine (engine threads: {', '.join(map(str, threads))}; with "
                     f"one thread it is the work of the step, and time given to other "
                     f"processes does not count in it); the wall time beside it is what a user "
                     f"waits. Measured {timing['written']} on "
                     f"{timing['machine']['cpus']} CPUs; load average (1/5/15 min): "
                     + "; ".join(f"{m} {_load(t['load_start'])} at start, "
                                 f"{_load(t['load_end'])} at end"
                                 for m, t in timing["methods"].items()) + ".")
            rep.text()
        for k, m in enumerate(self.methods):
            ref = next((s for c, s in done.items() if c.method == m and c.label == et.REF), None)
            fc_ref = (ref.get("steady") or {}).get("Fc") if ref else None
            tm = (timing or {}).get("methods", {}).get(m, {}).get("variants", {})
            labels, med, lo, hi, wall = [], [], [], [], []
            for c in self.cases(level):
                if c.method != m:
                    continue
                s, t = done.get(c) or {}, tm.get(c.label) or {}
                if not s and not t:
                    continue
                fc = (s.get("steady") or {}).get("Fc")
                dfc = 100 * (fc - fc_ref) / fc_ref if (fc is not None and fc_ref) else None
                fc_cell = None if fc is None else (
                    fc / 1e3 if s.get("status") == "complete"
                    else f"{fc / 1e3:.4g} (until {s.get('status')})")
                cps, wps = t.get("cpu_s_per_step"), t.get("s_per_step")
                rows.append([m, c.label, s.get("status"), _ms(cps), *_rel(t.get("cpu_ratio")),
                             _ms(wps), *_rel(t.get("ratio")),
                             t.get("rounds"), t.get("status") or ("ok" if t else None),
                             fc_cell, dfc, dissipation(s) if s else None])
                if cps:
                    labels.append(c.label)
                    med.append(1e3 * cps["median"])
                    lo.append(1e3 * (cps["median"] - cps["q1"]))
                    hi.append(1e3 * (cps["q3"] - cps["median"]))
                    wall.append([1e3 * wps[q] for q in ("q1", "median", "q3")])
            ax = axes[0, k]
            ax.barh(labels, med, xerr=[lo, hi], capsize=3, color=plots.METHOD_STYLE[m]["color"],
                    label="CPU time: median, quartiles")
            if labels:
                q1, wm, q3 = (list(c) for c in zip(*wall, strict=True))
                ax.errorbar(wm, labels, xerr=[[b - a for a, b in zip(q1, wm, strict=True)],
                                              [b - a for a, b in zip(wm, q3, strict=True)]],
                            fmt="k|", markersize=12, capsize=2, elinewidth=0.8,
                            label="wall time: median, quartiles")
            ax.invert_yaxis()
            ax.set_xlabel("time per step [ms]")
            ax.set_title(plots.METHOD_STYLE[m]["label"], fontsize="medium")
            allon = tm.get(et.REF) or {}
            headline[m] = {f"{key}_ms_per_step_all_on": _ms(allon.get(f"{pre}s_per_step"))
                           for key, pre in (("cpu", "cpu_"), ("wall", ""))}
        if any(ax.get_legend_handles_labels()[0] for ax in axes[0]):
            fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside lower center",
                       ncols=2, fontsize="small")
        ended = [f"{c.method} / {c.label}: {_ended(s)}" for c, s in done.items()
                 if s.get("status") != "complete"]
        if ended:
            rep.text("Runs that ended before the end of travel (their Fc is the mean before "
                     "they stopped; without plasticity the workpiece is linear elastic and the "
                     "tool compresses it to tens of GPa, so no chip forms and the run cannot "
                     "go on): " + "; ".join(ended) + ".")
            rep.text()
        plots.save(fig, rep.figure("effect_cost.png", "Time per step, each effect off in turn "
                                   "(interleaved benchmark; bars: CPU time, ticks: wall time; "
                                   "medians and quartiles over the rounds)"))
        rep.table("effect_cost", ["method", "case", "run status", "CPU ms / step", "Δ CPU %",
                                  "Δ CPU IQR %", "wall ms / step", "Δ wall %", "Δ wall IQR %",
                                  "rounds", "timing status",
                                  "steady Fc N/mm", "Δ Fc %", "numerical dissipation"], rows,
                  caption="Cost and effect of each effect (baseline). Time per step from the "
                          "interleaved benchmark: process CPU time (all threads of the process; "
                          "time the machine gave other processes does not count) and wall "
                          "time, medians and the quartiles of the change against all on; Fc "
                          "from the whole runs ('until failed / "
                          "distorted': the mean before the run stopped, not a steady cut). "
                          "'no mass_scaling' is the check that forces do not depend on the "
                          "mass-scaling factor: Fc at f = 1 against the level's f (target: "
                          "within 5 %)")
        return headline


def _ended(s: dict) -> str:
    """Why a run stopped: its error, or the cell that inverted."""
    d = s.get("distortion")
    if d:
        return (f"{s.get('status')} at t = {1e6 * d['time']:.3g} µs (step {d['step']}, cell "
                f"{d['cell']} inverted, det J = {d['det_J']:.3g})")
    return f"{s.get('status')}" + (f" — {s['error']}" if s.get("error") else "")


def _load(x) -> str:
    return "/".join(f"{v:.2f}" for v in x)
