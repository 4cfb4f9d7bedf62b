r"""Monaghan artificial viscosity is neutral to mass scaling (true m, ρ and c in Π_ij).

Problem 1 (closed form): two particles of an elastic aluminium (ρ = 2700 kg/m³, E = 68.9 GPa,
ν = 0.33, P-wave speed c = √(M/ρ)), spacing Δ = 0.1 mm apart on the x axis, h = 1.3 Δ, zero
stress, approaching at ±u = 5 m/s (particle 0 at x = 0 moving +x, particle 1 at x = Δ moving
−x). With x_01 = (−Δ, 0), v_01 = (2u, 0)::

    μ = h v_01·x_01 / (Δ² + 0.01 h²),   Π = (−α c μ + β μ²) / ρ,   α = 1, β = 2
    f_0 = −m² Π ∇_0 W,   ∇_0 W = W'(Δ) x_01 / Δ,   W'(r) = σ/h³ (−3q + 9/4 q²), q = Δ/h < 1

with m = ρ Δ², σ = 10/(7π). The engine's force at construction (no stress: the viscous force
alone) must equal it to 1e-12 with mass scaling off and at f = 25.

Problem 2: a 6 × 6 lattice with the converging field v = −200 s⁻¹ x plus a seeded random part:
the force on every particle is the same at f = 1 and f = 25 to 1e-12 of the largest.
"""

import math

import numpy as np
import pytest

from sph.engine import Body, Simulation
from tests.sph.helpers import elastic, lattice

DX = 1e-4
AV = {"artificial_viscosity": {"alpha": 1.0, "beta": 2.0}}


def _force(x, v, f):
    eff = dict(AV)
    if f != 1.0:
        eff["mass_scaling"] = {"factor": f}
    sim = Simulation([Body("b", x, DX, elastic(), velocity=v)], eff, threads=1)
    return sim.force.copy()


@pytest.mark.parametrize("f", [1.0, 25.0])
def test_pair_force_is_monaghan_closed_form_with_true_density_and_sound_speed(f):
    u = 5.0
    x = np.array([[0.0, 0.0], [DX, 0.0]])
    v = np.array([[u, 0.0], [-u, 0.0]])
    got = _force(x, v, f)
    mat = elastic()
    rho, c = mat.density, mat.wave_speed
    m = rho * DX * DX
    h = 1.3 * DX
    mu = h * (2 * u) * (-DX) / (DX * DX + 0.01 * h * h)
    Pi = (-1.0 * c * mu + 2.0 * mu * mu) / rho
    q = DX / h
    dW = 10.0 / (7.0 * math.pi) / h**3 * (-3.0 * q + 2.25 * q * q)
    f0 = -m * m * Pi * dW * np.array([-DX, 0.0]) / DX
    np.testing.assert_allclose(got[0], f0, rtol=1e-12, atol=1e-12 * abs(f0[0]))
    np.testing.assert_allclose(got[1], -f0, rtol=1e-12, atol=1e-12 * abs(f0[0]))
    assert f0[0] < 0.0  # particle 0 moves +x towards 1: the viscous force brakes it


def test_lattice_viscous_force_does_not_depend_on_mass_scaling():
    x = lattice(6, 6, DX)
    rng = np.random.default_rng(7)
    v = -200.0 * (x - x.mean(0)) + rng.normal(scale=0.5, size=x.shape)
    f1 = _force(x, v, 1.0)
    f25 = _force(x, v, 25.0)
    assert np.abs(f1).max() > 0.0
    np.testing.assert_allclose(f25, f1, rtol=0, atol=1e-12 * np.abs(f1).max())
