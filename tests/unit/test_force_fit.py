"""Weighted least-squares fits of the cutting-force models (:mod:`studies.force_fit`)."""

import math

import numpy as np
import pytest

from studies.force_fit import Z95, kienzle, replicas, weighted_line


def test_line_through_exact_points_and_closed_form_errors():
    """Points exactly on y = 3x + 2 with standard errors σ_i: the fit returns slope 3 and
    intercept 2, χ² = 0, and — R = 0 < 1, so no scaling — the standard errors of the normal
    equations: with S = Σw, Sx = Σw x, Sxx = Σw x², Δ = S Sxx − Sx²,
    se(slope) = √(S/Δ), se(intercept) = √(Sxx/Δ)."""
    x = np.array([1.0, 2.0, 4.0, 7.0])
    se = np.array([0.1, 0.2, 0.1, 0.4])
    fit = weighted_line(x, 3 * x + 2, se)
    w = 1 / se**2
    S, Sx, Sxx = w.sum(), (w * x).sum(), (w * x * x).sum()
    d = S * Sxx - Sx**2
    assert fit["slope"] == pytest.approx(3, rel=1e-12)
    assert fit["intercept"] == pytest.approx(2, rel=1e-12)
    assert fit["chi2"] == pytest.approx(0, abs=1e-18)
    assert fit["birge_ratio"] == pytest.approx(0, abs=1e-9)
    assert fit["slope_se"] == pytest.approx(math.sqrt(S / d), rel=1e-12)
    assert fit["intercept_se"] == pytest.approx(math.sqrt(Sxx / d), rel=1e-12)
    lo, hi = fit["slope_ci95"]
    assert (hi - lo) / 2 == pytest.approx(Z95 * math.sqrt(S / d), rel=1e-12)


def test_scatter_beyond_the_errors_scales_them_by_the_birge_ratio():
    """Three equally weighted points (σ = 1) at x = 0, 1, 2 with y = 0, 2, 1: the line is
    y = x/2 + 1/2, residuals (−1/2, 1, −1/2), χ² = 3/2, ν = 1, R = √1.5; the unscaled
    se(slope) = √(S/Δ) = √(3/6), and the reported one is R times that (PDG scale factor)."""
    fit = weighted_line([0, 1, 2], [0, 2, 1], [1, 1, 1])
    assert fit["slope"] == pytest.approx(0.5, rel=1e-12)
    assert fit["intercept"] == pytest.approx(0.5, rel=1e-12)
    assert fit["chi2"] == pytest.approx(1.5, rel=1e-12)
    assert fit["birge_ratio"] == pytest.approx(math.sqrt(1.5), rel=1e-12)
    assert fit["slope_se"] == pytest.approx(math.sqrt(1.5) * math.sqrt(0.5), rel=1e-12)


def test_two_points_are_not_checked():
    fit = weighted_line([1, 2], [1, 3], [0.5, 0.5])
    assert fit["dof"] == 0 and fit["birge_ratio"] is None
    assert fit["slope"] == pytest.approx(2) and fit["intercept"] == pytest.approx(-1)


@pytest.mark.parametrize("x, se", [([1, 1, 1], [1, 1, 1]), ([1, 2], [1, 0]), ([1, 2], [1, math.nan])])
def test_degenerate_input_refused(x, se):
    with pytest.raises(ValueError):
        weighted_line(x, [1, 2, 3][: len(x)], se)


def test_kienzle_recovers_an_exact_power_law():
    """Fc/b = 800 h^(1 − 0.25) N/mm (h in mm) sampled at four h with 1 % errors: kc1.1 = 800
    N/mm², mc = 0.25, Birge ratio 0."""
    h = np.array([0.05, 0.11, 0.24, 0.5])
    fc = 800 * h**0.75
    kz = kienzle(h, fc, 0.01 * fc)
    assert kz["kc11"] == pytest.approx(800, rel=1e-10)
    assert kz["mc"] == pytest.approx(0.25, abs=1e-12)
    assert kz["kc11_ci95"][0] < 800 < kz["kc11_ci95"][1]
    with pytest.raises(ValueError):
        kienzle(h, -fc, 0.01 * fc)


def test_replicas_count_dimensionless_copies():
    """Runs 1, 2, 4 have Fc/t0 = 9e8 and Ft/t0 = 3e8 to 1e-10 (copies of one dimensionless
    run); run 3 differs by 1 %: group sizes 3, 3, 1, 3."""
    t0 = np.array([1e-4, 2e-4, 3e-4, 5e-4])
    fc = 9e8 * t0 * np.array([1, 1 + 1e-10, 1.01, 1 - 1e-10])
    ft = 3e8 * t0
    assert replicas(t0, fc, ft) == [3, 3, 1, 3]
