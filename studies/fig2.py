"""Study ``fig2``: element death at two critical plastic strains (FE) vs the SPH separation models.

SAND97-1961 Fig. 2: "A finite element calculation of orthogonal cutting of Al 6061-T6 in which
material separation is achieved by 'killing off' elements that experience excessive plastic
strain." The FE model runs ``fig2-death-low`` (critical ε̄p = 0.5) and ``fig2-death-high``
(1.5) with death everywhere — *erosion*: it deletes chip cells too, and the table gives the share
of the swept chip layer it deleted. SPH runs the same cutting conditions with each separation
model of :mod:`cutting.separation`: ``material`` (tearing everywhere), ``cut_line`` (tearing only
within one spacing of the cut line: torn particles fail), ``crack`` (the same locus, but a torn
particle near the tool keeps its strength and its pairs across the cut line part) and ``none``
(kinematic, no criterion); no mass is removed. Reported: the chip and ε̄p maps at the end of the
cut, a movie of the cut with the methods side by side on one time axis (:mod:`studies.animate`),
Fc/Ft histories, mass lost, the deleted share of the chip, chip continuity (connected pieces,
share of the largest), failed particles inside the chip body, dead cells, orphaned nodes and the
worst element quality. Beside them, FE-remesh (issue 11): the FE model on the ``baseline`` with
adaptive remeshing and no deletion (:data:`studies.fig7.REMESH`, the same case as fig7's
FE-remesh ladder at this resolution), with its remesh count and the energy its transfers lost; a
run that ended ``distorted`` is shown at the state where it stopped, with its status.
"""

from __future__ import annotations

import numpy as np

from cutting import results
from studies import plots
from studies.base import Study, dissipation, level_scene, percent
from studies.fig7 import key_scene
from studies.frames import draw, last_frame, triangle_quality
from studies.runner import Case

RESOLUTION = {"quick": 6, "standard": 12, "full": 24}
#: the SPH separation models run beside FE element death, as scene overrides of fig2-death-low
SPH_MODELS = {"material": ('separation.model="material"',),
              "cut_line": ('separation.model="cut_line"',),
              "crack": ('separation.model="crack"',),
              "none": ('separation.model="none"', "sph.effects.failure=false")}


class Fig2(Study):
    name = "fig2"
    title = "Fig. 2 — element death (FE) at two critical strains vs SPH separation"
    figure = ("Fig. 2: a finite element calculation of orthogonal cutting of Al 6061-T6 in which "
              "material separation is achieved by “killing off” elements that experience "
              "excessive plastic strain.")
    methods = ("fem", "sph")

    def cases(self, level):
        n = RESOLUTION[level]
        # the whole travel (no stop at steady): mass lost and the deleted share grow with the
        # travel, and the movie and the chips compare the methods at one tool position
        lo = level_scene("fig2-death-low", level, n, stop_at_steady=False)
        hi = level_scene("fig2-death-high", level, n, stop_at_steady=False)
        sph = {m: level_scene("fig2-death-low", level, n, extra, stop_at_steady=False)
               for m, extra in SPH_MODELS.items()}
        remesh = key_scene("fem-remesh", level, n)
        return [Case(lo, "fem", "FE erosion, critical ε̄p 0.5"),
                Case(hi, "fem", "FE erosion, critical ε̄p 1.5"),
                Case(remesh, "fem", "FE-remesh, no deletion"),
                *(Case(sph[m], "sph", f"SPH {m}") for m in SPH_MODELS)]

    def write(self, rep, done, root, level):
        cases = [c for c in self.cases(level) if c in done]
        ncol = min(len(cases), 3) or 1
        fig, axes = plots.figure(ncol, -(-max(len(cases), 1) // ncol), width=4.2, height=3.6)
        for ax in axes.flat[len(cases):]:
            ax.set_visible(False)
        rows, head, remeshed = [], {}, []
        art = None
        for k, c in enumerate(cases):
            s = done[c]
            fr = last_frame(c.folder(root))
            qmin = None
            if fr is not None:
                art = draw(axes.flat[k], fr, c.scene, vmax=2.0,
                           title=f"{c.label}\n{s.get('status')}, t = {fr.time * 1e6:.0f} µs")
                if fr.triangles is not None:
                    alive = fr.cell_data.get("alive", np.ones(len(fr.triangles))) > 0.5
                    qmin = float(triangle_quality(fr.points, fr.triangles[alive]).min())
            st = s.get("steady") or {}
            rows.append([c.label, s.get("status"), st.get("Fc", np.nan) / 1e3,
                         st.get("Ft", np.nan) / 1e3, 100 * s.get("mass_lost_fraction", 0.0),
                         percent(s.get("chip_deleted_share")), s.get("chip_components", "—"),
                         percent(s.get("chip_largest_share")), percent(s.get("failed_in_chip_share")),
                         s.get("failed_layers", "—"), s.get("dead_cells", "—"),
                         s.get("orphan_nodes", "—"), qmin, dissipation(s),
                         s.get("n_cells", s.get("n_particles")), s.get("wall_time_s")])
            rm = s.get("remeshing")
            if rm:
                remeshed.append(f"{c.label}: {rm['remeshes']} remeshes, {rm['wall_s']:.3g} s "
                                f"of {s.get('wall_time_s', float('nan')):.3g} s wall, the transfers "
                                f"lost {rm['transfer_energy']:.3g} J/m "
                                f"({100 * rm['transfer_energy_share']:.2g} % of the external "
                                f"work), largest mass change before correction "
                                f"{100 * rm['mass_change_max']:.2g} %")
            head[c.label] = {"status": s.get("status"),
                             "mass_lost_percent": 100 * s.get("mass_lost_fraction", 0.0),
                             "chip_deleted_percent": percent(s.get("chip_deleted_share")),
                             "chip_components": s.get("chip_components")}
        if art is not None:
            fig.colorbar(art, ax=list(axes.flat), label="equivalent plastic strain ε̄p",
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
        _movie(rep, cases, root)
        if remeshed:
            rep.text("FE-remesh (see the `remesh_cost` study): " + "; ".join(remeshed) + ".")
            rep.text()
        rep.table("fig2", ["case", "status", "steady Fc N/mm", "steady Ft N/mm", "mass lost %",
                           "chip deleted %", "chip pieces", "largest piece %",
                           "failed in chip %", "failed layers", "dead cells", "orphan nodes",
                           "worst triangle quality", "numerical dissipation",
                           "cells / particles", "wall s"], rows,
                  caption="Element death (erosion) vs the SPH separation models. Chip deleted: "
                          "dead share of the chip-layer cells the tool has passed; chip pieces: "
                          "connected components of chip material (cutting.chip); failed in "
                          "chip: failed particles inside the chip body, share of chip "
                          "particles. Quality: 4√3A/Σl², 1 = equilateral, ≤ 0 inverted; FE "
                          "quads are drawn as two triangles.")
        return head


def _movie(rep, cases, root):
    """The methods side by side as a movie (fig2_movie.mp4, or a GIF without ffmpeg), linked
    from the report; a movie that cannot be made is one line in the report, not a lost report."""
    from cutting.errors import SceneError
    from studies.animate import animate

    if not cases:
        return
    try:
        mv = animate([c.folder(root) for c in cases], rep.folder / "fig2_movie.mp4",
                     labels=[c.label for c in cases], vmax=2.0, width_px=360)
    except SceneError as exc:
        rep.text(f"No movie: {exc}")
        rep.text()
        return
    rep.text(f"**Movie**: [{mv.path.name}]({mv.path.name}) — the chip forming in every case "
             f"on one time axis ({mv.n_frames} frames, t = 0–{mv.times[-1] * 1e6:.0f} µs; "
             "each panel shows its run's last frame at or before the movie time, a run that "
             "stopped early holds its last frame), coloured by ε̄p on one scale, the Fc "
             "(solid) and Ft (dashed) histories of all cases underneath with the time shown.")
    rep.text()
