"""Study ``edge_radius``: does the steady cutting force converge with resolution — sharp edge
against a rounded one, per method and separation model.

A sharp cutting edge is a point. No lattice resolves it: the particles or cells at the tip
round it to about one spacing, so the edge the material sees shrinks with every refinement and
the force follows the spacing, whatever decides where the chip parts. A rounded edge of radius
r is a length of the problem; once the spacing is a fraction of r the edge, and the stagnation
point on it where the material splits into chip and machined surface, are resolved.

The study runs the +30° rake, t0 = 0.01 in conditions with both edges — ``baseline`` (sharp)
and ``rake30-round`` (r = t0/4, the report's Fig. 5 refinement case) — on one resolution
ladder, each with the separation models that apply (:mod:`cutting.separation`):

* SPH ``crack`` (the built-in default: the tearing criterion on the cut-line locus parts pairs
  near the tool) and SPH ``none`` (no criterion: the tool's edge wedges the material apart);
* FE-remesh with ``cut_line`` (its parting row dies by the tearing criterion, fig7's FE-remesh)
  on the sharp edge, and with ``none`` on the rounded one (the material flows around the edge
  and the remesher follows it, as the commercial Lagrangian cutting codes do).

Per run: steady Fc with its conservative standard error (:func:`cutting.steady.conservative_se`),
chip thickness ratio and shear angle; per variant: the change of Fc between the two finest
levels, against 5 % (the separation issue's bound) and against two standard errors. Every run
covers the scene's whole travel (no stop at steady: a ladder compares the same stretch of cut).

Built by ``cutbench study edge_radius --level quick`` (not by ``cutbench report``: 18 cases, a
third of them shared with fig7's cache).
"""

from __future__ import annotations

import math

from cutting.steady import conservative_se
from studies import plots
from studies.base import Study, chip_pieces, level_scene, percent
from studies.fig7 import REMESH
from studies.runner import Case

LADDERS = {"quick": (6, 9, 12), "standard": (10, 14, 20), "full": (10, 20, 40)}
NONE = ('separation.model="none"', "effects.failure=false")
CRACK = ('separation.model="crack"', "effects.failure=true")
#: (edge, scene, method, label, extra overrides); every separation named, whatever the scene's
#: default (``crack`` in both scenes)
VARIANTS = (
    ("sharp", "baseline", "sph", "SPH crack", CRACK),
    ("sharp", "baseline", "sph", "SPH none", NONE),
    ("sharp", "baseline", "fem", "FE-remesh cut_line", (*REMESH, "effects.failure=true")),
    ("rounded", "rake30-round", "sph", "SPH crack", CRACK),
    ("rounded", "rake30-round", "sph", "SPH none", NONE),
    ("rounded", "rake30-round", "fem", "FE-remesh none",
     ("fem.effects.remeshing=true", "fem.effects.element_deletion=false", *NONE)),
)
EDGES = {"sharp": "sharp edge (`baseline`)", "rounded": "rounded edge r = t0/4 (`rake30-round`)"}
#: the separation issue's bound on the change between the two finest levels
TOLERANCE = 0.05


def variant_scene(v, level: str, n: int):
    return level_scene(v[1], level, n, v[4], stop_at_steady=False)


def steady(summary):
    """(Fc, its conservative SE) [N/m] of a complete run, else (None, None)."""
    st = (summary or {}).get("steady") or {}
    if (summary or {}).get("status") != "complete" or st.get("Fc") is None:
        return None, None
    return st["Fc"], conservative_se(st, "Fc")


def change(a, b) -> tuple[float, float] | None:
    """Relative change from (Fc, SE) ``a`` to ``b`` and its standard error (independent runs;
    first order in the SEs), None when either is missing."""
    if a[0] is None or b[0] is None:
        return None
    d = b[0] / a[0] - 1.0
    se = (b[0] / a[0]) * math.hypot((a[1] or 0.0) / a[0], (b[1] or 0.0) / b[0])
    return d, se


class EdgeRadius(Study):
    name = "edge_radius"
    title = ("Convergence of the cutting force with resolution: sharp against rounded edge, per "
             "method and separation model")
    figure = ""
    methods = ("sph", "fem")
    in_report = False

    def cases(self, level):
        return [Case(variant_scene(v, level, n), v[2], f"{v[0]} {v[3]} N={n}")
                for v in VARIANTS for n in LADDERS[level]]

    def results(self, level, done):
        """{variant index: [(n, summary or None)]}, matched by scene hash and method."""
        by = {(c.scene.hash, c.method): s for c, s in done.items()}
        return {k: [(n, by.get((variant_scene(v, level, n).hash, v[2])))
                    for n in LADDERS[level]] for k, v in enumerate(VARIANTS)}

    def write(self, rep, done, root, level):
        ns = LADDERS[level]
        res = self.results(level, done)
        rep.text(f"Level {level}: {', '.join(map(str, ns))} cells or particles across t0; "
                 f"forces per unit width in N/mm; ± one conservative standard error. Sharp: "
                 f"{EDGES['sharp']}; rounded: {EDGES['rounded']}, so r = "
                 + ", ".join(f"{n / 4:g}" for n in ns) + " spacings at these levels.")
        rep.text()
        rows, vrows, verdict = [], [], {}
        for k, v in enumerate(VARIANTS):
            pts = []
            for n, s in res[k]:
                fc, se = steady(s)
                pts.append((fc, se))
                rows.append([v[0], v[3], n, (s or {}).get("status", "missing"),
                             None if fc is None else fc * 1e-3,
                             None if se is None else se * 1e-3,
                             (s or {}).get("chip_thickness_ratio"),
                             (s or {}).get("shear_angle_deg"),
                             "" if s is None else chip_pieces(s),
                             None if s is None else s.get("wall_time_s")])
            steps = [change(pts[i], pts[i + 1]) for i in range(len(pts) - 1)]
            last = steps[-1]
            ok = last is not None and abs(last[0]) < TOLERANCE
            noise = last is not None and abs(last[0]) <= 2.0 * last[1]
            verdict[f"{v[0]} {v[3]}"] = None if last is None else last[0]
            vrows.append([v[0], v[3]]
                         + [None if c is None else f"{100 * c[0]:+.1f} ± {100 * c[1]:.1f}"
                            for c in steps]
                         + ["—" if last is None else ("yes" if ok else "no"),
                            "—" if last is None else ("yes" if noise else "no")])
        rep.table("edge_radius_runs", ["edge", "method, separation", "N across t0", "status",
                                       "Fc N/mm", "SE N/mm", "chip ratio r", "shear angle °",
                                       "chip pieces", "wall s"], rows,
                  "Every run: steady Fc, chip thickness ratio t0/t_c and shear angle")
        steps_hdr = [f"{a} → {b} %" for a, b in zip(ns[:-1], ns[1:], strict=True)]
        rep.table("edge_radius_changes", ["edge", "method, separation", *steps_hdr,
                                          f"finest change < {percent(TOLERANCE):g} %",
                                          "within 2 SE"], vrows,
                  "Change of steady Fc between successive levels (± its standard error)")
        rep.text("Reading: on a sharp edge the lattice rounds the tip to about one spacing, "
                 "so a force that keeps moving with the spacing there is expected of every "
                 "method and separation; on the rounded edge the finest change says whether "
                 "the force converged. Single SPH runs carry a realisation spread of several "
                 "per cent that their window standard error does not show (two realisations "
                 "of SPH crack on the rounded edge at 12 across differ by 10 %: "
                 "notes/edge_radius.md), so a change in SPH within that spread is no trend.")
        rep.text()
        self.plot(rep, res, ns)
        return {"finest_change": verdict}

    def plot(self, rep, res, ns):
        fig, axes = plots.figure(2, 1, width=5.0, height=3.8, sharey=True)
        colors = {"SPH crack": "tab:blue", "SPH none": "tab:green",
                  "FE-remesh cut_line": "tab:red", "FE-remesh none": "tab:red"}
        for j, edge in enumerate(("sharp", "rounded")):
            ax = axes[0, j]
            for k, v in enumerate(VARIANTS):
                if v[0] != edge:
                    continue
                pts = [(n, *steady(s)) for n, s in res[k]]
                pts = [(n, f, e) for n, f, e in pts if f is not None]
                if not pts:
                    continue
                ax.errorbar([p[0] for p in pts], [p[1] * 1e-3 for p in pts],
                            yerr=[2e-3 * (p[2] or 0.0) for p in pts], fmt="o-", capsize=3,
                            color=colors[v[3]], label=v[3])
            ax.set_title(EDGES[edge].replace("`", ""), fontsize=9)
            ax.set_xlabel("cells or particles across t0")
            ax.set_xticks(list(ns))
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        axes[0, 0].set_ylabel("steady Fc per unit width [N/mm]")
        path = rep.figure("edge_radius.png", "Steady Fc vs resolution (±2 standard errors), "
                          "sharp edge (left) and rounded edge r = t0/4 (right)")
        plots.save(fig, path)
