r"""Plane polygon helpers of the boundary re-sampling (:mod:`fem.resample`, issue 11):
signed area, turning angles, a point-in-polygon test and the small void pockets a remesh
closes."""

from __future__ import annotations

import numpy as np


def polygon_area(p) -> float:
    """Signed (shoelace) area of the closed polygon ``p`` (n, 2), > 0 counter-clockwise."""
    q = np.roll(p, -1, axis=0)
    return 0.5 * float(np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))


def turning_angles(p) -> np.ndarray:
    """Left-turn angle [rad] at each vertex of the closed polygon ``p`` (n, 2), in (−π, π]:
    with the material on the left of the direction of travel (a counter-clockwise outer loop,
    clockwise holes) the interior angle is ``π − turn``."""
    e_in = p - np.roll(p, 1, axis=0)
    e_out = np.roll(p, -1, axis=0) - p
    cr = e_in[:, 0] * e_out[:, 1] - e_in[:, 1] * e_out[:, 0]
    dt = np.sum(e_in * e_out, axis=1)
    return np.arctan2(cr, dt)


def pockets(p, fixed, anchors, size, pocket: float = 1.0, outside=None) -> dict:
    """``{a: indices of the vertices between a and b}`` for each pair of consecutive ``fixed``
    vertices a → b of the closed loop ``p`` (n, 2) (material on the left) that are both
    ``anchors`` (in contact with the tool) and bound a small pocket of the outside: at least
    one vertex between them, the chord a–b at most ``pocket`` × h long (h the size at its
    midpoint), the polygon a … b closed by the chord of negative signed area (outside on its
    inside: a dent, not a bump), every vertex between within ½ h of the chord and none of
    the points ``outside`` (m, 2) in the pocket (the tool's tip in the dent the workpiece
    wraps around it is not a void). Such a
    pocket is a void trapped between the workpiece and the tool (baseline at 9 across t0,
    81 % of travel: a 9° slit beside a 16° flap of the chip's underside, 5 µm from the rake
    face between two contact nodes 17 µm apart, where h is 28 µm; blossom left triangles
    there in every unsplit try)."""
    n = len(p)
    kept = np.flatnonzero(fixed)
    out = {}
    for i, a in enumerate(kept):
        b = int(kept[(i + 1) % len(kept)])
        a = int(a)
        gap = (b - a) % n
        if not (anchors[a] and anchors[b]) or gap < 2 or len(kept) < 2:
            continue
        inside = (a + 1 + np.arange(gap - 1)) % n
        c = p[b] - p[a]
        L = float(np.hypot(c[0], c[1]))
        h = size(*(0.5 * (p[a] + p[b])))
        if not 0.0 < L <= pocket * h:
            continue
        r = p[inside] - p[a]
        depth = np.abs(c[0] * r[:, 1] - c[1] * r[:, 0]).max() / L
        poly = p[np.concatenate([[a], inside, [b]])]
        if polygon_area(poly) < 0.0 and depth <= 0.5 * h and not (
                outside is not None and inside_polygon(np.asarray(outside), poly).any()):
            out[a] = inside
    return out


def inside_polygon(pts, poly) -> np.ndarray:
    """(m,) bool: the points ``pts`` (m, 2) strictly inside the closed polygon ``poly``
    (k, 2), by the even-odd rule (a ray in +x)."""
    a, b = poly, np.roll(poly, -1, axis=0)
    x, y = pts[:, 0:1], pts[:, 1:2]
    up = (a[None, :, 1] > y) != (b[None, :, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = a[None, :, 0] + (y - a[None, :, 1]) * (b[None, :, 0] - a[None, :, 0]) / (
            b[None, :, 1] - a[None, :, 1])
    return np.sum(up & (x < xc), axis=1) % 2 == 1
