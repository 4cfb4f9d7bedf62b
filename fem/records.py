r"""Records of the FE model: what its compiled stress update reads and accumulates, and the
energy and distortion bookkeeping (no dolfinx here).

Numba side: :data:`Cells` and :data:`Points` (namedtuples of arrays) carry the cell and
quadrature-point arrays into :func:`fem.kernels.update_stress`; :data:`STRESS_PARAMS` (a
record, one per model, filled from the effect table :mod:`fem.effects`) its switches and
constants; :data:`ACCUMULATORS` what it sums; :data:`DISTORTION` what
:func:`fem.kernels.inspect_cells` reports of an inverted cell. :func:`record` makes them.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass

import numpy as np

#: the cell arrays the stress update reads: ``L`` (nc, nq, 5), ``wq`` (nq,) weights,
#: ``mat_id`` (nc,), ``mats`` the material table (:func:`cutting.laws.material_row`),
#: ``alive`` (nc,) bool, ``ell`` (nc,) characteristic length [m], ``dead_now`` (nc,) bool out,
#: ``crit`` (nc,) bool: the failure criterion (tearing, failure, element death) may act here —
#: the locus of the scene's separation model (:func:`cutting.separation.locus`)
Cells = namedtuple("Cells", "L wq mat_id mats alive ell dead_now crit")
#: the quadrature-point state: ``sig`` (nc, nq, 4), ``eqps``, ``T`` (nc, nq), ``failed``
#: (nc, nq) bool — size 0 when their effect is off — and ``sig_force`` (nc, nq*4) out
Points = namedtuple("Points", "sig eqps T failed sig_force")

#: element-deletion criteria (``STRESS_PARAMS.delete``)
DELETE_NONE, DELETE_EQPS, DELETE_TEARING = 0, 1, 2
#: switches and constants of the stress update, filled from the effect table (fem.effects)
STRESS_PARAMS = np.dtype([
    ("dt", "f8"),           # time step of the increment [s]
    ("bbar", "?"),          # mean-dilatation (B-bar) volumetric strain
    ("plastic", "?"),       # radial return on plastic materials (effect plasticity)
    ("tearing", "?"),       # integrate the tearing parameter T
    ("failure", "?"),       # T ≥ T_crit: the point fails (effect failure)
    ("b1", "f8"),           # linear bulk-viscosity coefficient (0: off)
    ("b2", "f8"),           # quadratic bulk-viscosity coefficient
    ("delete", "i8"),       # DELETE_NONE | DELETE_EQPS | DELETE_TEARING (effect element_deletion)
    ("critical", "f8"),     # cell-mean criterion at which a cell dies (≤ 0: the material's T_crit)
])
#: what the stress update accumulates per unit width [J/m] (``dt_min``: CFL scale [s])
ACCUMULATORS = np.dtype([
    ("plastic", "f8"),      # plastic work, running sum
    ("viscous", "f8"),      # bulk-viscosity dissipation, running sum
    ("elastic", "f8"),      # elastic energy of the live cells now
    ("elastic_dead", "f8"), # elastic energy of cells deleted since the last read (then reset)
    ("internal", "f8"),     # internal work ∫σ:dε, running sum (diagnostic)
    ("released", "f8"),     # elastic energy released by points failing, running sum
    ("dt_min", "f8"),       # min ℓ/c (√(1+ξ²) − ξ) over live cells, for the next step
])


def record(dtype, n: int | None = None):
    """A zeroed record of ``dtype`` with attribute access (``n``: an array of n records, as
    the accumulators are passed, so the kernel can write them)."""
    arr = np.zeros(1 if n is None else n, dtype).view(np.recarray)
    return arr[0] if n is None else arr


#: an inverted cell found by :func:`inspect_cells` (``hmin``: the CFL scale min ℓ/c [s])
DISTORTION = np.dtype([("cell", "i8"), ("corner", "i8"), ("j00", "f8"), ("j01", "f8"),
                       ("j10", "f8"), ("j11", "f8"), ("det", "f8"), ("cx", "f8"),
                       ("cy", "f8"), ("hmin", "f8")])


@dataclass
class Energies:
    """Energy bookkeeping per unit width [J/m]."""

    external_work: float = 0.0
    kinetic: float = 0.0
    elastic: float = 0.0
    plastic: float = 0.0
    friction: float = 0.0
    viscous: float = 0.0
    penalty: float = 0.0      # stored in the contact springs (part of 'other')
    mass_lost: float = 0.0    # kinetic + elastic energy carried away by deleted cells
    released: float = 0.0     # elastic energy released by points failing (part of 'other')
    remesh: float = 0.0       # kinetic + elastic energy lost in state transfers (fem.restart)
    internal_work: float = 0.0
    initial_kinetic: float = 0.0  # the workpiece starts at the cutting speed

    def as_row(self) -> dict:
        """History/summary terms; the initial kinetic energy counts as work put in (the
        driven boundaries hold the workpiece at the cutting speed from t = 0)."""
        return {"external_work": self.external_work + self.initial_kinetic,
                "kinetic": self.kinetic,
                "elastic": self.elastic, "plastic": self.plastic, "friction": self.friction,
                "viscous": self.viscous,
                "other": self.penalty + self.mass_lost + self.released + self.remesh}


@dataclass
class Distortion:
    """The cell that stopped the run: where and when, with its corner Jacobian, and why
    (``reason``: an inverted cell, or the step collapse of :data:`fem.run.DT_COLLAPSE`)."""

    step: int
    time: float
    cell: int
    corner: int
    centroid: list
    jacobian: list
    det: float
    reason: str = "a cell turned inside out (oriented det J <= 0 at a corner)"

    def as_dict(self) -> dict:
        return {"step": self.step, "time": self.time, "cell": self.cell, "corner": self.corner,
                "centroid": self.centroid, "jacobian": self.jacobian, "det_J": self.det,
                "reason": self.reason}

    @classmethod
    def of_record(cls, b, step: int, time: float) -> Distortion:
        """From the :data:`DISTORTION` record ``b`` of :func:`fem.kernels.inspect_cells`."""
        return cls(step=step, time=time, cell=int(b.cell), corner=int(b.corner),
                   centroid=[float(b.cx), float(b.cy)],
                   jacobian=[[float(b.j00), float(b.j01)], [float(b.j10), float(b.j11)]],
                   det=float(b.det))

    @classmethod
    def of_cell(cls, x, sign0: float, cell: int, step: int, time: float) -> Distortion:
        """The corner of the quad ``x`` (4, 2) (dolfinx order) with the smallest oriented
        Jacobian ``sign0 · det J``, ``J = [x_b − x_a, x_d − x_c]`` at each corner."""
        dets, jacs = [], []
        for a, b, cc, d in ((0, 1, 0, 2), (0, 1, 1, 3), (2, 3, 0, 2), (2, 3, 1, 3)):
            J = np.column_stack([x[b] - x[a], x[d] - x[cc]])
            jacs.append(J)
            dets.append(sign0 * np.linalg.det(J))
        k = int(np.argmin(dets))
        return cls(step=step, time=time, cell=cell, corner=k, centroid=x.mean(axis=0).tolist(),
                   jacobian=jacs[k].tolist(), det=float(dets[k]))
