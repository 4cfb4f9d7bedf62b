r"""Explicit updated-Lagrangian FE model in dolfinx: state, compiled forms and one time step.

Discretisation (plane strain, per unit width):

- bilinear quadrilaterals (Q1), velocity in ``V = P1 vector``; the mesh geometry (the same
  bilinear map) is moved every step, ``x ← x + Δt v`` — geometry nodes and ``V`` dofs are
  numbered differently, so a map between them is built once (:attr:`dof_to_geo`);
- Cauchy stress in a quadrature space (2×2 Gauss, ``basix.ufl.quadrature_element``); the
  internal force ``f_a = ∫ σ̃ : ∇w_a dv`` is ONE form compiled once (FFCx), the reference;
- the step's force: ``fused=True`` (default) one numba pass over the cells (:mod:`fem.fused`,
  equal to the reference to round-off; threads measured, :mod:`cutting.threads`), or the
  dolfinx path (``fused=False``: gradient by ``fem.Expression``, the form assembled);
- the mean-dilatation (B-bar) stress update of :mod:`fem.kernels` with the pointwise laws of
  :mod:`cutting.laws` (Jaumann/Hughes–Winget rotation, radial return, tearing);
- row-sum lumped mass ``m_a = Σ_e ∫_e ρ0 N_a dA`` on the reference configuration (> 0 for Q1);
- central differences: ``v^{n+½} = v^{n−½} + Δt_mid M⁻¹(f_c − f_int)``, ``x^{n+1} = x^n +
  Δt v^{n+½}``, ``Δt`` from the CFL condition of the smallest current live element.

MPI: each rank steps its cells, interface-node copies kept equal, contact on a global set,
sums over owned entries reduced, decisions on reduced values (:mod:`fem.parallel`).
"""

from __future__ import annotations

import numpy as np
from mpi4py import MPI  # first: the dolfinx wheel needs libmpi loaded

# isort: split
import dolfinx

from cutting.laws import M_C, M_RHO
from cutting.threads import ThreadChooser

from . import contact as C
from . import fused as F
from . import kernels as K
from . import parallel as P
from .contact import Contact
from .effects import TABLE
from .forms import QUADRATURE_DEGREE, ForceForms  # noqa: F401  (re-exported)
from .readout import Readout
from .records import Distortion, Energies
from .timestep import combine_steps, contact_step


class ExplicitModel(Readout):
    """The explicit dynamics of one dolfinx quad mesh (state in geometry-node numbering).

    State arrays (``nn`` local geometry nodes, ``nc`` local cells, ``nq`` = 4 points):
    ``x`` (nn, 3) view of ``mesh.geometry.x`` [m]; ``v`` (nn, 2) velocity at the half step
    [m/s]; ``a`` (nn, 2) [m/s²]; ``sig`` (nc, nq, 4) [Pa]; ``eqps``, ``T`` (nc, nq); ``failed``
    (nc, nq) bool; ``alive`` (nc,) bool; ``mass`` (nn,) lumped mass [kg/m].

    ``effects`` (``{name: params}``, default plasticity only) select the rows of the FE effect
    table (:mod:`fem.effects`): they allocate the state (arrays of effects that are off are
    empty), fill the stress-update switches :attr:`par`, name :attr:`kernels`, add their
    phases and make up :meth:`state_dict`. ``friction``: the Coulomb μ, used with the friction
    effect; ``cfl``: the Courant factor; ``bbar``: the mean-dilatation formulation;
    ``criterion_cells`` (nc,) bool: where the failure criterion may act (None: everywhere);
    ``fused``: the step's internal force by the fused pass, else by the dolfinx form;
    ``threads``: the fused pass's numba threads (same result on any number); None: measured on
    the run's own steps by :class:`cutting.threads.ThreadChooser` (serial runs; 1 under MPI).
    """

    def __init__(self, msh, cell_material, materials, effects: dict | None = None, *,
                 cfl: float = 0.5, bbar: bool = True, friction: float = 0.0,
                 criterion_cells=None, fused: bool = True, threads: int | None = None):
        self.mesh = msh
        self.fused = bool(fused)
        self.effects = {k: dict(v) for k, v in ({"plasticity": {}} if effects is None
                                                 else effects).items()}
        self.cfl = float(cfl)
        self.bbar = bool(bbar)
        self.friction = float(friction)
        self.comm = msh.comm
        tdim = msh.topology.dim
        if msh.topology.cell_type != dolfinx.mesh.CellType.quadrilateral:
            raise ValueError("the FE model needs a quadrilateral mesh")
        self.nc = msh.topology.index_map(tdim).size_local + msh.topology.index_map(tdim).num_ghosts
        self.nc_owned = msh.topology.index_map(tdim).size_local
        if self.nc != self.nc_owned:  # fem.parallel keeps node copies, not ghost cells, equal
            raise ValueError("the FE model needs a mesh without ghost cells (GhostMode.none)")
        self.cells = np.asarray(msh.geometry.dofmaps[0], dtype=np.int64)  # (nc, 4) geometry nodes
        self.x = msh.geometry.x
        self.nn = self.x.shape[0]
        self.mat_id = np.ascontiguousarray(cell_material, dtype=np.int64)
        self.mats = np.array(np.vstack(materials), dtype=float)  # own copy: effects may scale it

        # -- the dolfinx layer: spaces, the one force form, the gradient expression ---------
        self.forms = ForceForms(msh, self.cells)
        f = self.forms
        self.V, self.nq, self.wq, self.L = f.V, f.nq, f.wq, f.L
        self.dof_to_geo, self.owned_geo, self.f_form = f.dof_to_geo, f.owned_geo, f.f_form
        self._own8 = self.owned_geo.astype(np.int8)  # the kinetic energy's nodes
        self.sig_force = f.sig_force  # the stress the form integrates (B-bar shifted)
        self.qpoints = f.points  # (nq, 2) the quadrature points on [0, 1]² (the fused pass's)
        self.x_half = np.zeros((self.nn, 2))  # mid-step geometry (fused: L is taken there)
        self._fe, self._chunk_sums = F.buffers(self.nc)  # the fused pass's work arrays
        self._gather = F.node_cells(self.cells, self.nc_owned, self.nn)
        # threads: fixed when given (or under MPI), else measured on the run's steps
        self._chooser = (ThreadChooser() if threads is None and self.comm.size == 1 and fused
                         else None)
        self._threads = (self._chooser.threads_for_step() if self._chooser is not None
                         else int(threads or 1))

        # -- state: allocated from the effect table (fem.effects) ------------------------------
        self._pars = K.record(K.STRESS_PARAMS, 1)  # (an array: the fused pass's threads read it)
        self.par = self._pars[0]   # stress-update switches, set by the rows (a view of _pars)
        self.par.bbar = self.bbar
        self.mu = 0.0
        self.mass_factor = 1.0
        self.table = TABLE.select(self.effects, self)
        TABLE.allocate(self.table, self, {"nc": self.nc, "nq": self.nq, "nn": self.nn})
        for name, dtype in (("eqps", float), ("T", float), ("failed", bool)):
            if getattr(self, name) is None:  # state of an effect that is off: empty, never read
                setattr(self, name, np.zeros((0, self.nq), dtype=dtype))
        self.table.setup(self, self.effects)
        self._force_hooks = self.table.hooks("forces")
        self.alive = np.ones(self.nc, dtype=bool)
        self.ell = np.zeros(self.nc)
        self.area = np.zeros(self.nc)
        self.crit = np.ascontiguousarray(True if criterion_cells is None else criterion_cells,
                                         dtype=bool) * np.ones(self.nc, dtype=bool)
        self.cells_rec = K.Cells(self.L, self.wq, self.mat_id, self.mats, self.alive, self.ell,
                                 self.dead_now, self.crit)
        self.points = K.Points(self.sig, self.eqps, self.T, self.failed, self.sig_force)
        self.time = 0.0
        self.step_count = 0
        self.dt_prev = 0.0
        self.energy = Energies()
        self.acc = K.record(K.ACCUMULATORS, 1)
        self._bad = K.record(K.DISTORTION, 1)
        self._ke = np.zeros(1)
        self.distortion: Distortion | None = None

        # orientation at t = 0 (the distortion check compares against it)
        self.sign0 = np.ones(self.nc)
        bad = K.inspect_cells(self.x, self.cells, self.alive, self.sign0, self.mat_id, self.mats,
                              self.ell, self.area, self._bad)
        if bad >= 0:  # cells with the other orientation: flip their reference sign
            self.sign0 = self._orientation()
        # lumped mass, per cell corner and per node
        self.cell_mass = np.zeros((self.nc, 4))
        K.cell_mass_matrix(self.x, self.cells, self.mats[self.mat_id, M_RHO], self.cell_mass)
        self.mass = np.zeros(self.nn)
        K.scatter_mass(self.cells, self.cell_mass, self.alive, self.mass)
        P.complete_mass(self)
        self.initial_mass = self.total_mass()

        # boundary conditions: prescribed velocity components
        self.free = np.ones((self.nn, 2), dtype=np.int8)
        self.v_bc = np.zeros((self.nn, 2))
        self.driven: list[np.ndarray] = []   # node sets whose reactions do external work
        self.load_sets: dict[str, np.ndarray] = {}
        self._power = 0.0
        self._driven_owned = None
        self._pending = (0.0, 0.0, 0.0)  # external work, friction, penalty energy at t_{n+1}
        self.energy_time = 0.0
        self.contact: Contact | None = None
        self._dt_contact = np.inf
        self.loads_pts = np.zeros((0, 2))
        self.loads_f = np.zeros((0, 2))

    @property
    def kernels(self) -> list[str]:
        """The compiled phases of the step (from the effect table and the contact set-up)."""
        return self.table.kernels(self)

    # -- set-up helpers ----------------------------------------------------------------------
    def _orientation(self) -> np.ndarray:
        x, c = self.x, self.cells
        e1 = x[c[:, 1], :2] - x[c[:, 0], :2]
        e2 = x[c[:, 2], :2] - x[c[:, 0], :2]
        return np.sign(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])

    def nodes_of_facets(self, facets) -> np.ndarray:
        """Geometry nodes on the given facets (local indices)."""
        if len(facets) == 0:
            return np.zeros(0, dtype=np.int64)
        self.mesh.topology.create_connectivity(1, 2)
        g = dolfinx.mesh.entities_to_geometry(self.mesh, 1, np.asarray(facets, dtype=np.int32))
        return np.unique(np.asarray(g, dtype=np.int64))

    def nodes_where(self, predicate) -> np.ndarray:
        """Geometry nodes whose coordinates satisfy ``predicate(x, y)`` (vectorised)."""
        return np.flatnonzero(predicate(self.x[:, 0], self.x[:, 1]))

    def prescribe(self, nodes, components, values) -> None:
        """Fix the velocity ``components`` (0 x, 1 y) of ``nodes`` to ``values`` [m/s]."""
        for comp, val in zip(components, values, strict=True):
            self.free[nodes, comp] = 0
            self.v_bc[nodes, comp] = val
            self.v[nodes, comp] = val

    def total_mass(self) -> float:
        return float(self.comm.allreduce(self.mass[self.owned_geo].sum(), op=MPI.SUM))

    def nodes_of_cells(self, cells) -> np.ndarray:
        return np.unique(self.cells[np.asarray(cells, dtype=np.int64)].ravel())

    def set_contact(self, contact: Contact) -> None:
        self.contact = contact
        self.refresh_contact()

    def boundary_segments(self, cells) -> np.ndarray:
        """Boundary facets of the cell set ``cells`` (:func:`fem.contact.boundary_segments`)."""
        return C.boundary_segments(self.cells[cells], self.sign0[cells], self.nn)

    def refresh_contact(self) -> None:
        """Slave candidates: nodes of live slave cells (follows element deletion)."""
        c = self.contact
        if c is None:
            return
        live = c.slave_cells[self.alive[c.slave_cells]]
        c.candidates = self.nodes_of_cells(live)
        # a contact spring k on the lightest live candidate node: Δt_c = 2√(m/k); the element
        # and contact limits combine as 1/Δt² = 1/Δt_e² + 1/Δt_c² (masses change only here)
        m = self.mass[c.candidates]
        m = m[m > 0.0]
        m_min = P.total(self.comm, float(m.min()) if len(m) else np.inf, MPI.MIN)
        self._dt_contact = contact_step(self.cfl, m_min if m_min < np.inf else 0.0,
                                        c.stiffness)
        if self.comm.size > 1:
            return P.refresh(self, live)
        if c.kind == "deformable":
            c.segments = self.boundary_segments(live)
        self.loads_pts = np.zeros((len(c.candidates), 2))
        self.loads_f = np.zeros((len(c.candidates), 2))

    # -- the pieces of a step ------------------------------------------------------------------
    def eval_velocity_gradient(self) -> None:
        """L and det J at the quadrature points on the current geometry (:class:`ForceForms`)."""
        self.forms.velocity_gradient(self.v)

    def update_stress(self, dt: float) -> None:
        """The stress update of :func:`fem.kernels.update_stress` over the cells."""
        self.par.dt = dt
        K.update_stress(self.cells_rec, self.points, self.par, self.acc)
        self.forms.push_stress()

    def internal_force(self) -> np.ndarray:
        """Assemble ``f_int`` (the one compiled form) into geometry numbering."""
        return self.forms.internal_force(self.f_int)

    def _mid_step(self) -> None:
        """At ``x^{n+½}``: the reference evaluates ``L`` now, the fused pass keeps the geometry."""
        if self.fused:
            F.keep_geometry(self.x, self.x_half)
        else:
            self.eval_velocity_gradient()

    def stress_and_force(self, dt: float) -> np.ndarray:
        """Stress update and ``f_int``: :func:`fem.fused.fused_pass` (``L`` on :attr:`x_half`,
        force on ``x``; :func:`~fem.fused.fused_pass_threads` when ``threads`` > 1), or (not
        :attr:`fused`) :meth:`update_stress` then :meth:`internal_force` (``L`` from
        :meth:`_mid_step`)."""
        if not self.fused:
            self.update_stress(dt)
            return self.internal_force()
        self.par.dt = dt
        fn = F.fused_pass if self._threads == 1 else F.fused_pass_threads
        if self._threads > 1:
            F.use_threads(self._threads)
        fn(self.x, self.x_half, self.v, self.cells, self.qpoints, self.nc_owned, self.cells_rec,
           self.points, self._pars, self.acc, self._fe, self._chunk_sums, *self._gather,
           self.f_int)
        return self.forms.complete(self.f_int)

    def contact_forces(self, dt: float) -> tuple[float, float]:
        """Contact forces into ``f_c`` (:func:`fem.contact.contact_forces`; MPI:
        :func:`fem.parallel.contact_forces`, this rank's share of the energies)."""
        if self.comm.size > 1:
            return P.contact_forces(self, dt)
        return C.contact_forces(self.contact, self.x, self.v, self.mu, dt, self.ft, self.f_c,
                                self.loads_pts, self.loads_f)

    def inspect(self) -> int:
        return K.inspect_cells(self.x, self.cells, self.alive, self.sign0, self.mat_id, self.mats,
                               self.ell, self.area, self._bad)

    def stable_dt(self) -> float:
        """CFL step ``cfl · min ℓ/c (√(1+ξ²) − ξ)`` over the live cells on the current geometry
        (computed by the last stress update, see :func:`fem.kernels.update_stress`), combined
        with the contact-spring limit."""
        dt = float(P.total(self.comm, self.cfl * float(self.acc[0].dt_min), MPI.MIN))
        return combine_steps(dt, self._dt_contact)

    def initialise(self) -> None:
        """Forces and accelerations at t = 0 (call once after the set-up)."""
        self.inspect()
        own = self.owned_geo
        ke0 = 0.5 * float(np.sum(self.mass[own] * np.sum(self.v[own] ** 2, axis=1)))
        self.energy.initial_kinetic = float(self.comm.allreduce(ke0, op=MPI.SUM))
        self.energy.kinetic = self.energy.initial_kinetic
        self._mid_step()
        self.stress_and_force(0.0)
        self.contact_forces(0.0)
        for hook in self._force_hooks:
            hook(self, 0.0)
        self._reactions()
        self._power = self._external_power()

    def _reactions(self):
        """Reactions at the prescribed components: ``R = f_int − f_c`` (their acceleration is
        zero: the prescribed velocities are constant over a step)."""
        K.reactions(self.free, self.f_int, self.f_c, self.reaction)

    def _external_power(self) -> float:
        """Power of the reactions at the driven node sets (owned nodes), ``Σ R·v``."""
        if self._driven_owned is None or self._driven_owned[0] is not self.driven:
            own = [n[self.owned_geo[n]] for n in self.driven]
            self._driven_owned = (self.driven, own)
        p = 0.0
        for nodes in self._driven_owned[1]:
            p += K.power(nodes, self.reaction, self.v)
        return p

    def step(self, dt: float | None = None) -> bool:
        """One central-difference step; returns False when a cell has inverted (then
        :attr:`distortion` holds the record and the state is that of the inverted geometry,
        forces and stress of the previous step: all finite)."""
        return self._timed_step(self._step, dt)  # threads: cutting.threads.ChosenThreads

    def _step(self, dt):
        if dt is None:
            dt = self.stable_dt()
        dt_mid = 0.5 * (self.dt_prev + dt) if self.step_count > 0 else 0.5 * dt
        fixed = self.free == 0
        self.v[fixed] = self.v_bc[fixed]
        # v^{n+½}, then the geometry to the mid-step configuration x^{n+½}, where the velocity
        # gradient is evaluated (incremental objectivity of the Hughes–Winget update: a rigid
        # increment gives a skew L there), then on to x^{n+1}
        K.advance(self.v, self.a, self.f_int, self.f_c, self.mass, self.free, self._own8,
                  dt_mid, 0.5 * dt, self.x, self._ke)
        self._mid_step()
        K.drift(self.x, self.v, 0.5 * dt)
        bad = self.inspect()
        # the energies are reported at t_n, the time at which the product-form kinetic
        # energy and the stress of the previous step both belong; under MPI each rank holds
        # its share (owned nodes and cells), summed here with the distortion verdict
        a = self.acc[0]
        vals = P.total(self.comm, np.array((self._ke[0], a.plastic, a.viscous, a.elastic,
                                            a.internal, a.released, *self._pending, bad >= 0)))
        e = self.energy
        (e.kinetic, e.plastic, e.viscous, e.elastic, e.internal_work, e.released,
         e.external_work, e.friction, e.penalty, n_bad) = map(float, vals)
        self.energy_time = self.time
        self.time += dt
        self.step_count += 1
        self.dt_prev = dt
        if n_bad > 0:
            self.distortion = P.first_holder(
                self.comm, bad >= 0,
                lambda: Distortion.of_record(self._bad[0], self.step_count, self.time))
            return False
        self.stress_and_force(dt)
        if P.total(self.comm, bool(self.dead_now.any()), MPI.LOR):
            self._remove_dead()
        w_fr, e_pen = self.contact_forces(dt)
        for hook in self._force_hooks:  # further nodal forces of the effect table's rows
            hook(self, dt)
        self._reactions()
        p = self._external_power()
        w_ext, fr, _ = self._pending
        self._pending = (w_ext + 0.5 * (self._power + p) * dt, fr + w_fr, e_pen)
        self._power = p
        return True

    def _remove_dead(self) -> None:
        """Cells that died this step: their corner masses leave the nodes (the kinetic energy
        they carry and their elastic energy go to 'mass lost'); contact candidates follow."""
        dead = np.flatnonzero(self.dead_now)
        old = self.mass.copy()
        K.scatter_mass(self.cells, self.cell_mass, self.alive, self.mass)
        P.complete_mass(self)
        dm = old - self.mass
        v2 = np.sum(self.v ** 2, axis=1)
        lost = 0.5 * float(np.sum((dm * v2)[self.owned_geo])) + float(self.acc[0].elastic_dead)
        self.energy.mass_lost += P.total(self.comm, lost)
        self.acc[0].elastic_dead = 0.0
        self.refresh_contact()
        self.last_dead = dead

    def degenerate_record(self) -> Distortion:
        """A :class:`Distortion` record for the live cell that limits the time step (the run
        stops with it when the step collapses: a cell crushed flat without turning over)."""
        r = np.where(self.alive, self.ell / self.mats[self.mat_id, M_C], np.inf)
        c = int(np.argmin(r))  # MPI: the rank holding the smallest (fem.parallel)
        return P.argmin_holder(self.comm, float(r[c]), lambda: Distortion.of_cell(
            self.x[self.cells[c], :2], self.sign0[c], c, self.step_count, self.time))

    # -- summaries ----------------------------------------------------------------------------
    def dead_cells(self) -> int:
        return int(self.comm.allreduce(int((~self.alive[: self.nc_owned]).sum()), op=MPI.SUM))

    def orphan_nodes(self) -> int:
        """Nodes that belonged to some cell but to no live cell now."""
        return int(self.comm.allreduce(int(((self.mass <= 0.0) & self.owned_geo).sum()),
                                       op=MPI.SUM))
