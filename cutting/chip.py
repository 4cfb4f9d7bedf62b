r"""Chip measurements from positions (particles or nodes), shared by the engines and the studies.

Chip thickness ``t_c``: workpiece points above the original top surface (y > t0) whose
projection on the rake face lies ``a … b`` from the tip (defaults 1.5 t0 … 3.5 t0) are the chip
in contact with the rake face; ``t_c`` is the 98th percentile of their distance from the rake
face line plus half a spacing (points are cell centres). Then the chip thickness ratio
``r = t0 / t_c`` and the shear angle of the shear-plane model ``tan φ = r cos α / (1 − r sin α)``.

:func:`chip_measures` is the measurement of a scene, used by the SPH run summary and the figure
studies alike: the rake face is the line at the rake angle α through the tool's sharp corner
(``Tool.corners()["sharp"]``: the tip of a sharp tool; with a fillet, the point outside it where
the two faces, extended, meet), which is also the origin of ``a … b``; t0 and the spacing are the
scene's depth of cut and fine spacing.

Stagnation zone: workpiece points within ``radius`` of the tip moving slower than ``frac`` × the
cutting speed (the tool is fixed, so these points stand still against it); its area is their
count × spacing².
"""

from __future__ import annotations

import math

import numpy as np


def rake_frame(rake: float):
    """Unit vectors up the rake face and its outward normal (towards the chip)."""
    d = np.array([math.sin(rake), math.cos(rake)])
    n = np.array([-math.cos(rake), math.sin(rake)])
    return d, n


def chip_thickness(points, rake: float, t0: float, spacing: float, *, a=1.5, b=3.5,
                   origin=(0.0, 0.0)) -> float | None:
    """Chip thickness [m] normal to the rake face, or None when no chip is found."""
    p = np.asarray(points, float) - np.asarray(origin, float)
    d, n = rake_frame(rake)
    s = p @ d
    dist = p @ n
    sel = (p[:, 1] > t0 + 0.5 * spacing) & (s >= a * t0) & (s <= b * t0) & (dist > 0) & (
        dist < 8 * t0)
    if sel.sum() < 3:
        return None
    return float(np.percentile(dist[sel], 98) + 0.5 * spacing)


def chip_ratio_and_shear_angle(t0: float, tc: float | None, rake: float):
    """(r, φ [rad]) from the chip thickness; (None, None) without a chip."""
    if not tc:
        return None, None
    r = t0 / tc
    phi = math.atan2(r * math.cos(rake), 1.0 - r * math.sin(rake))
    return r, phi


def chip_measures(points, scene) -> dict:
    """Chip thickness t_c [m], ratio r = t0/t_c and shear angle φ [deg] of the workpiece
    ``points`` (n, 2) of ``scene``, measured from the rake-face line through the tool's sharp
    corner; None values when no chip has formed yet. Keys: ``chip_thickness``,
    ``chip_thickness_ratio``, ``shear_angle_deg``."""
    rake, t0 = scene.tool.rake, scene.t0
    tc = chip_thickness(points, rake, t0, scene.fine_spacing, origin=scene.tool.corners()["sharp"])
    r, phi = chip_ratio_and_shear_angle(t0, tc, rake)
    return {"chip_thickness": tc, "chip_thickness_ratio": r,
            "shear_angle_deg": None if phi is None else float(np.degrees(phi))}


def stagnation_area(points, velocity, speed: float, spacing: float, *, radius: float,
                    frac: float = 0.1, origin=(0.0, 0.0)) -> float:
    """Area [m²] of the material within ``radius`` of the tip slower than ``frac``·speed."""
    p = np.asarray(points, float) - np.asarray(origin, float)
    v = np.linalg.norm(np.asarray(velocity, float)[:, :2], axis=1)
    sel = (np.hypot(p[:, 0], p[:, 1]) < radius) & (v < frac * speed)
    return float(sel.sum() * spacing**2)


def cleavage_lines(points, spacing: float, region, *, min_length: float = 4.0):
    """Spurious separations (cleavage lines) inside a block of substrate particles.

    ``region`` = (x0, x1, y0, y1) [m], away from free surfaces. A particle on a crack face
    has at most 3 neighbours within 1.25 × spacing (4 on the intact square lattice); crack-face
    particles within 1.5 × spacing of each other form one line; a line counts when it spans at
    least ``min_length`` spacings. Returns (count, list of (x_centre, y_centre, length)).
    """
    p = np.asarray(points, float)
    x0, x1, y0, y1 = region
    inside = (p[:, 0] > x0) & (p[:, 0] < x1) & (p[:, 1] > y0) & (p[:, 1] < y1)
    q = p[inside]
    if len(q) < 10:
        return 0, []
    # neighbours counted among all points, so the region's edges are not crack faces
    n = np.zeros(len(q), dtype=np.int64)
    r2 = (1.25 * spacing) ** 2
    for i in range(0, len(q), 1024):
        d2 = np.sum((q[i:i + 1024, None, :] - p[None, :, :]) ** 2, axis=-1)
        n[i:i + 1024] = (d2 <= r2).sum(axis=1) - 1
    face = q[n <= 3]
    if len(face) == 0:
        return 0, []
    # connected components of face particles (union–find over pairs within 1.5 spacing)
    parent = np.arange(len(face))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    d2 = np.sum((face[:, None, :] - face[None, :, :]) ** 2, axis=-1)
    ii, jj = np.nonzero(np.triu(d2 <= (1.5 * spacing) ** 2, 1))
    for i, j in zip(ii, jj, strict=True):
        ri, rj = find(i), find(j)
        if ri != rj:
            parent[ri] = rj
    roots = np.array([find(i) for i in range(len(face))])
    lines = []
    for r in np.unique(roots):
        pts = face[roots == r]
        ext = pts.max(axis=0) - pts.min(axis=0)
        length = float(np.hypot(*ext))
        if length >= min_length * spacing:
            c = pts.mean(axis=0)
            lines.append((float(c[0]), float(c[1]), length))
    return len(lines), lines
