r"""Plane-strain compression of a perfectly plastic block between frictionless platens.

A square block (20 × 20 particles, side a = 2 mm) of an elastic–perfectly-plastic material
(E = 68.9 GPa, ν = 0.33, σ_y = 300 MPa, A = 0) is squeezed by its two top and two bottom rows,
driven at v_y = ∓V (ramped smoothly over 10 wave transits, V = 1 m/s, quasi-static: ρcV ≪ σ_y)
and free to slide in x. Homogeneous plane-strain flow with σ_xx = 0 and ε_zz = 0 gives
σ_zz = σ_yy/2 and the von Mises condition ``|σ_yy| = 2σ_y/√3``, so the limit load per unit width
is ``P = 2σ_y/√3 · w``, w the current width (a/(1 − ε) for incompressible flow; measured as the
span of the platen particles plus one spacing). The platen reaction divided by P(w), averaged
over 2–3 % nominal strain, must be 1 within 3 %.
"""

import math

import numpy as np

from sph.engine import Body, Simulation
from tests.sph.helpers import lattice, perfectly_plastic


def test_limit_load_within_3_percent():
    mat = perfectly_plastic(sy=300e6)
    dx = 1e-4
    N = 20
    a = N * dx
    x = lattice(N, N, dx)
    top = x[:, 1] > a - 2 * dx
    bot = x[:, 1] < 2 * dx
    fix = np.zeros((len(x), 2), bool)
    fix[top | bot, 1] = True
    sim = Simulation([Body("block", x, dx, mat, fix=fix)],
                     {"plasticity": {}, "artificial_viscosity": {"alpha": 1.0, "beta": 2.0}})
    V = 1.0
    t_ramp = 10 * a / mat.wave_speed
    loads = []
    while True:
        s = min(sim.t / t_ramp, 1.0)
        v = V * (3 * s * s - 2 * s**3)
        sim.vfix[top, 1] = -v
        sim.vfix[bot, 1] = v
        sim.step()
        height = sim.x[top, 1].mean() - sim.x[bot, 1].mean()
        strain = 1 - height / (a - 2 * dx)
        if strain > 0.02:
            w = np.ptp(sim.x[top, 0]) + dx
            loads.append(-sim.reaction[top, 1].sum() / (2 * mat.yield_stress / math.sqrt(3) * w))
        if strain > 0.03:
            break
    assert abs(np.mean(loads) - 1) < 0.03, np.mean(loads)
    assert np.all(sim.eqps[~(top | bot)] > 0.0)  # every particle between the platens yielded
