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

Chip continuity and failed layers (:func:`chip_structure`): the **chip points** are the
workpiece points above the original top surface, ``y > t0 + spacing/2`` (current positions);
two points are connected when they lie within 1.5 spacings (the 8 lattice neighbours of a square
lattice, not a point two spacings away). ``chip_components``: connected components of the
intact (not failed) chip points with at least 5 points; ``chip_largest_share``: the share of
the intact chip points in the largest component (1 for a continuous chip). A failed point is
*inside* the chip body when at least 5 of its chip neighbours are intact (a point on a free
surface, or at a layer's end on one, has fewer): ``failed_in_chip_share`` is their count over
the chip points. ``failed_layers``: connected components of failed chip points whose length
(the diagonal of their bounding box plus one spacing, the extent of the cells they stand for)
reaches 60 % of the chip thickness (``t_c`` when measured, else t0: the simple rule the brief
allowed in place of a local thickness).

FE deleted share of the chip layer (:func:`chip_deleted_share`): cells whose initial centroid
lies in the layer 0 < y < t0 and has passed the tool tip (initial x + travel > tip x): the
share of them that are dead.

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


def chip_measures(points, scene, failed=None) -> dict:
    """Chip thickness t_c [m], ratio r = t0/t_c and shear angle φ [deg] of the workpiece
    ``points`` (n, 2) of ``scene``, measured from the rake-face line through the tool's sharp
    corner; None values when no chip has formed yet; and the chip's structure
    (:func:`chip_structure`, ``failed`` (n,) bool the failed points, None: none failed).
    Keys: ``chip_thickness``, ``chip_thickness_ratio``, ``shear_angle_deg``,
    ``chip_components``, ``chip_largest_share``, ``failed_in_chip_share``, ``failed_layers``."""
    rake, t0 = scene.tool.rake, scene.t0
    tc = chip_thickness(points, rake, t0, scene.fine_spacing, origin=scene.tool.corners()["sharp"])
    r, phi = chip_ratio_and_shear_angle(t0, tc, rake)
    out = {"chip_thickness": tc, "chip_thickness_ratio": r,
           "shear_angle_deg": None if phi is None else float(np.degrees(phi)),
           **chip_structure(points, t0, scene.fine_spacing, failed, thickness=tc or t0)}
    if tc is None:  # the reasons of the nulls (cutting.gaps)
        why = ("no chip along the rake face yet: fewer than 3 workpiece points above "
               "y = t0 + spacing/2 lie 1.5 t0 to 3.5 t0 up the rake face from the tool corner")
        out["chip_thickness_reason"] = why
        out["chip_thickness_ratio_reason"] = out["shear_angle_deg_reason"] = (
            "no chip thickness (see chip_thickness_reason)")
    return out


def neighbour_pairs(points, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (i, j), i < j, of points within ``radius`` (cell binning, O(n))."""
    p = np.asarray(points, float).reshape(-1, 2)
    if len(p) < 2:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    cell = np.floor((p - p.min(axis=0)) / radius).astype(np.int64)
    key = cell[:, 0] * (cell[:, 1].max() + 3) + cell[:, 1]
    order = np.argsort(key, kind="stable")
    skey = key[order]
    ii, jj = [], []
    for dx, dy in ((0, 0), (1, -1), (1, 0), (1, 1), (0, 1)):
        other = (cell[:, 0] + dx) * (cell[:, 1].max() + 3) + cell[:, 1] + dy
        lo = np.searchsorted(skey, other, "left")
        hi = np.searchsorted(skey, other, "right")
        cnt = hi - lo
        src = np.repeat(np.arange(len(p)), cnt)
        dst = order[np.repeat(lo, cnt) + (np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt,
                                                                            cnt))]
        keep = src < dst if (dx, dy) == (0, 0) else np.ones(len(src), bool)
        ii.append(src[keep])
        jj.append(dst[keep])
    i, j = np.concatenate(ii), np.concatenate(jj)
    close = np.sum((p[i] - p[j]) ** 2, axis=1) <= radius * radius
    i, j = i[close], j[close]
    return np.minimum(i, j), np.maximum(i, j)


def components(n: int, i, j) -> np.ndarray:
    """Component label (the smallest index in it) of each of ``n`` nodes joined by edges
    (i, j): label propagation with pointer jumping."""
    lab = np.arange(n)
    while True:
        old = lab.copy()
        m = np.minimum(lab[i], lab[j])
        np.minimum.at(lab, i, m)
        np.minimum.at(lab, j, m)
        lab = lab[lab]
        if np.array_equal(lab, old):
            return lab


def chip_structure(points, t0: float, spacing: float, failed=None, *,
                   thickness: float | None = None, min_points: int = 5) -> dict:
    """Continuity and failed layers of the chip (module doc): ``chip_components``,
    ``chip_largest_share``, ``failed_in_chip_share``, ``failed_layers`` (None values without
    chip points)."""
    p = np.asarray(points, float).reshape(-1, 2)
    fl = np.zeros(len(p), bool) if failed is None else np.asarray(failed, bool).ravel()
    chip = p[:, 1] > t0 + 0.5 * spacing
    q, f = p[chip], fl[chip]
    out = {"chip_components": None, "chip_largest_share": None, "failed_in_chip_share": None,
           "failed_layers": None}
    if len(q) == 0:
        why = "no chip yet: no workpiece point above y = t0 + spacing/2"
        return {**out, **{f"{k}_reason": why for k in out}}
    i, j = neighbour_pairs(q, 1.5 * spacing)
    intact = ~f
    both = intact[i] & intact[j]
    lab = components(len(q), i[both], j[both])[intact]
    sizes = np.unique(lab, return_counts=True)[1] if len(lab) else np.zeros(0, int)
    out["chip_components"] = int((sizes >= min_points).sum())
    out["chip_largest_share"] = float(sizes.max() / len(lab)) if len(lab) else 0.0
    # failed points inside the chip body: ≥ 5 intact chip neighbours
    n_intact = np.zeros(len(q), np.int64)
    np.add.at(n_intact, i, intact[j])
    np.add.at(n_intact, j, intact[i])
    out["failed_in_chip_share"] = float(np.sum(f & (n_intact >= 5)) / len(q))
    # failed layers: components of failed chip points as long as 60 % of the chip thickness
    ff = f[i] & f[j]
    flab = components(len(q), i[ff], j[ff])
    thick = t0 if not thickness else thickness
    layers = 0
    for r in np.unique(flab[f]):
        pts = q[flab == r]
        ext = pts.max(axis=0) - pts.min(axis=0)
        if float(np.hypot(*ext)) + spacing >= 0.6 * thick:
            layers += 1
    out["failed_layers"] = layers
    return out


def chip_deleted_share(initial_centroids, alive, travel: float, t0: float,
                       tip_x: float = 0.0) -> float | None:
    """Share of the dead cells among those whose initial centroid (x0, y0) lies in the chip
    layer 0 < y0 < t0 and has passed the tool tip, x0 + travel > ``tip_x`` (the workpiece moves
    in +x by ``travel`` [m]); None when no such cell."""
    c = np.asarray(initial_centroids, float).reshape(-1, 2)
    sel = (c[:, 1] > 0.0) & (c[:, 1] < t0) & (c[:, 0] + travel > tip_x)
    if not sel.any():
        return None
    return float(np.mean(~np.asarray(alive, bool)[sel]))


#: why :func:`chip_deleted_share` is None (the summary's ``chip_deleted_share_reason``)
DELETED_SHARE_NONE = "no cell of the chip layer 0 < y < t0 has passed the tool tip yet"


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
