r"""Signed distance of the tool outline against exact values.

Tool frame: tip at the origin, rake face from the tip along ``d_r = (sin α, cos α)`` with outward
normal ``n_r = (−cos α, sin α)``; clearance face along ``d_c = (cos γ, sin γ)`` with outward normal
``n_c = (sin γ, −cos γ)``. For a point ``p = s·d + δ·n`` over the interior of a face,
the exact signed distance is ``δ`` (while the face is the nearest feature). Outside a sharp tip,
between the two outward normals, the nearest point is the tip itself: ``d = |p|``. For a fillet
of radius r and centre c, ``p = c + (r + δ)·u`` with u in the arc's angular range gives ``δ``.
"""

import math

import numpy as np
import pytest

from cutting.tool import Tool

IN = 0.0254


def make(rake=30.0, clearance=5.0, r=0.0):
    return Tool(rake=math.radians(rake), clearance=math.radians(clearance), edge_radius=r,
                height=0.05 * IN, length=0.04 * IN)


@pytest.mark.parametrize("rake", [30.0, 0.0, -30.0, -45.0])
@pytest.mark.parametrize("delta", [3e-5, 1e-6, -1e-6, -3e-5])
def test_rake_face_exact(rake, delta):
    t = make(rake)
    a = math.radians(rake)
    d_r = np.array([math.sin(a), math.cos(a)])
    n_r = np.array([-math.cos(a), math.sin(a)])
    p = 0.5 * 0.05 * IN / math.cos(a) * d_r + delta * n_r
    d, n = t.sdf(p)
    assert d[0] == pytest.approx(delta, rel=1e-9)
    np.testing.assert_allclose(n[0], n_r, atol=1e-9)


@pytest.mark.parametrize("delta", [2e-5, 1e-6, -1e-6, -2e-5])
def test_clearance_face_exact(delta):
    t = make(30.0, 7.0)
    g = math.radians(7.0)
    d_c = np.array([math.cos(g), math.sin(g)])
    n_c = np.array([math.sin(g), -math.cos(g)])
    p = 0.5 * 0.04 * IN / math.cos(g) * d_c + delta * n_c
    d, n = t.sdf(p)
    assert d[0] == pytest.approx(delta, rel=1e-9)
    np.testing.assert_allclose(n[0], n_c, atol=1e-9)


def test_sharp_tip_vertex_region():
    """Below-left of the tip, between the outward normals, the distance is |p| and the normal
    is p/|p|; the tip itself has distance 0."""
    t = make(30.0)
    u = np.array([-1.0, -1.0]) / math.sqrt(2)
    d, n = t.sdf(1e-4 * u)
    assert d[0] == pytest.approx(1e-4, rel=1e-12)
    np.testing.assert_allclose(n[0], u, atol=1e-12)
    assert t.sdf([0.0, 0.0])[0][0] == 0.0


@pytest.mark.parametrize("rake", [30.0, -30.0])
@pytest.mark.parametrize("delta", [1e-5, 1e-7, -1e-7, -0.5])  # −0.5: half the radius inside
def test_fillet_exact(rake, delta):
    r = 0.0025 * IN
    t = make(rake, 5.0, r)
    c = t.corners()["centre"]
    g = t.geometry()
    a0, sweep = g[4], g[5]
    for frac in (0.1, 0.5, 0.9):
        ang = a0 + frac * sweep
        u = np.array([math.cos(ang), math.sin(ang)])
        dd = delta * r if delta == -0.5 else delta
        d, n = t.sdf(c + (r + dd) * u)
        assert d[0] == pytest.approx(dd, rel=1e-9)
        np.testing.assert_allclose(n[0], u, atol=1e-9)


def test_fillet_lowest_point_is_the_tip_on_the_cut_line():
    """With a fillet the arc's lowest point sits at the origin, on the cut line y = 0, and the
    outward normal there points straight down."""
    t = make(30.0, 5.0, 0.0025 * IN)
    c = t.corners()["centre"]
    assert c[0] == pytest.approx(0.0, abs=1e-18)
    assert c[1] == pytest.approx(0.0025 * IN, rel=1e-12)
    d, n = t.sdf([0.0, 0.0])
    assert abs(d[0]) < 1e-18
    np.testing.assert_allclose(n[0], [0.0, -1.0], atol=1e-9)
    low = t.polygon(24)[:, 1].min()  # sampled arc: at or just above the true lowest point
    assert 0.0 <= low < 1e-4 * 0.0025 * IN


def test_back_edges_and_polygon_on_zero_level():
    """Outside the clamped back edge x = length the distance is x − length; every outline
    vertex is on the zero level; the normal is the SDF gradient (central differences)."""
    t = make(-30.0, 5.0, 0.001 * IN)
    d, n = t.sdf([0.04 * IN + 1e-4, 0.03 * IN])
    assert d[0] == pytest.approx(1e-4, rel=1e-9)
    np.testing.assert_allclose(n[0], [1.0, 0.0], atol=1e-12)
    dv, _ = t.sdf(t.polygon(32))
    assert np.max(np.abs(dv)) < 1e-15
    rng = np.random.default_rng(0)
    pts = rng.uniform([-0.02 * IN, -0.02 * IN], [0.06 * IN, 0.07 * IN], (200, 2))
    d0, n0 = t.sdf(pts)
    h = 1e-9
    gx = (t.sdf(pts + [h, 0])[0] - t.sdf(pts - [h, 0])[0]) / (2 * h)
    gy = (t.sdf(pts + [0, h])[0] - t.sdf(pts - [0, h])[0]) / (2 * h)
    smooth = np.hypot(gx, gy) > 0.999  # away from the medial axis
    assert smooth.mean() > 0.9
    np.testing.assert_allclose(n0[smooth], np.column_stack([gx, gy])[smooth], atol=1e-5)


def test_inside_points_are_negative():
    """Points strictly inside the quadrilateral (centroid of the outline) have d < 0 and d
    equals minus the distance to the nearest face."""
    t = make(0.0, 0.0)  # a rectangle 0.04 in × 0.05 in with the tip at the origin
    p = np.array([0.01 * IN, 0.02 * IN])
    d, n = t.sdf(p)
    assert d[0] == pytest.approx(-0.01 * IN, rel=1e-12)
    np.testing.assert_allclose(n[0], [-1.0, 0.0], atol=1e-12)
