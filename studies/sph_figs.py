"""SPH figure studies of SAND97-1961: rake × feed (Fig. 3), −45° rake (Fig. 4) and mesh
refinement at +30° rounded tip and −30° (Figs. 5, 6).

Chip measurements (:mod:`cutting.chip`) are taken on the last frame of each run, the same way as
the SPH run summary takes them: chip thickness normal to the rake face, chip ratio r = t0/t_c,
shear angle from r, stagnation area in front of the tip; cleavage lines (spurious separations)
in the substrate below the tool for Fig. 4.
"""

from __future__ import annotations

import math

import numpy as np

from cutting import scene as sc
from cutting import theory
from cutting.chip import chip_measures, cleavage_lines, stagnation_area
from studies import plots
from studies.base import Study, chip_pieces, dissipation, level_scene, steady_value, stopped_note
from studies.frames import draw, last_frame
from studies.runner import Case


def measure(c: Case, root) -> dict:
    """:func:`cutting.chip.chip_measures` (t_c, r, φ) and the stagnation area [mm²] of a
    finished case, on its last frame; None values without a frame."""
    fr = last_frame(c.folder(root))
    if fr is None:
        return {"chip_thickness": None, "chip_thickness_ratio": None, "shear_angle_deg": None,
                "stagnation_mm2": None}
    scene = c.scene
    wp = fr.point_data.get("body", np.zeros(len(fr.points))) == 0
    pts = fr.points[wp]
    vel = fr.point_data.get("velocity")
    stag = None
    if vel is not None:
        stag = stagnation_area(pts, vel[wp], scene.process.cutting_speed, scene.fine_spacing,
                               radius=1.5 * scene.t0) * 1e6
    failed = fr.point_data.get("failed")
    return {**chip_measures(pts, scene, None if failed is None else failed[wp] > 0.5),
            "stagnation_mm2": stag}


def _image_grid(rep, name, caption, items, root, ncols, vmax=2.0, cmap="viridis", zoom=None,
                vmin=0.0):
    nrows = max(1, math.ceil(len(items) / ncols))
    fig, axes = plots.figure(ncols, nrows, width=3.6, height=3.3)
    art = None
    for k, (c, s, title) in enumerate(items):
        ax = axes[k // ncols, k % ncols]
        fr = last_frame(c.folder(root))
        if fr is None:
            ax.set_axis_off()
            continue
        kw = {"zoom": zoom} if zoom else {}
        if s.get("stopped_at_steady"):
            title = f"{title}\nstopped at steady, {s['travel_done'] / c.scene.t0:.2g} t0"
        art = draw(ax, fr, c.scene, vmax=vmax, vmin=vmin, cmap=cmap, title=title, **kw)
    for k in range(len(items), nrows * ncols):
        axes[k // ncols, k % ncols].set_axis_off()
    if art is not None:
        fig.colorbar(art, ax=axes.ravel().tolist(), label="ε̄p", shrink=0.7)
    plots.save(fig, rep.figure(name, caption))


class Fig3(Study):
    name = "fig3"
    title = "Fig. 3 — SPH cutting at three rake angles and three depths of cut"
    figure = ("Fig. 3: SPH simulation of cutting Aluminum 6061-T6 at various rake angles and "
              "feeds (sometimes referred to as depth of cut).")
    RES = {"quick": 6, "standard": 10, "full": 20}

    def cases(self, level):
        out = []
        for rake in (30, 0, -30):
            for mil in (5, 10, 20):
                s = level_scene(f"fig3-rake{rake}-{mil}mil", level, self.RES[level])
                out.append(Case(s, "sph", f"α {rake:+d}°, t0 {mil / 1000:.3f} in"))
        return out

    def write(self, rep, done, root, level):
        items, rows, head = [], [], {}
        for c in self.cases(level):
            s = done.get(c)
            if s is None:
                continue
            m = measure(c, root)
            th = theory.for_scene(c.scene)
            mer, ls = th["merchant"], th["lee_shaffer"]
            mh = th.get("merchant_hardening") or {}
            st = s.get("steady") or {}
            items.append((c, s, c.label))
            rows.append([c.label, s.get("status"), steady_value(s, "Fc"),
                         steady_value(s, "Ft"), mer["Fc"] / 1e3,
                         mh["Fc"] / 1e3 if mh else None,
                         ls["Fc"] / 1e3 if ls else None, m["chip_thickness_ratio"], mer["r"],
                         ls["r"] if ls else None, m["shear_angle_deg"],
                         math.degrees(mer["phi"]), math.degrees(ls["phi"]) if ls else None,
                         chip_pieces(s), dissipation(s)])
            head[c.scene.name] = {"Fc": st.get("Fc"), "r": m["chip_thickness_ratio"]}
        stopped_note(rep, done)
        _image_grid(rep, "fig3_grid.png", "Chips at the end of each run: rake +30°, 0°, −30° "
                    "(rows) × t0 = 0.005, 0.010, 0.020 in (columns), coloured by ε̄p; a run "
                    "stopped at steady shows its travel in t0", items, root, 3)
        rep.table("fig3", ["case", "status", "Fc N/mm", "Ft N/mm", "Merchant Fc",
                           "Merchant Fc, hardening", "Lee–Shaffer Fc", "chip ratio r",
                           "Merchant r", "Lee–Shaffer r", "shear angle φ °", "Merchant φ °",
                           "Lee–Shaffer φ °", "chip pieces", "numerical dissipation"], rows,
                  caption="Steady forces and chip geometry beside the shear-plane theories "
                          "(τ_s = σ_y/√3, and τ_s = σ_f(ε̄)/√3 at the shear-plane strain "
                          "ε̄ = γ/√3 with hardening); chip pieces: connected components of the "
                          "chip (failed share inside the chip body); numerical dissipation: "
                          "share of the input work taken by artificial viscosity (AV) and "
                          "conservative smoothing (CS)")
        return head


class Fig4(Study):
    name = "fig4"
    title = "Fig. 4 — −45° rake: plastic strain and cleavage lines, stabilisation on and off"
    figure = ("Fig. 4: SPH simulation of cutting of Al 6061-T6 at a rake angle of −45°.")
    RES = {"quick": 6, "standard": 10, "full": 20}
    # the report's SPH numerics: no particle shifting (the baseline's default since
    # notes/issue10_artificial_stress.md), conservative smoothing and artificial stress on / off
    NO_SHIFT = "sph.effects.particle_shifting=false"
    VARIANTS = (("conservative smoothing on, artificial stress off", []),
                ("both off", ["sph.effects.conservative_smoothing=false"]),
                ("both on", ["sph.effects.artificial_stress=true"]),
                ("conservative smoothing off, artificial stress on",
                 ["sph.effects.conservative_smoothing=false", "sph.effects.artificial_stress=true"]))

    def cases(self, level):
        # the whole travel: cleavage lines are counted over the substrate the scene's travel
        # has passed (and at −45° the chip-formed travel, 27 t0, exceeds it anyway)
        base = level_scene("rake-45", level, self.RES[level], (self.NO_SHIFT,),
                           stop_at_steady=False)
        return [Case(sc.apply_overrides(base, sets), "sph", label) for label, sets in
                self.VARIANTS]

    def write(self, rep, done, root, level):
        items, rows, head = [], [], {}
        for c in self.cases(level):
            s = done.get(c)
            if s is None:
                continue
            fr = last_frame(c.folder(root))
            n_lines = None
            if fr is not None:
                wp = fr.point_data.get("body", np.zeros(len(fr.points))) == 0
                t0 = c.scene.t0
                y0 = c.scene.workpiece_box()[2]
                # substrate already passed by the tool, away from the surfaces
                region = (-c.scene.process.travel + 2 * t0, -2 * t0, y0 + 2 * t0, -0.5 * t0)
                h = c.scene.resolution.spacing_at(-1.5 * t0, t0)
                n_lines, _ = cleavage_lines(fr.points[wp], h, region)
            st = s.get("steady") or {}
            items.append((c, s, c.label))
            rows.append([c.label, s.get("status"), st.get("Fc", math.nan) / 1e3,
                         st.get("Ft", math.nan) / 1e3, n_lines, s.get("wall_time_s")])
            head[c.label] = {"cleavage_lines": n_lines}
        _image_grid(rep, "fig4_eqps.png", "−45° rake, ε̄p in grey scale as in the report, for "
                    "each stabilisation variant (the scale starts below 0 so that undeformed "
                    "material shows light grey)", items, root, 2, vmax=2.0, vmin=-0.3, cmap="Greys",
                    zoom=(6, 3, 4, 5))
        rep.table("fig4", ["variant", "status", "Fc N/mm", "Ft N/mm", "cleavage lines",
                           "wall s"], rows,
                  caption="Cleavage lines: separations in the substrate below the cut "
                          "(particles with a missing lattice neighbour, lines ≥ 4 spacings)")
        return head


class Refinement(Study):
    """Figs. 5 and 6: the same scene at three resolutions."""

    scene_name = ""
    RES = {"quick": (4, 6, 8), "standard": (10, 15, 20), "full": (10, 20, 40)}

    def cases(self, level):
        # the whole travel: the panels compare resolutions, which must show the same tool
        # position (runs stopped at steady would each stop at their own travel)
        return [Case(level_scene(self.scene_name, level, n, stop_at_steady=False), "sph",
                     f"{n} across t0") for n in self.RES[level]]

    def write(self, rep, done, root, level):
        items, rows, head = [], [], {}
        for c in self.cases(level):
            s = done.get(c)
            if s is None:
                continue
            m = measure(c, root)
            tc, r = m["chip_thickness"], m["chip_thickness_ratio"]
            items.append((c, s, c.label))
            rows.append([c.scene.resolution.cells_across_t0, s.get("n_particles"),
                         s.get("status"), tc / c.scene.t0 if tc else None, r,
                         m["shear_angle_deg"], m["stagnation_mm2"],
                         steady_value(s, "Fc"), steady_value(s, "Ft"),
                         chip_pieces(s), dissipation(s), s.get("wall_time_s")])
            head[c.label] = {"r": r, "stagnation_mm2": m["stagnation_mm2"]}
        stopped_note(rep, done)
        _image_grid(rep, f"{self.name}_refinement.png", f"{self.scene_name} at three "
                    "resolutions, coloured by ε̄p (a run stopped at steady shows its travel)",
                    items, root, 3)
        rep.table(self.name, ["cells across t0", "particles", "status", "t_c / t0",
                              "chip ratio r", "shear angle φ °", "stagnation area mm²",
                              "Fc N/mm", "Ft N/mm", "chip pieces", "numerical dissipation",
                              "wall s"], rows,
                  caption="Chip thickness, shear angle and the stagnation zone (material "
                          "within 1.5 t0 of the tip moving slower than 10 % of V); chip "
                          "pieces and numerical dissipation as in fig3")
        return head


class Fig5(Refinement):
    name = "fig5"
    scene_name = "rake30-round"
    title = "Fig. 5 — mesh refinement, +30° rake with a rounded tip"
    figure = ("Fig. 5: SPH calculations exploring the qualitative effect of mesh refinement for "
              "the case of a 30° rake angle.")


class Fig6(Refinement):
    name = "fig6"
    scene_name = "rake-30"
    title = "Fig. 6 — mesh refinement, −30° rake"
    figure = ("Fig. 6: SPH calculations exploring the qualitative effect of mesh refinement for "
              "the case of a negative 30° rake angle.")
