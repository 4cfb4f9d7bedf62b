"""The closed forms of a block pressed on a rigid tool face and pulled along it, checked the same
way for both engines (tests/verification/test_sph_contact.py, tests/fem/test_contact_friction.py).

Inputs per load sample: ``loads`` (m, 3) the tool loads (Fc, Ft, M) — Fc the tangential force on
the tool along the pull, Ft the normal one —, ``du`` (m, c) the tangential displacement of the c
contact points since the pull began, ``pen`` (m, c) their overlap; ``dft`` (c,) the change of
their tangential contact force over the pull (at the last sample); ``k`` the penalty.

Tolerance of the means (1 %): the block rings on its contact springs; by momentum balance a time
average over the window equals the applied load up to the change of the block's momentum over
the window (seen ≤ 1e-4 of the load in both engines).
"""

import numpy as np
import pytest


def assert_sticks(loads, du, dft, pen, k, mu, N, Q):
    """Q < μN: every contact point sticks — its displacement is exactly the elastic spring
    displacement −Δf_t/k (to 1e-6) and stays inside its Coulomb range μ p (no slip) — and the
    tangential reaction is Q, as is k Σ Δu (within 1 %); the normal one is N."""
    assert np.all(pen > 0.0)
    np.testing.assert_allclose(du[-1], -dft / k, rtol=1e-6)
    assert np.all(np.abs(du) < mu * pen)
    assert loads[:, 0].mean() == pytest.approx(Q, rel=0.01)
    assert k * du.sum(1).mean() == pytest.approx(Q, rel=0.01)
    assert loads[:, 1].mean() == pytest.approx(N, rel=0.01)


def assert_slides(loads, du, pen, mu, N):
    """Q > μN: every contact point slides — tangential over normal force on the tool is μ at
    every sample (to 1e-9) —, the mean tangential force is μN (within 1 %) and the block has slid
    far beyond its elastic range (> 100 μ p)."""
    assert np.all(pen[-1] > 0.0)
    np.testing.assert_allclose(loads[:, 0] / loads[:, 1], mu, rtol=1e-9)
    assert loads[:, 0].mean() == pytest.approx(mu * N, rel=0.01)
    assert du[-1].min() > 100 * mu * pen[-1].max()
