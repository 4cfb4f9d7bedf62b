r"""Node-to-segment contact at a reflex vertex (:func:`fem.contact.contact_segments`).

The setting is the workpiece's notch around a sharp tool tip, made small. A body's boundary
has a reflex vertex V at the origin, the apex of a 60° wedge cut out of the body
(interior angle 300°, turn 120°). The two oriented facets are A = P_a → V and B = V → P_b,
with P_a = (cos 30°, −sin 30°) and P_b = (cos 30°, sin 30°), counter-clockwise around the
body, which lies outside the wedge |θ| < 30°. A slave node p at angle θ and distance r from V
lies inside the body for 30° < θ < 330°. For 120° ≤ θ ≤ 240° its nearest boundary point is V
itself, at gap r. Between 120° and 150° the node is in front of A's line, although it is
inside the body.

This is what the baseline cut at 6 cells across t0 showed, with remeshing, cut_line and no
element deletion. The tool's tip node sat at the workpiece's notch vertex (turn 108.7°) with
a penetration of 0.022 fine spacings (0.9 µm). The old rule ("behind every segment that
shares the nearest point") let go of it at step 45 044, and the tip node flew into the
workpiece at 160 m/s. Thirteen steps later the rule caught it again at 3 µm. That cycle
repeated, and the energy balance jumped by ½ k g² each time.
"""

import math

import numpy as np
import pytest

pytestmark = pytest.mark.fem

C30, S30 = math.cos(math.pi / 6), math.sin(math.pi / 6)


def _notch(p, flip=False):
    """Node arrays (x (4, 3), v (4, 2)) — 0 P_a, 1 V, 2 the slave p, 3 P_b — and the facets
    A, B (``flip``: reversed, so the body is the wedge and V a convex vertex)."""
    x = np.zeros((4, 3))
    x[0, :2] = (C30, -S30)
    x[2, :2] = p
    x[3, :2] = (C30, S30)
    seg = np.array([[0, 1], [1, 3]], dtype=np.int64)
    if flip:
        seg = np.array([[3, 1], [1, 0]], dtype=np.int64)
    return x, np.zeros((4, 2)), seg


def _force(x, v, seg, k=1.0, dt=1e-3):
    from fem.contact import contact_segments

    f = np.zeros((4, 2))
    ft = np.zeros((4, 2))
    box = np.array([-10.0, 10.0, -10.0, 10.0])
    _, e = contact_segments(x, v, np.array([2]), seg, k, 0.0, dt, ft, f, 10.0, box)
    return f[2].copy(), e


@pytest.mark.parametrize("theta", [125.0, 135.0, 145.0, 180.0, 215.0, 235.0])
def test_node_in_the_normal_cone_of_a_reflex_vertex_is_pushed_out_through_it(theta):
    """Exact problem: the notch of the module doc and a node at r = 0.1 and angle θ in V's
    normal cone (120°–240°). Its gap is r, and the penalty law gives ``f = k r`` towards V,
    with spring energy ``½ k r²`` (k = 1). Angles 125°, 135° and 145° lie in front of A's line
    and 215° and 235° in front of B's: under the old rule those gave no force."""
    r = 0.1
    p = r * np.array([math.cos(math.radians(theta)), math.sin(math.radians(theta))])
    x, v, seg = _notch(p)
    f, e = _force(x, v, seg)
    np.testing.assert_allclose(f, -p, rtol=1e-12, atol=1e-15)  # k r along (V − p)/r
    assert e == pytest.approx(0.5 * r * r, rel=1e-12)


@pytest.mark.parametrize("theta", [135.0, 180.0, 0.0, 20.0])
def test_convex_vertex_and_outside_points_are_free(theta):
    """Exact problem: the same nodes with the facets reversed, so the body is the 60° wedge and
    V a convex vertex. Every node at 90° < θ < 270° is outside and feels no force. With the
    notch as in the first test, a node inside the wedge (θ = 0°, 20°) is outside the body and
    feels no force either."""
    r = 0.1
    p = r * np.array([math.cos(math.radians(theta)), math.sin(math.radians(theta))])
    x, v, seg = _notch(p, flip=90.0 < theta < 270.0)
    f, e = _force(x, v, seg)
    assert np.all(f == 0.0) and e == 0.0


def test_energy_of_a_node_falling_through_the_vertex_cone_is_conserved():
    """Exact problem: a node of mass m = 1 starts inside the notch at r = 0.1, θ = 135°, where
    the old rule gave it no force. It has speed 0.02 at right angles to the radius. The facet
    nodes are held fixed, k = 1 and μ = 0.

    In V's normal cone the potential is ½ k |p|². The node falls through the cone past V into
    A's region, where the potential is ½ k g² of its depth below A. It then leaves the body
    through A into the wedge and flies on freely. The potential is continuous, so the energy
    ½ m v² + ½ k g² is conserved: exactly in continuous time, and to O((ωΔt)²) under central
    differences with Δt = 1e-3, over 2π/ω (6283 steps).

    Checks: the energy, with v at the step taken as the mean of the two half steps, stays
    within 1e-5 of its initial value 0.0052 (the measured error is 2.3e-7). Under the old rule
    the node started with no force at 135°, crossed the cone without one, and was caught again
    at a finite depth: its energy changed by O(1). The node leaves the body (it ends free, so
    the whole path through the cone was taken)."""
    m, k, dt = 1.0, 1.0, 1e-3
    r = 0.1
    th = math.radians(135.0)
    p = r * np.array([math.cos(th), math.sin(th)])
    x, v, seg = _notch(p)
    v[2] = 0.02 * np.array([-math.sin(th), math.cos(th)])
    f, e = _force(x, v, seg, k, dt)
    vh = v[2] + 0.5 * dt * f / m  # v at t = ½Δt
    e0 = 0.5 * m * v[2] @ v[2] + e
    worst = 0.0
    for _ in range(int(2 * math.pi / dt)):
        x[2, :2] += dt * vh
        v[2] = vh
        f, e = _force(x, v, seg, k, dt)
        vn = vh + dt * f / m
        vmid = 0.5 * (vh + vn)
        worst = max(worst, abs(0.5 * m * vmid @ vmid + e - e0))
        vh = vn
    assert worst < 1e-5 * e0
    assert e0 == pytest.approx(0.0052, rel=1e-12)
    assert e == 0.0  # out of the body at the end
