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


def test_shear_plane_strain_and_flow_stress_with_hardening():
    """γ = cot φ + tan(φ − α): at α = 0, φ = 45° it is 1 + 1 = 2 exactly. A non-hardening
    material (A = 0) gives τ_s = σ_y/√3 and Merchant's forces unchanged. Al 6061-T6 at the
    baseline (α = 30°, μ = 0.5, φ = 46.72°): γ = 0.9417 + 0.3004 = 1.242, ε̄ = γ/√3 = 0.717,
    σ_f = σ_y + A (ε̄ − ε_L)^n = 292.3 + 114.5·0.702^0.215 ≈ 398 MPa, between σ_y = 292 MPa and
    ~420 MPa; the forces scale by σ_f/σ_y, the chip ratio does not change."""
    from cutting import scene as sc

    assert theory.shear_strain(math.radians(45), 0.0) == pytest.approx(2.0, rel=1e-14)
    s = sc.load("baseline")
    flat = s.material.replace(hardening_coefficient=0.0)
    a, t0 = s.tool.rake, s.t0
    sp = theory.shear_plane_stress(flat, math.radians(40), a)
    assert sp["tau_s"] == pytest.approx(flat.yield_stress / math.sqrt(3), rel=1e-14)
    assert sp["eqps"] == pytest.approx(sp["gamma"] / math.sqrt(3), rel=1e-14)
    mh, m = theory.merchant_hardening(a, 0.5, t0, flat), theory.merchant(a, 0.5, t0,
                                                                           flat.shear_yield)
    assert mh["Fc"] == pytest.approx(m["Fc"], rel=1e-14) and mh["r"] == m["r"]
    th = theory.for_scene(s)
    h = th["merchant_hardening"]
    assert h["gamma"] == pytest.approx(1.242, abs=1e-3)
    assert 292e6 < h["flow_stress"] < 420e6
    assert h["flow_stress"] == pytest.approx(398e6, rel=0.005)
    assert h["Fc"] / th["merchant"]["Fc"] == pytest.approx(h["flow_stress"] / 292.3e6, rel=1e-3)
    assert h["r"] == th["merchant"]["r"]
    assert th["lee_shaffer_hardening"]["tau_s"] > th["tau_s"]
