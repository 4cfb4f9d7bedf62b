"""The fused FE pass (:mod:`fem.fused`) against the dolfinx reference path.

The reference: the velocity gradient through the ``fem.Expression`` and the internal force by
assembling the one compiled form (:class:`fem.forms.ForceForms`), with
:func:`fem.kernels.update_stress` between them. The fused pass computes the same from the
geometry directly, calling the same per-cell stress update. Tolerances are relative to the
max-norm of the reference field; the two differ only in the order of floating-point operations
(measured: ~5e-15 for L and f on one state).
"""

import numba
import numpy as np
import pytest

from tests.fem.helpers import al, block_model

pytestmark = pytest.mark.fem

DEATH = {"element_deletion": {"criterion": "eqps", "critical": 0.05}}


def _stressed_block(seed=3, nx=12, ny=8):
    """A ``nx`` × ``ny`` (default 12 × 8) block of [0, 2 mm] × [0, 1 mm] of Al 6061-T6,
    interior nodes moved randomly by
    up to 30 % of the spacing (a distorted mesh), deletion at cell-mean ε̄p ≥ 0.05; a state
    from three reference increments of Δt = 2 µs under ``v = (γ̇ y max(2x/W − 1, 0), 0) +
    noise``, γ̇ = 1e4 1/s, W = 2 mm, noise 0.2 % of γ̇·H (no shear on the left half, a shear
    growing to ~2 % per increment at the right edge: elastic points left, plastic right), then
    five cells killed by hand (dead: alive false, zero stress). The velocity gets a fresh
    noise."""
    m = block_model(nx, ny, 2e-3, 1e-3, al(), perturb=0.3, seed=seed, effects=DEATH)
    m.fused = False
    rng = np.random.default_rng(seed)
    gdot, H, W = 1e4, 1e-3, 2e-3

    def shear():
        ramp = np.clip(2.0 * m.x[:, 0] / W - 1.0, 0.0, None)  # 0 on the left half
        m.v[:, 0] = gdot * m.x[:, 1] * ramp + 2e-3 * gdot * H * rng.standard_normal(m.nn)
        m.v[:, 1] = 2e-3 * gdot * H * rng.standard_normal(m.nn)

    for _ in range(3):
        shear()
        m.inspect()
        m.eval_velocity_gradient()
        m.update_stress(2e-6)
    dead = rng.choice(m.nc, 5, replace=False)
    m.alive[dead] = False
    m.sig[dead] = 0.0
    m.sig_force[dead] = 0.0
    shear()
    m.inspect()
    return m


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def test_fused_internal_force_equals_the_assembled_form():
    """Problem: the distorted, plastically sheared block of :func:`_stressed_block` (some points
    past yield, five dead cells; force stress ``σ̃`` the B-bar shifted stress the stress update
    wrote). ``f_a = ∫ σ̃ : ∇w_a dv`` by :func:`fem.fused.internal_force` (from the node
    coordinates and the cell node lists) equals the dolfinx-assembled form at every node to
    1e-12 of max |f| (round-off: the two sum the same products in another order)."""
    from fem import fused as F

    m = _stressed_block()
    assert (m.eqps > 0).sum() > 50 and (m.eqps == 0).sum() > 50  # plastic and elastic
    assert (~m.alive).sum() == 5
    assert np.abs(m.sig_force).max() > 1e8
    ref = m.internal_force().copy()
    f = np.zeros_like(ref)
    F.internal_force(m.x, m.cells, m.qpoints, m.wq, m.nc_owned, m.alive, m.sig_force, m._fe,
                     *m._gather, f)
    assert _rel(f, ref) <= 1e-12


def _pair(seed=3, nx=12, ny=8):
    a, b = _stressed_block(seed, nx, ny), _stressed_block(seed, nx, ny)
    # cells about to die: put their ε̄p past the critical 0.05 (they die in this increment)
    live = np.flatnonzero(a.alive)[:3]
    for m in (a, b):
        m.eqps[live] = 0.06
    return a, b, live


def test_fused_pass_equals_reference_gradient_and_stress_update():
    """Problem: the state of :func:`_stressed_block`, copied twice, with three live cells'
    ε̄p set past the critical 0.05 (they die in this increment). One increment of Δt = 2 µs on
    the same geometry (mid-step = end geometry here): the reference (Expression → update_stress
    → assembled form) and the fused pass give the same velocity gradient and det J on the live
    cells, stress, ε̄p, force stress, nodal force (all to 1e-12 of their max-norm), energy sums
    and CFL scale (1e-12 relative), and exactly the same cells dying (the three, and any other
    whose mean ε̄p crosses 0.05 now) and dead."""
    from fem import fused as F

    ref, fu, dying = _pair()
    ref.eval_velocity_gradient()
    ref.stress_and_force(2e-6)
    fu.fused = True
    F.keep_geometry(fu.x, fu.x_half)
    fu.stress_and_force(2e-6)
    live = fu.alive | fu.dead_now  # the cells that were live at the start of the increment
    assert _rel(fu.L[live], ref.L[live]) <= 1e-12
    np.testing.assert_array_equal(fu.dead_now, ref.dead_now)
    np.testing.assert_array_equal(fu.alive, ref.alive)
    assert fu.dead_now[dying].all()
    assert (ref.eqps[fu.alive] > 0).any()
    for name in ("sig", "eqps", "sig_force", "f_int"):
        assert _rel(getattr(fu, name), getattr(ref, name)) <= 1e-12, name
    for k in ("plastic", "elastic", "elastic_dead", "internal", "dt_min"):
        assert fu.acc[0][k] == pytest.approx(ref.acc[0][k], rel=1e-12, abs=0.0), k


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_fused_pass_is_the_same_on_one_and_two_threads():
    """Problem: as the previous test on a 40 × 16 block (640 cells: three chunks of
    :data:`fem.fused.CHUNK` = 256, so the two threads share the chunks and the node gather).
    The fused pass on two numba threads gives bit for bit the result on one (chunks own their
    cells; sums in chunk order; the force gathered per node in cell order)."""
    from fem import fused as F

    one, two, _ = _pair(nx=40, ny=16)
    assert one.nc > 2 * F.CHUNK
    two.threads = 2
    for m in (one, two):
        m.fused = True
        F.keep_geometry(m.x, m.x_half)
        m.stress_and_force(2e-6)
    for name in ("L", "sig", "eqps", "sig_force", "f_int", "alive"):
        np.testing.assert_array_equal(getattr(two, name), getattr(one, name), name)
    assert two.acc.tobytes() == one.acc.tobytes()


def test_cutting_run_same_by_both_paths():
    """Problem: the baseline scene (+30° rake, elastic tool, friction μ 0.5, bulk viscosity,
    element deletion), quick-level mass scaling ×25, 4 cells across t0: 2000 steps, into the cut
    (the tool reached at ~1100 steps, plastic flow, cells deleted by ~1800), once with the
    fused pass and once with the dolfinx path. Every 100 steps: the tool loads (Fc, Ft, M, both
    readings), the nodal internal force and every energy term agree, and the deleted cells are
    the same. Seen: |Δf_int| ≈ 1.3e-13 of σ_y·h (h the fine spacing), loads ≈ 7e-14 of σ_y·t0,
    energies ≈ 2e-14 of the external work — the round-off of the gradient (≈ 1e-15) carried
    and grown by the dynamics. Tolerances: 1e-10 of
    σ_y·h (forces; loads per unit width: of σ_y·t0) and 1e-12 of the external work, three
    orders above what is seen and far below any change of formulation."""
    from cutting import results
    from cutting import scene as sc
    from fem import run as frun

    scene = sc.load("baseline", ["effects.mass_scaling={factor = 25}",
                                 "resolution.cells_across_t0=4"])
    (fu, info), (ref, _) = frun.build(scene, fused=True), frun.build(scene, fused=False)
    assert fu.fused and not ref.fused
    sy, h, t0 = scene.material.yield_stress, scene.fine_spacing, scene.t0
    seen = {"f": 0.0, "loads": 0.0, "energy": 0.0}
    for i in range(2000):
        assert fu.step() and ref.step()
        if i % 100 == 99:
            np.testing.assert_array_equal(fu.alive, ref.alive)
            seen["f"] = max(seen["f"], np.abs(fu.f_int - ref.f_int).max() / (sy * h))
            for r in ("clamp", "contact"):
                la = results.tool_loads(*frun.tool_forces(fu, info, r))
                lb = results.tool_loads(*frun.tool_forces(ref, info, r))
                d = max(abs(la[0] - lb[0]) / (sy * t0), abs(la[1] - lb[1]) / (sy * t0),
                        abs(la[2] - lb[2]) / (sy * t0 * t0))
                seen["loads"] = max(seen["loads"], d)
            ea, eb = fu.energies(), ref.energies()
            terms = [k for k in eb if k != "balance_error"]  # energies [J/m]; not the ratio
            seen["energy"] = max(seen["energy"], max(abs(ea[k] - eb[k]) for k in terms)
                                 / eb["external_work"])
    assert fu.dead_cells() > 0 and fu.eqps.max() > 0.3  # cut, plastic flow, deletion
    assert abs(results.tool_loads(*frun.tool_forces(ref, info, "clamp"))[0]) > 0.1 * sy * t0
    assert seen["f"] <= 1e-10 and seen["loads"] <= 1e-10, seen
    assert seen["energy"] <= 1e-12, seen


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_measured_thread_choice_leaves_the_run_unchanged():
    """Problem: the baseline scene as in the previous test (mass scaling ×25, 4 cells across
    t0), 1300 steps (past first contact at ~1100), once with the thread count measured on the
    run's own steps (:class:`cutting.threads.ThreadChooser`, re-checked every 100 steps so
    that steps run on 1 and on 2 threads alike) and once fixed at one thread. The fused pass
    sums in a fixed order, so positions, velocities, stress, internal force and the energy
    accumulators must be equal bit for bit."""
    from cutting import scene as sc
    from cutting.threads import ThreadChooser
    from fem import run as frun

    scene = sc.load("baseline", ["effects.mass_scaling={factor = 25}",
                                 "resolution.cells_across_t0=4"])
    (meas, _), (one, _) = frun.build(scene), frun.build(scene)
    assert meas.thread_report()["rule"] == "measured"
    meas._chooser = ThreadChooser(cap=2, recheck=100)
    one.threads = 1
    used = set()
    for _ in range(1300):
        used.add(meas._threads)
        assert meas.step() and one.step()
    assert used == {1, 2}
    for name in ("x", "v", "sig", "eqps", "f_int", "f_c"):
        np.testing.assert_array_equal(getattr(meas, name), getattr(one, name), name)
    assert meas.acc.tobytes() == one.acc.tobytes()
    assert meas.thread_report()["checks"] >= 10
