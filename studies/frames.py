"""Reading run frames and drawing them the way a person looks at a cut.

:func:`last_frame` reads the newest VTK frame of a run folder (``frames.pvd``); :func:`draw`
colours particles (SPH) or live cells (FE) by a field — ε̄p by default — on equal axes zoomed on
the cutting zone, with the tool outline in grey.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass
class Frame:
    time: float
    points: np.ndarray  # (n, 2) [m]
    triangles: np.ndarray | None  # (m, 3) for FE, None for particles
    point_data: dict
    cell_data: dict

    def field(self, name: str) -> tuple[np.ndarray, str]:
        """(values, 'point'|'cell') of ``name``; stress fields as von Mises not supported here."""
        if name in self.point_data:
            return self.point_data[name], "point"
        if name in self.cell_data:
            return self.cell_data[name], "cell"
        raise KeyError(name)


def frame_files(folder) -> list[tuple[float, Path]]:
    pvd = Path(folder) / "frames.pvd"
    if not pvd.exists():
        return []
    try:
        root = ET.parse(pvd).getroot()
    except ET.ParseError as exc:
        raise ValueError(f"{pvd}: not a VTK collection ({exc})") from None
    return [(float(d.get("timestep")), Path(folder) / d.get("file")) for d in root.iter("DataSet")]


def read_frame(t: float, path: Path) -> Frame:
    """The frame at ``path`` (a ``.vtu``); a file that does not read is one
    :class:`cutting.integrity.DamagedResult` naming it."""
    from cutting.integrity import read_vtu

    m = read_vtu(path)
    tri = None
    cdata = {}
    for block_k, block in enumerate(m.cells):
        if block.type == "triangle":
            tri = block.data
            cdata = {k: v[block_k] for k, v in m.cell_data.items()}
    return Frame(t, m.points[:, :2], tri, dict(m.point_data), cdata)


def run_files(folder):
    """(frame files, history, summary or None) of the run folder ``folder``, for ``plot`` and
    ``animate``: a finished run's files are read strictly (:func:`cutting.integrity.check_run`),
    an unfinished run's frames too; a file that cannot be read (not text, truncated, not its
    format) is one :class:`cutting.errors.SceneError` naming it."""
    from cutting import integrity, results
    from cutting.errors import SceneError

    folder = Path(folder)
    if integrity.check_run(folder) is None and (folder / "frames.pvd").exists():
        integrity.check_frames(folder)
    path = folder / "frames.pvd"
    try:
        files = frame_files(folder)
        path = folder / "history.csv"
        hist = results.read_history(path)
        path = folder / "summary.json"
        return files, hist, results.read_summary(folder)
    except FileNotFoundError:
        raise SceneError("missing", file=str(path)) from None
    except (UnicodeDecodeError, ValueError, IndexError, KeyError) as exc:
        raise SceneError(f"cannot be read ({type(exc).__name__}): not a cutbench result file",
                         file=str(path)) from None


def last_frame(folder) -> Frame | None:
    files = frame_files(folder)
    return read_frame(*files[-1]) if files else None


def triangle_quality(points, tri) -> np.ndarray:
    """4√3·A / Σ l² per triangle: 1 for equilateral, 0 for degenerate, < 0 when inverted."""
    a, b, c = (points[tri[:, k]] for k in range(3))
    area = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    l2 = (np.sum((b - a) ** 2, 1) + np.sum((c - b) ** 2, 1) + np.sum((a - c) ** 2, 1))
    return 4 * np.sqrt(3) * area / np.maximum(l2, 1e-300)


#: colour-bar labels of the frame fields, with units
FIELD_LABELS = {"eqps": "equivalent plastic strain ε̄p [–]", "T": "tearing parameter T [–]",
                "failed": "failed (1) / intact (0)", "alive": "alive (1) / deleted (0)",
                "body": "body: workpiece (0) / tool (1)"}

TOOL_COLOUR = "#a9bcd0"  # steel blue-grey, distinct from a grey-scale workpiece


def draw(ax, frame: Frame, scene, *, field="eqps", vmax=None, vmin=0.0, cmap="viridis",
         zoom=(5, 3, 3, 6), title=""):
    """Draw ``frame`` coloured by ``field`` on ``ax``; returns the mappable (for a colorbar).

    ``zoom`` = (left, right, below, above) in multiples of t0 around the tool tip.
    """
    import matplotlib.patches as mpatches

    t0 = scene.t0
    mm = 1e3
    vals, where = frame.field(field)
    vmax = vmax if vmax is not None else max(float(np.nanpercentile(vals, 99)), 1e-6)
    ax.set_xlim(-zoom[0] * t0 * mm, zoom[1] * t0 * mm)
    ax.set_ylim(-zoom[2] * t0 * mm, zoom[3] * t0 * mm)
    ax.set_aspect("equal")
    if frame.triangles is None:  # particles; the tool body (if elastic) drawn in grey
        body = frame.point_data.get("body", np.zeros(len(frame.points)))
        wp = body == 0
        # marker area: one particle spacing across, in points² at the figure's size
        fig_w = ax.figure.get_size_inches()[0] * 72 * ax.get_position().width
        dx_pts = scene.fine_spacing * mm / ((zoom[0] + zoom[1]) * t0 * mm) * fig_w
        s = max(dx_pts**2, 0.5)
        ax.scatter(frame.points[~wp, 0] * mm, frame.points[~wp, 1] * mm, s=s, c=TOOL_COLOUR,
                   linewidths=0)
        art = ax.scatter(frame.points[wp, 0] * mm, frame.points[wp, 1] * mm, c=vals[wp], s=s,
                         cmap=cmap, vmin=vmin, vmax=vmax, linewidths=0)
    else:
        alive = frame.cell_data.get("alive", np.ones(len(frame.triangles))) > 0.5
        body = frame.cell_data.get("body", np.zeros(len(frame.triangles)))
        tri = frame.triangles
        wp = alive & (body == 0)
        c = vals if where == "cell" else None
        art = ax.tripcolor(frame.points[:, 0] * mm, frame.points[:, 1] * mm, tri[wp],
                           facecolors=c[wp] if c is not None else None, cmap=cmap, vmin=vmin,
                           vmax=vmax, edgecolors="k", linewidth=0.05)
        tool = ~wp & alive & (body != 0)
        if tool.any():
            ax.triplot(frame.points[:, 0] * mm, frame.points[:, 1] * mm, tri[tool],
                       color=TOOL_COLOUR, lw=0.3)
    poly = scene.tool.polygon() * mm
    ax.add_patch(mpatches.Polygon(poly, closed=True, fill=not scene.tool.elastic,
                                  facecolor=TOOL_COLOUR, edgecolor="0.3", lw=0.8, zorder=3))
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    if title:
        ax.set_title(title, fontsize=9)
    return art
