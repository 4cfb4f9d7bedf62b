"""Stability lobes of orthogonal turning with one tool mode against their closed forms
(:mod:`studies.lobes`)."""

import math

import numpy as np
import pytest

from studies import lobes as lb

K, k, zeta, fn = 2.0e8, 2.0e7, 0.03, 1500.0  # N/m², N/m, -, Hz


def test_minimum_width_and_chatter_frequency_closed_form():
    """One mode G = 1/(k(1 − r² + 2iζr)), r = ω/ωn, cut with K_θ > 0: the limit width
    b_lim(ω) = −1/(2 K_θ Re G(iω)) has its minimum 2kζ(1+ζ)/K_θ at r² = 1 + 2ζ.

    Sampled on a geometric grid of 200001 frequencies in (fn, 3 fn) that does not contain
    r² = 1 + 2ζ, the smallest b_lim is within the grid's quadratic error (relative
    (Δr/r)² ~ 3e-11 near the minimum, bounded here by 1e-8) of the closed form and at a
    frequency within one grid step of fn √(1 + 2ζ)."""
    bmin, fmin = lb.b_lim_min(K, k, zeta, fn)
    assert bmin == pytest.approx(2 * k * zeta * (1 + zeta) / K, rel=1e-15)
    assert fmin == pytest.approx(fn * math.sqrt(1 + 2 * zeta), rel=1e-15)
    f = np.geomspace(fn * (1 + 1e-6), 3 * fn, 200001)
    g = lb.frf(2 * math.pi * f, k, zeta, fn)
    b = -1 / (2 * K * g.real)
    b[g.real >= 0] = np.inf
    i = int(np.argmin(b))
    assert b[i] == pytest.approx(bmin, rel=1e-8)
    step = f[1] / f[0]
    assert fmin / step <= f[i] <= fmin * step


def test_negative_coefficient_minimum_below_natural_frequency():
    """K_θ < 0 (a thicker chip pulls the tool in): b_lim = −1/(2 K_θ Re G) is positive where
    Re G > 0, below ωn; max Re G = 1/(4kζ(1−ζ)) at r² = 1 − 2ζ, so b_lim,min = 2kζ(1−ζ)/|K_θ|.
    Checked on a dense grid in (fn/3, fn) as above."""
    bmin, fmin = lb.b_lim_min(-K, k, zeta, fn)
    assert bmin == pytest.approx(2 * k * zeta * (1 - zeta) / K, rel=1e-15)
    assert fmin == pytest.approx(fn * math.sqrt(1 - 2 * zeta), rel=1e-15)
    f = np.geomspace(fn / 3, fn * (1 - 1e-6), 200001)
    g = lb.frf(2 * math.pi * f, k, zeta, fn)
    b = np.where(g.real > 0, 1 / (2 * K * g.real), np.inf)
    assert b.min() == pytest.approx(bmin, rel=1e-8)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_every_lobe_point_solves_the_characteristic_equation(sign):
    """Each (b_lim, ω, T = 60/N) of every lobe solves 1 + K_θ b (1 − e^{−iωT}) G(iω) = 0 (the
    regenerative loop at the stability limit) to round-off, each lobe's minimum is the closed
    form, and the spindle period is (ε + 2πn)/ω with ε in (0, 2π]."""
    Ks = sign * K
    bmin, _ = lb.b_lim_min(Ks, k, zeta, fn)
    for lobe in lb.lobes(Ks, k, zeta, fn, n_lobes=5):
        w = 2 * math.pi * lobe["chatter_hz"]
        T = 60.0 / lobe["spindle_rpm"]
        g = lb.frf(w, k, zeta, fn)
        res = 1 + Ks * lobe["b_lim_m"] * (1 - np.exp(-1j * w * T)) * g
        assert np.abs(res).max() < 1e-9
        assert lobe["b_lim_m"].min() == pytest.approx(bmin, rel=1e-12)
        assert np.all((lobe["epsilon"] > 0) & (lobe["epsilon"] <= 2 * math.pi))
        assert np.allclose(w * T, lobe["epsilon"] + 2 * math.pi * lobe["n"], rtol=1e-12)
        assert np.all(np.diff(lobe["spindle_rpm"]) > 0)


def test_spindle_speed_at_the_lobe_minimum_closed_form():
    """At r² = 1 + 2ζ: Re G = −2ζ/(kD), Im G = −2ζr/(kD), so the phase of G is
    ψ = atan(r) − π and ε = 3π + 2ψ = π + 2 atan(r); lobe n has its minimum at
    N = 60 ωc / (ε + 2πn) rpm, ωc = 2π fn r."""
    r = math.sqrt(1 + 2 * zeta)
    eps = math.pi + 2 * math.atan(r)
    wc = 2 * math.pi * fn * r
    for lobe in lb.lobes(K, k, zeta, fn, n_lobes=4):
        i = int(np.argmin(lobe["b_lim_m"]))
        n = lobe["n"]
        assert lobe["spindle_rpm"][i] == pytest.approx(60 * wc / (eps + 2 * math.pi * n),
                                                       rel=1e-12)
        assert lobe["epsilon"][i] == pytest.approx(eps, rel=1e-12)


def test_envelope_is_the_lowest_lobe():
    """Between two lobes' speeds the boundary is the smaller b_lim of those covering the speed;
    its minimum over all speeds is b_lim,min, reached once per lobe."""
    ls = lb.lobes(K, k, zeta, fn, n_lobes=4)
    rpm = np.concatenate([lobe["spindle_rpm"] for lobe in ls])
    env = lb.envelope(ls, rpm)
    for lobe in ls:
        own = lb.envelope([lobe], rpm)
        assert np.all(env <= own)
    assert env.min() == pytest.approx(lb.b_lim_min(K, k, zeta, fn)[0], rel=1e-12)


def test_directional_coefficient():
    """K_θ = cos θ (Kfc cos θ + Ktc sin θ): Kfc along the chip-thickness direction (θ = 0),
    0 along the cutting speed (θ = 90°), and its largest value (Kfc + √(Ktc² + Kfc²))/2 at
    2θ = atan2(Ktc, Kfc) (Tlusty's Ks u with u = cos(β − θ) cos θ)."""
    ktc, kfc = 7.0e8, 3.0e8
    assert lb.directional_coefficient(ktc, kfc, 0.0) == kfc
    assert lb.directional_coefficient(ktc, kfc, math.pi / 2) == pytest.approx(0.0, abs=1e-6)
    th = 0.5 * math.atan2(ktc, kfc)
    ks = math.hypot(ktc, kfc)
    assert lb.directional_coefficient(ktc, kfc, th) == pytest.approx((kfc + ks) / 2, rel=1e-14)
    beta = math.atan2(ktc, kfc)
    for t in (-0.4, 0.2, 1.1):
        assert lb.directional_coefficient(ktc, kfc, t) == pytest.approx(
            ks * math.cos(beta - t) * math.cos(t), rel=1e-13)


def test_no_limit_without_coupling():
    with pytest.raises(ValueError):
        lb.lobes(0.0, k, zeta, fn)
    with pytest.raises(ValueError):
        lb.b_lim_min(-K, k, 0.6, fn)
