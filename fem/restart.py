r"""A model restarted on a new mesh with its state transferred (issue 11, FE-remesh).

:func:`pack` collects what an :class:`fem.model.ExplicitModel` carries into the two stacks of
:func:`fem.transfer.transfer` — nodal ``v``, ``a`` (plus any caller's nodal fields, e.g. the
displacement), and per quadrature point σ (4), ε̄p, T, the failed indicator and the **current
density** ``ρ = m_e / A_e`` of the cell (its lumped mass over its current area: the mass the
old cell carries, so the new cells' masses follow the material, not ρ0 × the new areas, which
differ by the elastic volume change) and the indicator of the separation model's locus (the
cells where the failure criterion acts: a set of material, so it is transferred like the
failed flag, not recomputed from current positions). Arrays of effects that are off are
carried as zeros and dropped again.

:func:`restart` builds the new model (the same material rows, effects and numerics), writes the
transferred state, sets the cell masses from the transferred density, copies the clock, the
accumulators and the energies, lets the caller apply boundary conditions and contact
(``setup(new_model, bundle)``), and then evaluates forces at the new state
(:meth:`ExplicitModel.initialise`: a stress update with Δt = 0, which returns points that the
transfer left outside the yield surface back onto it — booked by the kernel as plastic work).
The energy lost by the transfer, ``ΔE = (K + E_el)_old − (K + E_el)_new`` (K = ½ Σ m v² with
the nodal masses, E_el of :func:`fem.transfer.elastic_energy` with the transferred stress
before that return), is booked as :attr:`fem.records.Energies.remesh` (part of 'other').
The cell masses are not taken from the interpolated density (point samples of a density
that jumps between old cells: up to 1.9 % of the chip's mass missed late in the baseline) but
from the exact overlaps of new and old cells (:func:`fem.remap.overlap_masses`: each new cell
the density of the old mass it covers over the area it covers, as a constant): the old mass
to round-off where the new boundary is the old one; with a re-sampled boundary
(:mod:`fem.resample`) the mass changes by the density × the net change of area, which the
re-sampling keeps to the cut-off corners. The new cell masses of each body are then scaled
by one factor to that body's old mass, so no mass is lost or gained; the report
(:class:`Report`) gives the mass before that correction (``mass_interpolated``,
:attr:`Report.mass_change`) and the energy change.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from . import kernels as K
from . import mesh as fmesh
from . import remap as RM
from . import transfer as TR
from .model import ExplicitModel

#: columns of the quadrature-point stack of :func:`pack`
POINT_FIELDS = ("sxx", "syy", "szz", "sxy", "eqps", "T", "failed", "rho", "crit")


@dataclass
class Report:
    """One transfer: energies [J/m] and masses [kg/m] before/after, peak ε̄p, cells, times [s]."""

    kinetic_old: float
    kinetic_new: float
    elastic_old: float
    elastic_new: float
    mass_old: float
    mass_new: float           # after the per-body correction (= mass_old to round-off)
    mass_interpolated: float  # from the transferred density, before the correction
    eqps_max_old: float
    eqps_max_new: float
    cells_old: int
    cells_new: int
    wall_s: float = 0.0
    remesh_s: float = 0.0  # the gmsh part, when a caller remeshed (fem.remesh_scene)
    cpu_s: float = 0.0
    boundary: dict = field(default_factory=dict)  # the re-sampling's figures (fem.remesh_scene)

    @property
    def energy_lost(self) -> float:
        return (self.kinetic_old + self.elastic_old) - (self.kinetic_new + self.elastic_new)

    @property
    def mass_change(self) -> float:
        """The transfer's relative mass error before the correction, ``M_interp/M_old − 1``."""
        return self.mass_interpolated / self.mass_old - 1.0

    def as_dict(self) -> dict:
        return {**asdict(self), "energy_lost": self.energy_lost, "mass_change": self.mass_change}


def pack(model, extra_nodal=None):
    """(nodal (nn, 4 + k), points (nc, nq, 9)) of ``model``: columns ``v, a`` then
    ``extra_nodal`` (nn, k); points :data:`POINT_FIELDS`."""
    nq = model.nq
    nodal = np.hstack([model.v, model.a] + ([] if extra_nodal is None else [extra_nodal]))
    pts = np.zeros((model.nc, nq, len(POINT_FIELDS)))
    pts[..., :4] = model.sig
    for j, name in ((4, "eqps"), (5, "T"), (6, "failed")):
        a = getattr(model, name)
        if len(a):
            pts[..., j] = a
    area = np.where(model.area > 0.0, model.area, 1.0)
    pts[..., 7] = (model.cell_mass.sum(axis=1) / area)[:, None]
    pts[..., 8] = model.crit[:, None]
    return nodal, pts


def kinetic(model) -> float:
    own = model.owned_geo
    return 0.5 * float(np.sum(model.mass[own] * np.sum(model.v[own] ** 2, axis=1)))


def restart(model, bundle, materials, *, pairs=None, extra_nodal=None, setup=None,
            criterion_cells=None, padding: float = 1e-10):
    """(new model on ``bundle`` (:class:`fem.mesh.MeshBundle`), transferred ``extra_nodal``,
    :class:`Report`). ``materials``: the material rows the old model was built with (its own
    table may be scaled by an effect); cell materials from ``bundle.cell_tags`` (body tag − 1,
    as :func:`fem.run.build` numbers them); ``pairs``: ``[(old cells, new cells), ...]``, one
    transfer per pair (one per body: no value crosses between bodies; default: the live old
    cells onto all new cells); ``setup(new, bundle)``: boundary conditions and contact;
    ``criterion_cells`` (nc_new,) bool: where the failure criterion acts (None: the transferred
    locus, a cell whose points' mean indicator is ≥ ½); ``padding`` [m]: how far outside the
    old cells a new point may lie (:func:`fem.transfer.transfer`)."""
    import time

    t_start = time.perf_counter()
    msh = bundle.mesh
    body = fmesh.cell_bodies(bundle)
    if pairs is None:
        pairs = [(np.flatnonzero(model.alive), np.arange(len(body)))]
    model.inspect()  # areas on the current geometry
    nodal, pts = pack(model, extra_nodal)
    old = np.concatenate([np.asarray(o) for o, _ in pairs])
    k_old, m_old = kinetic(model), float(model.cell_mass[old].sum())
    e_old = TR.elastic_energy(model.sig[old], TR.point_volumes(model.mesh)[old], model.mats,
                              model.mat_id[old])
    eq_old = float(model.eqps[old].max()) if len(model.eqps) else 0.0
    new_nodal = np.zeros((msh.geometry.x.shape[0], nodal.shape[1]))
    new_pts = np.zeros((len(body),) + pts.shape[1:])
    for old_cells, new_cells in pairs:
        n_k, p_k = TR.transfer(model.mesh, old_cells, msh, nodal, pts, new_cells,
                                padding=padding)
        mine = np.unique(np.asarray(msh.geometry.dofmaps[0])[np.asarray(new_cells)])
        new_nodal[mine] = n_k[mine]
        new_pts[np.asarray(new_cells)] = p_k

    if criterion_cells is None:
        criterion_cells = new_pts[..., 8].mean(axis=1) >= 0.5
    new = ExplicitModel(msh, body - 1, materials, model.effects, cfl=model.cfl, bbar=model.bbar,
                        friction=model.friction, criterion_cells=criterion_cells,
                        fused=model.fused,
                        threads=None if model._chooser is not None else model._threads)
    new.v[:] = new_nodal[:, 0:2]
    new.a[:] = new_nodal[:, 2:4]
    new.sig[:] = new_pts[..., :4]
    eqps, T = new_pts[..., 4].copy(), new_pts[..., 5].copy()
    failed = TR.clean_points(eqps, T, new_pts[..., 6])
    for name, val in (("eqps", eqps), ("T", T), ("failed", failed)):
        if len(getattr(new, name)):
            getattr(new, name)[:] = val
    # cell masses: the old mass each new cell overlaps (fem.remap; ρ0 × area would not
    # conserve mass, nor would the interpolated density), spread as a constant density
    rho_old = model.cell_mass.sum(axis=1) / np.where(model.area > 0.0, model.area, 1.0)
    rho = np.zeros(len(body))
    for old_cells, new_cells in pairs:
        nc_ = np.asarray(new_cells)
        m_c, cov = RM.overlap_masses(model.x, model.cells[np.asarray(old_cells)],
                                     rho_old[np.asarray(old_cells)], new.x, new.cells[nc_],
                                     covered=True)
        # a cell partly outside the old mesh (a re-sampled boundary): its covered part's
        # density over all of it, so the mass follows the net area (fem.resample keeps it)
        rho[nc_] = np.where(cov > 0.0, m_c / np.where(cov > 0.0, cov, 1.0),
                            m_c.sum() / max(cov.sum(), 1e-300))
    K.cell_mass_matrix(new.x, new.cells, rho, new.cell_mass)
    m_interp = float(new.cell_mass.sum())
    for old_cells, new_cells in pairs:  # one factor per body: its old mass (module doc)
        new.cell_mass[new_cells] *= (model.cell_mass[old_cells].sum()
                                     / new.cell_mass[new_cells].sum())
    K.scatter_mass(new.cells, new.cell_mass, new.alive, new.mass)
    dv = TR.point_volumes(msh)
    e_new = TR.elastic_energy(new.sig, dv, new.mats, new.mat_id)
    k_new = kinetic(new)
    if setup is not None:
        setup(new, bundle)
    # clock, running sums and energies go on; forces at the new state
    new.acc[...] = model.acc
    new.initialise()
    for key, val in vars(model.energy).items():
        setattr(new.energy, key, val)
    new.initial_mass = model.initial_mass
    new.time, new.step_count, new.dt_prev = model.time, model.step_count, model.dt_prev
    new.energy_time = model.energy_time
    new._pending = model._pending  # work, friction and penalty energy pending for t_{n+1}
    report = Report(k_old, k_new, e_old, e_new, m_old, float(new.cell_mass.sum()), m_interp,
                    eq_old,
                    float(eqps.max()) if len(new.eqps) else 0.0, len(old), len(body))
    new.energy.remesh += report.energy_lost
    report.wall_s = time.perf_counter() - t_start
    return new, new_nodal[:, 4:], report
