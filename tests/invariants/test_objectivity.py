r"""Objectivity of the stress update under rigid rotation (Jaumann rate, Hughes–Winget).

A block with stress σ0 spins rigidly: v = Ω × x, so ``L = [[0, −Ω], [Ω, 0]]``, ``D = 0`` and
``W_xy = −Ω``. Over a total angle θ = ΩT the exact stress is ``Q(θ) σ0 Q(θ)ᵀ``. The Hughes–Winget
rotation is exactly orthogonal, so the invariants (von Mises, trace, σzz) are kept to round-off
after any number of steps: no spurious stress growth. The rotated components match Q σ0 Qᵀ
to second order in the step (Hughes–Winget angle ≈ ΩΔt).
"""

import math

import numpy as np
import pytest

from cutting.laws import rotate_stress, strain_increment, von_mises


def rot(theta, s):
    c, si = math.cos(theta), math.sin(theta)
    Q = np.array([[c, -si], [si, c]])
    S = np.array([[s[0], s[3]], [s[3], s[1]]])
    R = Q @ S @ Q.T
    return R[0, 0], R[1, 1], s[2], R[0, 1]


@pytest.mark.parametrize("steps", [100, 10000])
def test_rigid_rotation_keeps_stress_invariants(steps):
    s0 = (200e6, -50e6, 30e6, 80e6)
    omega = 1.0e4  # rad/s
    T = 2 * math.pi / omega  # one full turn
    dt = T / steps
    s = s0
    for _ in range(steps):
        dexx, deyy, dexy, wdt = strain_increment(0.0, -omega, omega, 0.0, dt)
        assert dexx == deyy == dexy == 0.0
        s = rotate_stress(*s, wdt)
    assert von_mises(*s) == pytest.approx(von_mises(*s0), rel=1e-12)
    assert s[0] + s[1] == pytest.approx(s0[0] + s0[1], rel=1e-12)
    assert s[2] == s0[2]
    # Hughes–Winget turns each step by 2·atan(ΩΔt/2): compare with that exact angle
    theta = steps * 2 * math.atan(omega * dt / 2)
    np.testing.assert_allclose(s, rot(theta, s0), rtol=0, atol=1e-9 * 200e6)
    # and with the physical angle to second order
    np.testing.assert_allclose(s, rot(omega * T, s0), rtol=0,
                               atol=5 * (omega * dt) ** 2 * 200e6 * steps / 12 + 1e-6 * 200e6)


def test_quarter_turn_swaps_axes():
    """After a rigid quarter turn, uniaxial σxx becomes σyy."""
    steps = 2000
    omega = 1.0
    dt = (math.pi / 2) / omega / steps
    s = (100.0, 0.0, 0.0, 0.0)
    for _ in range(steps):
        *_, wdt = strain_increment(0.0, -omega, omega, 0.0, dt)
        s = rotate_stress(*s, wdt)
    assert s[1] == pytest.approx(100.0, rel=1e-6)
    assert abs(s[0]) < 1e-5 and abs(s[3]) < 1e-2
