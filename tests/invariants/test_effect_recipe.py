r"""The recipe of CONTRIBUTING.md: an effect added from outside the engines runs in both.

A test effect ``test_body_force`` — a uniform body force per unit mass ``g`` [m/s²] on every
particle / node — is registered here and only here: one registry entry
(:func:`cutting.effects.register`), its "kernel" (a function adding ``m g`` to the forces),
and one row in each engine's effect table (``sph.effects.TABLE``, ``fem.effects.TABLE``) with
the array it allocates (its work ``W = Σ_steps m g·v Δt``), the parameter it reads, the kernel
it names, the state it checkpoints and the energy term it books (external work).

Exact problem: a free, stress-free elastic block, every point at rest, under ``g = (0, −g)``.
The motion is a uniform translation with no strain, so the stress stays zero and each point
has ``a = g``. The leapfrog / central-difference velocity after n steps is the sum of its
kicks, ``v = g (t_{n−1} + t_n)/2`` (the mid-step times: half-kick first, then
(Δt_{k−1} + Δt_k)/2 per step), to round-off, whatever the step sequence; the booked work then
equals the kinetic energy ½ M |v|² up to the leapfrog's O(Δt) offset between v at half steps.
"""

import numpy as np
import pytest

from cutting import effects
from cutting.effect_table import Row
from tests.fem.helpers import al

G = 2.0e4  # m/s²: large, so that a short run moves the block measurably


@pytest.fixture
def body_force():
    """Register the effect and its rows; remove them afterwards."""
    from sph import effects as sfx

    eff = effects.register(effects.effect(
        "test_body_force", "uniform body force per unit mass (a test of the effect recipe)",
        sph={"g": effects.Param(9.81, "acceleration [m/s²], along −y", ge=0.0)},
        fem={"g": effects.Param(9.81, "acceleration [m/s²], along −y", ge=0.0)}))

    def setup(engine, p):
        engine.bf_g = float(p["g"])

    def sph_kernel(sim, dt):
        sim.force[:, 1] -= sim.minert * sim.bf_g
        sim.bf_w -= sim.minert * sim.bf_g * sim.v[:, 1] * dt

    sfx.TABLE.register(Row("test_body_force", arrays={"bf_w": (("n",), np.float64)},
                           params=("g",), kernels=("body_force",), checkpoint=("bf_w",),
                           energies={"external_work": "bf_w"}, hooks={"forces": sph_kernel},
                           setup=setup))
    fem_tables = []
    try:
        from fem import effects as ffx
    except ImportError:  # pragma: no cover - dolfinx missing
        ffx = None
    if ffx is not None:
        def fem_kernel(model, dt):
            model.f_c[:, 1] -= model.mass * model.bf_g
            model.bf_w -= model.mass * model.bf_g * model.v[:, 1] * dt

        ffx.TABLE.register(Row("test_body_force", arrays={"bf_w": (("nn",), np.float64)},
                               params=("g",), kernels=("body_force",), checkpoint=("bf_w",),
                               energies={"external_work": "bf_w"},
                               hooks={"forces": fem_kernel}, setup=setup))
        fem_tables.append(ffx.TABLE)
    orders = [sfx.TABLE.order, *(t.order for t in fem_tables)]
    yield eff
    effects.unregister("test_body_force")
    sfx.TABLE.unregister("test_body_force")
    for t in fem_tables:
        t.unregister("test_body_force")
    # unregistering leaves the tables as they were: no row, no kernel name in the step order
    for table, order in zip([sfx.TABLE, *fem_tables], orders, strict=True):
        assert "test_body_force" not in table.effects() and "body_force" not in table.order
        assert order != table.order and "body_force" in order


def _check_free_fall(v, sig, t, dt_prev, energies):
    """The closed form of the module docstring for velocities ``v`` (n, 2) at time ``t`` after
    a last step ``dt_prev``; stress ``sig`` zero; booked work ≈ kinetic energy (the leapfrog
    offset between half-step velocities is one step in 60, so 5 %)."""
    v_exact = -G * (t - 0.5 * dt_prev)
    np.testing.assert_allclose(v[:, 1], v_exact, rtol=1e-10)
    np.testing.assert_allclose(v[:, 0], 0.0, atol=1e-12 * abs(v_exact))
    assert np.abs(sig).max() < 1e-6 * al().yield_stress
    assert energies["external_work"] == pytest.approx(energies["kinetic"], rel=0.05)
    assert abs(energies["balance_error"]) < 0.05


def test_registry_parses_the_new_effect(body_force):
    """The scene layer knows it: parameters checked and defaulted, per engine."""
    got = effects.resolve({"test_body_force": {"g": G}}, {}, "sph")
    assert got == {"test_body_force": {"g": G}}
    assert effects.resolve({"test_body_force": {}}, {}, "fem") == {"test_body_force": {"g": 9.81}}
    with pytest.raises(Exception, match="must be >="):
        effects.parse_table({"test_body_force": {"g": -1.0}}, engine=None, prefix="effects")


def test_sph_runs_the_new_effect(body_force):
    from sph.engine import Body, Simulation

    s = 1e-4
    X, Y = np.meshgrid(np.arange(6) * s, np.arange(6) * s)
    block = Body("block", np.column_stack([X.ravel(), Y.ravel()]), s, al(elastic=True))
    off = Simulation([block], {})
    assert off.bf_w is None  # the table declares it; the effect is off: not allocated
    assert "body_force" not in off.kernels
    sim = Simulation([block], {"test_body_force": {"g": G}})
    assert "body_force" in sim.kernels and sim.bf_w.shape == (sim.n,)
    assert "bf_w" in sim.state_dict()
    for _ in range(60):
        sim.step()
    _check_free_fall(sim.v, sim.sig, sim.t, sim._dt_prev, sim.energies())


@pytest.mark.fem
def test_fem_runs_the_new_effect(body_force):
    from tests.fem.helpers import block_model

    off = block_model(3, 3, 1e-3, 1e-3, al(elastic=True), plastic=False)
    assert off.bf_w is None and "body_force" not in off.kernels
    m = block_model(3, 3, 1e-3, 1e-3, al(elastic=True), plastic=False,
                    effects={"test_body_force": {"g": G}})
    assert "body_force" in m.kernels and m.bf_w.shape == (m.nn,)
    assert "bf_w" in m.state_dict()
    m.initialise()
    for _ in range(60):
        assert m.step()
    _check_free_fall(m.v, m.sig, m.time, m.dt_prev, m.energies())
