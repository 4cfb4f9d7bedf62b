r"""What made the baseline at 9 cells across t0 end ``distorted`` at 81 % of travel (issue 11,
FE-remesh), each fixed and tested here against a closed form: a small void pocket between
the workpiece and the tool closed by its chord (:func:`fem.resample.pockets`), two cut-off
corners whose chamfers meet (the loop used to be walked twice), and the tool's mesh kept as
it is through a remesh (:mod:`fem.remesh_keep`)."""

import math

import numpy as np
import pytest

pytestmark = pytest.mark.fem


def _square_with_a_dent(depth=0.05, tip=None):
    """The unit square counter-clockwise (material inside), its bottom side with a
    triangular dent into the material between (0.4, 0) and (0.5, 0), apex (0.45, ``depth``)
    (a pocket of the outside: the void between the chip and the rake face). Returns the
    points and the soft (contact) flags: the dent's two ends."""
    p = np.array([[0, 0], [0.4, 0], [0.45, depth], [0.5, 0], [1, 0], [1, 1], [0, 1]], float)
    soft = np.zeros(len(p), bool)
    soft[[1, 3]] = True
    return p, soft


def test_a_pocket_between_two_contact_nodes_is_closed_and_its_area_taken_beside_it():
    """Exact problem: the square of :func:`_square_with_a_dent` (depth 0.05, so its area is
    1 − ½ · 0.1 · 0.05 = 0.9975) re-sampled at h = 0.1 with the dent's ends soft-fixed. The
    chord (0.4, 0)–(0.5, 0) is 1 h long and the apex ½ h deep: the pocket is closed (one
    pocket, no point within 1e-9 of the apex, the two contact nodes consecutive), and the
    runs beside it give back its area 0.0025, so the loop's area stays 0.9975 (to the
    Newton steps' round-off, 1e-12). A bump (the apex at y = −0.05: material, not a void)
    is not closed, nor is the pocket with ``pocket=0``, nor with a point of the tool
    (``outside``) inside it (the workpiece wrapped around the tool's tip)."""
    from fem.resample import polygon_area, resample_loop

    p, soft = _square_with_a_dent()
    assert polygon_area(p) == pytest.approx(0.9975, abs=1e-15)
    q, src, rep = resample_loop(p, soft, lambda x, y: 0.1, soft=soft)
    assert rep.pockets == 1
    assert np.hypot(*(q - [0.45, 0.05]).T).min() > 1e-9
    i, j = (int(np.flatnonzero(src == k)[0]) for k in (1, 3))
    assert j == (i + 1) % len(q)
    assert rep.area_new == pytest.approx(0.9975, abs=1e-12)
    bump, _ = _square_with_a_dent(depth=-0.05)
    assert resample_loop(bump, soft, lambda x, y: 0.1, soft=soft)[2].pockets == 0
    assert resample_loop(p, soft, lambda x, y: 0.1, soft=soft, pocket=0.0)[2].pockets == 0
    r = resample_loop(p, soft, lambda x, y: 0.1, soft=soft, outside=np.array([[0.45, 0.02]]))
    assert r[2].pockets == 0
    assert np.hypot(*(r[0] - [0.45, 0.05]).T).min() < 1e-12


def test_a_pocket_longer_or_deeper_than_the_bounds_stays():
    """The dent of :func:`_square_with_a_dent` at h = 0.05: its chord 0.1 is 2 h (> 1 h) —
    not closed; at h = 0.1 with depth 0.06 (> ½ h) — not closed."""
    from fem.resample import resample_loop

    p, soft = _square_with_a_dent()
    assert resample_loop(p, soft, lambda x, y: 0.05, soft=soft)[2].pockets == 0
    p, soft = _square_with_a_dent(depth=0.06)
    assert resample_loop(p, soft, lambda x, y: 0.1, soft=soft)[2].pockets == 0


def test_two_cut_corners_whose_chamfers_meet_share_their_point():
    """Exact problem: the triangle A (0, 0), B (2, 0), C (1, tan 10°) counter-clockwise,
    angles 10°, 10°, 160° (C turns 20°: no feature), re-sampled at h = 5 with nothing fixed.
    A and B are sharp (< 50°) and each chamfer reaches half the arc AB = 1, so both end at
    M = (1, 0); the chamfer points 1 from A along CA and 1 from B along BC are
    (cos 10°, sin 10°) and (2 − cos 10°, sin 10°). Without even count and area keeping the
    loop is exactly those three points (C's run is one chord), area
    ½ · (2 − 2 cos 10°) · sin 10°; with them it has four points, the original area
    ½ · 2 · tan 10° to 1e-12, and does not cross itself (before the fix the two breaks at M
    made a run around the whole loop: twice the points, 53 self-crossings in the 9-across
    baseline's loop)."""
    from fem.resample import crossings, polygon_area, resample_loop

    t = math.radians(10.0)
    p = np.array([[0, 0], [2, 0], [1, math.tan(t)]])
    q, _, rep = resample_loop(p, np.zeros(3, bool), lambda x, y: 5.0, even=False,
                              keep_area=False)
    want = np.array([[math.cos(t), math.sin(t)], [1, 0], [2 - math.cos(t), math.sin(t)]])
    assert rep.cut == 2 and len(q) == 3
    assert np.hypot(*(q[:, None] - want[None]).transpose(2, 0, 1)).min(axis=1).max() < 1e-12
    assert polygon_area(q) == pytest.approx(0.5 * (2 - 2 * math.cos(t)) * math.sin(t),
                                            rel=1e-12)
    q, _, rep = resample_loop(p, np.zeros(3, bool), lambda x, y: 5.0)
    assert len(q) == 4 and not len(crossings(q))
    assert rep.area_new == pytest.approx(math.tan(t), rel=1e-12)


def test_the_tool_keeps_its_mesh_through_a_remesh():
    """The baseline scene at 4 cells across t0 as built by :func:`fem.run.build`, both
    bodies given to :func:`fem.remesh.remesh` with ``keep={TOOL}``: the new tool cells are
    the old ones — as many, each new cell's four corners the four corners of one old tool
    cell (to 1e-15 m) — and the clamp's facet tag holds the old clamp nodes; the workpiece
    is meshed again (all quads, its area the old polygon's to 1e-12, re-sampling off)."""
    from cutting import scene as sc
    from fem import mesh as fmesh
    from fem import remesh as R
    from fem.run import build

    scene = sc.load("baseline", ["resolution.cells_across_t0=4"])
    m, info = build(scene)
    body = info["body"]
    bodies = {b: np.flatnonzero(body == b) for b in (fmesh.WORKPIECE, fmesh.TOOL)}
    tags = {fmesh.BOTTOM: info["driven"], fmesh.CLAMP: info["clamp"]}
    b = R.remesh(m.x, m.cells, m.sign0, bodies, R.size_field(scene), tags,
                 keep={fmesh.TOOL})
    xn, cn = b.mesh.geometry.x, np.asarray(b.mesh.geometry.dofmaps[0])
    new_tool = b.cell_tags.indices[b.cell_tags.values == fmesh.TOOL]

    def corner_sets(c):  # each cell's four corners sorted, the cells sorted: (n, 8)
        c = np.asarray(c)[:, :, :2]
        c = np.take_along_axis(c, np.lexsort((c[:, :, 1], c[:, :, 0]))[:, :, None], axis=1)
        c = c.reshape(len(c), 8)
        return c[np.lexsort(c.T[::-1])]

    old = corner_sets(m.x[m.cells[bodies[fmesh.TOOL]]])
    new = corner_sets(xn[cn[new_tool]])
    assert new.shape == old.shape
    assert np.abs(new - old).max() < 1e-15
    nodes = np.unique(_facet_nodes(b, fmesh.CLAMP))
    assert len(nodes) == len(info["clamp"])
    dist = np.linalg.norm(xn[nodes, None, :2] - m.x[None, info["clamp"], :2], axis=2)
    assert dist.min(axis=1).max() < 1e-15
    work = b.cell_tags.indices[b.cell_tags.values == fmesh.WORKPIECE]
    (loop,) = R.boundary_loops(m.x, m.cells[bodies[fmesh.WORKPIECE]],
                               m.sign0[bodies[fmesh.WORKPIECE]])
    pw = xn[cn[work], :2]
    a = 0.5 * np.abs((pw[:, 1, 0] - pw[:, 2, 0]) * (pw[:, 3, 1] - pw[:, 0, 1])
                     - (pw[:, 3, 0] - pw[:, 0, 0]) * (pw[:, 1, 1] - pw[:, 2, 1]))
    assert a.sum() == pytest.approx(R.polygon_area(m.x[loop, :2]), rel=1e-12)


def _facet_nodes(b, tag):
    from dolfinx import mesh as dmesh

    b.mesh.topology.create_connectivity(1, 2)
    return dmesh.entities_to_geometry(b.mesh, 1, b.facet_tags.find(tag))
