r"""The FE model's effect table: one row per effect (:mod:`cutting.effect_table`).

:class:`~fem.model.ExplicitModel` allocates, checkpoints, books energies, names its kernels and
fills its stress-update parameters (:data:`fem.kernels.STRESS_PARAMS`) from the rows of the
effects a scene switches on. Arrays of rows that are off are empty (size 0) rather than None:
the quadrature-point state travels to the compiled stress update in one record
(:class:`fem.kernels.Points`), and the parameters' switches keep the kernel from reading them.

Phases at which rows attach functions (``hooks``): ``forces`` — after contact, before the
reactions: any further nodal force, added to ``model.f_c`` (forces on the body, [N/m]).
Array sizes: ``"nc"`` cells, ``"nq"`` quadrature points per cell, ``"nn"`` geometry nodes.
"""

from __future__ import annotations

import math

import numpy as np

from cutting.effect_table import EffectTable, Row
from cutting.laws import M_C, M_PLASTIC, M_RHO

from . import kernels as K

ORDER = ("velocity_gradient", "bbar_dilatation", "jaumann_rotation", "radial_return",
         "hooke_update", "tearing_failure", "element_deletion", "bulk_viscosity",
         "internal_force", "rigid_contact", "deformable_contact", "coulomb_friction",
         "mass_scaling", "central_difference")
PHASES = ("forces",)
F8, B1 = np.float64, np.bool_


def _core_kernels(model):
    k = ["velocity_gradient", "jaumann_rotation", "internal_force", "central_difference"]
    if model.bbar:
        k.append("bbar_dilatation")
    if "plasticity" not in model.effects or not (model.mats[:, M_PLASTIC] > 0).all():
        k.append("hooke_update")
    if model.contact is not None:
        k.append("rigid_contact" if model.contact.kind == "rigid" else "deformable_contact")
    return tuple(k)


def _setup_plasticity(model, p):
    model.par.plastic = True


def _setup_failure(model, p):
    model.par.tearing = True
    model.par.failure = True


def _setup_deletion(model, p):
    """``criterion`` 'eqps' or 'tearing'; ``critical`` the cell-mean value at which a cell dies
    (tearing without ``critical`` given: the material's T_crit, flagged by ``critical`` ≤ 0)."""
    par = model.par
    par.delete = K.DELETE_EQPS if p["criterion"] == "eqps" else K.DELETE_TEARING
    crit = p["critical"]
    if crit is None:
        crit = 1.0 if par.delete == K.DELETE_EQPS else -1.0
    par.critical = float(crit)
    if par.delete == K.DELETE_TEARING:
        par.tearing = True
        par.failure = False  # the cell dies on the criterion: no point-wise failure


def _setup_viscosity(model, p):
    model.par.b1, model.par.b2 = float(p["linear"]), float(p["quadratic"])


def _setup_mass_scaling(model, p):
    """Density × f (wave speed / √f, so the stable step grows by √f)."""
    f = float(p["factor"])
    model.mass_factor = f
    model.mats[:, M_RHO] *= f
    model.mats[:, M_C] /= math.sqrt(f)


def _setup_friction(model, p):
    model.mu = float(model.friction)


def _acc(field):
    return lambda model: float(model.acc[0][field])


TABLE = EffectTable("fem", order=ORDER, phases=PHASES, rows=[
    Row(None, arrays={"v": (("nn", 2), F8), "a": (("nn", 2), F8), "f_int": (("nn", 2), F8),
                      "f_c": (("nn", 2), F8), "ft": (("nn", 2), F8), "reaction": (("nn", 2), F8),
                      "sig": (("nc", "nq", 4), F8), "dead_now": (("nc",), B1)},
        kernels=_core_kernels,
        checkpoint=("x", "v", "a", "f_int", "f_c", "ft", "sig", "alive", "mass", "sig_force",
                    "reaction")),
    Row("plasticity", arrays={"eqps": (("nc", "nq"), F8)}, kernels=("radial_return",),
        checkpoint=("eqps",), setup=_setup_plasticity),
    Row("failure", arrays={"T": (("nc", "nq"), F8), "failed": (("nc", "nq"), B1)},
        kernels=("tearing_failure",), checkpoint=("T", "failed"), setup=_setup_failure),
    Row("element_deletion", arrays={"T": (("nc", "nq"), F8)}, params=("criterion", "critical"),
        kernels=("element_deletion",), checkpoint=("T",), setup=_setup_deletion),
    Row("artificial_viscosity", params=("linear", "quadratic"), kernels=("bulk_viscosity",),
        setup=_setup_viscosity),
    Row("mass_scaling", params=("factor",), kernels=("mass_scaling",),
        setup=_setup_mass_scaling),
    Row("friction", kernels=("coulomb_friction",), setup=_setup_friction),
    # the elastic tool is a body of cells, meshed and clamped by fem.run; nothing to add here
    Row("elastic_tool"),
    # remeshing replaces the model between steps (fem.run.FEEngine, fem.remesh_scene)
    Row("remeshing", params=("threshold", "every", "boundary")),
])
