r"""State transfer between non-matching quad meshes (:mod:`fem.transfer`, :mod:`fem.restart`).

Meshes: the unit block ``[0, 1 mm]²`` as a 7×5 and a 9×11 structured quad mesh, interior nodes
moved randomly by up to 0.3 of the spacing (two different seeds): the two meshes share the
domain and nothing else.
"""

import numpy as np
import pytest

from tests.fem.helpers import al, block_model, platen_compression, smooth_ramp

pytestmark = pytest.mark.fem

H = 1e-3


def _meshes():
    from fem.mesh import block_mesh

    return (block_mesh(7, 5, H, H, perturb=0.3, seed=1),
            block_mesh(9, 11, H, H, perturb=0.3, seed=2))


def _points(msh):
    """Physical coordinates of the 2×2 Gauss points (nc, 4, 2)."""
    import basix
    import ufl
    from dolfinx import fem

    pts, w = basix.make_quadrature(basix.CellType.quadrilateral, 2)
    e = fem.Expression(ufl.SpatialCoordinate(msh), pts)
    nc = msh.topology.index_map(2).size_local
    return e.eval(msh, np.arange(nc, dtype=np.int32)).reshape(nc, len(w), 2)


def _nc(msh):
    return msh.topology.index_map(2).size_local


def _linear_nodal(x):
    """u = (1 + 2000 x − 3000 y, −4 + 5000 y) [µm-scale numbers, O(1)]."""
    return np.c_[1 + 2e3 * x[:, 0] - 3e3 * x[:, 1], -4 + 5e3 * x[:, 1]]


def _point_fields(X):
    """σ constant (−300, 120, −90, 45) MPa, ε̄p = 0.1 + 50 x + 80 y, T = 0.2 (nc, 4, 6)."""
    nc, nq = X.shape[:2]
    out = np.zeros((nc, nq, 6))
    out[..., :4] = np.array([-300e6, 120e6, -90e6, 45e6])
    out[..., 4] = 0.1 + 50.0 * X[..., 0] + 80.0 * X[..., 1]
    out[..., 5] = 0.2
    return out


def test_linear_field_and_constant_stress_transfer_exactly():
    """Exact problem: a linear nodal vector field u(x) (:func:`_linear_nodal`) and, at the
    Gauss points, a constant stress and a linear ε̄p (:func:`_point_fields`) on the 7×5 mesh,
    transferred to the 9×11 mesh: both are in the spaces the transfer interpolates in
    (bilinear per old cell), so the new values equal the fields at the new nodes / points to
    round-off, 1e-12 relative — the nodal field and the constants everywhere; the linear ε̄p
    (with the limiter, :mod:`fem.transfer`) at every new point farther than one old spacing
    (0.2 mm) from the block's boundary, where the value lies inside its old patch's range.
    Nearer the boundary a new point can lie outside the outer row of old Gauss points (0.21
    of an old spacing in), where the linear value is beyond every old value: the limiter
    clips it, so there the check is only that the value stays within the old values' range
    and within the field's change over one old spacing (130 × 0.2e-3) of the exact one. The
    unlimited transfer (``limit=False``) is exact at every point, the boundary included."""
    from fem import transfer as TR

    a, b = _meshes()
    pa = _point_fields(_points(a))
    nodal, pts = TR.transfer(a, np.arange(_nc(a)), b, _linear_nodal(a.geometry.x), pa)
    ref_n = _linear_nodal(b.geometry.x)
    X = _points(b)
    ref_p = _point_fields(X)
    assert np.abs(nodal - ref_n).max() <= 1e-12 * np.abs(ref_n).max()
    inner = (np.minimum(X, H - X) > 0.2 * H).all(axis=2)
    assert inner.sum() > 0.3 * inner.size
    for j in range(6):
        tol = 1e-12 * np.abs(ref_p[..., j]).max()
        assert np.abs(pts[..., j] - ref_p[..., j])[inner].max() <= tol
        if j != 4:
            assert np.abs(pts[..., j] - ref_p[..., j]).max() <= tol
    e = pts[..., 4]
    assert pa[..., 4].min() <= e.min() and e.max() <= pa[..., 4].max()
    assert np.abs(e - ref_p[..., 4]).max() <= 130.0 * 0.2 * H
    _, raw = TR.transfer(a, np.arange(_nc(a)), b, _linear_nodal(a.geometry.x), pa, limit=False)
    assert np.abs(raw - ref_p).max(axis=(0, 1))[4] <= 1e-12 * np.abs(ref_p[..., 4]).max()


def test_limiter_keeps_a_one_point_peak_and_indicators_in_range():
    """Exact problem: on the 7×5 mesh, a field 1 at ONE Gauss point (cell 17, point 0) and 0 at
    every other, and the 0/1 indicators of a random failed flag and locus (seed 4), transferred
    to the 9×11 mesh. The DG-Q1 evaluation alone reaches up to 1.866 (the corner weight) and
    down to −0.5 near that point; with the limiter every new value lies in [0, 1] for every
    field (no new extremum), and a constant 7.5 stays 7.5 exactly. The unlimited transfer is
    checked to overshoot here (max > 1), so the test exercises the clamp."""
    from fem import transfer as TR

    a, b = _meshes()
    rng = np.random.default_rng(4)
    pa = np.zeros((_nc(a), 4, 4))
    pa[17, 0, 0] = 1.0
    pa[..., 1:3] = rng.integers(0, 2, size=(_nc(a), 4, 2))
    pa[..., 3] = 7.5
    nodal = np.zeros((a.geometry.x.shape[0], 1))
    _, lim = TR.transfer(a, np.arange(_nc(a)), b, nodal, pa)
    _, raw = TR.transfer(a, np.arange(_nc(a)), b, nodal, pa, limit=False)
    assert raw[..., 0].max() > 1.0 + 1e-3 or raw[..., 0].min() < -1e-3
    assert raw[..., 1:3].max() > 1.0 + 1e-3 and raw[..., 1:3].min() < -1e-3
    assert lim[..., :3].min() >= 0.0 and lim[..., :3].max() <= 1.0
    assert lim[..., 0].max() > 0.0  # the peak is carried, not erased
    assert np.all(lim[..., 3] == 7.5)


def test_limiter_patch_range_closed_form():
    """Exact problem: three cells in a row, nodes (0,1,5,4), (1,2,6,5), (2,3,7,6); Gauss values
    cell 0: (1, 2, 3, 4), cell 1: (0, 0, 0, 0), cell 2: (−5, 9, 0, 0). Each cell's patch is
    itself and the cells sharing a node: cell 0 ∪ 1 → [0, 4]; cell 1 ∪ 0 ∪ 2 → [−5, 9];
    cell 2 ∪ 1 → [−5, 9]."""
    from fem.transfer import _patch_range

    cells = np.array([[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6]])
    v = np.array([[1, 2, 3, 4], [0, 0, 0, 0], [-5, 9, 0, 0]], dtype=float)[..., None]
    lo, hi = _patch_range(cells, v)
    assert np.array_equal(lo[:, 0], [0.0, -5.0, -5.0])
    assert np.array_equal(hi[:, 0], [4.0, 9.0, 9.0])


def test_rigid_motion_leaves_fields_unchanged():
    """Exact problem: (1) the velocity of a rigid motion, v = (0.3, −0.2) + ω × x with
    ω = 500 rad/s, transfers exactly (to 1e-12: it is linear); (2) turning both meshes by
    37° and shifting them by (2, −1) mm changes no transferred value (to 1e-12 relative):
    the transfer depends only on the relative position of the meshes."""
    from fem import transfer as TR

    a, b = _meshes()
    om = 500.0
    rigid = lambda x: np.c_[0.3 - om * x[:, 1], -0.2 + om * x[:, 0]]  # noqa: E731
    fields = _point_fields(_points(a))
    values = rigid(a.geometry.x)  # nodal values, carried by the nodes when the meshes move
    n1, p1 = TR.transfer(a, np.arange(_nc(a)), b, values, fields)
    assert np.abs(n1 - rigid(b.geometry.x)).max() <= 1e-12 * np.abs(n1).max()
    c, s = np.cos(np.radians(37.0)), np.sin(np.radians(37.0))
    for msh in (a, b):
        x = msh.geometry.x.copy()
        msh.geometry.x[:, 0] = c * x[:, 0] - s * x[:, 1] + 2e-3
        msh.geometry.x[:, 1] = s * x[:, 0] + c * x[:, 1] - 1e-3
    n2, p2 = TR.transfer(a, np.arange(_nc(a)), b, values, fields)
    assert np.abs(n2 - n1).max() <= 1e-12 * np.abs(n1).max()
    for j in range(6):
        assert np.abs(p2[..., j] - p1[..., j]).max() <= 1e-12 * np.abs(p1[..., j]).max()


def test_points_outside_the_old_mesh_are_refused():
    """A new mesh larger than the old one ([0, 1.1 mm]²): its outer nodes lie in no old
    cell; the transfer raises rather than giving them a silent zero."""
    from fem import transfer as TR
    from fem.mesh import block_mesh

    a, _ = _meshes()
    big = block_mesh(6, 6, 1.1 * H, 1.1 * H)
    with pytest.raises(RuntimeError, match="outside the old cells"):
        TR.transfer(a, np.arange(_nc(a)), big, _linear_nodal(a.geometry.x),
                    _point_fields(_points(a)))


def compressed_block(n, strain=0.02):
    """Al 6061-T6 (the project's J2 law with hardening), 1 mm block on an n×n quad mesh with
    interior nodes moved by up to 0.2 of the spacing; bottom stuck, top pressed down by a
    frictionless platen (v_y prescribed, smooth ramp) to ``strain`` ≈ 2 % compression: the
    whole block is plastic, with ε̄p peaking at the stuck corners. (model, material, top,
    bottom nodes)."""
    mat = al()
    m = block_model(n, n, H, H, mat, perturb=0.2, seed=3)
    bottom, top, V0 = platen_compression(m, mat, H)
    t_end = strain * H / V0 / 0.85
    while m.time < t_end:
        m.v_bc[top, 1] = -V0 * smooth_ramp(m.time, 0.3 * t_end)
        assert m.step()
    return m, mat, top, bottom


BOTTOM_TAG, TOP_TAG = 11, 12


def remesh_block(m, mat, top, bottom, n):
    """Remesh the compressed block (its current polygon kept, size 0.9/n mm, top and bottom
    facets tagged) and restart it there with the transferred state and the same platen BCs.
    (new model, new top nodes, report)."""
    from cutting.laws import material_row
    from fem import remesh as R
    from fem import restart as RS

    b = R.remesh(m.x, m.cells, m.sign0, {1: np.arange(m.nc)}, lambda x, y: 0.9 * H / n,
                 {BOTTOM_TAG: bottom, TOP_TAG: top})
    vy = float(m.v_bc[top, 1].mean())
    tops = {}

    def setup(new, bundle):
        bt = new.nodes_of_facets(bundle.facet_tags.find(BOTTOM_TAG))
        tp = new.nodes_of_facets(bundle.facet_tags.find(TOP_TAG))
        new.prescribe(bt, (0, 1), (0.0, 0.0))
        new.prescribe(tp, (1,), (vy,))
        new.driven = [tp, bt]
        tops["top"] = tp

    new, _, rep = RS.restart(m, b, [material_row(mat, plastic=True)], setup=setup)
    return new, tops["top"], rep


def stress_variation(m):
    """η = Σ |σ_q − σ̄_e| dv / Σ |σ_q| dv: the variation of the stress within the cells (σ̄_e
    the cell mean of the four points, |·| the Euclidean norm of the four components)."""
    from fem import transfer as TR

    dv = TR.point_volumes(m.mesh)
    dev = np.linalg.norm(m.sig - m.sig.mean(axis=1, keepdims=True), axis=2)
    return float((dev * dv).sum() / (np.linalg.norm(m.sig, axis=2) * dv).sum())


@pytest.fixture(scope="module")
def plastic_transfers():
    """The transfer of the compressed block at n = 8 and 16: the relative changes of stored
    (elastic + kinetic) energy, of the top resultant force (the internal force at the platen
    nodes, after the restart's Δt = 0 stress update) and of the peak ε̄p, the mass change, the
    stress variation η and the rigorous peak bound (see the test)."""
    out = {}
    for n in (8, 16):
        m, mat, top, bottom = compressed_block(n)
        eq = m.eqps
        bound = float((eq.max(axis=1) + (eq.max(axis=1) - eq.min(axis=1))).max())
        eta = stress_variation(m)
        new, new_top, rep = remesh_block(m, mat, top, bottom, n)
        F0, F1 = m.f_int[top, 1].sum(), new.f_int[new_top, 1].sum()
        out[n] = {"energy": -rep.energy_lost / (rep.elastic_old + rep.kinetic_old),
                  "force": float(F1 / F0 - 1.0),
                  "eqps": rep.eqps_max_new / rep.eqps_max_old - 1.0, "mass": rep.mass_change,
                  "peak": rep.eqps_max_new, "bound": bound, "eta": eta, "wall_s": rep.wall_s,
                  "cells": (rep.cells_old, rep.cells_new)}
        print(n, out[n])
    return out


def test_plastic_block_transfer_changes_are_reported_and_bounded(plastic_transfers):
    """Exact problem: one remesh + transfer of :func:`compressed_block` (2 % compression,
    J2 with hardening, fully plastic) at n = 8 and n = 16 (new size 0.9 × the old spacing).

    Bounds and why:

    - peak ε̄p: every new point lies in an old cell, where the transferred field is the
      bilinear function through the four Gauss values; its maximum over the cell is a corner
      value, ``Σ c_k f_k`` with the 2-D extrapolation weights (1.866, −0.5, −0.5, 0.134), so
      it exceeds the cell's largest point value by at most 1.0 × the cell's spread: new peak
      ≤ max over cells of (max + spread) — rigorous, checked; with the limiter (default) no
      new value exceeds the old patch's largest, so the new peak ≤ the old peak, checked;
    - stored energy and the platen resultant: the transfer is exact for a stress linear in
      each old cell, so its error is of the order of the stress's departure from that, at
      most its variation within the cells, η (:func:`stress_variation`; O(h): 2.7 % at
      n = 8, 1.4 % at 16, 0.86 % at 32). Asserted: both relative changes ≤ 0.2 η (twice the
      worst seen over two gmsh smoothing settings, 0.09 η), and η shrinks with the mesh
      (η₁₆ < 0.6 η₈). Measured (two gmsh smoothing settings, n = 8/16/32):
      energy 4e-4–2.4e-3 / 2e-4–5e-4 / 0.6e-4–2e-4, force 1e-4–2.7e-4 / 1.3e-4–2.2e-4 /
      0.3e-5–3.5e-5 — a tenth of η or less, but not monotone between two single meshes:
      the error depends on where the new points fall in the old cells;
    - mass (the exact overlaps of new and old cells, :mod:`fem.remap`, before the per-body
      correction of :mod:`fem.restart`; the boundary is kept, so the new cells cover the old
      exactly): round-off, below 1e-12 relative (the interpolated density it replaced missed
      by up to 1e-5 here).
    """
    r = plastic_transfers
    for n in (8, 16):
        assert r[n]["peak"] <= r[n]["bound"]
        assert r[n]["eqps"] <= 1e-12  # the limiter: the new peak ≤ the old peak
        assert abs(r[n]["energy"]) <= 0.2 * r[n]["eta"]
        assert abs(r[n]["force"]) <= 0.2 * r[n]["eta"]
        assert abs(r[n]["mass"]) < 1e-12
    assert r[16]["eta"] < 0.6 * r[8]["eta"]
