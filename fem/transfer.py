r"""State transfer between non-matching meshes (issue 11, FE-remesh): ONE routine for every field.

:func:`transfer` moves all nodal fields and all quadrature-point fields of the old mesh onto a
new mesh in two passes of the same dolfinx operation,
``Function.interpolate_nonmatching`` (:func:`dolfinx.fem.create_interpolation_data`: each new
point is located in an old cell, pulled back by Newton's method on the bilinear map, and the
old function evaluated there):

* **nodal fields** (displacement, velocity, acceleration, ... stacked as columns): the old
  P1 (Q1) field evaluated at the new nodes — exact for any field bilinear on each old cell,
  so a linear field and a rigid motion transfer to round-off;
* **quadrature-point fields** (σ's four components, ε̄p, T, the failed flag, the current
  density, ... stacked): L2 projection onto the discontinuous Q1 space of the old mesh with
  the same 2×2 Gauss rule — per cell the bilinear function through the four point values
  (the projection's normal equations ``AᵀWA c = AᵀW f`` with ``A`` the 4×4 tabulation of Q1
  at the Gauss points, invertible, give ``A c = f``: the projection *interpolates* the point
  values) — then evaluated at the new mesh's quadrature points (dolfinx interpolation into the
  new quadrature space). Exact for a field linear (bilinear) in each old cell, so a constant
  stress and a linear ε̄p transfer to round-off. Between cells the projected field jumps,
  and extrapolation to a cell's corners (weights 1.866, −0.5, −0.5, 0.134 of the four point
  values) would overshoot the largest point value of the cell by up to 1.0 × the spread of its
  point values (peak ε̄p, see ``tests/fem/test_transfer.py``). Hence the **limiter**
  (``limit=True``, the default): each transferred point component is clamped to
  ``[min, max]`` of the old Gauss values of the *patch* of the old cell it was evaluated in
  (the cell and every old cell of ``old_cells`` sharing a vertex with it; :func:`_patch_range`).
  The transfer creates no new extremum (a one-point peak of 1 in zeros stays in [0, 1]; the
  failed flag and locus indicators stay in [0, 1]), a constant stays exact, and a linear field
  stays exact wherever its value lies in its patch's range — everywhere in the interior
  (a cell lies inside the hull of its patch's Gauss points); only points near the body's
  boundary, outside the outer row of Gauss points, are clipped. The patch rather than the
  cell alone: clamping to the cell's own four values would also clip a linear field at every
  cell's corners (outside its Gauss square) in the interior, i.e. flatten smooth gradients
  at every transfer; the patch bound stops only values no old point near by holds. Each new
  point finds its host cell through one more component carried by the same evaluation (the
  old cell's index, constant per cell), so the bounds are the exact old values; the index is
  process-local, so the limiter is serial (as FE-remesh is, :mod:`fem.run`).

The source is a submesh of the old mesh restricted to the cells given (one body's live cells),
so no new point takes a value from another body (the tool) or a dead cell. Every pass carries
an extra constant component 1: a new point that found no old cell would read 0 there, and
:func:`transfer` raises instead of returning a silent zero.

After the transfer the caller applies the point-wise rules of the state (:func:`clean_points`):
ε̄p, T ≥ 0; a boolean (the failed flag) is transferred as its indicator 0/1 and is True where the
transferred value is ≥ ½ (the majority of the old points around the new point).

:func:`elastic_energy` gives ``Σ_q e(σ_q) w_q |det J_q|`` (:func:`cutting.laws.elastic_energy_density`)
on either mesh, so the energy change of the transfer can be booked as its own term.
"""

from __future__ import annotations

import numpy as np
from mpi4py import MPI  # noqa: F401  (first: the dolfinx wheel needs libmpi loaded)

# isort: split
import basix
import basix.ufl
import ufl
from dolfinx import fem
from dolfinx import mesh as dmesh

from cutting.laws import M_G, M_LAM, elastic_energy_density

from .forms import QUADRATURE_DEGREE


def _gauss():
    return basix.make_quadrature(basix.CellType.quadrilateral, QUADRATURE_DEGREE)


def _nodal_space(msh, n):
    return fem.functionspace(msh, ("Lagrange", 1, (n,)))


def _point_space(msh, n):
    qe = basix.ufl.quadrature_element(msh.basix_cell(), value_shape=(n,),
                                      degree=QUADRATURE_DEGREE)
    return fem.functionspace(msh, qe)


def _geo_of_dofs(V, msh):
    """Geometry node of each (blocked) dof of the P1 space ``V`` on ``msh``."""
    g = np.asarray(msh.geometry.dofmaps[0])
    d = np.asarray(V.dofmap.list)
    imap = V.dofmap.index_map
    out = np.full(imap.size_local + imap.num_ghosts, -1, dtype=np.int64)
    out[d.ravel()] = g.ravel()
    return out


def _extrapolation():
    """``E`` (4, nq): the Q1 dof values (basix local order) of the bilinear function through
    the values at the 2×2 Gauss points, ``E = A⁻¹`` with ``A[q, k] = N_k(ξ_q)``."""
    pts, _ = _gauss()
    el = basix.create_element(basix.ElementFamily.P, basix.CellType.quadrilateral, 1,
                              basix.LagrangeVariant.gll_warped, discontinuous=True)
    A = el.tabulate(0, pts)[0, :, :, 0]
    return np.linalg.inv(A)


def transfer(old_mesh, old_cells, new_mesh, nodal, points, new_cells=None, *,
             padding: float = 1e-10, limit: bool = True):
    """Nodal and quadrature-point fields of ``old_mesh`` (restricted to ``old_cells``) on
    ``new_mesh`` (restricted to ``new_cells``, default all).

    ``nodal`` (nn_old, k) in old geometry-node numbering; ``points`` (nc_old, nq, m) per old
    cell and Gauss point. Returns ``(nodal_new (nn_new, k), points_new (len(new_cells), nq,
    m))`` in the new mesh's geometry-node numbering (zero on nodes of no cell of
    ``new_cells``) and in the order of ``new_cells``. Raises if a new node or point lies in
    no old cell of ``old_cells`` (the extra component of ones, module doc); a point
    within ``padding`` [m] of an old cell takes the value of the nearest old cell there
    (its bilinear map extrapolated: exact for a linear field), the margin a re-sampled
    boundary needs (:mod:`fem.resample`). ``limit``: clamp the point values to the range of
    the old patch (module doc); False gives the unlimited DG-Q1 evaluation.
    """
    old_cells = np.asarray(old_cells, dtype=np.int32)
    sub, cell_map, _, node_map = dmesh.create_submesh(old_mesh, 2, old_cells)
    sub_cells = np.arange(len(old_cells), dtype=np.int32)
    parent = cell_map.sub_topology_to_topology(sub_cells, False)
    if new_cells is None:
        new_cells = np.arange(new_mesh.topology.index_map(2).size_local
                              + new_mesh.topology.index_map(2).num_ghosts)
    new_cells = np.asarray(new_cells, dtype=np.int32)
    nodal = np.asarray(nodal, dtype=float)
    points = np.asarray(points, dtype=float)

    # nodal pass: P1 (k + 1 components, the last ≡ 1) old → new
    k = nodal.shape[1]
    V0, V1 = _nodal_space(sub, k + 1), _nodal_space(new_mesh, k + 1)
    f0, f1 = fem.Function(V0), fem.Function(V1)
    src = np.hstack([nodal, np.ones((len(nodal), 1))])
    f0.x.array.reshape(-1, k + 1)[:] = src[np.asarray(node_map)[_geo_of_dofs(V0, sub)]]
    _interpolate(f1, f0, new_cells, padding)
    out_nodal = np.zeros((new_mesh.geometry.x.shape[0], k + 1))
    out_nodal[_geo_of_dofs(V1, new_mesh)] = f1.x.array.reshape(-1, k + 1)
    mine = np.unique(np.asarray(new_mesh.geometry.dofmaps[0])[new_cells])

    # point pass: DG Q1 through the Gauss values (L2 projection, module doc) → new points
    # with the limiter one more component, constant per old cell: the cell's index, which the
    # same evaluation hands to each new point from its host cell (rounded: exact integers),
    # so the point is clamped to its host's patch range exactly as computed here
    m = points.shape[2]
    mw = m + 1 + (1 if limit else 0)
    W0 = fem.functionspace(sub, ("DG", 1, (mw,)))
    Q1 = _point_space(new_mesh, mw)
    g0, g1 = fem.Function(W0), fem.Function(Q1)
    pp = points[parent]
    extra = [np.ones(pp.shape[:2] + (1,))]
    if limit:
        extra.append(np.broadcast_to(sub_cells.astype(float)[:, None, None], pp.shape[:2] + (1,)))
    vals = np.concatenate([pp] + extra, axis=2)
    corner = np.einsum("kq,cqj->ckj", _extrapolation(), vals)  # (nsub, 4, mw)
    dofs = np.asarray(W0.dofmap.list)
    g0.x.array.reshape(-1, mw)[dofs.ravel()] = corner.reshape(-1, mw)
    _interpolate(g1, g0, new_cells, padding)
    qdm = np.asarray(Q1.dofmap.list)  # (nc_new, nq) point dofs of each cell
    out_points = g1.x.array.reshape(-1, mw)[qdm[new_cells]]
    if limit:
        if old_mesh.comm.size > 1:  # the host index is a process-local cell number
            raise NotImplementedError("transfer: the limiter is serial (FE-remesh runs serially "
                                      "only, fem.run); pass limit=False under MPI")
        host = np.clip(np.rint(out_points[..., m + 1]), 0, len(sub_cells) - 1).astype(np.int64)
        lo, hi = _patch_range(np.asarray(old_mesh.geometry.dofmaps[0])[parent], pp)
        out_points[..., :m] = np.clip(out_points[..., :m], lo[host], hi[host])
    lost_n = np.abs(out_nodal[mine, -1] - 1.0).max()
    lost_q = np.abs(out_points[..., m] - 1.0).max()
    if not (lost_n < 1e-8 and lost_q < 1e-8):
        raise RuntimeError(f"transfer: new points outside the old cells (ones component off "
                           f"by {max(lost_n, lost_q):.3g})")
    return out_nodal[:, :k], out_points[..., :m]


def _patch_range(cell_nodes, vals):
    """(lo, hi) (nc, m): per cell, the min / max of ``vals`` (nc, nq, m) over the Gauss points
    of the cell and of every cell of the list sharing a node with it (``cell_nodes`` (nc, 4)
    geometry nodes)."""
    cmin, cmax = vals.min(axis=1), vals.max(axis=1)  # (nc, m)
    nodes, inv = np.unique(cell_nodes, return_inverse=True)
    inv = inv.reshape(cell_nodes.shape)
    nmin = np.full((len(nodes), vals.shape[2]), np.inf)
    nmax = np.full((len(nodes), vals.shape[2]), -np.inf)
    for k in range(cell_nodes.shape[1]):
        np.minimum.at(nmin, inv[:, k], cmin)
        np.maximum.at(nmax, inv[:, k], cmax)
    return nmin[inv].min(axis=1), nmax[inv].max(axis=1)


def _interpolate(f_new, f_old, new_cells, padding):
    """The one operation of every pass: dolfinx non-matching interpolation."""
    V_new, V_old = f_new.function_space, f_old.function_space
    data = fem.create_interpolation_data(V_new, V_old, new_cells, padding=padding)
    f_new.interpolate_nonmatching(f_old, new_cells, data, tol=1e-12, maxit=30)
    f_new.x.scatter_forward()


def clean_points(eqps=None, T=None, failed=None):
    """Point-wise rules after a transfer: ε̄p, T ≥ 0 (in place); the failed flag from its
    transferred indicator (≥ ½ → True). Returns the boolean flag (or None)."""
    for a in (eqps, T):
        if a is not None:
            np.maximum(a, 0.0, out=a)
    return None if failed is None else np.asarray(failed) >= 0.5


def point_volumes(msh) -> np.ndarray:
    """``w_q |det J_q|`` (nc, nq) at the 2×2 Gauss points of the quad mesh ``msh``."""
    pts, wts = _gauss()
    expr = fem.Expression(ufl.JacobianDeterminant(msh), pts)
    nc = msh.topology.index_map(2).size_local + msh.topology.index_map(2).num_ghosts
    det = expr.eval(msh, np.arange(nc, dtype=np.int32)).reshape(nc, len(wts))
    return np.abs(det) * wts[None, :]


def elastic_energy(sig, dv, mats, mat_id) -> float:
    """``Σ e(σ) dv`` [J/m] of the stress ``sig`` (nc, nq, 4), point volumes ``dv`` (nc, nq),
    the material table ``mats`` and cell materials ``mat_id``."""
    lam = mats[mat_id, M_LAM][:, None]
    G = mats[mat_id, M_G][:, None]
    e = elastic_energy_density(sig[..., 0], sig[..., 1], sig[..., 2], sig[..., 3], lam, G)
    return float(np.sum(e * dv))
