r"""One law, two callers: the engines call the pointwise laws of ``cutting.laws`` themselves.

1. Both engines' kernel modules hold the very function objects of ``cutting.laws`` (no copies),
   among them the whole material-point sequence ``material_update``, and both build their
   material table with the one ``cutting.laws.material_row``.
2. A material point driven through the FE model's quadrature-point stress update gives, to
   round-off, what the law gives when called directly: simple shear with spin,
   ``L = [[0, γ̇], [0, 0]]`` at γ̇ = 1e5 1/s, Δt = 1e-8 s, 3000 steps (ε̄p well past ε_L),
   on one cell of four quadrature points with B-bar on (a uniform L leaves it unchanged).
"""

import numpy as np
import pytest

from cutting import laws
from cutting.material import AL6061_T6

SHARED = ("material_update", "radial_return", "rotate_stress", "strain_increment",
          "tearing_increment", "elastic_update", "failed_update", "failed_stress",
          "failed_friction_update", "fail_if_torn", "elastic_energy_density")
#: what each engine must hold from cutting.laws (the rest reaches it through material_update)
MUST = {"material_update", "strain_increment", "elastic_energy_density"}


def _no_copies(module):
    """Every shared law the module names is the very object of cutting.laws; and no module
    of the engine defines a function of the same name (a copy)."""
    used = {n for n in SHARED if hasattr(module, n)}
    assert MUST <= used, MUST - used
    for name in used:
        assert getattr(module, name) is getattr(laws, name), name


def test_sph_kernels_hold_the_shared_laws():
    from sph import engine, physics

    _no_copies(physics)
    assert engine.material_row is laws.material_row  # one material table


def test_fem_kernels_hold_the_shared_laws():
    from fem import kernels, run

    _no_copies(kernels)
    assert run.material_row is laws.material_row  # one material table


def test_fem_quadrature_update_equals_the_pointwise_law():
    from fem import kernels as K

    m = AL6061_T6
    nq, dt, gdot, steps = 4, 1e-8, 1e5, 3000
    Lq = np.zeros((1, nq, 5))
    Lq[0, :, 1] = gdot  # ∂vx/∂y
    Lq[0, :, 4] = 1.0  # det J
    mats = laws.material_row(m)[None, :]
    cells = K.Cells(Lq, np.full(nq, 0.25), np.zeros(1, dtype=np.int64), mats,
                    np.ones(1, dtype=np.bool_), np.ones(1), np.zeros(1, dtype=np.bool_),
                    np.ones(1, dtype=np.bool_))
    pts = K.Points(np.zeros((1, nq, 4)), np.zeros((1, nq)), np.zeros((1, nq)),
                   np.zeros((1, nq), dtype=np.bool_), np.zeros((1, 4 * nq)))
    par = K.record(K.STRESS_PARAMS)
    par.dt, par.bbar, par.plastic, par.tearing = dt, True, True, True
    acc = K.record(K.ACCUMULATORS, 1)
    for _ in range(steps):
        K.update_stress(cells, pts, par, acc)
    s, eq, tt = (0.0, 0.0, 0.0, 0.0), 0.0, 0.0
    lam, G = m.lame_lambda, m.shear_modulus
    for _ in range(steps):
        dexx, deyy, dexy, wdt = laws.strain_increment(0.0, gdot, 0.0, 0.0, dt)
        s = laws.rotate_stress(*s, wdt)
        *s, eq, deq, _ = laws.radial_return(*s, dexx, deyy, dexy, eq, lam, G, *m.flow_params())
        tt += laws.tearing_increment(*s, deq, m.tearing_exponent)
    assert eq > 2 * m.luders_strain
    for q in range(nq):
        np.testing.assert_allclose(pts.sig[0, q], s, rtol=1e-12, atol=1e-6)
        assert pts.eqps[0, q] == pytest.approx(eq, rel=1e-12)
        assert pts.T[0, q] == pytest.approx(tt, rel=1e-12)


def test_both_engines_hold_the_one_contact_law():
    """The penalty + Coulomb law and the stiffness rule are cutting.contact's own objects in
    both engines' contact modules (no copy of the law in sph/ or fem/)."""
    from cutting import contact
    from fem import contact as fc
    from fem import kernels
    from fem import run as frun
    from sph import contact as sc
    from sph import engine, physics

    for mod in (sc, fc):
        for name in ("normal_force", "coulomb_friction"):
            assert getattr(mod, name) is getattr(contact, name), (mod.__name__, name)
    assert fc.spring_energy is contact.spring_energy
    assert engine.contact_stiffness is contact.contact_stiffness
    assert frun.contact_stiffness is contact.contact_stiffness
    # the former copies are gone from the physics modules
    for name in ("_friction", "rigid_contact", "body_contact", "body_contact_reaction"):
        assert not hasattr(physics, name), name
    for name in ("contact_rigid", "contact_deformable", "contact_segments", "_node_segment_force"):
        assert not hasattr(kernels, name), name
