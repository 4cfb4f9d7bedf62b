r"""The MPI layer of the FE model (``mpiexec -n R cutbench run SCENE --method fem``).

The mesh is partitioned by dolfinx (``dolfinx.io.gmsh.model_to_mesh``, rank 0 meshes, no ghost
cells): every rank steps its own cells; the nodes on a partition interface are held by every
rank that has a cell there (one owner, the others a ghost copy). Each step keeps the copies
equal, so that every rank moves them as the owner does:

- the nodal force of the cells (:meth:`fem.forms.ForceForms.complete`) and the lumped mass
  (:func:`complete_mass`) are summed over the ranks (``scatter_reverse``) and the totals sent
  back to the copies (``scatter_forward``); a copy then takes the same central-difference step
  as its owner, bit for bit;
- contact (:func:`contact_forces`): rigid tool — each node against the signed distance, on
  every copy alike (the friction state too); elastic tool — the tool's boundary loop and the
  workpiece's live boundary facets are global (:class:`Exchange`, in global node numbers), their
  nodes' positions and velocities gathered to every rank each step (rows of their own arrays:
  :func:`fem.contact.contact_loop` takes the loop's nodes apart from the candidates'). The
  workpiece nodes are checked against the loop on every copy; the reactions on the loop are
  summed over the owned nodes (an ``Allreduce``); the tool nodes against the workpiece facets
  are computed on every rank alike (a replicated set). Each reaction is counted once;
- every sum (kinetic energy, stress work, external power, friction, penalty, mass lost, loads)
  is over the owned nodes / cells and reduced; every decision (distortion, element death,
  step, contact spring limit) is taken on the reduced value, so all ranks take one branch.

Output is gathered to rank 0 (:func:`gather_frame`, :func:`gather_rows`); the run driver writes
the result folder there once (:mod:`cutting.driver`). Serial runs never enter this module's
exchange (a one-rank communicator returns at once).
"""

from __future__ import annotations

import numpy as np
from mpi4py import MPI

from . import contact as C


def global_ids(model) -> np.ndarray:
    """Global numbers of the local geometry nodes (the geometry index map's)."""
    im = model.mesh.geometry.index_map()
    return np.asarray(im.local_to_global(np.arange(model.nn, dtype=np.int32)), dtype=np.int64)


def total(comm, value, op=MPI.SUM):
    """``value`` reduced over the ranks (``op``); itself in serial."""
    return comm.allreduce(value, op=op) if comm.size > 1 else value


def complete_mass(model) -> None:
    """The lumped mass of interface nodes summed over the ranks (no-op in serial)."""
    if model.comm.size == 1:
        return
    tmp = np.zeros((model.nn, 2))
    tmp[:, 0] = model.mass
    model.forms.complete(tmp)
    model.mass[:] = tmp[:, 0]


def allgather_rows(comm, a) -> np.ndarray:
    """The arrays ``a`` of every rank stacked in rank order (on every rank)."""
    parts = comm.allgather(np.ascontiguousarray(a))
    return np.concatenate(parts) if len(parts) else np.asarray(a)


def _local_index(gid, wanted) -> np.ndarray:
    """Local index of each global node number in ``wanted`` (-1 where not held here)."""
    wanted = np.asarray(wanted, dtype=np.int64)
    if len(gid) == 0:
        return np.full(len(wanted), -1, dtype=np.int64)
    order = np.argsort(gid, kind="stable")
    s = gid[order]
    pos = np.minimum(np.searchsorted(s, wanted), len(s) - 1)
    return np.where(s[pos] == wanted, order[pos], -1).astype(np.int64)


def global_edges(model, cells, edges_of) -> np.ndarray:
    """``edges_of(cell_nodes, sign0)`` of the local ``cells`` in global node numbers, stacked
    over the ranks in rank order (the same array on every rank)."""
    gid = global_ids(model)
    e = edges_of(model.cells[cells], model.sign0[cells])
    return allgather_rows(model.comm, gid[e].reshape(-1, 2))


def global_boundary_segments(model, cells) -> np.ndarray:
    """:func:`fem.contact.boundary_segments` of the cell set ``cells`` of all ranks, as global
    node pairs (facets of one cell only, over the whole mesh: a partition interface is none)."""
    e = global_edges(model, cells, C.oriented_edges)
    n = int(model.mesh.geometry.index_map().size_global)
    return C.single_edges(e, n)


class Exchange:
    """The global contact set of an elastic tool: rows ``G`` (global node numbers) = the tool's
    boundary loop first (fixed), then the workpiece boundary-facet nodes (they follow element
    deletion, :meth:`set_segments`). :meth:`gather` fills ``x``, ``v`` of the rows (the same on
    every rank); the kernels take the loop, the tool's masters and the facets as row numbers;
    ``ft`` holds the friction state of the rows (the masters' is kept across refreshes)."""

    def __init__(self, model, loop_gid, master_gid):
        self.model = model
        self.gid = global_ids(model)
        self.loop_gid = np.asarray(loop_gid, dtype=np.int64)
        self.master_gid = np.asarray(master_gid, dtype=np.int64)
        self.loop = np.arange(len(self.loop_gid), dtype=np.int64)
        self.ft = np.zeros((len(self.loop_gid), 2))
        self.seg_gid = np.zeros((0, 2), dtype=np.int64)
        self._build()

    def set_segments(self, seg_gid) -> None:
        self.seg_gid = np.asarray(seg_gid, dtype=np.int64).reshape(-1, 2)
        self._build()

    def _build(self):
        m = self.model
        nl = len(self.loop_gid)
        extra = np.setdiff1d(np.unique(self.seg_gid), self.loop_gid)
        self.rows = np.concatenate([self.loop_gid, extra])
        order = np.argsort(self.rows, kind="stable")
        def row_of(g):
            return order[np.searchsorted(self.rows[order], g)].astype(np.int64)
        self.masters = row_of(self.master_gid)
        self.segments = np.ascontiguousarray(row_of(self.seg_gid).reshape(-1, 2))
        loc = _local_index(self.gid, self.rows)
        held = loc >= 0
        self.held_rows, self.held_local = np.flatnonzero(held), loc[held]
        own = held.copy()
        own[held] = m.owned_geo[loc[held]]
        self.own_rows, self.own_local = np.flatnonzero(own), loc[own]
        n = len(self.rows)
        self.x = np.zeros((n, 2))
        self.v = np.zeros((n, 2))
        self.f = np.zeros((n, 2))
        self.f_scratch = np.zeros((n, 2))  # reactions of the ghost copies: dropped
        ft = np.zeros((n, 2))
        ft[:nl] = self.ft[:nl]
        self.ft = ft
        self._buf = np.zeros((n, 4))

    def gather(self) -> None:
        """``x``, ``v`` of the rows, from their owners (one owner per row: the sum is exact)."""
        m, buf = self.model, self._buf
        buf[:] = 0.0
        buf[self.own_rows, :2] = m.x[self.own_local, :2]
        buf[self.own_rows, 2:] = m.v[self.own_local]
        m.comm.Allreduce(MPI.IN_PLACE, buf, op=MPI.SUM)
        self.x[:] = buf[:, :2]
        self.v[:] = buf[:, 2:]


def split_owned(model, nodes):
    """(owned, ghost copies) of the local ``nodes``."""
    own = model.owned_geo[nodes]
    return np.ascontiguousarray(nodes[own]), np.ascontiguousarray(nodes[~own])


def refresh(model, live) -> None:
    """The parallel part of :meth:`fem.model.ExplicitModel.refresh_contact`: candidates split
    into owned and ghost copies, the global facets of the live slave cells, the loads' rows."""
    c = model.contact
    c.cand_own, c.cand_ghost = split_owned(model, c.candidates)
    if c.kind == "deformable":
        c.exchange.set_segments(global_boundary_segments(model, live))
    model.loads_pts = np.zeros((len(c.cand_own), 2))
    model.loads_f = np.zeros((len(c.cand_own), 2))


def contact_forces(model, dt) -> tuple[float, float]:
    """All contact forces into ``model.f_c`` on every local node (owned and ghost copies
    alike, totals); returns this rank's share of (friction dissipation, spring energy), to be
    summed over the ranks. See the module doc."""
    c, f_c, ft = model.contact, model.f_c, model.ft
    f_c[:] = 0.0
    if c is None:
        return 0.0, 0.0
    k, mu = c.stiffness, model.mu
    if c.kind == "rigid":
        w, e = C.contact_rigid(model.x, model.v, c.cand_own, c.geometry, k, mu, dt, ft, f_c,
                               model.loads_pts, model.loads_f)
        n = len(c.cand_ghost)
        C.contact_rigid(model.x, model.v, c.cand_ghost, c.geometry, k, mu, dt, ft, f_c,
                        np.zeros((n, 2)), np.zeros((n, 2)))
        return w, e
    ex = c.exchange
    ex.gather()
    nl = len(ex.loop)
    F = ex.f
    F[:] = 0.0
    # workpiece nodes against the loop, on every copy; the loop's reactions of owned ones only
    w1, e1 = C.contact_loop(model.x, model.v, c.cand_own, ex.x, ex.v, ex.loop, k, mu, dt, ft,
                            f_c, F, c.gmax)
    ex.f_scratch[:nl] = 0.0
    C.contact_loop(model.x, model.v, c.cand_ghost, ex.x, ex.v, ex.loop, k, mu, dt, ft, f_c,
                   ex.f_scratch, c.gmax)
    R = np.ascontiguousarray(F[:nl])
    model.comm.Allreduce(MPI.IN_PLACE, R, op=MPI.SUM)
    F[:nl] = R
    # the tool's nodes against the workpiece's live facets: replicated, the same on every rank
    lx, ly = ex.x[ex.loop, 0], ex.x[ex.loop, 1]
    box = np.array([lx.min() - c.gmax, lx.max() + c.gmax, ly.min() - c.gmax, ly.max() + c.gmax])
    w2, e2 = C.contact_segments(ex.x, ex.v, ex.masters, ex.segments, k, mu, dt, ex.ft, F,
                                c.gmax, box)
    f_c[ex.held_local] += F[ex.held_rows]
    first = model.comm.rank == 0  # the replicated pass counted once
    return w1 + (w2 if first else 0.0), e1 + (e2 if first else 0.0)


def tool_loop(model, tool_cells, loop_of_edges) -> np.ndarray:
    """The tool's boundary loop over all ranks, in global node numbers (every rank)."""
    e = global_edges(model, tool_cells, C.loop_edges)
    return loop_of_edges(e)


def global_nodes(model, nodes) -> np.ndarray:
    """Global numbers of the local ``nodes`` of every rank, unique."""
    return np.unique(allgather_rows(model.comm, global_ids(model)[nodes]))


def first_holder(comm, has: bool, make):
    """``make()`` of the lowest rank where ``has`` holds, on every rank (None on none)."""
    if comm.size == 1:
        return make() if has else None
    src = comm.allreduce(comm.rank if has else comm.size, op=MPI.MIN)
    if src == comm.size:
        return None
    return comm.bcast(make() if comm.rank == src else None, root=src)


def argmin_holder(comm, value: float, make):
    """``make()`` of the rank with the smallest ``value`` (lowest rank on ties), everywhere."""
    best = comm.allreduce(value, op=MPI.MIN)
    return first_holder(comm, value == best, make)


def gather_rows(comm, *arrays):
    """Each array stacked over the ranks in rank order (every rank)."""
    return tuple(allgather_rows(comm, a) for a in arrays)


def gather_frame(comm, points, cells, point_data, cell_data):
    """One frame's pieces gathered to rank 0 (cell node numbers offset by each rank's points:
    interface nodes appear once per rank holding them). None on the other ranks."""
    parts = comm.gather((points, cells, point_data, cell_data), root=0)
    if comm.rank != 0:
        return None
    off = np.cumsum([0] + [len(p[0]) for p in parts])
    pts = np.concatenate([p[0] for p in parts])
    cel = np.concatenate([p[1] + o for p, o in zip(parts, off[:-1], strict=True)])
    pd = {k: np.concatenate([p[2][k] for p in parts]) for k in point_data}
    cd = {k: np.concatenate([p[3][k] for p in parts]) for k in cell_data}
    return pts, cel, pd, cd
