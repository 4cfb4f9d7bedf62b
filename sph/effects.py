r"""The SPH engine's effect table: one row per effect (:mod:`cutting.effect_table`).

:class:`~sph.engine.Simulation` allocates, checkpoints, books energies and names its kernels from
the rows of the effects a scene switches on; nothing about an effect is written in the engine.
The fused particle kernels of :mod:`sph.physics` receive ``None`` for the arrays of the rows that
are off and numba compiles them with those branches pruned.

Phases of the step at which rows attach functions (``hooks``), in step order:
``smoothing`` (after the stress update, before the stress matrix: conservative smoothing),
``tearing`` (after smoothing, before the stress matrix: tearing-parameter failure,
:mod:`sph.tearing`), ``contact`` (after the internal force: tool contact), ``forces`` (after
contact: any further force on the particles, added to ``sim.force``; particle shifting,
:mod:`sph.shifting`, moves the particles there, after the forces at their old positions are
known). Array sizes: ``"n"`` particles.
"""

from __future__ import annotations

import math

import numpy as np

from cutting.effect_table import EffectTable, Row

from . import contact as ct
from .shifting import shift_pass, surface_pass
from .smoothing import conservative_smoothing
from .tearing import tearing_failure

#: the step's compiled phases, in order (``Simulation.kernels`` lists those switched on)
ORDER = ("neighbour_search", "velocity_gradient", "continuity", "jaumann_rotation",
         "kernel_correction", "radial_return", "hooke_update", "tearing_failure",
         "internal_force", "monaghan_viscosity", "monaghan_artificial_stress", "body_contact",
         "rigid_contact", "coulomb_friction", "particle_shifting", "conservative_smoothing",
         "mass_scaling", "kick", "drift")
PHASES = ("smoothing", "tearing", "contact", "forces")
F8, U1 = np.float64, np.uint8


def _core_kernels(sim):
    k = ["neighbour_search", "velocity_gradient", "continuity", "jaumann_rotation",
         "internal_force", "kick", "drift"]
    if "plasticity" not in sim.effects or any(not m.plastic for m in sim.materials):
        k.append("hooke_update")
    return tuple(k)


def _setup_viscosity(sim, p):
    sim.av = np.array([p["alpha"], p["beta"]])


def _setup_stress(sim, p):
    sim.as_eps, sim.as_n = float(p["epsilon"]), float(p["exponent"])


def _setup_smoothing(sim, p):
    sim.cs_coef = float(p["coefficient"])


def _setup_mass_scaling(sim, p):
    sim.mass_factor = float(p["factor"])


def _smooth(sim, dt):
    """Wen–Hicks–Swegle smoothing of velocity (coefficient / √f under mass scaling: its viscous
    stress then does not depend on f) and of the step's stress increment."""
    if dt == 0.0:
        return
    nl = sim.nl
    conservative_smoothing(sim.x, sim.v, sim.vol, sim.minert, sim.sig, sim._dsig, sim.S, sim._iS,
                           nl.pj, nl.pn, nl.pW, sim.cs_coef / math.sqrt(sim.mass_factor), sim.cs_coef,
                           sim.failed, sim.mat_id, sim.mats, sim._v2, sim._sig2, sim.cs_w,
                           sim.other_w)
    sim.v, sim._v2 = sim._v2, sim.v
    sim.sig, sim._sig2 = sim._sig2, sim.sig


def _tear(sim, dt):
    """Tearing parameter from the kernel-averaged stress, failure where ``sim.tear_active``."""
    if dt == 0.0:
        return
    nl = sim.nl
    tearing_failure(sim.x, sim.h, sim.vol, sim.mass, sim.rho, sim.sig, nl.nbr, nl.nn, sim.deq,
                    sim.T, sim.failed, sim.tear_active, sim.mat_id, sim.mats, sim.other_w,
                    sim.tear_smooth, sim.eqps, sim.parted if sim.pair_parting else None,
                    sim.tool_geometry if sim.pair_parting else None, sim.crack_zone or 0.0,
                    sim.side if sim.pair_parting else None)


def _setup_failure(sim, p):
    """The stress the criterion reads: as given, else the particle's own on a prescribed locus
    (``sim.tear_active`` set: the separation model ``cut_line``) and the kernel average where
    the criterion acts everywhere (``material``) — see :mod:`sph.tearing`. With the ``crack``
    separation model (``sim.crack_zone`` [m] set: pairs part, :mod:`sph.tearing`) also each
    particle's side of the cut line (``sim.side``: +1 above y = 0, −1 below, 0 off the
    workpiece; from the initial positions; a particle that parts takes the side it is on
    then)."""
    stress = p["stress"] or ("particle" if sim.tear_active is not None else "kernel_average")
    sim.tear_smooth = stress == "kernel_average"
    sim.tear_stress = stress
    sim.pair_parting = sim.crack_zone is not None
    if sim.pair_parting:
        on = sim.body == (sim.work if sim.work >= 0 else 0)
        sim.side[:] = np.where(on, np.where(sim.X[:, 1] > 0.0, 1, -1), 0)


def _contact(sim, dt):
    """Penalty contact (and Coulomb friction) of the workpiece on the tool (:mod:`sph.contact`,
    the law of :mod:`cutting.contact`)."""
    if sim.tool < 0:
        ct.rigid_contact(sim.x, sim.v, sim.spacing, sim.body, sim.work, sim.tool_geometry,
                         sim.tool_box, sim.k_contact, sim.mu, dt, sim.force, sim.fc, sim.cpt,
                         sim.pen, sim.ft, sim.fric_w, sim.other_w)
    else:
        nl = sim.nl
        ct.body_contact(sim.x, sim.v, sim.X, sim.spacing, sim.h, sim.body, sim.work, sim.tool,
                        nl.xnbr, nl.xnn, sim.tool_geometry, sim.k_contact, sim.mu, dt, sim.force,
                        sim.fc, sim.cpt, sim.pen, sim.wsum, sim.ft, sim.fric_w, sim.other_w)
        ct.body_contact_reaction(sim.x, sim.h, sim.body, sim.tool, nl.xnbr, nl.xnn, sim.fc,
                                 sim.wsum, sim.force)


def _setup_friction(sim, p):
    sim.mu = float(sim.friction)


def _setup_shifting(sim, p):
    """Constants of the shift; ``sim.shift_mask``: the particles it may move — those of the
    body in contact with the tool (every body without a tool: an elastic tool is not shifted)
    with no prescribed velocity component, off the separation locus (``sim.tear_active``: the
    particles that carry a prescribed parting line stay material points)."""
    sim.ps_coef, sim.ps_cap = float(p["coefficient"]), float(p["max_shift"])
    sim.ps_rep, sim.ps_surface = float(p["repulsion"]), float(p["surface"])
    sim.ps_every = int(p["every"])
    free = sim.fix.sum(1) == 0
    if sim.work >= 0:
        free &= sim.body == sim.work
    if sim.tear_active is not None:  # the separation locus stays material
        free &= sim.tear_active == 0
    sim.shift_mask = free.astype(np.uint8)
    sim._ps_idx = np.flatnonzero(free)  # the RMS speed's particles, a take and not a mask


def _shift(sim, dt):
    """Particle shifting (:mod:`sph.shifting`) with U the RMS speed of the particles it may
    move; the new state is copied into the engine's arrays."""
    if dt == 0.0 or len(sim._ps_idx) == 0:
        return
    # every k steps, by the time since the last shift (``ps_clock``: [time, steps] since then)
    clock = sim.ps_clock
    clock[0] += dt
    clock[1] += 1.0
    if clock[1] < sim.ps_every:
        return
    dt = float(clock[0])
    clock[:] = 0.0
    nl = sim.nl
    # the RMS speed: a take and two products (numpy's axis-1 sum of an (n, 2) array took
    # ~200 of the ~230 µs this line took at 10k particles; the same values, bit for bit)
    w = np.take(sim.v, sim._ps_idx, axis=0)
    U = math.sqrt(float((w[:, 0] * w[:, 0] + w[:, 1] * w[:, 1]).mean()))
    np.divide(sim.mass, sim.rho, out=sim._psV)  # the volumes after this step's continuity
    surface_pass(sim.x, sim.h, sim._psV, nl.pj, nl.pn, nl.pF, nl.pW, sim.ps_S, sim.ps_n,
                 sim.ps_uni)
    shift_pass(sim.x, sim.v, sim.rho, sim.mass, sim._psV, sim.minert, sim.h, sim.spacing, sim.sig,
               sim.eqps, sim.T, sim.failed, nl.pj, nl.pn, nl.pF, nl.pW, sim.shift_mask, sim.ps_S,
               sim.ps_n, sim.ps_uni,
               sim.ps_coef * U * dt, sim.ps_cap, sim.ps_rep, 1.0 / sim.h_over_dx,
               sim.ps_surface, sim.mat_id, sim.mats, sim._x2, sim._pv2, sim._rho2, sim._psig2,
               sim._eq2 if sim.eqps is not None else None,
               sim._T2 if sim.T is not None else None, sim.shift_dr, sim.shift_w)
    np.copyto(sim.x, sim._x2)
    np.copyto(sim.v, sim._pv2)
    np.copyto(sim.rho, sim._rho2)
    np.copyto(sim.sig, sim._psig2)
    if sim.eqps is not None:
        np.copyto(sim.eqps, sim._eq2)
    if sim.T is not None:
        np.copyto(sim.T, sim._T2)


def _has_tool(sim):
    return sim.tool_geometry is not None


TABLE = EffectTable("sph", order=ORDER, phases=PHASES, rows=[
    Row(None, arrays={"L": (("n", 4), F8), "A": (("n", 4), F8), "force": (("n", 2), F8),
                      "reaction": (("n", 2), F8), "ext_w": (("n",), F8),
                      "other_w": (("n",), F8)},
        kernels=_core_kernels,
        checkpoint=("x", "v", "rho", "sig", "force", "reaction", "ext_w", "other_w", "A", "L",
                    "vfix"),
        energies={"external_work": "ext_w", "other": "other_w"}),
    Row("plasticity", arrays={"eqps": (("n",), F8), "wp": (("n",), F8)},
        kernels=("radial_return",), checkpoint=("eqps", "wp"), energies={"plastic": "wp"}),
    Row("failure", arrays={"T": (("n",), F8), "failed": (("n",), U1), "deq": (("n",), F8),
                           "parted": (("n",), U1), "pcn": (("n",), np.int32),
                           "side": (("n",), np.int8)},
        params=("stress",), kernels=("tearing_failure",),
        checkpoint=("T", "failed", "parted", "side"),
        hooks={"tearing": _tear}, setup=_setup_failure),
    Row("kernel_correction", arrays={"C": (("n", 4), F8)}, kernels=("kernel_correction",),
        checkpoint=("C",)),
    Row("artificial_viscosity", arrays={"visc_w": (("n",), F8)}, params=("alpha", "beta"),
        kernels=("monaghan_viscosity",), checkpoint=("visc_w",), energies={"viscous": "visc_w"},
        setup=_setup_viscosity),
    Row("artificial_stress", arrays={"R": (("n", 3), F8), "as_w": (("n",), F8)},
        params=("epsilon", "exponent"), kernels=("monaghan_artificial_stress",),
        checkpoint=("R", "as_w"), energies={"other": "as_w"}, setup=_setup_stress),
    Row("conservative_smoothing",
        arrays={"S": (("n",), F8), "_iS": (("n",), F8), "cs_w": (("n",), F8),
                "_v2": (("n", 2), F8), "_sig2": (("n", 4), F8), "_dsig": (("n", 4), F8)},
        params=("coefficient",), kernels=("conservative_smoothing",), checkpoint=("S", "cs_w"),
        energies={"viscous": "cs_w"}, hooks={"smoothing": _smooth}, setup=_setup_smoothing),
    Row("particle_shifting",
        arrays={"shift_w": (("n",), F8), "shift_dr": (("n", 2), F8), "ps_S": (("n",), F8),
                "ps_n": (("n", 2), F8), "ps_uni": (("n",), U1), "_x2": (("n", 2), F8),
                "_pv2": (("n", 2), F8), "_rho2": (("n",), F8), "_psig2": (("n", 4), F8),
                "_eq2": (("n",), F8), "_T2": (("n",), F8), "_psV": (("n",), F8),
                "ps_clock": ((2,), F8)},
        params=("coefficient", "max_shift", "repulsion", "surface", "every"),
        kernels=("particle_shifting",), checkpoint=("shift_w", "ps_clock"),
        energies={"other": "shift_w"}, hooks={"forces": _shift}, setup=_setup_shifting),
    Row("mass_scaling", params=("factor",), kernels=("mass_scaling",),
        setup=_setup_mass_scaling),
    Row(None, when=_has_tool,
        arrays={"fc": (("n", 2), F8), "cpt": (("n", 2), F8), "pen": (("n",), F8)},
        kernels=lambda sim: ("body_contact",) if sim.tool >= 0 else ("rigid_contact",),
        checkpoint=("pen", "fc", "cpt"),
        energies={"other": lambda sim: 0.5 * sim.k_contact * float(np.sum(sim.pen ** 2))},
        hooks={"contact": _contact}),
    Row(None, when=lambda sim: _has_tool(sim) and sim.tool >= 0,
        arrays={"wsum": (("n",), F8)}, checkpoint=("wsum",)),
    # the elastic tool is a body of particles, set up by sph.builder; nothing to add here
    Row("elastic_tool"),
    Row("friction", when=_has_tool, arrays={"fric_w": (("n",), F8), "ft": (("n", 2), F8)},
        kernels=("coulomb_friction",), checkpoint=("fric_w", "ft"),
        energies={"friction": "fric_w"}, setup=_setup_friction),
])
