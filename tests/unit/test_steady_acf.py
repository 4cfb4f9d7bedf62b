r"""Integrated autocorrelation time and its standard error of the mean (cutting.steady).

Problem: AR(1) ``x_k = φ x_{k−1} + e_k``, e_k ~ N(0, 1) independent, x_0 drawn from the
stationary law N(0, 1/(1 − φ²)). Closed forms: ρ(k) = φ^k, the integrated autocorrelation
time τ = 1 + 2 Σ_{k≥1} φ^k = (1 + φ)/(1 − φ), and the standard error of the mean of n values
σ·√(τ/n) with σ² = 1/(1 − φ²) (n ≫ τ). The estimator's relative standard deviation is about
√(2(2M + 1)/n) (Sokal 1997, eq. 3.19) with the window M ≈ 5τ; the tolerances below are about
4 of those.

Anticorrelated record: x_k = (−1)^k (ρ(k) = (−1)^k, the window sum 1 + 2 Σ_{k≤M} ρ(k) is −1 at
odd M): τ is floored at 1, so σ·√(τ/n) = 1/√n, finite (it was NaN from τ = −1).
"""

import numpy as np
import pytest
from numba import njit

from cutting.steady import acf_se, autocorrelation, batch_means_se, integrated_autocorr_time


@njit(cache=True)
def _recur(phi, e):
    x = e.copy()
    for k in range(1, len(x)):
        x[k] = phi * x[k - 1] + e[k]
    return x


def ar1(phi: float, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    e = rng.normal(0.0, 1.0, n)
    e[0] /= np.sqrt(1.0 - phi**2)  # x_0 from the stationary law
    return _recur(phi, e)


@pytest.mark.parametrize("phi", [0.0, 0.5, 0.9])
def test_tau_of_ar1_matches_closed_form(phi):
    """φ = 0, 0.5, 0.9 (τ = 1, 3, 19), n = 10⁶, seed 5: relative sd of τ̂ ≈ 0.5 %, 0.8 %,
    2.0 %; asserted within 8 %."""
    x = ar1(phi, 1_000_000, 5)
    tau, converged = integrated_autocorr_time(x)
    assert converged
    assert tau == pytest.approx((1 + phi) / (1 - phi), rel=0.08)


def test_autocorrelation_of_ar1_is_geometric():
    """ρ(k) = φ^k for φ = 0.9, k ≤ 10, n = 10⁶ (sd of ρ̂(k) ≈ √((1+φ²)/(1−φ²)/n) ≈ 0.004)."""
    rho = autocorrelation(ar1(0.9, 1_000_000, 6))
    assert rho[0] == 1.0
    np.testing.assert_allclose(rho[:11], 0.9 ** np.arange(11), atol=0.03)


def test_acf_se_of_ar1_matches_closed_form():
    """φ = 0.8 (τ = 9), n = 4·10⁵, seed 7: se = σ·√(τ/n), σ = 1/√(1 − φ²); within 8 %, and
    the batch-means se (b = m = 632 ≫ τ) agrees with it within 15 % (its own sd ≈ 2.8 %)."""
    phi, n = 0.8, 400_000
    x = ar1(phi, n, 7)
    exact = np.sqrt((1 + phi) / (1 - phi) / n) / np.sqrt(1 - phi**2)
    se, tau, converged = acf_se(x)
    assert converged
    assert se == pytest.approx(exact, rel=0.08)
    assert batch_means_se(x) == pytest.approx(exact, rel=0.15)


def test_record_shorter_than_its_correlation_is_flagged():
    """φ = 0.995 (τ = 399) but only n = 400 values (a cut's steady window of ~320 history rows
    over a slow excursion), seeds 0–199. The exact se is σ·√(τ/n) ≈ 10σ/√n. Such a record
    cannot measure its own correlation: the sample mean absorbs the excursion, so ρ̂ falls
    fast and both estimates understate the se. Asserted: most records (≥ 85 %) are marked not
    converged (no M < n/4 with M ≥ 5τ(M)), and on average both the ⌊√n⌋ batch-means se
    (m = 20 ≪ τ) and σ·√(τ̂/n) stay below half the exact se — only a longer record tells."""
    phi, n = 0.995, 400
    exact = np.sqrt((1 + phi) / (1 - phi) / n) / np.sqrt(1 - phi**2)
    bm, ac, flags = [], [], []
    for seed in range(200):
        x = ar1(phi, n, seed)
        se, _, converged = acf_se(x)
        flags.append(converged)
        ac.append(se)
        bm.append(batch_means_se(x))
    assert np.mean(flags) <= 0.15
    assert np.mean(bm) < 0.5 * exact
    assert np.mean(ac) < 0.5 * exact


def test_short_or_constant_series():
    """A constant series has ρ ≡ 0 and τ = 1 (converged: no fluctuation to correlate; before the
    guard, ρ(0) = 0 gave τ = −1 reported as converged), so σ√(τ/n) = 0; too few values give
    None / not converged."""
    assert not np.any(autocorrelation(np.ones(100)))
    assert integrated_autocorr_time(np.ones(100)) == (1.0, True)
    assert acf_se(np.ones(100)) == (0.0, 1.0, True)
    assert acf_se([1.0, 2.0, 3.0])[0] is None
    assert integrated_autocorr_time([1.0, 2.0])[1] is False


def test_steady_state_reports_tau_and_acf_se():
    """A steady AR(1) record, φ = 0.9 (τ = 19 rows), n = 2·10⁵ rows every dt = 1e-8 s, mean
    100, seed 8: the window (m ≥ 1.8·10⁵ rows) reports ``Fc_tau_s`` = τ·dt within 15 % (sd of
    τ̂ ≈ √(2(2·95 + 1)/m) ≈ 4.6 %), converged, and ``Fc_se_acf`` = σ√(τ/m) within 15 % (half
    the relative sd of τ̂)."""
    from cutting.steady import steady_state

    phi, n, dt = 0.9, 200_000, 1e-8
    f = 100.0 + ar1(phi, n, 8)
    t = dt * np.arange(n)
    out = steady_state(t, {"Fc": f})
    sel = t >= out["t_start"]
    m = int(sel.sum())
    tau = (1 + phi) / (1 - phi)
    assert out["Fc_tau_converged"]
    assert out["Fc_tau_s"] == pytest.approx(tau * dt, rel=0.15)
    exact = np.sqrt(tau / m) / np.sqrt(1 - phi**2)
    assert out["Fc_se_acf"] == pytest.approx(exact, rel=0.15)


def test_conservative_se_is_the_larger_of_the_two():
    """``conservative_se``: max(batch means, σ√(τ/n)) where both exist, the one present where
    only one does, None where neither (a dict stands for a summary's steady entry)."""
    from cutting.steady import conservative_se

    assert conservative_se({"Fc_se": 1.0, "Fc_se_acf": 2.5}, "Fc") == 2.5
    assert conservative_se({"Fc_se": 3.0, "Fc_se_acf": 2.5}, "Fc") == 3.0
    assert conservative_se({"Fc_se": None, "Fc_se_acf": 2.5}, "Fc") == 2.5
    assert conservative_se({"Fc_se": 1.5}, "Fc") == 1.5
    assert conservative_se({"Fc_se": None, "Fc_se_acf": None}, "Fc") is None


def test_anticorrelated_record_gets_the_error_of_an_uncorrelated_one():
    x = np.array([(-1.0) ** k for k in range(400)])
    tau, converged = integrated_autocorr_time(x)
    assert tau == 1.0 and converged
    se, _, _ = acf_se(x)
    assert se == pytest.approx(1.0 / np.sqrt(400), rel=1e-12)
