r"""The cutting tool: a wedge with rake face, clearance face and an optionally filleted tip.

Frame (both engines): x along the machined surface, y up, the machined surface (the cut line) at
``y = 0``; the workpiece lies at ``x < 0`` and moves in ``+x`` towards the tool, whose lowest
point — the **tool-tip reference point**, the point about which the moment M is taken — is the
origin. The uncut chip is the layer ``0 < y < t0``.

Geometry (angles positive as drawn in machining texts)::

              P2 ____________ P3          rake face: from the tip up, direction (sin α, cos α)
                /            |            clearance face: from the tip to the right,
     chip  →   / rake        |                direction (cos γ, sin γ)
              /   face       |            back edges P1–P3 and P3–P2: where the tool is clamped
             /               |
        tip o________________| P1
               clearance face

A positive rake α leans the rake face back (+x) from the vertical; a negative one leans it
forward over the cut. The wedge angle is 90° − α − γ. With an edge radius r > 0 the sharp corner
is replaced by a circular arc tangent to both faces, and the whole tool is shifted up so that the
arc's lowest point sits on the cut line at the origin.

The signed distance (negative inside) and its gradient (the outward normal of the nearest
boundary point) are numba functions of a packed float64 array (:meth:`Tool.geometry`), so the
SPH contact kernel and the FE contact search evaluate the same shape.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from . import spec
from .errors import SceneError
from .material import TOOL_STEEL, Material

# Layout of the packed geometry array (see Tool.geometry):
#   [0]  number of segments ns
#   [1:4] arc: centre x, centre y, radius (radius 0: sharp tip, no arc)
#   [4:6] arc angular range: start angle, sweep (radians, counter-clockwise)
#   [6 : 6+4*ns] segments (x0, y0, x1, y1), counter-clockwise around the tool
_HEAD = 6


@dataclass(frozen=True, kw_only=True)
class Tool:
    """Cutting tool (SI, angles in radians).

    ``elastic`` is not read from the ``[tool]`` table: it is true exactly when the scene lists
    the ``elastic_tool`` effect (one source of truth); a tool built in Python sets it directly.
    """

    rake: float = spec.quantity("rad", "rake angle α (positive leans the rake face back)",
                                gt=-math.pi / 2, lt=math.pi / 2)
    clearance: float = spec.quantity("rad", "clearance angle γ under the cutting edge",
                                     math.radians(5.0), ge=0.0, lt=math.pi / 2)
    edge_radius: float = spec.quantity("m", "cutting-edge (fillet) radius r; 0 = sharp", 0.0,
                                       ge=0.0)
    height: float = spec.quantity("m", "tool height above the cut line (to the clamped top edge)",
                                  gt=0.0)
    length: float = spec.quantity("m", "tool length along x from the tip (to the clamped back edge)",
                                  gt=0.0)
    material: Material = spec.nested("tool material (a built-in name or a table)", TOOL_STEEL)
    elastic: bool = spec.flag("elastic (deformable) tool; otherwise rigid", False)

    def __post_init__(self):
        spec.check(self)
        if self.rake + self.clearance >= math.pi / 2:
            raise SceneError(f"rake + clearance must be < 90 deg (wedge angle > 0), got "
                             f"{math.degrees(self.rake):.6g} + {math.degrees(self.clearance):.6g}"
                             " deg", key="rake")
        c = _corners(self.rake, self.clearance, self.edge_radius, self.height, self.length)
        if c is None:
            raise SceneError("tool length is too short for its height and rake: the back edge "
                             "would cross the rake face", key="length")
        if self.edge_radius > 0.0 and c["tangent_length"] >= 0.5 * min(c["rake_len"],
                                                                       c["clear_len"]):
            raise SceneError("edge radius is too large for the tool's faces", key="edge_radius")

    def corners(self) -> dict:
        """Named points of the outline: ``tip``, ``P1`` (clearance end), ``P3`` (top back),
        ``P2`` (top of the rake face); with a fillet also ``t_clear``, ``t_rake`` (tangent
        points) and ``centre``."""
        return _corners(self.rake, self.clearance, self.edge_radius, self.height, self.length)

    def clamped_edges(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """The two back edges (P1→P3, P3→P2) where the tool is held and reactions are read."""
        c = self.corners()
        return [(c["P1"], c["P3"]), (c["P3"], c["P2"])]

    def geometry(self) -> np.ndarray:
        """The packed float64 array read by :func:`signed_distance` (layout in the source)."""
        c = self.corners()
        segs = [(c["t_clear"], c["P1"]), (c["P1"], c["P3"]), (c["P3"], c["P2"]),
                (c["P2"], c["t_rake"])]
        g = np.zeros(_HEAD + 4 * len(segs))
        g[0] = len(segs)
        if self.edge_radius > 0.0:
            g[1:4] = (*c["centre"], self.edge_radius)
            a0 = math.atan2(*(c["t_rake"] - c["centre"])[::-1])
            a1 = math.atan2(*(c["t_clear"] - c["centre"])[::-1])
            g[4] = a0
            g[5] = (a1 - a0) % (2 * math.pi)  # counter-clockwise from the rake to the clearance
        for k, (a, b) in enumerate(segs):
            g[_HEAD + 4 * k: _HEAD + 4 * k + 4] = (*a, *b)
        return g

    def polygon(self, n_arc: int = 24) -> np.ndarray:
        """Outline as an (m, 2) counter-clockwise array, the fillet sampled with ``n_arc`` points
        (for meshing and plots)."""
        c = self.corners()
        pts = []
        if self.edge_radius > 0.0:
            g = self.geometry()
            a0, sweep = g[4], g[5]
            for k in range(n_arc + 1):
                a = a0 + sweep * k / n_arc
                pts.append(c["centre"] + self.edge_radius * np.array([math.cos(a), math.sin(a)]))
        else:
            pts.append(c["tip"])
        pts += [c["P1"], c["P3"], c["P2"]]
        return np.array(pts)

    def foremost_x_below(self, y: float, n_arc: int = 64) -> float:
        """The smallest x [m] of the tool at or below height ``y`` (≥ 0): where a workpiece
        whose top surface is at ``y`` must end to stand clear of the tool.

        The minimum of three candidates: the tip reference point (the origin, the tool's lowest
        point), the outline vertices at or below ``y`` (:meth:`polygon` with the fillet sampled
        by ``n_arc`` points), and the rake-face line at ``y`` — the face may lean forward (α < 0),
        so its foremost point below ``y`` is where it crosses ``y``, between two vertices::

            x_rake(y) = x_t + (y − y_t) · (x_P2 − x_t) / (y_P2 − y_t)      (= x_t + (y − y_t) tan α)

        through the rake tangent point t = (x_t, y_t) (the sharp corner without a fillet) and the
        top of the rake face P2. Below t the line runs ahead of the fillet, which lies inside
        the wedge, so the result never falls behind the outline by more than the arc sampling.
        """
        poly = self.polygon(n_arc)
        low = poly[poly[:, 1] <= y + 1e-15]
        a = self.corners()
        d = a["P2"] - a["t_rake"]
        x_rake = a["t_rake"][0] + d[0] * (y - a["t_rake"][1]) / d[1]
        return min(float(low[:, 0].min()) if len(low) else 0.0, x_rake, 0.0)

    def sdf(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance [m] (negative inside) and outward unit normal at ``points`` (n, 2)."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        d = np.empty(len(p))
        nrm = np.empty((len(p), 2))
        _sdf_many(self.geometry(), p, d, nrm)
        return d, nrm


def _corners(rake, clearance, r, height, length):
    d_r = np.array([math.sin(rake), math.cos(rake)])  # up the rake face
    d_c = np.array([math.cos(clearance), math.sin(clearance)])  # along the clearance face
    theta = math.pi / 2 - rake - clearance  # wedge angle
    if r > 0.0:
        bis = d_r + d_c
        bis /= np.linalg.norm(bis)
        centre = bis * r / math.sin(theta / 2)
        tl = r / math.tan(theta / 2)
        shift = np.array([0.0, r]) - centre  # put the arc's lowest point at the origin
        sharp = shift
        centre = centre + shift
        t_rake, t_clear = sharp + tl * d_r, sharp + tl * d_c
    else:
        sharp = np.zeros(2)
        tl = 0.0
        centre = None
        t_rake = t_clear = sharp
    # Rake face from the sharp corner up to y = height; clearance face out to x = length.
    s_r = (height - sharp[1]) / d_r[1]
    s_c = (length - sharp[0]) / d_c[0]
    P2 = sharp + s_r * d_r
    P1 = sharp + s_c * d_c
    P3 = np.array([length, height])
    if P1[1] >= height or P2[0] >= length:
        return None
    out = {"tip": np.zeros(2), "sharp": sharp, "P1": P1, "P2": P2, "P3": P3,
           "t_rake": t_rake, "t_clear": t_clear, "tangent_length": tl,
           "rake_len": s_r, "clear_len": s_c}
    if centre is not None:
        out["centre"] = centre
    return out


@njit(cache=True)
def _seg_closest(px, py, x0, y0, x1, y1):
    ex = x1 - x0
    ey = y1 - y0
    L2 = ex * ex + ey * ey
    t = ((px - x0) * ex + (py - y0) * ey) / L2 if L2 > 0.0 else 0.0
    t = min(max(t, 0.0), 1.0)
    return x0 + t * ex, y0 + t * ey


@njit(cache=True)
def signed_distance(g, px, py):
    """Signed distance of (px, py) to the tool outline ``g`` (negative inside) and the outward
    unit normal of the nearest boundary point: returns ``(d, nx, ny)``."""
    ns = int(g[0])
    best = math.inf
    bx = 0.0
    by = 0.0
    fnx = 0.0  # outward normal of the nearest feature, used when p is on the boundary
    fny = 0.0
    inside = True
    for k in range(ns):
        o = _HEAD + 4 * k
        x0, y0, x1, y1 = g[o], g[o + 1], g[o + 2], g[o + 3]
        # counter-clockwise outline: outward normal (ey, −ex); inside = left of every edge
        ex = x1 - x0
        ey = y1 - y0
        L = math.sqrt(ex * ex + ey * ey)
        if L == 0.0:
            continue
        if (px - x0) * ey - (py - y0) * ex > 0.0:
            inside = False
        cx, cy = _seg_closest(px, py, x0, y0, x1, y1)
        dd = (px - cx) ** 2 + (py - cy) ** 2
        if dd < best:
            best = dd
            bx, by = cx, cy
            fnx, fny = ey / L, -ex / L
    r = g[3]
    if r > 0.0:
        cx, cy = g[1], g[2]
        # the chord closing the outline between the two tangent points (t_rake → t_clear)
        x0, y0 = g[_HEAD + 4 * (ns - 1) + 2], g[_HEAD + 4 * (ns - 1) + 3]
        x1, y1 = g[_HEAD], g[_HEAD + 1]
        if (px - x0) * (y1 - y0) - (py - y0) * (x1 - x0) > 0.0:
            # beyond the chord: inside only if inside the fillet circle
            if (px - cx) ** 2 + (py - cy) ** 2 > r * r:
                inside = False
        rx = px - cx
        ry = py - cy
        rho = math.sqrt(rx * rx + ry * ry)
        a = math.atan2(ry, rx)
        rel = (a - g[4]) % (2.0 * math.pi)
        if rel <= g[5] and rho > 0.0:
            qx = cx + r * rx / rho
            qy = cy + r * ry / rho
            dd = (px - qx) ** 2 + (py - qy) ** 2
            if dd < best:
                best = dd
                bx, by = qx, qy
                fnx, fny = rx / rho, ry / rho
    # (a sharp tip needs nothing more: the rake and clearance segments meet at the tip)
    d = math.sqrt(best)
    sign = -1.0 if inside else 1.0
    if d > 1.0e-14 * (abs(px) + abs(py) + 1.0e-300):
        nx = sign * (px - bx) / d
        ny = sign * (py - by) / d
    else:
        nx, ny = fnx, fny
    return sign * d, nx, ny


@njit(cache=True)
def _sdf_many(g, p, d, nrm):
    for i in range(p.shape[0]):
        d[i], nrm[i, 0], nrm[i, 1] = signed_distance(g, p[i, 0], p[i, 1])


def from_table(table, material: Material, *, elastic: bool) -> Tool:
    """A :class:`Tool` from the scene's ``[tool]`` table (material built by the caller)."""
    return spec.build(Tool, table, exclude=("elastic",), material=material, elastic=elastic)
