"""Small set-ups shared by the FE tests (blocks of quads, materials, the step loop)."""

from __future__ import annotations

import numpy as np

from cutting import material


def al(**changes):
    """Al 6061-T6, optionally with changed constants (a plain elastic copy with no flow law
    when ``elastic=True``)."""
    elastic = changes.pop("elastic", False)
    m = material.AL6061_T6.replace(**changes)
    if elastic:
        m = m.replace(yield_stress=None, hardening_coefficient=None, hardening_exponent=None,
                      luders_strain=None, critical_tearing=None)
    return m


def block_model(nx, ny, lx, ly, mat, *, origin=(0.0, 0.0), perturb=0.0, seed=0, plastic=True,
                friction=None, effects=None, cfl=0.5, bbar=True):
    """An :class:`fem.model.ExplicitModel` of one block of ``mat``: the effects ``effects``
    (``{name: params}``), plus ``plasticity`` when ``plastic`` and ``friction`` (μ) when
    given."""
    from cutting.laws import material_row
    from fem.mesh import block_mesh
    from fem.model import ExplicitModel

    msh = block_mesh(nx, ny, lx, ly, origin=origin, perturb=perturb, seed=seed)
    fx = dict(effects or {})
    if plastic:
        fx.setdefault("plasticity", {})
    if friction is not None:
        fx.setdefault("friction", {})
    nc = msh.topology.index_map(2).size_local
    return ExplicitModel(msh, np.zeros(nc, dtype=np.int64), [material_row(mat, plastic=plastic)],
                         fx, cfl=cfl, bbar=bbar, friction=friction or 0.0)


def smooth_ramp(t, t_ramp):
    """0 → 1 over ``t_ramp`` with zero slope at both ends (½(1 − cos πt/t_ramp))."""
    return 1.0 if t >= t_ramp else 0.5 * (1.0 - np.cos(np.pi * t / t_ramp))
