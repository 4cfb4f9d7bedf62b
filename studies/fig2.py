"""Study ``fig2``: element death at two critical plastic strains (FE) vs SPH separation.

SAND97-1961 Fig. 2: "A finite element calculation of orthogonal cutting of Al 6061-T6 in which
material separation is achieved by 'killing off' elements that experience excessive plastic
strain." The FE model runs ``fig2-death-low`` (critical ε̄p = 0.5) and ``fig2-death-high``
(1.5); SPH runs the same cutting conditions with tearing-parameter separation (no mass removed).
Reported: the chip and ε̄p maps at the end of the cut, Fc/Ft histories, mass lost, dead cells,
orphaned nodes and the worst element quality.
"""

from __future__ import annotations

import numpy as np

from cutting import results
from studies import plots
from studies.base import Study, level_scene
from studies.frames import draw, last_frame, triangle_quality
from studies.runner import Case

RESOLUTION = {"quick": 6, "full": 24}


class Fig2(Study):
    name = "fig2"
    title = "Fig. 2 — element death (FE) at two critical strains vs SPH separation"
    figure = ("Fig. 2: a finite element calculation of orthogonal cutting of Al 6061-T6 in which "
              "material separation is achieved by “killing off” elements that experience "
              "excessive plastic strain.")
    methods = ("fem", "sph")

    def cases(self, level):
        n = RESOLUTION[level]
        lo = level_scene("fig2-death-low", level, n)
        hi = level_scene("fig2-death-high", level, n)
        return [Case(lo, "fem", "FE, critical ε̄p 0.5"), Case(hi, "fem", "FE, critical ε̄p 1.5"),
                Case(lo, "sph", "SPH, tearing separation")]

    def write(self, rep, done, root, level):
        cases = [c for c in self.cases(level) if c in done]
        fig, axes = plots.figure(len(cases) or 1, 1, width=4.4, height=4.0)
        rows, head = [], {}
        art = None
        for k, c in enumerate(cases):
            s = done[c]
            fr = last_frame(c.folder(root))
            qmin = None
            if fr is not None:
                art = draw(axes[0, k], fr, c.scene, vmax=2.0,
                           title=f"{c.label}\n{s.get('status')}, t = {fr.time * 1e6:.0f} µs")
                if fr.triangles is not None:
                    alive = fr.cell_data.get("alive", np.ones(len(fr.triangles))) > 0.5
                    qmin = float(triangle_quality(fr.points, fr.triangles[alive]).min())
            st = s.get("steady") or {}
            rows.append([c.label, s.get("status"), st.get("Fc", np.nan) / 1e3,
                         st.get("Ft", np.nan) / 1e3, 100 * s.get("mass_lost_fraction", 0.0),
                         s.get("dead_cells", "—"), s.get("orphan_nodes", "—"),
                         _pct(s.get("chip_deleted_share")), s.get("chip_components"),
                         s.get("failed_layers"), qmin,
                         s.get("n_cells", s.get("n_particles")), s.get("wall_time_s")])
            head[c.label] = {"status": s.get("status"),
                             "mass_lost_percent": 100 * s.get("mass_lost_fraction", 0.0)}
        if art is not None:
            fig.colorbar(art, ax=list(axes[0]), label="equivalent plastic strain ε̄p",
                         shrink=0.8)
        plots.save(fig, rep.figure("fig2_chips.png", "Chip and ε̄p at the end of the cut "
                                                     "(deleted cells are not drawn)"))
        fig, axes = plots.figure(2, 1, width=5.0)
        for c in cases:
            h = results.read_history(c.folder(root) / "history.csv")
            travel = h["time"] * c.scene.process.cutting_speed / c.scene.t0
            for ax, q in zip(axes[0], ("Fc", "Ft"), strict=True):
                plots.history(ax, travel, h[q] / 1e3, c.label)
        for ax, q in zip(axes[0], ("Fc", "Ft"), strict=True):
            ax.set_xlabel("tool travel / t0")
            ax.set_ylabel(f"{q} [N/mm]")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        plots.save(fig, rep.figure("fig2_forces.png", "Cutting and thrust force histories "
                                   "(thin: samples; bold: moving average over 0.5 t0 of travel)"))
        rep.table("fig2", ["case", "status", "steady Fc N/mm", "steady Ft N/mm", "mass lost %",
                           "dead cells", "orphan nodes", "chip layer deleted %",
                           "chip components", "failed layers", "worst triangle quality",
                           "cells / particles", "wall s"], rows,
                  caption="Element death vs SPH separation (quality: 4√3A/Σl², 1 = equilateral, "
                          "≤ 0 inverted; FE quads are drawn as two triangles)")
        return head


def _pct(v):
    return None if v is None else 100 * v
