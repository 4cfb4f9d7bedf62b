r"""Invariants of the SPH engine.

1. Free flight with every effect on (plasticity, failure, Monaghan viscosity, conservative
   smoothing, artificial stress, kernel correction, mass scaling): a block of 14 × 14 particles,
   translating at (3, −2) m/s, spinning at Ω = 2e4 rad/s about its centre and carrying a
   non-uniform initial stress, flies free for 300 steps. No external force acts, so the total
   linear momentum Σ m' v and the angular momentum Σ m' x × v are constant; the discrete
   equations conserve both exactly (antisymmetric central pair terms; Bonet–Lok form of the
   stress term), so they may change only by round-off: relative change below 1e-10 of
   Σ m'|v| and Σ m'|x||v|.
2. Conservative smoothing alone, one pass on a random velocity field: linear and angular momentum
   unchanged to round-off and kinetic energy not increased.
3. Rigid rotation of a stressed block (objectivity): every particle is driven with
   v^{n+1/2} = Ω × x^n. The explicit drift x^{n+1} = (I + ΔtΩ) x^n is a rotation by
   2 atan(ωΔt/2)... plus the uniform in-plane stretch |I + ΔtΩ| − 1 = (ωΔt)² per step, which the
   velocity gradient sees as ``D Δt = (ωΔt)² I`` (sym of Ω(I + ΔtΩ)⁻¹Δt). So the exact
   hypoelastic answer after the quarter turn is ``Q(θ) σ0 Q(θ)ᵀ + (λ tr e I₃ + 2G e)`` with the
   accumulated in-plane strain ``e = Σ(ωΔt)² I₂`` (an isotropic increment commutes with the
   rotation). With the kernel correction the SPH stress must match it to 1e-6 of |σ0| at every
   particle. Without it the interior velocity gradient is b·L (b = 0.9895, the lattice moment of
   the kernel, see test_sph_kernel): the stress turns 1 % slower than the block and sees 1 % less
   stretch, but its invariants must still be those of the exact answer — von Mises stress to
   1e-3 (the 1 % of the ≈15 MPa stretch increment) at every interior particle: no spurious
   growth.
4. Failure separates without removing mass: a bar of a material with T_crit = 0.05, pulled at
   both ends, tears; afterwards particles have failed, the bar is in two pieces (no same-body
   pair within the kernel support 2h_ij links them) and the total mass is unchanged.
"""

import math

import numpy as np
import pytest

from cutting.laws import von_mises
from sph import physics as ph
from sph.engine import Body, Simulation
from sph.smoothing import conservative_smoothing
from tests.sph.helpers import ALL_STABILISATION, lattice, perfectly_plastic

EVERYTHING = {"plasticity": {}, "failure": {}, "mass_scaling": {"factor": 4.0}, **ALL_STABILISATION}


def spinning_block(effects, n=14, dx=1e-4, omega=2e4, sigma=True):
    x = lattice(n, n, dx, origin=(-0.5 * n * dx, -0.5 * n * dx))
    v = np.column_stack([3.0 - omega * x[:, 1], -2.0 + omega * x[:, 0]])
    s = np.zeros((len(x), 4))
    if sigma:
        s[:, 0] = 150e6 * np.cos(x[:, 0] / (n * dx) * 3)
        s[:, 1] = -80e6 + 60e6 * np.sin(x[:, 1] / (n * dx) * 2)
        s[:, 2] = 0.5 * (s[:, 0] + s[:, 1])
        s[:, 3] = 40e6 * x[:, 0] / (n * dx)
    mat = perfectly_plastic(sy=150e6, Tcrit=0.5)
    return Simulation([Body("b", x, dx, mat, velocity=v, sigma=s)], effects, threads=1)


def test_momentum_conserved_with_every_effect():
    sim = spinning_block(EVERYTHING)
    P0, L0 = sim.momentum()
    for _ in range(300):
        sim.step()
    P, L = sim.momentum()
    sp = np.sum(sim.minert * np.linalg.norm(sim.v, axis=1))
    sl = np.sum(sim.minert * np.linalg.norm(sim.x, axis=1) * np.linalg.norm(sim.v, axis=1))
    assert np.abs(P - P0).max() < 1e-10 * sp
    assert abs(L - L0) < 1e-10 * sl
    assert sim.eqps.max() > 0  # the stress state did load the effects


def test_conservative_smoothing_conserves_momentum():
    sim = spinning_block({"conservative_smoothing": {"coefficient": 0.5}}, sigma=False)
    rng = np.random.default_rng(3)
    sim.v[:] = rng.normal(size=sim.v.shape)
    P0, L0 = sim.momentum()
    K0 = sim.kinetic_energy()
    nl = sim.nl
    ph.velocity_gradient(sim.x, sim.v, sim.vol, sim.h, nl.nbr, nl.nn, sim.L, None, sim.S,
                         nl.pj, nl.pn, nl.pF, nl.pW, sim._ks)
    v2 = np.zeros_like(sim.v)
    conservative_smoothing(sim.x, sim.v, sim.vol, sim.minert, sim.sig,
                           np.zeros_like(sim.sig), sim.S, np.empty(sim.n), nl.pj, nl.pn, nl.pW,
                           0.5, 0.5, None, sim.mat_id, sim.mats, v2, np.zeros_like(sim.sig), np.zeros(sim.n),
                           np.zeros(sim.n))
    sim.v[:] = v2
    P, L = sim.momentum()
    assert np.abs(P - P0).max() < 1e-13 * np.sum(sim.minert * np.linalg.norm(v2, axis=1))
    assert abs(L - L0) < 1e-13 * np.sum(sim.minert * np.linalg.norm(sim.x, axis=1)
                                        * np.linalg.norm(v2, axis=1))
    assert sim.kinetic_energy() < K0


@pytest.mark.parametrize("corrected", [True, False])
def test_rigid_rotation_of_stressed_block(corrected):
    n, dx, omega = 12, 1e-4, 1e4
    x = lattice(n, n, dx, origin=(-0.5 * n * dx, -0.5 * n * dx))
    s0 = np.array([200e6, -50e6, 30e6, 80e6])
    fix = np.ones((len(x), 2), bool)
    sim = Simulation([Body("b", x, dx, perfectly_plastic(sy=1e9), sigma=s0, fix=fix)],
                     {"kernel_correction": {}} if corrected else {}, threads=1)
    theta = 0.0
    e = 0.0
    while theta < math.pi / 2:
        sim.vfix[:, 0] = -omega * sim.x[:, 1]
        sim.vfix[:, 1] = omega * sim.x[:, 0]
        sim.step()
        theta += math.atan(omega * sim._dt_prev)  # the drift's rotation angle per step
        e += (omega * sim._dt_prev) ** 2
    keep = np.ones(sim.n, bool) if corrected else (np.abs(x).max(axis=1) < (0.5 * n - 3) * dx)
    c, si = math.cos(theta), math.sin(theta)
    Q = np.array([[c, -si], [si, c]])
    S = Q @ np.array([[s0[0], s0[3]], [s0[3], s0[1]]]) @ Q.T
    mat = sim.materials[0]
    lam, G = mat.lame_lambda, mat.shear_modulus
    ds = 2 * lam * e + 2 * G * e
    exact = np.array([S[0, 0] + ds, S[1, 1] + ds, s0[2] + 2 * lam * e, S[0, 1]])
    q0 = von_mises(*s0)
    if corrected:
        assert np.abs(sim.sig[keep] - exact).max() < 1e-6 * q0
    else:
        q = np.array([von_mises(*r) for r in sim.sig[keep]])
        assert np.abs(q / von_mises(*exact) - 1).max() < 1e-3


def test_failure_separates_without_mass_change():
    dx = 1e-4
    x = lattice(40, 6, dx)
    mat = perfectly_plastic(sy=300e6, Tcrit=0.05)
    left = x[:, 0] < 2 * dx
    right = x[:, 0] > 38 * dx
    fix = np.repeat((left | right)[:, None], 2, axis=1)
    sim = Simulation([Body("bar", x, dx, mat, fix=fix)],
                     {"plasticity": {}, "failure": {},
                      "artificial_viscosity": {"alpha": 1.0, "beta": 2.0}}, threads=1)
    m0 = sim.mass.sum()
    n0 = sim.n
    t_ramp = 2e-6
    while sim.t < 1.5e-5:
        s = min(sim.t / t_ramp, 1.0)
        sim.vfix[left, 0] = -30.0 * s
        sim.vfix[right, 0] = 30.0 * s
        sim.step()
    assert sim.failed.sum() > 0
    assert sim.n == n0 and sim.mass.sum() == m0
    # connected pieces of the graph of pairs within the kernel support
    sim.nl.build(sim.x, sim.h, sim.body)
    parent = np.arange(sim.n)

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(sim.n):
        for j in sim.nl.nbr[i, :sim.nl.nn[i]]:
            if np.linalg.norm(sim.x[i] - sim.x[j]) < sim.h[i] + sim.h[j]:
                a, b = find(i), find(j)
                if a != b:
                    parent[a] = b
    roots = np.array([find(i) for i in range(sim.n)])
    assert find(int(np.flatnonzero(left)[0])) != find(int(np.flatnonzero(right)[0]))
    assert len(np.unique(roots)) >= 2
