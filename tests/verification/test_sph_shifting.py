r"""Particle shifting (:mod:`sph.shifting`, the ``particle_shifting`` effect) against closed forms.

Every problem is a block of an elastic-plastic aluminium (ρ0 = 2700 kg/m³, E = 68.9 GPa,
ν = 0.33, σy = 300 MPa, T_crit = 0.5) on a square lattice of spacing Δ = 0.1 mm, h = 1.3 Δ,
with A = 4 (Sun et al.'s value, four times the default: A only scales the shift, and a larger
one makes every check sharper) and the other parameters at their defaults (cap 0.1 Δ, R = 0.2,
surface 0.95); the shift is applied once through the row's hook with Δt the engine's stable
step, unless stated.

1. **Fixed point.** A uniform lattice (20 × 20) moving at a uniform velocity (3, −2) m/s with a
   uniform stress: by symmetry ∇C̃ = 0 in the bulk and is normal to the face on the faces
   (removed there), so δr = 0 (to 10⁻¹² Δ) for every particle farther than 3 Δ from a corner
   and the state is unchanged.
2. **Linear fields are carried exactly.** On a lattice perturbed by a seeded uniform random
   displacement of ±0.2 Δ, with σ_a, v_a, ρ, ε̄p and T each a linear function φ = a + k·x,
   every particle whose support is full (more than 2h from the edges) holds after the shift
   φ(x + δr) = a + k·(x + δr) to 10⁻⁹ of the field's range (the corrected gradient is exact for
   linear fields). The shifts are not trivial (the largest ≥ 10⁻³ Δ) and none exceeds the cap;
   particles with a prescribed velocity component (the bottom row) are not moved.
3. **Conservation.** The same disordered block with a uniform state (velocity (3, −2) m/s, a
   uniform stress, ρ = ρ0): masses, the total momentum and every field are unchanged (∇φ = 0)
   while particles move; the kinetic + elastic + ``other`` energy with the linear fields of
   problem 2 is unchanged to 10⁻¹² (the change is booked in ``shift_w``).
4. **No new extremum.** The disordered block with a stress jump (σxx = −1 GPa for x < 8 Δ, 0
   beyond) and a failed particle in the bulk: every carried σxx stays within [−1 GPa, 0] and
   within the range of its own neighbourhood; the failed particle and the particles of a
   prescribed separation locus (a band |y − 8 Δ| < Δ, ``tear_active``) are not moved (the
   failed particle: the one nearest (8 Δ, 4 Δ)).
5. **Relaxation.** A 24 × 24 lattice perturbed by ±0.25 Δ translating rigidly at 50 m/s (no
   stress, mass scaling f = 100 so that a step shifts by a useful fraction of the disorder),
   run 80 steps of the engine: the scatter of the nearest-neighbour distances in the bulk
   (standard deviation over Δ) falls to below half its initial value, and falls at every
   20-step check.
6. **Interval.** ``every = 4`` on the shear of problem 4 (no jump): the first three calls of
   the hook with Δt move no particle and change no field; the fourth moves every particle and
   carries every field exactly (bit for bit) as one call with ``every = 1`` on a copy of the
   same state with the time the clock holds, ((Δt + Δt) + Δt) + Δt, and books the same energy.
"""

import numpy as np
import pytest

from sph.effects import _shift
from sph.engine import Body, Simulation
from tests.sph.helpers import lattice, perfectly_plastic

DX = 1e-4
H = 1.3 * DX
EFF = {"plasticity": {}, "failure": {}, "particle_shifting": {"coefficient": 4.0}}


def _sim(x, v, sig=None, fix=None, effects=EFF, tear_active=None):
    mat = perfectly_plastic(Tcrit=0.5)
    body = Body("b", x, DX, mat, velocity=v, sigma=sig, fix=fix)
    return Simulation([body], effects, threads=1, tear_active=tear_active)


def _disordered(nx, ny, amp, seed=3):
    x = lattice(nx, ny, DX)
    rng = np.random.default_rng(seed)
    return x + rng.uniform(-amp * DX, amp * DX, size=x.shape)


def test_uniform_lattice_is_a_fixed_point():
    x = lattice(20, 20, DX)
    sig = np.array([-50e6, 20e6, -10e6, 5e6])
    sim = _sim(x, np.array([3.0, -2.0]), sig=sig)
    x0, s0, v0 = sim.x.copy(), sim.sig.copy(), sim.v.copy()
    _shift(sim, sim.dt)
    L = 20 * DX
    near_x = np.minimum(x0[:, 0], L - x0[:, 0]) < 3 * DX
    near_y = np.minimum(x0[:, 1], L - x0[:, 1]) < 3 * DX
    keep = ~(near_x & near_y)
    assert keep.sum() > 300
    assert np.abs(sim.shift_dr[keep]).max() < 1e-12 * DX
    np.testing.assert_allclose(sim.sig[keep], s0[keep], rtol=0, atol=1e-12 * 50e6)
    np.testing.assert_allclose(sim.v[keep], v0[keep], rtol=0, atol=1e-12)
    np.testing.assert_allclose(sim.x[keep], x0[keep], rtol=0, atol=1e-12 * DX)


def _linear_state(sim):
    """Linear fields φ = a + k·x of every carried quantity (arrays of the particle positions)."""
    def lin(a, kx, ky):
        return lambda p: a + kx * p[:, 0] + ky * p[:, 1]
    return {
        "sig": [lin(-1e8, 3e11, -2e11), lin(5e7, 1e11, 4e11), lin(0.0, -2e11, 1e11),
                lin(2e7, 5e10, -3e11)],
        "v": [lin(3.0, 2e3, -1e4), lin(-2.0, 1e4, 3e3)],
        "rho": [lin(2700.0, 1e5, -5e4)],
        "eqps": [lin(0.5, 300.0, 500.0)],
        "T": [lin(0.2, -100.0, 200.0)],
    }


def _set_linear(sim, fields):
    for name, fs in fields.items():
        arr = getattr(sim, name)
        if arr.ndim == 1:
            arr[:] = fs[0](sim.x)
        else:
            for a, f in enumerate(fs):
                arr[:, a] = f(sim.x)


def test_linear_fields_are_carried_exactly_and_fixed_particles_stay():
    nx = ny = 18
    x = _disordered(nx, ny, 0.2)
    fix = np.zeros((len(x), 2), bool)
    fix[x[:, 1] < DX] = True
    sim = _sim(x, np.zeros(2), fix=fix)
    fields = _linear_state(sim)
    _set_linear(sim, fields)
    x0 = sim.x.copy()
    _shift(sim, sim.dt)
    dr = sim.shift_dr
    step = np.sqrt((dr**2).sum(1))
    assert step.max() >= 1e-3 * DX
    assert step.max() <= 0.1 * DX * (1 + 1e-12)
    assert np.all(step[fix[:, 0]] == 0.0)
    np.testing.assert_allclose(sim.x, x0 + dr, rtol=0, atol=1e-15)
    L = nx * DX
    inner = np.all((x0 > 2 * H + 0.3 * DX) & (x0 < L - 2 * H - 0.3 * DX), axis=1)
    assert inner.sum() > 50 and step[inner].min() > 0.0
    for name, fs in fields.items():
        arr = getattr(sim, name)
        for a, f in enumerate(fs):
            got = arr[inner] if arr.ndim == 1 else arr[inner, a]
            want = f(sim.x[inner])
            span = np.ptp(f(x0)) + abs(f(x0)).max()
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * span, err_msg=name)


def test_uniform_state_conserves_mass_momentum_and_fields():
    x = _disordered(16, 16, 0.2)
    sig = np.array([-50e6, 20e6, -10e6, 5e6])
    sim = _sim(x, np.array([3.0, -2.0]), sig=sig)
    m0, (p0, _) = sim.mass.copy(), sim.momentum()
    s0, r0 = sim.sig.copy(), sim.rho.copy()
    _shift(sim, sim.dt)
    assert np.abs(sim.shift_dr).max() > 1e-4 * DX
    np.testing.assert_array_equal(sim.mass, m0)
    p1, _ = sim.momentum()
    np.testing.assert_allclose(p1, p0, rtol=1e-13, atol=0)
    np.testing.assert_allclose(sim.sig, s0, rtol=1e-12, atol=0)
    np.testing.assert_allclose(sim.rho, r0, rtol=1e-13, atol=0)


def test_energy_change_is_booked_in_other():
    x = _disordered(16, 16, 0.2)
    sim = _sim(x, np.zeros(2))
    _set_linear(sim, _linear_state(sim))

    def total(e):
        return e["kinetic"] + e["elastic"] + e["other"]
    e0 = sim.energies()
    _shift(sim, sim.dt)
    e1 = sim.energies()
    assert abs(e1["kinetic"] + e1["elastic"] - e0["kinetic"] - e0["elastic"]) > 0.0
    assert total(e1) == pytest.approx(total(e0), rel=1e-12)


def test_a_jump_gets_no_new_extremum_and_failed_particles_stay():
    x = _disordered(16, 16, 0.2)
    sig = np.zeros((len(x), 4))
    sig[x[:, 0] < 8 * DX, 0] = -1e9
    band = np.abs(x[:, 1] - 8 * DX) < DX
    sim = _sim(x, np.array([3.0, -2.0]), sig=sig, tear_active=band)
    sim.v[:, 0] += 2e4 * sim.x[:, 1]  # a shear, so that the shift is not tiny
    k = int(np.argmin(((sim.x - np.array([8 * DX, 4 * DX])) ** 2).sum(1)))
    sim.failed[k] = 1
    s0 = sim.sig[:, 0].copy()
    nl = sim.nl
    lo = np.array([min(s0[i], s0[nl.nbr[i, :nl.nn[i]]].min()) for i in range(sim.n)])
    hi = np.array([max(s0[i], s0[nl.nbr[i, :nl.nn[i]]].max()) for i in range(sim.n)])
    _shift(sim, sim.dt)
    moved = np.sqrt((sim.shift_dr**2).sum(1)) > 0.0
    jump = (lo < hi) & moved
    assert jump.sum() > 10
    assert np.all(sim.sig[:, 0] >= lo) and np.all(sim.sig[:, 0] <= hi)
    assert np.all(sim.shift_dr[k] == 0.0)
    assert band.sum() > 10 and np.all(sim.shift_dr[band] == 0.0)


def _nn_scatter(x, inner):
    d = np.sqrt(((x[inner, None, :] - x[None, :, :]) ** 2).sum(-1))
    d[d == 0.0] = np.inf
    return float(d.min(1).std() / DX)


def test_disordered_lattice_relaxes_towards_uniform():
    n = 24
    x = _disordered(n, n, 0.25, seed=11)
    eff = dict(EFF, mass_scaling={"factor": 100.0})
    sim = _sim(x, np.array([50.0, 0.0]), effects=eff)
    L = n * DX
    inner = np.all((x > 4 * DX) & (x < L - 4 * DX), axis=1)
    scatter = [_nn_scatter(sim.x, inner)]
    for _ in range(4):
        for _ in range(20):
            sim.step()
        scatter.append(_nn_scatter(sim.x, inner))
    assert np.all(np.diff(scatter) < 0.0), scatter
    assert scatter[-1] < 0.5 * scatter[0], scatter


def test_every_k_steps_shifts_once_by_the_time_since_the_last():
    x = _disordered(16, 16, 0.2)
    every = dict(EFF, particle_shifting=dict(EFF["particle_shifting"], every=4))
    a, b = _sim(x, np.array([3.0, -2.0]), effects=every), _sim(x, np.array([3.0, -2.0]))
    for sim in (a, b):
        sim.v[:, 0] += 2e4 * sim.x[:, 1]
    dt = a.dt
    x0, v0, s0 = a.x.copy(), a.v.copy(), a.sig.copy()
    for _ in range(3):
        _shift(a, dt)
        assert np.array_equal(a.x, x0) and np.array_equal(a.v, v0)
        assert np.array_equal(a.sig, s0) and not a.shift_w.any()
    _shift(a, dt)
    _shift(b, ((dt + dt) + dt) + dt)
    assert np.abs(b.shift_dr).max() > 1e-4 * DX
    for k in ("shift_dr", "x", "v", "sig", "rho", "eqps", "T", "shift_w"):
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    assert np.all(a.ps_clock == 0.0)
