r"""Boundary re-sampling at remesh time (:mod:`fem.resample`, :func:`fem.remesh.remesh` with
``resample``) and the transfer's margin for points just outside the old mesh."""

import math

import numpy as np
import pytest

pytestmark = pytest.mark.fem

H = 1e-3


def _square_with_stretched_bottom():
    """The unit square (side 1) counter-clockwise: its bottom one facet (0,0)→(1,0) (a
    stretched facet), its other sides at spacing 0.1 (the last facet of the left side ends
    at the start)."""
    right = [[1.0, y] for y in np.linspace(0.1, 0.9, 9)]
    left = [[0.0, y] for y in np.linspace(0.9, 0.1, 9)]
    return np.array([[0, 0], [1, 0], *right, [1, 1], [0, 1], *left], float)


def test_square_with_a_stretched_edge_resampled_to_spacing_h():
    """Exact problem: the square of :func:`_square_with_stretched_bottom` re-sampled to the
    constant spacing h = 0.1 with nothing fixed. Its four 90° corners are feature corners
    (kept); each side of length 1 gets round(1/h) = 10 segments, so 40 points, every facet
    of length 0.1 (the stretched bottom facet refined into 10), and since every new point
    lies on a straight side the area is exactly 1 (round-off) and no chord deviates."""
    from fem.resample import resample_loop

    p = _square_with_stretched_bottom()
    q, src, rep = resample_loop(p, np.zeros(len(p), bool), lambda x, y: 0.1)
    assert len(q) == 40 and rep.n_new == 40 and rep.cut == 0
    assert rep.area_new == pytest.approx(1.0, abs=1e-14) and rep.area_old == pytest.approx(1.0)
    assert rep.deviation == pytest.approx(0.0, abs=1e-15)
    ln = np.hypot(*(np.roll(q, -1, axis=0) - q).T)
    assert ln == pytest.approx(np.full(40, 0.1), abs=1e-14)
    corners = {(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)}
    kept = {tuple(p[s]) for s in src if s >= 0}
    assert corners <= kept


def test_compressed_facets_coarsened():
    """Exact problem: the same square with its right side at spacing 0.01 (100 facets, a
    compressed side; 112 vertices) re-sampled to h = 0.1: the right side comes back with 10 facets of 0.1,
    40 points in all, area 1."""
    from fem.resample import resample_loop

    right = [[1.0, y] for y in np.linspace(0.01, 0.99, 99)]
    left = [[0.0, y] for y in np.linspace(0.9, 0.1, 9)]
    p = np.array([[0, 0], [1, 0], *right, [1, 1], [0, 1], *left], float)
    q, _, rep = resample_loop(p, np.zeros(len(p), bool), lambda x, y: 0.1)
    assert rep.n_old == 112 and rep.n_new == 40
    assert rep.area_new == pytest.approx(1.0, abs=1e-14)


def _spike(theta_deg=10.0, height=10.0):
    """The rectangle [0, 4] × [0, 1] with a spike of apex angle θ on its top side: apex at
    (2, 1 + height), base half-width w = height · tan(θ/2). Counter-clockwise."""
    w = height * math.tan(math.radians(theta_deg) / 2)
    return np.array([[0, 0], [4, 0], [4, 1], [2 + w, 1], [2, 1 + height], [2 - w, 1],
                     [0, 1]], float)


def test_a_10_degree_spike_is_cut_by_the_closed_form_triangle():
    """Exact problem: the polygon of :func:`_spike` (θ = 10°, height 10), re-sampled to
    h = 0.5, first without the area restoring offset (``keep_area=False``). The apex
    (interior angle 10° < 50°) is sharp: it is replaced by the two points
    at distance d = h = 0.5 along its two sides, so the removed area is the triangle
    ½ d² sin θ exactly (the sides are straight, so re-sampling them changes nothing else);
    the interior angle at both chamfer ends is 90° + θ/2 = 95°, every other new point lies
    on a straight side (180°), no other corner is cut, the rectangle's four corners and the
    spike's two base corners are kept."""
    from fem.resample import resample_loop, turning_angles

    th, d = math.radians(10.0), 0.5
    p = _spike()
    q, src, rep = resample_loop(p, np.zeros(len(p), bool), lambda x, y: d, keep_area=False)
    assert rep.cut == 1
    assert rep.area_old - rep.area_new == pytest.approx(0.5 * d * d * math.sin(th), rel=1e-12)
    interior = np.degrees(np.pi - turning_angles(q))[src < 0]  # the new points
    ends = np.isclose(np.hypot(*(q[src < 0] - p[4]).T), d, rtol=1e-12)
    assert ends.sum() == 2
    assert interior[ends] == pytest.approx([95.0, 95.0], abs=1e-9)
    assert interior[~ends] == pytest.approx(np.full((~ends).sum(), 180.0), abs=1e-9)
    assert sorted(int(s) for s in src if s >= 0) == [0, 1, 2, 3, 5, 6]
    assert not np.any(np.all(np.isclose(q, p[4]), axis=1))  # the apex is gone


def test_the_cut_corner_area_is_given_back_beside_it():
    """Exact problem: the spike of :func:`_spike` re-sampled at h = 0.5 with ``keep_area``
    (the default): the apex is cut as in the test above, and the two runs beside it (the
    spike's sides) are moved outward by the offset that adds half the cut triangle each, so
    the loop's area is the old one (three Newton steps on an area quadratic in the offset:
    1e-12 relative), the chamfer points lie within ``deviation`` of the old sides, and the
    rectangle's corners are untouched."""
    from fem.resample import resample_loop

    p = _spike()
    q, src, rep = resample_loop(p, np.zeros(len(p), bool), lambda x, y: 0.5)
    assert rep.cut == 1
    assert rep.area_new == pytest.approx(rep.area_old, rel=1e-12)
    assert 0.0 < rep.deviation < 0.5
    for k in (0, 1, 2, 6):
        assert q[src == k] == pytest.approx(p[k:k + 1], abs=1e-15)


def test_fixed_vertices_are_kept_and_a_long_facet_between_them_refined():
    """Exact problem: the spike polygon with the apex and the bottom corners fixed (as a
    contact node is): the apex is not cut although sharp (area unchanged to round-off), and
    the bottom facet (0, 0)–(4, 0) between the two fixed corners, 8 sizes long, is refined:
    src 0, then 7 new points at x = 0.5, 1, …, 3.5 on y = 0, then src 1."""
    from fem.resample import resample_loop

    p = _spike()
    fixed = np.zeros(len(p), bool)
    fixed[[0, 1, 4]] = True
    q, src, rep = resample_loop(p, fixed, lambda x, y: 0.5)
    assert rep.cut == 0
    assert rep.area_new == pytest.approx(rep.area_old, rel=1e-13)
    i = int(np.flatnonzero(src == 0)[0])
    assert src[(i + 8) % len(src)] == 1
    mid = q[[(i + k) % len(q) for k in range(1, 8)]]
    assert mid == pytest.approx(np.column_stack([0.5 * np.arange(1, 8), np.zeros(7)]),
                                abs=1e-14)
    assert 4 in src


def test_resampled_remesh_keeps_tags_and_area_of_a_block():
    """Exact problem: the 8×8 block of 1 mm (interior nodes moved by up to 0.3 spacing), its
    bottom (y = 0) nodes tagged 11, remeshed with its boundary re-sampled at 0.09 mm: the
    block is a rectangle, so every new boundary point lies on its sides and the new mesh's
    area is 1 mm² to round-off; the tagged stretch (the bottom) is re-sampled like the
    rest, its two ends (where the tag starts and stops) kept: round(1 mm / 0.09 mm) = 11
    facets on each side, 44 in all (even, so blossom recombines all quads without the split
    fallback), and the new mesh's facets tagged 11 are exactly the bottom's 11, their 12
    nodes at x = k/11 mm on y = 0; the stats give area change 0 and deviation 0."""
    from fem import remesh as R
    from tests.fem.test_remesh import _block, _facet_nodes

    m, bottom = _block()
    stats = {}
    b = R.remesh(m.x, m.cells, m.sign0, {1: np.arange(m.nc)}, lambda x, y: 0.09 * H,
                 {11: bottom}, resample={1: np.zeros(m.x.shape[0], bool)}, stats=stats)
    xn = b.mesh.geometry.x
    cn = np.asarray(b.mesh.geometry.dofmaps[0])
    assert R.scaled_jacobian(xn, cn, np.ones(len(cn))).min() > 0.0
    p = xn[cn, :2]
    area = 0.5 * np.abs((p[:, 1, 0] - p[:, 2, 0]) * (p[:, 3, 1] - p[:, 0, 1])
                        - (p[:, 3, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 2, 1]))
    assert area.sum() == pytest.approx(H * H, rel=1e-12)
    tagged = xn[np.unique(np.asarray(_facet_nodes(b, 11))), :2]
    assert len(tagged) == 12
    assert np.sort(tagged[:, 0]) == pytest.approx(np.arange(12) / 11 * H, abs=1e-15 * H)
    assert tagged[:, 1] == pytest.approx(np.zeros(12), abs=1e-15 * H)
    (rep,) = stats["loops"][1]
    assert rep.n_new == 44
    assert stats["area_change"][1] == pytest.approx(0.0, abs=1e-12 * H * H)
    assert stats["deviation"] == pytest.approx(0.0, abs=1e-15 * H)


def test_transfer_padding_takes_points_just_outside_and_still_refuses_far_ones():
    """Exact problem: the old mesh the 7×5 perturbed block [0, 1 mm]², the new one the
    structured block [−δ, 1 mm] × [0, 1 mm + δ] (δ = 0.01 mm: new nodes up to δ outside the
    old mesh). With padding 2δ the linear nodal field u = (x + 2y, 3x − y) and the constant
    point field transfer exactly (the nearest old cell's bilinear map extrapolated is exact
    for them); with the default padding (1e-10 m) the transfer raises."""
    from fem.mesh import block_mesh
    from fem.transfer import transfer

    old = block_mesh(7, 5, H, H, perturb=0.3, seed=1)
    dl = 0.01 * H
    new = block_mesh(6, 6, H + dl, H + dl, origin=(-dl, 0.0))
    xo = old.geometry.x
    nodal = np.column_stack([xo[:, 0] + 2 * xo[:, 1], 3 * xo[:, 0] - xo[:, 1]])
    nco = old.topology.index_map(2).size_local
    pts = np.full((nco, 4, 1), 7.0)
    n1, p1 = transfer(old, np.arange(nco), new, nodal, pts, padding=2 * dl)
    xn = new.geometry.x
    assert n1[:, 0] == pytest.approx(xn[:, 0] + 2 * xn[:, 1], abs=1e-12 * H)
    assert n1[:, 1] == pytest.approx(3 * xn[:, 0] - xn[:, 1], abs=1e-12 * H)
    assert p1 == pytest.approx(7.0, rel=1e-12)
    with pytest.raises(RuntimeError, match="outside the old cells"):
        transfer(old, np.arange(nco), new, nodal, pts)


def test_crowded_soft_vertices_are_thinned():
    """Exact problem: the unit square with 101 vertices on its bottom side (spacing 0.01, a
    compressed contact face), all of them given as ``soft`` fixed vertices, re-sampled to
    h = 0.1 with ``thin`` = 0.55: walking the loop from the corner (0, 0), a soft vertex is
    kept only 0.055 or more after the last kept one, so the bottom keeps x = 0.06,
    0.12, ..., 0.96 (16 vertices; each kept one is an old vertex: src ≥ 0) and the last
    run, 0.96 → 1, is one facet; the area stays 1."""
    from fem.resample import resample_loop

    bottom = [[x, 0.0] for x in np.linspace(0.0, 1.0, 101)]
    right = [[1.0, y] for y in np.linspace(0.1, 0.9, 9)]
    left = [[0.0, y] for y in np.linspace(0.9, 0.1, 9)]
    p = np.array([*bottom, *right, [1, 1], [0, 1], *left], float)
    soft = np.zeros(len(p), bool)
    soft[1:100] = True
    q, src, rep = resample_loop(p, soft, lambda x, y: 0.1, soft=soft, thin=0.55)
    kept_bottom = sorted(p[s, 0] for s in src if 0 < s < 100)
    assert kept_bottom == pytest.approx(0.06 * np.arange(1, 17), abs=1e-12)
    assert rep.area_new == pytest.approx(1.0, abs=1e-14)


def test_a_self_crossing_knot_is_cut_off():
    """Exact problem: the unit square whose bottom side runs (0, 0) → (0.3, 0) → (0.6, 0) →
    (0.6, 0.1) → (0.5, −0.1) → (0.8, 0) → (1, 0): the facet (0.6, 0.1)–(0.5, −0.1) crosses
    (0.3, 0)–(0.6, 0) at X = (0.55, 0), making a knot X → (0.6, 0) → (0.6, 0.1) → X.
    :func:`fem.resample.untangle` drops the knot's two vertices and keeps X: no crossing is
    left, and the area is the square's plus the dip X, (0.5, −0.1), (0.8, 0) below the
    side, ½ · 0.25 · 0.1 = 0.0125, so 1.0125; the other vertices keep their indices.
    :func:`fem.resample.resample_loop` untangles before re-sampling."""
    from fem.resample import crossings, resample_loop, untangle

    p = np.array([[0, 0], [0.3, 0], [0.6, 0], [0.6, 0.1], [0.5, -0.1], [0.8, 0], [1, 0],
                  [1, 1], [0, 1]], float)
    assert len(crossings(p)) == 1
    q, idx = untangle(p)
    assert len(crossings(q)) == 0
    assert len(q) == len(p) - 1
    assert q[idx < 0] == pytest.approx(np.array([[0.55, 0.0]]), abs=1e-15)
    assert sorted(idx[idx >= 0].tolist()) == [0, 1, 4, 5, 6, 7, 8]
    q2 = q[np.r_[1:len(q), 0]]  # any start
    a = 0.5 * np.sum(q2[:, 0] * np.roll(q2[:, 1], -1) - np.roll(q2[:, 0], -1) * q2[:, 1])
    assert a == pytest.approx(1.0125, rel=1e-13)
    r, _, rep = resample_loop(p, np.zeros(len(p), bool), lambda x, y: 0.1)
    assert len(crossings(r)) == 0


def test_tool_resampling_keeps_its_edge_and_respaces_its_faces():
    """Exact problem: a tool-like wedge, counter-clockwise: the triangle A = (0, 0),
    B = (2, 0), C = (0, 2 tan 30°), whose corner B has the interior angle 30° (a sharp tool
    tip), its corner A rounded by a quarter circle of radius r = 0.1 about (r, r) (5 points,
    turning 22.5° at each inner one), its faces carrying the halved facets a split leaves
    (spacing 0.05). With :data:`fem.remesh_scene.TOOL_RESAMPLE` and h = 0.2: no corner is cut
    (B stays although below 50°), every vertex where the boundary turns by ≥ 1° stays (the
    round, B, C), the straight faces are re-spaced (fewer vertices), and the area is the
    old one to round-off (every run is straight)."""
    from fem.remesh_scene import TOOL_RESAMPLE
    from fem.resample import resample_loop, turning_angles

    c, r = 2 * math.tan(math.radians(30.0)), 0.1
    bottom = [[x, 0.0] for x in np.arange(r, 2.0 - 1e-9, 0.05)]
    hyp = [[2.0 * (1 - s), c * s] for s in np.arange(0.0, 1.0 - 1e-9, 0.025)]
    left = [[0.0, y] for y in np.arange(c, r + 1e-9, -0.05)]
    th = np.radians([202.5, 225.0, 247.5])
    arc = [[r + r * math.cos(a), r + r * math.sin(a)] for a in th]
    p = np.array([*bottom, *hyp, *left, [0.0, r], *arc], float)
    turning = np.abs(np.degrees(turning_angles(p))) >= 1.0
    tip = int(np.argmin(np.hypot(*(p - [2.0, 0.0]).T)))
    assert np.degrees(np.pi - turning_angles(p))[tip] == pytest.approx(30.0, abs=1e-9)
    assert turning.sum() == 7  # B, C, and the round's 5 points
    q, src, rep = resample_loop(p, np.zeros(len(p), bool), lambda x, y: 0.2, **TOOL_RESAMPLE)
    assert rep.cut == 0
    assert set(np.flatnonzero(turning).tolist()) <= set(src[src >= 0].tolist())
    assert rep.n_new < rep.n_old
    assert rep.area_new == pytest.approx(rep.area_old, rel=1e-12)
