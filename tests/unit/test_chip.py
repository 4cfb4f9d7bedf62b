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


def _strip(s=1e-5, t0=1e-4, nx=41, ny=10):
    """A square lattice chip of spacing s: nx columns × ny rows above the top surface
    (y = t0 + s … t0 + ny·s), plus one row below it (not chip)."""
    x, y = np.meshgrid(np.arange(nx) * s, t0 + np.arange(0, ny + 1) * s)
    return np.column_stack([x.ravel(), y.ravel()]), s, t0


def test_neighbour_pairs_match_brute_force():
    from cutting.chip import neighbour_pairs

    rng = np.random.default_rng(2)
    p = rng.uniform(0, 1, (300, 2))
    i, j = neighbour_pairs(p, 0.07)
    d2 = np.sum((p[:, None] - p[None]) ** 2, axis=-1)
    bi, bj = np.nonzero(np.triu(d2 <= 0.07**2, 1))
    assert sorted(zip(i.tolist(), j.tolist(), strict=True)) == sorted(
        zip(bi.tolist(), bj.tolist(), strict=True))


def test_continuous_strip_is_one_component():
    """41 × 10 lattice chip, nothing failed: 1 component holding every chip point, no failed
    points, no layers (the row at y = t0 is not chip: y must exceed t0 + s/2)."""
    from cutting.chip import chip_structure

    p, s, t0 = _strip()
    out = chip_structure(p, t0, s, thickness=10 * s)
    assert out == {"chip_components": 1, "chip_largest_share": 1.0,
                   "failed_in_chip_share": 0.0, "failed_layers": 0}


def test_chip_split_by_a_failed_layer():
    """The same chip with its column x = 20 s failed across all 10 rows: the intact points
    form 2 components of 200 (left and right: the columns 19 and 21 are 2 s > 1.5 s apart), the
    largest holds 200/400 = 0.5 of them; the failed column's 8 inner points have 6 intact
    neighbours (≥ 5: inside the chip), its 2 end points only 4: failed_in_chip_share = 8/410;
    the column is 9 s + s = 10 s long ≥ 0.6 × 10 s: 1 failed layer. Half a column (rows 1–3)
    is no layer: 3 s < 6 s."""
    from cutting.chip import chip_structure

    p, s, t0 = _strip()
    col = np.isclose(p[:, 0], 20 * s) & (p[:, 1] > t0 + 0.5 * s)
    out = chip_structure(p, t0, s, col, thickness=10 * s)
    assert out["chip_components"] == 2 and out["chip_largest_share"] == 0.5
    assert out["failed_in_chip_share"] == pytest.approx(8 / 410, rel=1e-12)
    assert out["failed_layers"] == 1
    short = col & (p[:, 1] < t0 + 3.5 * s)
    assert chip_structure(p, t0, s, short, thickness=10 * s)["failed_layers"] == 0


def test_chip_deleted_share_of_a_synthetic_pattern():
    """Cells on a 10 × 4 grid of initial centroids x0 = −4.5 … 4.5 (step 1), y0 = −0.5, 0.5,
    1.5, 2.5 with t0 = 2: the chip layer is y0 ∈ {0.5, 1.5}; with travel 2 the cells x0 > −2
    (x0 = −1.5 … 4.5: 7 a row) have passed the tip: 14 cells. Dead: x0 ∈ {0.5, 1.5} in both
    rows (4), plus cells outside the selection (y0 = −0.5, and x0 = −3.5) that must not count:
    share 4/14 exactly. No cell selected (travel −10): None."""
    from cutting.chip import chip_deleted_share

    x, y = np.meshgrid(np.arange(10) - 4.5, np.array([-0.5, 0.5, 1.5, 2.5]))
    c = np.column_stack([x.ravel(), y.ravel()])
    alive = np.ones(len(c), bool)
    alive[np.isin(c[:, 0], [0.5, 1.5]) & np.isin(c[:, 1], [0.5, 1.5])] = False
    alive[(c[:, 1] == -0.5) | (c[:, 0] == -3.5)] = False
    assert chip_deleted_share(c, alive, 2.0, 2.0) == 4 / 14
    assert chip_deleted_share(c, alive, -10.0, 2.0) is None
