r"""Steady-state detection by the drift test on synthetic force histories.

``F(t) = F∞ (1 − e^{−t/τ}) + noise`` over 10τ: the window must start where the remaining
exponential drift is below the tolerance, and its mean is F∞ within 1 %. A ramp ``F = t``
has no steady window.
"""

import numpy as np
import pytest

from cutting.steady import steady_state, steady_window


def test_exponential_approach_with_noise():
    rng = np.random.default_rng(3)
    tau, F = 1.0, 100.0
    t = np.linspace(0, 10 * tau, 2000)
    f = F * (1 - np.exp(-t / tau)) + rng.normal(0, 2.0, t.size)
    out = steady_state(t, {"Fc": f, "Ft": 0.5 * f})
    assert out is not None
    assert out["Fc"] == pytest.approx(F, rel=0.01)
    assert out["Ft"] == pytest.approx(0.5 * F, rel=0.01)
    assert out["Fc_spread"] == pytest.approx(2.0, rel=0.2)
    assert out["t_start"] >= 1.0 * tau  # the transient is excluded


def test_ramp_has_no_steady_window():
    t = np.linspace(0, 1, 500)
    assert steady_window(t, 1 + t) is None
    assert steady_window(t[:5], t[:5]) is None
