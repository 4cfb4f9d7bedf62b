"""Study ``fig7``: steady cutting force, thrust force and tool moment vs resolution.

SAND97-1961 Fig. 7: "Convergence of the SPH calculation is investigated by examination of the
convergence of reaction forces and moments on the cutting tool" — +30° rake, t0 = 0.01 in.
Here both methods run these conditions (SPH ``baseline``, FE ``fig2-death-low``: see
:data:`SCENES`) on a ladder of resolutions (cells across t0);
the finest three give Richardson's extrapolated value, the observed order and Roache's GCI
(:mod:`studies.convergence`).
"""

from __future__ import annotations

import math

import numpy as np

from cutting.units import LBF_PER_IN
from studies import plots
from studies.base import Study, level_scene
from studies.convergence import noise_pairs, richardson
from studies.runner import Case

LADDERS = {"quick": {"sph": (4, 6, 9), "fem": (4, 6, 9)},
           "full": {"sph": (8, 12, 18, 27), "fem": (8, 12, 18, 27)}}
QUANTITIES = (("Fc", "N/mm", 1e-3), ("Ft", "N/mm", 1e-3), ("M", "N·m/m", 1.0))


#: The +30°, t0 = 0.01 in cutting conditions per method. The FE model runs them with element
#: death at ε̄p = 0.5 and no tearing failure (``fig2-death-low``): with tearing failure a failed
#: cell keeps no shear stiffness and the mesh folds there (status ``distorted``).
SCENES = {"sph": "baseline", "fem": "fig2-death-low"}


def ladder_cases(scenes: dict, level: str, methods=("sph", "fem")) -> list[Case]:
    out = []
    for m in methods:
        for n in LADDERS[level][m]:
            out.append(Case(level_scene(scenes[m], level, n), m, f"{m} N={n}"))
    return out


def convergence_table(done: dict, method: str, quantity: str):
    """(resolutions, values, richardson dict or None, standard errors) of the steady
    ``quantity`` (standard error: ``quantity_se`` of the steady entry, None where absent)."""
    pts = sorted((c.scene.resolution.cells_across_t0, s["steady"][quantity],
                  s["steady"].get(f"{quantity}_se"))
                 for c, s in done.items()
                 if c.method == method and s.get("status") == "complete" and s.get("steady"))
    ns, vals, ses = [p[0] for p in pts], [p[1] for p in pts], [p[2] for p in pts]
    if len(pts) < 3:
        return ns, vals, None, ses
    finest = pts[-3:]
    res = richardson([1.0 / p[0] for p in finest], [p[1] for p in finest])
    return ns, vals, res, ses


def _se(v, scale):
    return None if v is None else v * scale


class Fig7(Study):
    name = "fig7"
    title = "Fig. 7 — convergence of tool forces and moment with resolution (+30° rake)"
    figure = ("Fig. 7: convergence of the SPH calculation is investigated by examination of the "
              "convergence of reaction forces and moments on the cutting tool.")
    methods = ("sph", "fem")

    def cases(self, level):
        return ladder_cases(SCENES, level, self.methods)

    def write(self, rep, done, root, level):
        fig, axes = plots.figure(3, 1, width=4.2)
        rows, headline, noisy = [], {}, []
        for k, (q, unit, scale) in enumerate(QUANTITIES):
            ax = axes[0, k]
            for m in self.methods:
                ns, vals, res, ses = convergence_table(done, m, q)
                if not ns:
                    continue
                st = plots.METHOD_STYLE[m]
                ax.plot(ns, np.array(vals) * scale, **st)
                if all(v is not None for v in ses):
                    ax.errorbar(ns, np.array(vals) * scale, yerr=2 * np.array(ses) * scale,
                                color=st["color"], capsize=2, elinewidth=0.8, fmt="none")
                if res and math.isfinite(res["f_ext"]):
                    ax.axhline(res["f_ext"] * scale, color=st["color"], ls="--", lw=0.8)
                    ax.errorbar([ns[-1]], [vals[-1] * scale],
                                yerr=[abs(res["gci_fine"] * vals[-1] * scale)],
                                color=st["color"], capsize=4, elinewidth=1.2, fmt="none")
                if res:
                    pairs = noise_pairs(vals[-3:], ses[-3:])
                    noisy += [f"{m} {q} N = {a} → {b}" for (a, b), w in
                              zip(zip(ns[-3:], ns[-2:], strict=False), pairs, strict=True) if w]
                if res and math.isfinite(res["f_ext"]):
                    rows.append([m, q, unit, *[v * scale for v in vals[-3:]],
                                 *[_se(v, scale) for v in ses[-3:]], res["p"],
                                 res["f_ext"] * scale, 100 * res["gci_fine"],
                                 100 * res["gci_medium"], res["oscillatory"],
                                 " / ".join("?" if w is None else "yes" if w else "no"
                                            for w in pairs)])
                    headline[f"{m}_{q}"] = {"p": res["p"], "f_ext": res["f_ext"],
                                            "gci_fine": res["gci_fine"]}
            ax.set_xlabel("cells across t0")
            ax.set_ylabel(f"steady {q} [{unit}]")
            ax.set_xscale("log")
            ticks = sorted({c.scene.resolution.cells_across_t0 for c in done})
            ax.set_xticks(ticks, [str(t) for t in ticks])
            ax.minorticks_off()
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        rep.text("Steady values come from the force history by the drift test "
                 "(`cutting.steady`); dashed lines are Richardson's extrapolated values from the "
                 "three finest resolutions, the wide bar on the finest point its GCI, the thin "
                 "bars ±2 batch-means standard errors of each steady value (SE: ⌊√n⌋ batches, "
                 "Flegal & Jones 2010).")
        rep.text()
        rep.text("Differences between levels within 2 combined standard errors "
                 "(2√(SE_a² + SE_b²): the order and GCI of these pairs measure noise, not "
                 "discretisation error): " + ("; ".join(noisy) if noisy else "none") + ".")
        rep.text()
        plots.save(fig, rep.figure("fig7_convergence.png",
                                   "Steady Fc, Ft and M vs resolution, both methods"))
        rep.table("fig7_gci", ["method", "quantity", "unit", "coarse", "medium", "fine",
                               "SE coarse", "SE medium", "SE fine",
                               "observed order p", "extrapolated", "GCI fine %",
                               "GCI medium %", "oscillatory",
                               "within 2 SE (coarse→medium / medium→fine)"], rows,
                  caption="Richardson extrapolation and GCI (Celik et al. 2008, Fs = 1.25)")
        def lb(s, key):
            v = (s.get("steady") or {}).get(key)
            return None if v is None else v / LBF_PER_IN

        lbf = [[c.method, c.scene.resolution.cells_across_t0, lb(s, "Fc"), lb(s, "Fc_se"),
                lb(s, "Ft"), lb(s, "Ft_se"), s.get("status"), s.get("wall_time_s")]
               for c, s in sorted(
                    done.items(), key=lambda kv: (kv[0].method,
                                                  kv[0].scene.resolution.cells_across_t0))]
        rep.table("fig7_runs", ["method", "cells across t0", "Fc lbf/in", "Fc SE lbf/in",
                                "Ft lbf/in", "Ft SE lbf/in", "status", "wall s"], lbf,
                  caption="All runs, inch–pound units")
        return headline
