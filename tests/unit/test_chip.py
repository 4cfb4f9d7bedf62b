r"""Chip measurements on a manufactured chip.

A lattice of spacing Δ fills a band of thickness t_c = 2.5 t0 along a rake face of α = 20°,
from the tip to 5 t0 up the face, lifted above y = t0 where it counts as chip: the measured
thickness must be t_c within one spacing, and r = t0/t_c with
tan φ = r cos α / (1 − r sin α).
"""

import math

import numpy as np
import pytest

from cutting.chip import chip_ratio_and_shear_angle, chip_thickness, rake_frame, stagnation_area


def test_chip_thickness_of_a_band():
    t0, dx, alpha, tc = 1.0, 0.05, math.radians(20), 2.5
    d, n = rake_frame(alpha)
    s, q = np.meshgrid(np.arange(dx / 2, 5 * t0, dx), np.arange(dx / 2, tc, dx))
    pts = s.reshape(-1, 1) * d + q.reshape(-1, 1) * n
    got = chip_thickness(pts, alpha, t0, dx)
    assert got == pytest.approx(tc, abs=dx)
    r, phi = chip_ratio_and_shear_angle(t0, tc, alpha)
    assert r == pytest.approx(0.4)
    assert math.tan(phi) == pytest.approx(0.4 * math.cos(alpha) / (1 - 0.4 * math.sin(alpha)))
    assert chip_thickness(pts[:2], alpha, t0, dx) is None


def test_stagnation_area():
    """A 10×10 block of still points of spacing 0.1 around the tip: area 1.0."""
    g = np.arange(-0.45, 0.5, 0.1)
    x, y = np.meshgrid(g, g)
    pts = np.column_stack([x.ravel(), y.ravel()])
    v = np.zeros_like(pts)
    assert stagnation_area(pts, v, 1.0, 0.1, radius=1.0) == pytest.approx(1.0)
    assert stagnation_area(pts, v + 1.0, 1.0, 0.1, radius=1.0) == 0.0


def test_cleavage_line_detection():
    """A square lattice (spacing 1) with one row pair pulled apart by 0.8 over x ∈ [10, 30]
    has one cleavage line of length 20–22 (the particles just beyond each crack tip lose a
    neighbour too: one spacing at each end); the intact lattice has none."""
    from cutting.chip import cleavage_lines

    x, y = np.meshgrid(np.arange(0, 40.0), np.arange(0, 20.0))
    pts = np.column_stack([x.ravel(), y.ravel()])
    region = (2, 38, 2, 18)
    assert cleavage_lines(pts, 1.0, region)[0] == 0
    crack = pts.copy()
    sel = (crack[:, 1] >= 10) & (crack[:, 0] >= 10) & (crack[:, 0] <= 30)
    crack[sel, 1] += 0.8
    n, lines = cleavage_lines(crack, 1.0, region)
    assert n == 1
    assert 20 <= lines[0][2] <= 22.5
