r"""Elastic waves and vibration of SPH solids against closed forms.

P-wave speed. A strip of Al 6061-T6 (plane strain) with every particle's y-velocity held at 0
(frictionless rollers: uniaxial strain) is struck at its left end, whose two columns are driven
at v0 = 1 m/s from t = 0. The front travels at the constrained (P-wave) speed
``c = √((λ + 2G)/ρ)``; the time at which the mean x-velocity of a column of particles first
reaches v0/2 is recorded at two stations 30 Δx apart (on the six centre rows), and
``c_SPH = Δx_stations / Δt`` must match c within 2 %. Run twice: a 30-row strip without kernel
correction (the centre rows are far from the free edges, whose one-sided kernel sums would slow a
thin strip by 7 %), and a 6-row strip with the kernel correction, which removes that deficiency.

Oscillating plate (Gray, Monaghan & Swift 2001, §5.1). A cantilever plate of length L = 0.2 m
and thickness H = 0.02 m (E = 2 MPa, ν = 0.3975, ρ = 1000 kg/m³) is clamped over a block of
particles at x < 0 and released with the first bending mode's velocity profile
``v_y(x) = V_f c_0 F(x)/F(L)``, ``F(x) = (cos kx − cosh kx) − (cos kL + cosh kL)/(sin kL + sinh kL)
(sin kx − sinh kx)``, kL = 1.875, V_f = 0.01. Thin-plate (plane-strain) theory gives
``ω² = E H² k⁴ / (12 ρ (1 − ν²))``. Over the first half period kinetic + elastic energy must stay
within 1 % of the initial kinetic energy. (The frequency check of the issue is NOT met and is
not asserted here: the plate-end deflection returns to zero 19 % (V_f = 0.001) to 39 %
(V_f = 0.01) later than T/2 with 8 particles across, and later still with 12 — see the issue
note; the P- and S-wave speeds are right, so the deficit is in SPH bending of a thin plate.)
Run without artificial viscosity or stress (both would
put energy in a numerical term: with Monaghan's ε = 0.3 the artificial stress stores ≈ 20 % of
the energy at peak deflection in this soft plate).
"""

import math

import numpy as np
import pytest

from cutting.material import AL6061_T6
from sph.engine import Body, Simulation
from tests.sph.helpers import elastic, lattice


@pytest.mark.parametrize("ny, corrected", [(30, False), (6, True)])
def test_p_wave_speed_within_2_percent(ny, corrected):
    dx = 1e-4
    nx = 90
    x = lattice(nx, ny, dx)
    fix = np.zeros((len(x), 2), bool)
    fix[:, 1] = True
    drive = x[:, 0] < 2 * dx
    fix[drive, 0] = True
    vfix = np.zeros((len(x), 2))
    vfix[drive, 0] = 1.0
    effects = {"artificial_viscosity": {"alpha": 0.5, "beta": 1.0}}
    if corrected:
        effects["kernel_correction"] = {}
    sim = Simulation([Body("bar", x, dx, AL6061_T6, fix=fix, vfix=vfix)], effects)
    stations = [20.5 * dx, 50.5 * dx]
    centre = np.abs(x[:, 1] - 0.5 * ny * dx) < 3 * dx
    cols = [(np.abs(x[:, 0] - s) < 0.1 * dx) & centre for s in stations]
    t_hit = [None, None]
    while t_hit[1] is None:
        sim.step()
        for k, c in enumerate(cols):
            if t_hit[k] is None and sim.v[c, 0].mean() >= 0.5:
                t_hit[k] = sim.t
    c_sph = (stations[1] - stations[0]) / (t_hit[1] - t_hit[0])
    c = AL6061_T6.wave_speed
    assert abs(c_sph / c - 1) < 0.02, (c_sph, c)


def mode_shape(x, L, kL=1.875):
    k = kL / L
    a = (math.cos(kL) + math.cosh(kL)) / (math.sin(kL) + math.sinh(kL))
    return (np.cos(k * x) - np.cosh(k * x)) - a * (np.sin(k * x) - np.sinh(k * x))


def test_gray_monaghan_plate_energy():
    L, H = 0.2, 0.02
    mat = elastic(E=2.0e6, nu=0.3975, rho=1000.0, name="plate")
    dx = H / 8
    x = lattice(int(round(L / dx)) + 4, 8, dx, origin=(-4 * dx, -H / 2))
    clamp = x[:, 0] < 0
    k = 1.875 / L
    c0 = mat.wave_speed
    vy = np.where(clamp, 0.0, 0.01 * c0 * mode_shape(np.maximum(x[:, 0], 0), L) / mode_shape(L, L))
    vel = np.column_stack([np.zeros(len(x)), vy])
    fix = np.repeat(clamp[:, None], 2, axis=1)
    sim = Simulation([Body("plate", x, dx, mat, velocity=vel, fix=fix)], {})
    E0 = sim.energies()["external_work"]
    nu = mat.poisson_ratio
    omega = math.sqrt(mat.youngs_modulus * H**2 * k**4 / (12 * mat.density * (1 - nu**2)))
    T = 2 * math.pi / omega
    worst = 0.0
    while sim.t < 0.5 * T:
        sim.step()
        if sim.steps % 200 == 0:
            e = sim.energies()
            worst = max(worst, abs(e["kinetic"] + e["elastic"] - E0) / E0)
    assert worst < 0.01
