"""Small set-ups shared by the FE tests (blocks of quads, materials, the step loop)."""

from __future__ import annotations

import math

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


def platen_bcs(m, bottom, top):
    """Plane-strain compression between platens: the ``bottom`` nodes stuck (v = 0), the
    ``top`` nodes' vertical velocity prescribed (a frictionless platen; the caller sets
    ``m.v_bc[top, 1]``), both driven (their reactions do the external work)."""
    m.prescribe(bottom, (0, 1), (0.0, 0.0))
    m.prescribe(top, (1,), (0.0,))
    m.driven = [top, bottom]


def platen_compression(m, mat, H):
    """:func:`platen_bcs` on the block ``m`` of height ``H`` (nodes at y = 0 and y = H), then
    the model initialised. Returns (bottom, top, V0): V0 = 2e-4 × the wave speed of ``mat``,
    the platen speed of the slow (quasi-static) compression tests."""
    bottom = m.nodes_where(lambda x, y: np.abs(y) < 1e-12)
    top = m.nodes_where(lambda x, y: np.abs(y - H) < 1e-12)
    platen_bcs(m, bottom, top)
    m.initialise()
    return bottom, top, 2e-4 * mat.wave_speed


def limit_load_ratio(m, top, V0, t_end, yield_stress):
    """Press the top platen down at ``V0`` (smooth ramp over 0.3 ``t_end``) until ``t_end``:
    the mean top pressure over the last 20 % (top reaction over the current mean width, area /
    height of the deformed block) divided by the plane-strain limit 2σ_y/√3."""
    loads = []
    while m.time < t_end:
        m.v_bc[top, 1] = -V0 * smooth_ramp(m.time, 0.3 * t_end)
        assert m.step()
        if m.time > 0.8 * t_end:
            width = m.area.sum() / m.x[top, 1].mean()
            loads.append(-m.reaction[top, 1].sum() / width)
    return float(np.mean(loads)) / (2 * yield_stress / math.sqrt(3))
