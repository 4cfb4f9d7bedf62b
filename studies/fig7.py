"""Study ``fig7``: steady cutting force, thrust force and tool moment vs resolution.

SAND97-1961 Fig. 7: "Convergence of the SPH calculation is investigated by examination of the
convergence of reaction forces and moments on the cutting tool" — +30° rake, t0 = 0.01 in.
Here three methods run these conditions (SPH ``baseline``, FE ``fig2-death-low`` with element
death, and FE-remesh — FE on ``baseline`` with adaptive remeshing, no deletion,
:data:`REMESH` — keyed ``sph``, ``fem``, ``fem-remesh``: see :data:`SCENES`, :func:`method_key`)
on a ladder of resolutions (cells across t0); the report names the separation model of each
(:mod:`cutting.separation`). A run that ended before the end of travel (FE-remesh ``distorted``:
a remesh could not restore the element quality) is listed with its status and left out of
the fits. The finest three give Richardson's extrapolated value,
the observed order and Roache's GCI (:mod:`studies.convergence`) — for a method whose chip
separation is *erosion* (FE element death everywhere) only when the ladder is in the asymptotic
range (:func:`fit_verdict`): erosion deletes more of the chip as the mesh is refined, so its
forces fall because chip is removed, not because the discretisation error shrinks.
"""

from __future__ import annotations

import math

import numpy as np

from cutting.steady import conservative_se
from cutting.units import LBF_PER_IN
from studies import plots
from studies.base import Study, chip_pieces, dissipation, level_scene, percent, stopped_note
from studies.convergence import noise_pairs, richardson
from studies.runner import Case

#: quick: SPH at 6 / 9 / 12 across t0 (the separation issue's acceptance ladder; 12 is above
#: the field's routine 10), FE and FE-remesh at 4 / 6 / 9 (erosion is not fitted at these
#: resolutions anyway)
LADDERS = {"quick": {"sph": (6, 9, 12), "fem": (4, 6, 9), "fem-remesh": (4, 6, 9)},
           "standard": {"sph": (10, 20, 40), "fem": (10, 20, 40), "fem-remesh": (10, 20, 40)},
           "full": {"sph": (8, 12, 18, 27), "fem": (8, 12, 18, 27),
                    "fem-remesh": (8, 12, 18, 27)}}
QUANTITIES = (("Fc", "N/mm", 1e-3), ("Ft", "N/mm", 1e-3), ("M", "N·m/m", 1.0))


#: The +30°, t0 = 0.01 in cutting conditions per method. The FE model runs them with element
#: death at ε̄p = 0.5 and no tearing failure (``fig2-death-low``): with tearing failure a failed
#: cell keeps no shear stiffness and the mesh folds there (status ``distorted``).
SCENES = {"sph": "baseline", "fem": "fig2-death-low", "fem-remesh": "baseline"}

#: FE-remesh (issue 11): the FE model with the ``remeshing`` effect (remesh when the smallest
#: scaled Jacobian falls below 0.2), no element deletion, tearing only in the parting row
REMESH = ("fem.effects.remeshing=true", "fem.effects.element_deletion=false",
          'fem.separation.model="cut_line"')
#: per ladder key: (engine method, extra overrides)
KEYS = {"sph": ("sph", ()), "fem": ("fem", ()), "fem-remesh": ("fem", REMESH)}
#: the report's name of each key
LABELS = {"sph": "SPH", "fem": "FE", "fem-remesh": "FE-remesh"}


def method_key(case) -> str:
    """The ladder key of a case: ``fem-remesh`` for an FE case with the ``remeshing`` effect,
    else its method."""
    if case.method == "fem" and "remeshing" in case.scene.effects_for("fem"):
        return "fem-remesh"
    return case.method


def key_scene(key: str, level: str, n: int, *, stop_at_steady=False):
    """The scene of ladder key ``key`` at ``n`` cells across t0 (:data:`SCENES`, the extra
    overrides of :data:`KEYS`), over the whole travel unless ``stop_at_steady``."""
    return level_scene(SCENES[key], level, n, KEYS[key][1], stop_at_steady=stop_at_steady)


def ladder_cases(scenes: dict, level: str, methods=("sph", "fem", "fem-remesh")) -> list[Case]:
    """The resolution ladder, every case over the scene's whole travel: a ladder compares
    levels, so each must average the same stretch of the cut (a run stopped at steady stops
    at its own travel, and the standard error of a run stopped when it first falls under a
    tolerance is biased low — the "within 2 SE" verdicts and the GCI rest on it). ``methods``:
    ladder keys (:data:`KEYS`)."""
    out = []
    for k in methods:
        method, extra = KEYS[k]
        for n in LADDERS[level][k]:
            out.append(Case(level_scene(scenes[k], level, n, extra, stop_at_steady=False),
                            method, f"{k} N={n}"))
    return out


def convergence_table(done: dict, method: str, quantity: str):
    """(resolutions, values, richardson dict or None, standard errors) of the steady
    ``quantity`` (standard error: the larger of batch means and σ√(τ/n),
    :func:`cutting.steady.conservative_se`; None where absent) of the complete runs of ladder
    key ``method`` (:func:`method_key`)."""
    pts = sorted((c.scene.resolution.cells_across_t0, s["steady"][quantity],
                  conservative_se(s["steady"], quantity))
                 for c, s in done.items()
                 if method_key(c) == method and s.get("status") == "complete" and s.get("steady"))
    ns, vals, ses = [p[0] for p in pts], [p[1] for p in pts], [p[2] for p in pts]
    if len(pts) < 3:
        return ns, vals, None, ses
    finest = pts[-3:]
    res = richardson([1.0 / p[0] for p in finest], [p[1] for p in finest])
    return ns, vals, res, ses


#: the largest change of the deleted chip share across the finest three runs for which an
#: erosion ladder may still be fitted, and the band of Roache's asymptotic ratio accepted
ERODED_SHARE_TOL = 0.02
ASYMPTOTIC_BAND = (0.8, 1.25)
#: observed orders accepted for a Richardson fit (both methods are first to second order)
ORDER_BAND = (0.5, 4.0)


def erosion(case) -> bool:
    """Whether the case separates the chip by erosion (FE element death everywhere)."""
    return (case.method == "fem" and "element_deletion" in case.scene.effects_for("fem")
            and case.scene.separation_for("fem").model == "material")


def pair_label(case) -> str:
    """What a ladder compares: the method and its separation model, erosion named."""
    if erosion(case):
        return "FE element death everywhere (erosion)"
    sep = case.scene.separation_for(case.method).describe()
    if method_key(case) == "fem-remesh":
        return f"FE-remesh separation {sep}"
    return f"{'SPH' if case.method == 'sph' else 'FE'} separation {sep}"


def fit_verdict(done: dict, method: str, res) -> tuple[bool, str]:
    """(fit it?, why) for the Richardson fit of ``method``'s ladder. Every method: only a
    monotone ladder (Celik et al. 2008: oscillatory convergence has no extrapolated value)
    with an observed order in :data:`ORDER_BAND` (beyond it the three values are not in the
    asymptotic range: the "order" then measures noise or a change of regime). Erosion in
    addition only if the deleted chip share of the finest three runs varies by less than
    :data:`ERODED_SHARE_TOL` and Roache's asymptotic ratio lies in :data:`ASYMPTOTIC_BAND`."""
    from studies.convergence import asymptotic_ratio

    if res is None or not math.isfinite(res["f_ext"]):
        return False, "no extrapolation (fewer than 3 steady runs, or p ≤ 0)"
    if res["oscillatory"]:
        return False, "oscillatory (no extrapolated value)"
    if not ORDER_BAND[0] <= res["p"] <= ORDER_BAND[1]:
        return False, f"observed order {res['p']:.2g} outside {ORDER_BAND[0]:g}–{ORDER_BAND[1]:g}"
    runs = sorted((c.scene.resolution.cells_across_t0, c, s) for c, s in done.items()
                  if method_key(c) == method and s.get("status") == "complete" and s.get("steady"))
    if not any(erosion(c) for _, c, _ in runs):
        return True, "fitted"
    shares = [s.get("chip_deleted_share") for _, _, s in runs[-3:]]
    if any(v is None for v in shares):
        return False, "erosion: deleted chip share not reported"
    spread = max(shares) - min(shares)
    if spread >= ERODED_SHARE_TOL:
        return False, (f"erosion: deleted chip share {100 * min(shares):.0f}–"
                       f"{100 * max(shares):.0f} % over the finest three (changes with the "
                       "mesh: not asymptotic)")
    ratio = asymptotic_ratio(res)
    if res["oscillatory"] or not ASYMPTOTIC_BAND[0] <= ratio <= ASYMPTOTIC_BAND[1]:
        return False, f"erosion: not in the asymptotic range (ratio {ratio:.2f})"
    return True, "fitted (erosion in the asymptotic range)"


def ended_values(done: dict, key: str, quantity: str) -> list[tuple[int, float, str]]:
    """(resolution, value, status) of the runs of ladder key ``key`` that ended before the end
    of travel, their ``quantity`` over the travel they ran (the steady window, else the last
    window); drawn hollow in the figure, never fitted."""
    out = []
    for c, s in done.items():
        if method_key(c) != key or s.get("status") == "complete":
            continue
        w = s.get("steady") or s.get("last_window") or {}
        if w.get(quantity) is not None:
            out.append((c.scene.resolution.cells_across_t0, w[quantity], s.get("status")))
    return sorted(out)


def ended_note(rep, done: dict) -> None:
    """One line naming the runs that ended before the end of travel (status ``distorted``,
    ``failed``, ...) with the travel they reached: listed, never dropped, and not fitted."""
    runs = []
    for c, s in sorted(done.items(), key=lambda kv: (method_key(kv[0]),
                                                      kv[0].scene.resolution.cells_across_t0)):
        if s.get("status") == "complete":
            continue
        td = s.get("travel_done")
        at = "" if td is None else f" at {td / c.scene.t0:.2g} t0 of " \
                                   f"{c.scene.process.travel / c.scene.t0:.2g}"
        why = (s.get("distortion") or {}).get("reason") or s.get("error")
        runs.append(f"{LABELS.get(method_key(c), c.method)} N = "
                    f"{c.scene.resolution.cells_across_t0}: {s.get('status')}{at}"
                    + (f" ({why})" if why else ""))
    if runs:
        rep.text("Ended before the end of travel (listed in the runs table with their status, "
                 "left out of the fits): " + "; ".join(runs) + ".")
        rep.text()


def _se(v, scale):
    return None if v is None else v * scale


class Fig7(Study):
    name = "fig7"
    title = "Fig. 7 — convergence of tool forces and moment with resolution (+30° rake)"
    figure = ("Fig. 7: convergence of the SPH calculation is investigated by examination of the "
              "convergence of reaction forces and moments on the cutting tool.")
    methods = ("sph", "fem")
    #: the ladder keys (:data:`KEYS`): both methods and FE-remesh
    keys = ("sph", "fem", "fem-remesh")

    def cases(self, level):
        return ladder_cases(SCENES, level, self.keys)

    def write(self, rep, done, root, level):
        fig, axes = plots.figure(3, 1, width=4.2)
        stopped_note(rep, done)
        ended_note(rep, done)
        rows, headline, noisy, unfitted = [], {}, [], set()
        pairs_run = {method_key(c): pair_label(c) for c in done}
        for k, (q, unit, scale) in enumerate(QUANTITIES):
            ax = axes[0, k]
            for m in self.keys:
                ns, vals, res, ses = convergence_table(done, m, q)
                st = plots.METHOD_STYLE[m]
                early = ended_values(done, m, q)
                if early:
                    ended = ", ".join(sorted({e[2] for e in early}))
                    ax.plot([e[0] for e in early], [e[1] * scale for e in early], ls="none",
                            marker=st["marker"], color=st["color"], markerfacecolor="none",
                            label=f"{LABELS[m]}: {ended} (mean before it stopped; not "
                                  "fitted)")
                if not ns:
                    continue
                ax.plot(ns, np.array(vals) * scale, **st)
                if all(v is not None for v in ses):
                    ax.errorbar(ns, np.array(vals) * scale, yerr=2 * np.array(ses) * scale,
                                color=st["color"], capsize=2, elinewidth=0.8, fmt="none")
                fit, why = fit_verdict(done, m, res)
                if not fit:
                    unfitted.add(f"{m} {q}: {why}")
                    res = None if res is None or not math.isfinite(res["f_ext"]) else res
                if fit:
                    ax.axhline(res["f_ext"] * scale, color=st["color"], ls="--", lw=0.8)
                    ax.errorbar([ns[-1]], [vals[-1] * scale],
                                yerr=[abs(res["gci_fine"] * vals[-1] * scale)],
                                color=st["color"], capsize=4, elinewidth=1.2, fmt="none")
                if res:
                    pairs = noise_pairs(vals[-3:], ses[-3:])
                    noisy += [f"{m} {q} N = {a} → {b}" for (a, b), w in
                              zip(zip(ns[-3:], ns[-2:], strict=False), pairs, strict=True) if w]
                if res and math.isfinite(res["f_ext"]):
                    rows.append([m, q, unit, why, *[v * scale for v in vals[-3:]],
                                 *[_se(v, scale) for v in ses[-3:]], res["p"],
                                 res["f_ext"] * scale, 100 * res["gci_fine"],
                                 100 * res["gci_medium"], res["oscillatory"],
                                 " / ".join("?" if w is None else "yes" if w else "no"
                                            for w in pairs)])
                    headline[f"{m}_{q}"] = {"p": res["p"], "f_ext": res["f_ext"],
                                            "gci_fine": res["gci_fine"], "fitted": fit}
            ax.set_xlabel("cells across t0")
            ax.set_ylabel(f"steady {q} [{unit}]")
            ax.set_xscale("log")
            ticks = sorted({c.scene.resolution.cells_across_t0 for c in done})
            ax.set_xticks(ticks, [str(t) for t in ticks])
            ax.minorticks_off()
            ax.grid(alpha=0.3)
        legend = {}  # one legend for the three panels, below them
        for ax in axes[0]:
            for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
                legend.setdefault(lab, h)
        if legend:
            fig.legend(list(legend.values()), list(legend), loc="outside lower center",
                       ncols=min(len(legend), 3), fontsize=8)
        rep.text("Compared: " + "; ".join(f"{LABELS[m]} — {lbl}" for m, lbl in
                                          sorted(pairs_run.items())) + ".")
        rep.text()
        if unfitted:
            rep.text("Not fitted (points shown, no extrapolated line): "
                     + "; ".join(sorted(unfitted)) + ".")
            rep.text()
        rep.text("Steady values come from the force history by the drift test "
                 "(`cutting.steady`); dashed lines are Richardson's extrapolated values from the "
                 "three finest resolutions, the wide bar on the finest point its GCI, the thin "
                 "bars ±2 standard errors of each steady value (SE: the larger of ⌊√n⌋ batch "
                 "means, Flegal & Jones 2010, and σ√(τ/n) with τ the integrated autocorrelation "
                 "time, Sokal's window: `cutting.steady.conservative_se`). Both are lower bounds "
                 "when the window is shorter than a few τ, and neither sees a force that switches "
                 "between chip-flow states over several t0 (notes/issue10_window.md: the SPH "
                 "baseline does, with failure on the cut line).")
        rep.text()
        rep.text("Differences between levels within 2 combined standard errors "
                 "(2√(SE_a² + SE_b²): the order and GCI of these pairs measure noise, not "
                 "discretisation error): " + ("; ".join(noisy) if noisy else "none") + ".")
        rep.text()
        plots.save(fig, rep.figure("fig7_convergence.png",
                                   "Steady Fc, Ft and M vs resolution, each method"))
        rep.table("fig7_gci", ["method", "quantity", "unit", "fit", "coarse", "medium", "fine",
                               "SE coarse", "SE medium", "SE fine",
                               "observed order p", "extrapolated", "GCI fine %",
                               "GCI medium %", "oscillatory",
                               "within 2 SE (coarse→medium / medium→fine)"], rows,
                  caption="Richardson extrapolation and GCI (Celik et al. 2008, Fs = 1.25); "
                          "'fit' says whether the extrapolation is used (erosion only in the "
                          "asymptotic range)")
        def lb(s, key):
            v = (s.get("steady") or {}).get(key)
            return None if v is None else v / LBF_PER_IN

        lbf = [[method_key(c), c.scene.resolution.cells_across_t0, lb(s, "Fc"), lb(s, "Fc_se"),
                lb(s, "Ft"), lb(s, "Ft_se"), s.get("status"), chip_pieces(s),
                percent(s.get("chip_deleted_share")), dissipation(s), s.get("wall_time_s")]
               for c, s in sorted(
                    done.items(), key=lambda kv: (method_key(kv[0]),
                                                  kv[0].scene.resolution.cells_across_t0))]
        rep.table("fig7_runs", ["method", "cells across t0", "Fc lbf/in", "Fc SE lbf/in",
                                "Ft lbf/in", "Ft SE lbf/in", "status", "chip pieces",
                                "chip deleted %", "numerical dissipation", "wall s"], lbf,
                  caption="All runs, inch–pound units; chip pieces (failed share inside the "
                          "chip body), the deleted share of the chip layer (FE erosion) and "
                          "the share of the input work each numerical term dissipated")
        return headline
