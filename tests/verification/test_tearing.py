r"""Tearing parameter increment ``dT = ⟨2σ_max / (3(σ_max − σ_m))⟩^4 dε̄p`` on closed-form states.

* uniaxial tension ``σ = diag(σ, 0, 0)``: σ_max = σ, σ_m = σ/3 → integrand 1;
* pure shear ``σxy = τ``: σ_max = τ, σ_m = 0 → (2/3)^4;
* uniaxial compression ``diag(−σ, 0, 0)``: σ_max = 0 → 0; hydrostatic compression → 0;
* equibiaxial tension ``diag(σ, σ, 0)``: σ_max = σ, σ_m = 2σ/3 → 2^4 = 16.
"""

import pytest

from cutting.laws import max_principal, tearing_increment

S = 300e6
D = 0.01


@pytest.mark.parametrize("state, factor", [
    ((S, 0.0, 0.0, 0.0), 1.0),
    ((0.0, 0.0, S, 0.0), 1.0),            # tension out of plane counts too
    ((0.0, 0.0, 0.0, S), (2 / 3) ** 4),
    ((-S, 0.0, 0.0, 0.0), 0.0),
    ((-S, -S, -S, 0.0), 0.0),
    ((S, S, 0.0, 0.0), 16.0),
])
def test_tearing_increment_closed_forms(state, factor):
    assert tearing_increment(*state, D, 4.0) == pytest.approx(factor * D, rel=1e-12, abs=0)


def test_tearing_needs_plastic_flow_and_rotated_tension():
    """No plastic increment, no tearing; uniaxial tension rotated by 30° in plane is still 1."""
    assert tearing_increment(S, 0.0, 0.0, 0.0, 0.0, 4.0) == 0.0
    import math

    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    sxx, syy, sxy = S * c * c, S * s * s, S * c * s
    assert max_principal(sxx, syy, 0.0, sxy) == pytest.approx(S)
    assert tearing_increment(sxx, syy, 0.0, sxy, D, 4.0) == pytest.approx(D, rel=1e-12)


def test_tearing_near_hydrostatic_tension_is_finite():
    """σ_max − σ_m → 0 (nearly hydrostatic tension) gives a large but finite increment."""
    v = tearing_increment(S, S, S * (1 - 1e-14), 0.0, D, 4.0)
    assert v > 1e6 * D and v < float("inf")


def test_failed_point_keeps_only_compressive_pressure():
    """After failure: tension and shear vanish; compression follows the bulk modulus,
    p = min(σ_m⁻ + K tr Δε, 0), K = λ + 2G/3."""
    from cutting.laws import failed_update

    lam, G = 50e9, 26e9
    K = lam + 2 * G / 3
    assert failed_update(S, 0.0, 0.0, S, 1e-3, 0.0, 0.0, lam, G) == (0.0, 0.0, 0.0, 0.0)
    p = failed_update(-S, -S, -S, S, -1e-4, 0.0, 0.0, lam, G)
    assert p[0] == p[1] == p[2] == pytest.approx(-S - K * 1e-4) and p[3] == 0.0
