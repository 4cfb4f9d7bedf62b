"""The figure of one movie frame (:mod:`studies.animate`): the runs' panels, one colour bar,
the force panel with its time markers; drawn once, redrawn per frame on a frozen layout."""

from __future__ import annotations

import math

import numpy as np

from cutting.errors import SceneError
from studies import plots
from studies.animate import RUN_COLOURS, TOL, _read
from studies.frames import FIELD_LABELS, draw

DPI = 100
SMOOTH_T0 = 0.5  # moving average of the force panel, in tool travel / t0 (as studies.plots)


def _field_values(frame, field: str, where_file) -> np.ndarray:
    try:
        vals, _ = frame.field(field)
    except KeyError:
        names = sorted({*frame.point_data, *frame.cell_data})
        raise SceneError(f"no field {field!r} in the frames (fields: {', '.join(names)})",
                         key="--field", file=str(where_file)) from None
    vals = np.asarray(vals)
    if vals.ndim != 1:
        raise SceneError(f"field {field!r} has {vals.shape[1]} components; give a scalar field",
                         key="--field", file=str(where_file))
    return vals


def _workpiece(frame, vals) -> np.ndarray:
    """The field's values on the workpiece (body 0; FE: live cells)."""
    n = len(vals)
    src = frame.point_data if n == len(frame.points) else frame.cell_data
    keep = np.asarray(src.get("body", np.zeros(n))) == 0
    if "alive" in src:
        keep &= np.asarray(src["alive"]) > 0.5
    return vals[keep] if keep.any() else vals


class MovieFigure:
    """Panels of ``runs`` (rows of up to three), a common colour scale, the force panel."""

    def __init__(self, runs, field, *, vmax=None, renderer="matplotlib", width_px=420,
                 dT=None, cmap="viridis"):
        import matplotlib.pyplot as plt
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize

        self.runs, self.field, self.cmap = runs, field, cmap
        self.dT = dT
        last = [_read(*r.frames[-1]) for r in runs]
        tops = [np.nanpercentile(_workpiece(fr, _field_values(fr, field, r.folder)), 99)
                for r, fr in zip(runs, last, strict=True)]
        self.vmax = float(vmax) if vmax is not None else max(max(tops), 1e-6)
        self.vmin = 0.0
        self.renderer = None
        if renderer == "pyvista":
            from studies.render_pv import PanelRenderer

            self.renderer = PanelRenderer(cmap=cmap, vmin=self.vmin, vmax=self.vmax)
        n = len(runs)
        ncol, nrow = min(n, 3), math.ceil(n / 3)
        w = 16 * math.ceil((ncol * width_px + 120) / 16)
        h = 16 * math.ceil((nrow * 1.12 * width_px + max(0.62 * width_px, 300)) / 16)
        self.size = (w, h)
        self.fig = plt.figure(figsize=(w / DPI, h / DPI), dpi=DPI, layout="constrained")
        gs = self.fig.add_gridspec(nrow + 1, ncol,
                                   height_ratios=[1.12 * width_px] * nrow
                                   + [max(0.62 * width_px, 300)])
        self.axes = [self.fig.add_subplot(gs[k // 3, k % 3]) for k in range(n)]
        sm = ScalarMappable(Normalize(self.vmin, self.vmax), cmap)
        self.fig.colorbar(sm, ax=self.axes, shrink=0.85, extend="max",
                          label=FIELD_LABELS.get(field, f"{field} (as written in the frames)"))
        self.force_ax = self.fig.add_subplot(gs[nrow, :])
        self._force_panel()
        self._frames: dict[tuple[int, int], object] = {}
        self._bg = None
        # lay out once on the last frames (the longest titles, the biggest chips), then freeze
        self.render(max(r.times[-1] for r in runs), [len(r.frames) - 1 for r in runs])
        self.fig.set_layout_engine("none")
        # the static picture (axes, ticks, colour bar, force histories), kept as a bitmap: a
        # frame restores it and draws only what changes (blitting)
        self._show_dynamic(False)
        self.fig.canvas.draw()
        self._bg = self.fig.canvas.copy_from_bbox(self.fig.bbox)
        self._show_dynamic(True)

    def _dynamic(self, ax):
        return sorted([*ax.collections, *ax.patches, *ax.images, *ax.lines],
                      key=lambda a: a.get_zorder())

    def _show_dynamic(self, on: bool):
        for ax in self.axes:
            for art in [*self._dynamic(ax), ax.title]:
                art.set_visible(on)
        for m in self.markers:
            m.set_visible(on)

    def _force_panel(self):
        ax = self.force_ax
        self.markers = []
        xmax, lo, hi = 0.0, 0.0, 0.0
        for j, r in enumerate(self.runs):
            c = RUN_COLOURS[j % len(RUN_COLOURS)]
            s = r.scene
            x = r.history["time"] * s.process.cutting_speed / s.t0
            xmax = max(xmax, float(x[-1]) if len(x) else 0.0)
            for q, ls in (("Fc", "-"), ("Ft", "--")):
                y = r.history[q] / 1e3
                ax.plot(x, y, lw=0.4, alpha=0.3, color=c, ls=ls)
                ys = plots.smooth(x, y, SMOOTH_T0)
                ax.plot(x, ys, lw=1.5, color=c, ls=ls)
                if len(ys):
                    lo, hi = min(lo, float(ys.min())), max(hi, float(ys.max()))
            self.markers.append(ax.axvline(0.0, color=c, lw=1.0, alpha=0.8))
        ax.set_xlim(0, 1.01 * max(xmax, 1e-9))  # a marker at the end stays off the spine
        pad = 0.3 * max(hi - lo, 1e-9)  # scaled to the averages: raw samples may leave it
        ax.set_ylim(lo - pad, hi + pad)
        ax.axhline(0.0, color="0.5", lw=0.5)
        ax.set_xlabel("tool travel / t0")
        ax.set_ylabel("force per unit width [N/mm]")
        ax.grid(alpha=0.3)
        ax.set_title(f"tool forces: Fc solid, Ft dashed, colour of the run's panel frame (thin: "
                     f"samples; bold: moving average over {SMOOTH_T0} t0 of travel); vertical "
                     "lines: the time shown", fontsize=8)

    def _frame(self, j, i):
        key = (j, i)
        if key not in self._frames:
            self._frames = {k: v for k, v in self._frames.items() if k[0] != j}
            self._frames[key] = _read(*self.runs[j].frames[i])
        return self._frames[key]

    def render(self, T: float, picks) -> np.ndarray:
        """The RGB image (h, w, 3) of movie time ``T``: run j at its frame ``picks[j]``."""
        for j, (r, i) in enumerate(zip(self.runs, picks, strict=True)):
            fr = self._frame(j, int(i))
            s = r.scene
            travel = fr.time * s.process.cutting_speed / s.t0
            title = f"{r.label}\nt = {fr.time * 1e6:.1f} µs, travel {travel:.2f} t0"
            ended = i == len(r.frames) - 1 and self.dT and T > fr.time + TOL * self.dT
            if ended:
                title += f" — ended ({(r.summary or {}).get('status', 'running')})"
            ax = self.axes[j]
            # remove the last frame's artists only: clearing the axes would rebuild its ticks
            # every frame (most of the drawing time); limits, ticks and labels stay put
            for art in self._dynamic(ax):
                art.remove()
            if self.renderer is None:
                draw(ax, fr, s, field=self.field, vmin=self.vmin, vmax=self.vmax,
                     cmap=self.cmap, title=title)
            else:
                self.renderer.draw(ax, fr, s, field=self.field, title=title, key=j)
            ax.title.set_fontsize(8)
            c = RUN_COLOURS[j % len(RUN_COLOURS)]
            for sp in ax.spines.values():
                sp.set_edgecolor(c)
                sp.set_linewidth(1.5)
            self.markers[j].set_xdata([travel, travel])
        canvas = self.fig.canvas
        if self._bg is None:
            canvas.draw()
        else:
            canvas.restore_region(self._bg)
            for ax in self.axes:
                for art in [*self._dynamic(ax), ax.title, *ax.spines.values()]:
                    ax.draw_artist(art)
            for m in self.markers:
                self.force_ax.draw_artist(m)
        img = np.asarray(self.fig.canvas.buffer_rgba())[:, :, :3]
        w, h = self.size
        out = np.full((h, w, 3), 255, np.uint8)
        out[:min(h, img.shape[0]), :min(w, img.shape[1])] = img[:h, :w]
        return out

    def close(self):
        import matplotlib.pyplot as plt

        plt.close(self.fig)
        if self.renderer is not None:
            self.renderer.close()
