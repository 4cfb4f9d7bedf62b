r"""Steady-state detection by the drift test on synthetic force histories.

``F(t) = F∞ (1 − e^{−t/τ}) + noise`` over 10τ: the window must start where the remaining
exponential drift is below the tolerance, and its mean is F∞ within 1 %. A ramp ``F = t``
has no steady window.
"""

import numpy as np
import pytest

from cutting import steady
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


def test_batch_means_se_of_ar1_matches_closed_form():
    """AR(1) ``x_k = ρ x_{k−1} + e_k``, e ~ N(0, 1), ρ = 0.6, n = 2·10⁵, seed 11: the
    marginal variance is σ² = 1/(1 − ρ²) and the standard error of the mean tends to
    ``σ/√n · √((1 + ρ)/(1 − ρ))`` (= 2σ/√n here). The batch-means estimate (b = ⌊√n⌋ = 447
    batches) has a relative standard deviation of about 1/√(2(b − 1)) ≈ 3.3 % and a batch-size
    bias of about −2ρ/((1 − ρ²) m) ≈ −0.4 % (m = 447): it must agree within 12 % (≈ 3.5 sd).
    White noise (ρ = 0, same n): se = σ/√n within 12 %, and far below the AR(1) value."""
    from cutting.steady import batch_means_se

    rng = np.random.default_rng(11)
    n, rho = 200_000, 0.6
    e = rng.normal(0.0, 1.0, n)
    x = np.empty(n)
    x[0] = e[0] / np.sqrt(1 - rho**2)
    for k in range(1, n):
        x[k] = rho * x[k - 1] + e[k]
    sigma = 1.0 / np.sqrt(1 - rho**2)
    exact = sigma / np.sqrt(n) * np.sqrt((1 + rho) / (1 - rho))
    assert batch_means_se(x) == pytest.approx(exact, rel=0.12)
    assert batch_means_se(e) == pytest.approx(1.0 / np.sqrt(n), rel=0.12)
    assert batch_means_se(e) < 0.7 * exact * np.sqrt(1 - rho**2)  # σ_e/√n vs 2σ_x/√n
    assert batch_means_se([1.0, 2.0, 3.0]) is None


def test_steady_state_reports_se_beside_the_spread():
    rng = np.random.default_rng(3)
    t = np.linspace(0, 10, 2000)
    f = 100 + rng.normal(0, 2.0, t.size)  # white noise on a constant: se ≈ spread/√n
    out = steady_state(t, {"Fc": f})
    n = int(np.sum(t >= out["t_start"]))
    assert out["Fc_se"] == pytest.approx(out["Fc_spread"] / np.sqrt(n), rel=0.3)
    assert "Flegal" in out["se_rule"]


def test_no_steady_reason_and_marked_last_window():
    """A ramp Fc = 100 + 50 t/T kN/m over 100 rows has no steady window. The reason names the
    drift over the last 20 % of the record: the least-squares line changes Fc by
    50·0.2/mean(last window) = 10/145 = 6.9 % and the half means of its 21 rows (t = 0.80 …
    1.00; 10 and 11 rows, means at t = 0.845 and 0.95) differ by 50·0.105/145 = 3.6 %; the
    last-window mean is 145 kN/m (the ramp's value at t = 0.9 T), marked not
    steady. A history of 5 rows is too short, with that reason and no last window."""
    t = np.linspace(0.0, 1.0, 101)
    h = {"time": t, "Fc": 1e5 + 5e4 * t, "Ft": np.zeros_like(t), "M": np.zeros_like(t)}
    assert steady.steady_forces(h) is None
    reason, last = steady.no_steady_reason(h)
    assert "drifts" in reason and last["steady"] is False
    assert last["Fc"] == pytest.approx(1.45e5, rel=1e-12)
    assert last["Fc_drift_percent"] == pytest.approx(100 * 1e4 / 1.45e5, rel=1e-9)
    assert last["Fc_half_gap_percent"] == pytest.approx(100 * 5e4 * 0.105 / 1.45e5, rel=1e-9)
    short = {k: v[:5] for k, v in h.items()}
    reason, last = steady.no_steady_reason(short)
    assert "5 history rows" in reason and last is None
