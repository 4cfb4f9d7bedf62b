r"""Merchant and Lee–Shaffer against hand-computed values.

α = 30°, μ = 0.5 (β = 26.565°), t0 = 0.254 mm, τ_s = 169 MPa:
Merchant φ = 45° − (β − α)/2 = 46.717°; Lee–Shaffer φ = 45° − β + α = 48.435°.
Fc = τ_s t0 cos(β − α)/(sin φ cos(φ + β − α)), r = sin φ / cos(φ − α).
"""

import math

import pytest

from cutting import theory


def test_merchant_hand_values():
    a, mu, t0, tau = math.radians(30), 0.5, 0.254e-3, 169e6
    m = theory.merchant(a, mu, t0, tau)
    beta = math.atan(0.5)
    phi = math.radians(45) - (beta - a) / 2
    assert math.degrees(m["phi"]) == pytest.approx(46.7175, abs=1e-4)
    den = math.sin(phi) * math.cos(phi + beta - a)
    assert m["Fc"] == pytest.approx(tau * t0 * math.cos(beta - a) / den, rel=1e-14)
    assert m["Ft"] < 0  # β < α: the tool is pulled into the work
    assert m["r"] == pytest.approx(math.sin(phi) / math.cos(phi - a), rel=1e-14)
    # Merchant's minimum-energy condition: dFc/dφ = 0 at φ
    f = lambda p: math.cos(beta - a) / (math.sin(p) * math.cos(p + beta - a))  # noqa: E731
    h = 1e-6
    assert (f(phi + h) - f(phi - h)) / (2 * h) == pytest.approx(0.0, abs=1e-6)


def test_lee_shaffer_and_no_solution():
    ls = theory.lee_shaffer(math.radians(30), 0.5, 1.0, 1.0)
    assert math.degrees(ls["phi"]) == pytest.approx(45 - math.degrees(math.atan(0.5)) + 30)
    assert theory.lee_shaffer(math.radians(-45), 0.5, 1.0, 1.0) is None
