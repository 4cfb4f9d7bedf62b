r"""The dolfinx layer of the FE model: spaces, the one internal-force form, the gradient expression.

:class:`ForceForms` is built once per mesh and holds everything dolfinx compiles (FFCx) or
numbers:

- ``V`` = P1 vector (velocity / force), ``Q`` = a 2×2 Gauss quadrature space of (2, 2) tensors;
- the internal force ``f_a = ∫ σ̃ : ∇w_a dv`` — ONE form, assembled every step with the
  quadrature stress ``sig_force`` (nc, nq·4) passed straight in as its packed coefficient (when
  dolfinx numbers the quadrature dofs cell by cell, checked once; otherwise copied in);
- the velocity gradient and ``det J`` at the quadrature points, ``L`` (nc, nq, 5), through one
  ``fem.Expression``, tabulated with the velocity packed as ``v[cells]`` from the geometry-
  numbered velocity (checked once against dolfinx's own packing);
- the maps between V dofs (blocked, bs 2) and geometry nodes (:attr:`dof_to_geo`), and the
  owned geometry nodes (:attr:`owned_geo`, for reductions in parallel).
"""

from __future__ import annotations

import numpy as np
from mpi4py import MPI  # noqa: F401  (first: the dolfinx wheel needs libmpi loaded)

# isort: split
import basix
import basix.ufl
import ufl
from dolfinx import cpp as _cpp
from dolfinx import fem, la

from . import kernels as K

QUADRATURE_DEGREE = 2  # 2×2 Gauss on the quadrilateral


class ForceForms:
    """The compiled forms of one quad mesh ``msh`` whose cells have geometry nodes ``cells``."""

    def __init__(self, msh, cells):
        self.mesh = msh
        self.cells = cells
        self.nc = cells.shape[0]
        self.nn = msh.geometry.x.shape[0]
        self.V = fem.functionspace(msh, ("Lagrange", 1, (2,)))
        qe = basix.ufl.quadrature_element(msh.basix_cell(), value_shape=(2, 2),
                                          degree=QUADRATURE_DEGREE)
        self.Q = fem.functionspace(msh, qe)
        pts, wts = basix.make_quadrature(basix.CellType.quadrilateral, QUADRATURE_DEGREE)
        self.wq = np.asarray(wts, dtype=float)
        self.points = np.asarray(pts, dtype=float)  # (nq, 2) on [0, 1]² (the fused pass's too)
        self.nq = len(wts)
        self.sig_q = fem.Function(self.Q, name="stress")
        self.v_fun = fem.Function(self.V, name="velocity")
        w = ufl.TestFunction(self.V)
        dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": QUADRATURE_DEGREE})
        self.f_form = fem.form(ufl.inner(self.sig_q, ufl.grad(w)) * dx)
        gv = ufl.grad(self.v_fun)
        self.L_expr = fem.Expression(
            ufl.as_vector([gv[0, 0], gv[0, 1], gv[1, 0], gv[1, 1],
                           ufl.JacobianDeterminant(msh)]), pts)
        self.cell_ids = np.arange(self.nc, dtype=np.int32)
        self.L = np.zeros((self.nc, self.nq, 5))

        # numbering maps: V dofs (blocked, bs 2) ↔ geometry nodes
        vdm = np.asarray(self.V.dofmap.list)
        imap = self.V.dofmap.index_map
        self.n_vnodes = imap.size_local + imap.num_ghosts
        self.dof_to_geo = np.full(self.n_vnodes, -1, dtype=np.int64)
        self.dof_to_geo[vdm.ravel()] = cells.ravel()
        self.owned_geo = np.zeros(self.nn, dtype=bool)
        self.owned_geo[self.dof_to_geo[: imap.size_local]] = True
        self._setup_expression_packing()

        # the quadrature stress is the packed coefficient of the form
        self.constants = fem.pack_constants(self.f_form)
        packed = fem.pack_coefficients(self.f_form)
        (key,) = packed.keys()
        qdm = np.asarray(self.Q.dofmap.list)
        self.direct = bool(np.array_equal(qdm, np.arange(qdm.size).reshape(qdm.shape)))
        if self.direct:
            self.sig_force = self.sig_q.x.array.reshape(self.nc, self.nq * 4)
        else:  # general numbering: keep our own array and copy into the function each step
            self.sig_force = np.zeros((self.nc, self.nq * 4))
        self.coeffs = {key: self.sig_force if self.direct else packed[key]}
        self.f_vec = la.vector(imap, self.V.dofmap.index_map_bs)

    def _setup_expression_packing(self) -> None:
        """The expression's only coefficient is the P1 velocity, whose cell dofs follow the
        cell's geometry nodes: its packed array is ``v[cells]``, filled straight from the
        geometry-numbered velocity. Checked once against dolfinx's own packing."""
        self._expr_cpp = self.L_expr._cpp_object
        self._expr_consts = _cpp.fem.pack_constants(self._expr_cpp)
        self._v_packed = np.zeros((self.nc, 4, 2))
        probe = np.random.default_rng(0).standard_normal((self.nn, 2))
        self.v_fun.x.array.reshape(-1, 2)[:] = probe[self.dof_to_geo]
        ref = _cpp.fem.pack_coefficients(self._expr_cpp, self.mesh._cpp_object, self.cell_ids)
        self._fast_expr = bool(np.array_equal(ref.reshape(self.nc, 4, 2), probe[self.cells]))
        self.v_fun.x.array[:] = 0.0

    def velocity_gradient(self, v) -> np.ndarray:
        """``L`` (nc, nq, 5): ∂v/∂x and det J at the quadrature points on the current geometry,
        from the geometry-numbered velocity ``v`` (nn, 2)."""
        if self._fast_expr:
            K.gather_nodal(v, self.cells, self._v_packed)
            _cpp.fem.tabulate_expression(self.L, self._expr_cpp, self._expr_consts,
                                         self._v_packed.reshape(self.nc, 8),
                                         self.mesh._cpp_object, self.cell_ids)
        else:
            self.v_fun.x.array.reshape(-1, 2)[:] = v[self.dof_to_geo]
            self.L_expr.eval(self.mesh, self.cell_ids, self.L)
        return self.L

    def push_stress(self) -> None:
        """Make ``sig_force`` the form's coefficient (a no-op when it is already its array)."""
        if not self.direct:  # pragma: no cover - only for non-identity quadrature numbering
            self.sig_q.x.array[:] = self.sig_force.reshape(-1)[self._q_perm()]

    def _q_perm(self):  # pragma: no cover - only for non-identity quadrature numbering
        qdm = np.asarray(self.Q.dofmap.list)
        perm = np.empty(qdm.size * 4, dtype=np.int64)
        for c in range(qdm.shape[0]):
            for q in range(qdm.shape[1]):
                perm[4 * qdm[c, q]: 4 * qdm[c, q] + 4] = np.arange(4) + 4 * (c * self.nq + q)
        return perm

    def internal_force(self, out) -> np.ndarray:
        """Assemble ``f_int`` (the one compiled form) into geometry numbering ``out`` (nn, 2)."""
        b = self.f_vec.array
        b[:] = 0.0
        if self.direct:
            fem.assemble_vector(b, self.f_form, self.constants, self.coeffs)
        else:
            fem.assemble_vector(b, self.f_form)
        self.f_vec.scatter_reverse(la.InsertMode.add)  # ghost contributions to their owners
        self.f_vec.scatter_forward()  # owners' totals back to the ghosts (no-op in serial)
        K.to_geometry(b.reshape(-1, 2), self.dof_to_geo, out)
        return out

    def complete(self, f) -> np.ndarray:
        """A geometry-numbered nodal force ``f`` (nn, 2) summed over the owned cells only (the
        fused pass): ghost-node contributions added to their owners and the totals sent back
        to the ghosts, as :meth:`internal_force` does; nothing to do in serial. Only the
        interface nodes (:meth:`interface`) are copied in and out of the vector."""
        if self.mesh.comm.size == 1:
            return f
        dofs, geo = self.interface()
        b = self.f_vec.array.reshape(-1, 2)
        b[dofs] = f[geo]
        self.f_vec.scatter_reverse(la.InsertMode.add)
        self.f_vec.scatter_forward()
        f[geo] = b[dofs]
        return f

    def interface(self):
        """(V nodes, geometry nodes) of the partition interface: the ghosts, and the owned
        nodes some other rank holds a ghost of (found once by a reverse scatter of ones)."""
        if getattr(self, "_interface", None) is None:
            imap = self.V.dofmap.index_map
            b = self.f_vec.array.reshape(-1, 2)
            b[:] = 0.0
            b[imap.size_local:] = 1.0
            self.f_vec.scatter_reverse(la.InsertMode.add)
            dofs = np.flatnonzero(b[:, 0] > 0.0)
            b[:] = 0.0
            self._interface = (dofs, self.dof_to_geo[dofs])
        return self._interface
