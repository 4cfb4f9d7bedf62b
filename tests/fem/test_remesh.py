r"""Remeshing (:mod:`fem.remesh`): quality measure, boundary polygon, tags, element, scene bodies."""

import math

import numpy as np
import pytest

from tests.fem.helpers import al, block_model, limit_load_ratio, platen_compression

pytestmark = pytest.mark.fem

H = 1e-3
SY = 300e6


def test_scaled_jacobian_of_known_quads():
    """Exact values: the unit square → 1; a parallelogram with a 60° angle → sin 60°; a
    square with one corner pushed through the opposite diagonal (a dart) → negative at that
    corner. Corners in dolfinx order (0,0), (1,0), (0,1), (1,1)."""
    from fem.remesh import scaled_jacobian

    sq = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
    c = math.cos(math.pi / 3)
    par = np.array([[0, 0, 0], [1, 0, 0], [c, math.sin(math.pi / 3), 0],
                    [1 + c, math.sin(math.pi / 3), 0]], float)
    dart = sq.copy()
    dart[3, :2] = (0.2, 0.2)
    x = np.vstack([sq, par, dart])
    cells = np.arange(12).reshape(3, 4)
    s = scaled_jacobian(x, cells, np.ones(3))
    assert s[0] == pytest.approx(1.0, abs=1e-15)
    assert s[1] == pytest.approx(math.sin(math.pi / 3), abs=1e-15)
    assert s[2] < 0.0


def _block():
    """The 8×8 block with interior nodes moved by up to 0.3 of the spacing, its bottom
    (y = 0) nodes."""
    m = block_model(8, 8, H, H, al(), perturb=0.3, seed=5)
    bottom = m.nodes_where(lambda x, y: np.abs(y) < 1e-12)
    return m, bottom


def _distort(m):
    """A smooth non-affine motion of every node, x += 0.1 mm · (sin πy/H · y/H, sin πx/H ·
    x/H): the boundary becomes a curved polygon."""
    x, y = m.x[:, 0].copy(), m.x[:, 1].copy()
    m.x[:, 0] += 0.1 * H * np.sin(np.pi * y / H) * y / H
    m.x[:, 1] += 0.1 * H * np.sin(np.pi * x / H) * x / H


def test_remeshed_boundary_is_the_old_polygon_and_tags_follow():
    """Exact problem: the block of :func:`_block` moved by :func:`_distort` (a curved
    boundary), remeshed at 0.09 mm with its bottom facets tagged 11. Every old boundary node
    is a node of the new mesh (to 1e-15 H: the nodes are kept), so the new boundary is the
    old polygon: the new cells' total area equals the polygon's shoelace area to round-off
    (1e-12 relative: n ≈ 100 area terms of 1e-16 relative error each); the new facets
    tagged 11 have exactly the old bottom nodes; all cells are quads of positive scaled
    Jacobian."""
    from fem import remesh as R

    m, bottom = _block()
    _distort(m)
    (loop,) = R.boundary_loops(m.x, m.cells, m.sign0)
    area = R.polygon_area(m.x[loop, :2])
    assert area > 0.0  # counter-clockwise
    b = R.remesh(m.x, m.cells, m.sign0, {1: np.arange(m.nc)}, lambda x, y: 0.09 * H,
                 {11: bottom})
    xn = b.mesh.geometry.x
    cn = np.asarray(b.mesh.geometry.dofmaps[0])
    d = np.linalg.norm(xn[None, :, :2] - m.x[loop, None, :2], axis=2).min(axis=1)
    assert d.max() <= 1e-15 * H
    q = R.scaled_jacobian(xn, cn, np.ones(len(cn)))
    assert q.min() > 0.0
    p = xn[cn, :2]
    cell_area = 0.5 * np.abs((p[:, 1, 0] - p[:, 2, 0]) * (p[:, 3, 1] - p[:, 0, 1])
                             - (p[:, 3, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 2, 1]))
    assert cell_area.sum() == pytest.approx(area, rel=1e-12)
    tagged = np.unique(np.asarray(_facet_nodes(b, 11)))
    old = m.x[bottom, :2]
    new = xn[tagged, :2]
    assert len(new) == len(old)
    assert np.linalg.norm(new[:, None] - old[None], axis=2).min(axis=1).max() <= 1e-15 * H


def _facet_nodes(b, tag):
    from dolfinx import mesh as dmesh

    b.mesh.topology.create_connectivity(1, 2)
    return dmesh.entities_to_geometry(b.mesh, 1, b.facet_tags.find(tag))


def _compression_on(msh, bbar, strain=0.015):
    """The locking test of ``tests/fem/test_plastic_contact.py`` (perfectly plastic,
    ν = 0.49, plane strain, bottom stuck, top pressed by a frictionless platen) on the mesh
    ``msh``: mean top pressure over the last 20 % divided by 2σ_y/√3."""
    from cutting.laws import material_row
    from fem.model import ExplicitModel

    mat = al(yield_stress=SY, hardening_coefficient=0.0, luders_strain=0.0, poisson_ratio=0.49,
             critical_tearing=None)
    nc = msh.topology.index_map(2).size_local
    m = ExplicitModel(msh, np.zeros(nc, dtype=np.int64), [material_row(mat, plastic=True)],
                      {"plasticity": {}}, cfl=0.5, bbar=bbar)
    bottom, top, V0 = platen_compression(m, mat, H)
    t_end = strain * H / V0 / 0.85
    return limit_load_ratio(m, top, V0, t_end, SY), m


def test_locking_test_passes_on_a_remeshed_mesh():
    """The project's locking test (``test_plane_strain_limit_load_without_locking``: exact
    limit load P = 2σ_y/√3 × width) on the unstructured all-quad mesh that
    :func:`fem.remesh.remesh` makes of the 8×8 block at 0.12 mm: the B-bar Q1 element that
    the remesher keeps is within 3 % of the limit load; the same mesh with full volumetric
    integration locks (> 1.10), so the test can tell on this mesh too."""
    from fem import remesh as R

    m, _ = _block()
    b = R.remesh(m.x, m.cells, m.sign0, {1: np.arange(m.nc)}, lambda x, y: 0.12 * H)
    ratio, mb = _compression_on(b.mesh, True)
    assert ratio == pytest.approx(1.0, abs=0.03)
    assert mb.eqps.max() > 0.005
    b2 = R.remesh(m.x, m.cells, m.sign0, {1: np.arange(m.nc)}, lambda x, y: 0.12 * H)
    locked, _ = _compression_on(b2.mesh, False)
    assert locked > 1.10


def test_baseline_scene_bodies_remesh_with_their_tags():
    """The baseline scene (4 cells across t0, elastic tool) as built by :func:`fem.run.build`:
    both bodies remeshed at the scene's size field (:func:`fem.remesh.size_field`), the
    driven nodes (bottom + upstream) and the tool clamp carried as facet tags. Each body's
    area is kept to round-off (1e-12 relative), all cells are quads, the workpiece cells
    near the cut line have the fine spacing (median edge within 35 % of t0/4 — an
    unstructured mesh at a target size), and the carried node sets are the old ones."""
    from cutting import scene as sc
    from fem import mesh as fmesh
    from fem import remesh as R
    from fem.run import build

    scene = sc.load("baseline", ["resolution.cells_across_t0=4"])
    model, info = build(scene)
    body = info["body"]
    bodies = {fmesh.WORKPIECE: np.flatnonzero(body == fmesh.WORKPIECE),
              fmesh.TOOL: np.flatnonzero(body == fmesh.TOOL)}
    tags = {fmesh.BOTTOM: info["driven"], fmesh.CLAMP: info["clamp"]}
    b = R.remesh(model.x, model.cells, model.sign0, bodies, R.size_field(scene), tags)
    xn = b.mesh.geometry.x
    cn = np.asarray(b.mesh.geometry.dofmaps[0])
    for tag, sel in bodies.items():
        (loop, *holes) = R.boundary_loops(model.x, model.cells[sel], model.sign0[sel])
        assert not holes
        new = b.cell_tags.indices[b.cell_tags.values == tag]
        p = xn[cn[new], :2]
        a = 0.5 * np.abs((p[:, 1, 0] - p[:, 2, 0]) * (p[:, 3, 1] - p[:, 0, 1])
                         - (p[:, 3, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 2, 1]))
        assert a.sum() == pytest.approx(R.polygon_area(model.x[loop, :2]), rel=1e-12)
    for tag, nodes in tags.items():
        new = xn[np.unique(np.asarray(_facet_nodes(b, tag))), :2]
        old = model.x[nodes, :2]
        assert len(new) == len(old)
        assert np.linalg.norm(new[:, None] - old[None], axis=2).min(axis=1).max() < 1e-15
    work = b.cell_tags.indices[b.cell_tags.values == fmesh.WORKPIECE]
    cy = xn[cn[work], 1].mean(axis=1)
    near = work[np.abs(cy) < 0.5 * scene.t0]
    edge = np.linalg.norm(xn[cn[near, 1], :2] - xn[cn[near, 0], :2], axis=1)
    assert np.median(edge) == pytest.approx(scene.fine_spacing, rel=0.35)


def test_trigger_rule():
    """:func:`fem.remesh.needs_remesh`: the undistorted 4×4 block (quality 1) is not due at
    threshold 0.2, is due at threshold 1.01 (quality below it), and with ``every=10`` is due
    at step 10 and 20, not at 0 or 15; the quality returned is the minimum scaled Jacobian."""
    from fem import remesh as R

    m = block_model(4, 4, H, H, al())
    assert R.needs_remesh(m) == (False, pytest.approx(1.0, abs=1e-12))
    assert R.needs_remesh(m, threshold=1.01)[0]
    for step, due in ((0, False), (10, True), (15, False), (20, True)):
        m.step_count = step
        assert R.needs_remesh(m, every=10)[0] is due


def test_compiled_minimum_equals_the_numpy_formula_over_live_cells():
    """Problem: a 12 × 8 block with interior nodes moved by up to 30 % of the spacing, five
    cells marked dead. :func:`fem.remesh.min_scaled_jacobian` (compiled, asked before every
    step of a remeshing run) equals the minimum over the live cells of the scaled Jacobian
    written out in numpy — per corner ``s0 · det[e1, e2] / (|e1| |e2|)`` with the edges to the
    corner's two neighbours — to round-off (1e-14), and ``scaled_jacobian`` per cell too."""
    from fem import remesh as R

    m = block_model(12, 8, H, H, al(), perturb=0.3, seed=7)
    m.alive[[3, 17, 40, 41, 90]] = False
    p = m.x[m.cells, :2]
    ref = np.full(m.nc, np.inf)
    for a, b, c in R._NEIGHBOURS:
        e1, e2 = p[:, b] - p[:, a], p[:, c] - p[:, a]
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        n = np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1)
        ref = np.minimum(ref, m.sign0 * det / n)
    np.testing.assert_allclose(R.scaled_jacobian(m.x, m.cells, m.sign0), ref, rtol=0, atol=1e-14)
    got = R.min_scaled_jacobian(m.x, m.cells, m.alive, m.sign0)
    assert abs(got - ref[m.alive].min()) <= 1e-14
    assert 0.0 < got < 0.99  # distorted, not inverted
    assert R.needs_remesh(m, threshold=1.0) == (True, got)
