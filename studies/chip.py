r"""Chip measurements from a frame (particle or node positions), shared by the figure studies.

Chip thickness ``t_c``: workpiece points above the original top surface (y > t0) whose
projection on the rake face lies ``a … b`` from the tip (defaults 1.5 t0 … 3.5 t0) are the chip
in contact with the rake face; ``t_c`` is the 98th percentile of their distance from the rake
face line plus half a spacing (points are cell centres). Then the chip thickness ratio
``r = t0 / t_c`` and the shear angle of the shear-plane model ``tan φ = r cos α / (1 − r sin α)``.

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


def stagnation_area(points, velocity, speed: float, spacing: float, *, radius: float,
                    frac: float = 0.1, origin=(0.0, 0.0)) -> float:
    """Area [m²] of the material within ``radius`` of the tip slower than ``frac``·speed."""
    p = np.asarray(points, float) - np.asarray(origin, float)
    v = np.linalg.norm(np.asarray(velocity, float)[:, :2], axis=1)
    sel = (np.hypot(p[:, 0], p[:, 1]) < radius) & (v < frac * speed)
    return float(sel.sum() * spacing**2)
