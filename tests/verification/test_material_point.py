r"""Material-point verification of the plane-strain J2 radial return against closed forms.

Drivers (strain controlled, from a stress-free state, Al 6061-T6 unless stated):

* **Uniaxial strain** ``ε = diag(ε, 0, 0)`` (plane strain with Δεyy = 0: 3D uniaxial strain).
  Elastic while ``2Gε ≤ σ_y``. Beyond, J2 flow with plastic incompressibility gives
  ``q = 2Gε − 3Gε̄p = σ_f(ε̄p)``, ``σxx = Kε + 2q/3``, ``σyy = σzz = Kε − q/3``.
* **Pure shear** ``ε = [[0, γ/2], [γ/2, 0]]``: ``q = √3 |σxy|``; plastic
  ``q = 2√3 G εxy − 3Gε̄p = σ_f(ε̄p)``, ``σxx = σyy = σzz = 0``.

Both are proportional deviatoric paths, for which the backward-Euler radial return is exact:
every increment must match the closed form to round-off, whatever the step size. The scalar
equation for ε̄p is solved here independently by bisection.
"""

import math

import numpy as np
import pytest

from cutting.laws import flow_stress, radial_return, von_mises
from cutting.material import AL6061_T6


def params(m):
    return m.lame_lambda, m.shear_modulus, *m.flow_params()


def eqps_closed_form(a, G, sy, A, n, eL):
    """ε̄p ≥ 0 with σ_f(ε̄p) = a − 3Gε̄p, by bisection (independent of the code under test)."""
    if a <= sy:
        return 0.0
    lo, hi = 0.0, a / (3 * G)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        sf = sy if mid <= eL else sy + A * (mid - eL) ** n
        if a - 3 * G * mid - sf > 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def drive(path, m=AL6061_T6, steps=200):
    """Apply ``path(k) -> (Δεxx, Δεyy, Δεxy)`` for ``steps`` increments; return state history."""
    lam, G, sy, A, n, eL = params(m)
    s = (0.0, 0.0, 0.0, 0.0)
    eq = 0.0
    out = []
    for k in range(steps):
        dexx, deyy, dexy = path(k)
        *s, eq, _, _ = radial_return(*s, dexx, deyy, dexy, eq, lam, G, sy, A, n, eL)
        s = tuple(s)
        out.append((*s, eq))
    return np.array(out)


@pytest.mark.parametrize("steps", [1, 7, 400])
def test_uniaxial_strain_matches_closed_form(steps):
    """Uniaxial strain to ε = 0.2 in 1, 7 or 400 increments: σ and ε̄p equal the closed form."""
    m = AL6061_T6
    lam, G, sy, A, n, eL = params(m)
    K = m.bulk_modulus
    eps_end = 0.2
    hist = drive(lambda k: (eps_end / steps, 0.0, 0.0), steps=steps)
    for k, (sxx, syy, szz, sxy, eq) in enumerate(hist):
        eps = eps_end * (k + 1) / steps
        eq_ref = eqps_closed_form(2 * G * eps, G, sy, A, n, eL)
        q = 2 * G * eps - 3 * G * eq_ref
        assert eq == pytest.approx(eq_ref, rel=1e-9, abs=1e-14)
        assert sxx == pytest.approx(K * eps + 2 * q / 3, rel=1e-9)
        assert syy == pytest.approx(K * eps - q / 3, rel=1e-9)
        assert szz == pytest.approx(syy, rel=1e-12)
        assert sxy == 0.0


def test_uniaxial_strain_elastic_range_and_yield_point():
    """Below 2Gε = σ_y the response is Hooke's: σxx = (λ + 2G)ε, σyy = σzz = λε, ε̄p = 0."""
    m = AL6061_T6
    lam, G, sy, *_ = params(m)
    eps_y = sy / (2 * G)
    hist = drive(lambda k: (0.99 * eps_y / 50, 0.0, 0.0), steps=50)
    sxx, syy, szz, sxy, eq = hist[-1]
    eps = 0.99 * eps_y
    assert eq == 0.0
    assert sxx == pytest.approx((lam + 2 * G) * eps, rel=1e-12)
    assert syy == pytest.approx(lam * eps, rel=1e-12)
    assert szz == pytest.approx(lam * eps, rel=1e-12)


def test_pure_shear_flow_curve_and_luders_plateau():
    """Pure shear to γ = 2 (εxy = 1): q = σ_y exactly while ε̄p ≤ ε_L (the Lüders plateau),
    then q = σ_f(ε̄p); σxx = σyy = σzz = 0 throughout."""
    m = AL6061_T6
    lam, G, sy, A, n, eL = params(m)
    steps = 2000
    hist = drive(lambda k: (0.0, 0.0, 1.0 / steps), steps=steps)
    plateau = 0
    for k, (sxx, syy, szz, sxy, eq) in enumerate(hist):
        exy = (k + 1) / steps
        eq_ref = eqps_closed_form(2 * math.sqrt(3) * G * exy, G, sy, A, n, eL)
        assert eq == pytest.approx(eq_ref, rel=1e-9, abs=1e-14)
        q = math.sqrt(3) * abs(sxy)
        if eq > 0:
            assert q == pytest.approx(flow_stress(eq, sy, A, n, eL), rel=1e-12)
        assert abs(sxx) + abs(syy) + abs(szz) <= 1e-6 * q
        if 0 < eq <= eL:
            plateau += 1
            assert q == pytest.approx(sy, rel=1e-13)
    assert plateau > 5, "the path must cross the Lüders plateau"
    assert hist[-1, 4] > 1.0, "and go far into hardening"


def test_elastic_unloading_and_reverse_yield():
    """Shear to εxy = 0.05, then reverse: the unloading slope is 2G with ε̄p frozen, and reverse
    yield happens at σxy = −σ_f(ε̄p)/√3 (isotropic hardening)."""
    m = AL6061_T6
    lam, G, sy, A, n, eL = params(m)
    load = drive(lambda k: (0.0, 0.0, 0.05 / 100), steps=100)
    s = tuple(load[-1, :4])
    eq0 = load[-1, 4]
    sf = flow_stress(eq0, sy, A, n, eL)
    d = 1e-5
    sxy_prev = s[3]
    eq = eq0
    reverse_yield_at = None
    for _ in range(2000):
        *s, eq, deq, _ = radial_return(*s, 0.0, 0.0, -d, eq, lam, G, sy, A, n, eL)
        if deq == 0.0:
            assert s[3] - sxy_prev == pytest.approx(-2 * G * d, rel=1e-9)
            assert eq == eq0
        elif reverse_yield_at is None:
            reverse_yield_at = s[3]
        sxy_prev = s[3]
    assert reverse_yield_at is not None
    assert reverse_yield_at == pytest.approx(-sf / math.sqrt(3), rel=2e-3)


def test_plane_strain_szz_consistent():
    """On a non-proportional path the out-of-plane strain stays zero: the elastic part
    (σzz − ν(σxx + σyy))/E plus the accumulated plastic part Σ Δε̄p·(3/2)s_zz/q is 0."""
    m = AL6061_T6
    lam, G, sy, A, n, eL = params(m)
    rng = np.random.default_rng(1)
    s = (0.0, 0.0, 0.0, 0.0)
    eq = 0.0
    ep_zz = 0.0
    for _ in range(3000):
        de = rng.normal(0.0, 2e-3, 3)
        *s, eq, deq, _ = radial_return(*s, *de, eq, lam, G, sy, A, n, eL)
        s = tuple(s)
        if deq > 0:
            q = von_mises(*s)
            szz_dev = s[2] - (s[0] + s[1] + s[2]) / 3
            ep_zz += deq * 1.5 * szz_dev / q
    ee_zz = (s[2] - m.poisson_ratio * (s[0] + s[1])) / m.youngs_modulus
    assert eq > 0.1
    assert abs(ee_zz + ep_zz) < 1e-10 * eq


@pytest.mark.parametrize("n_exp, A", [(0.215, 16.6e3 * 6894.757), (0.5, 1e8), (1.0, 5e8),
                                      (0.05, 1e8), (0.215, 0.0)])
def test_large_increments_and_luders_kink_are_robust(n_exp, A):
    """Huge increments, increments landing exactly on ε_L, and starting exactly at ε̄p = ε_L
    (infinite hardening slope for n < 1) give finite results with q = σ_f(ε̄p) to 1e-10."""
    m = AL6061_T6.replace(hardening_exponent=n_exp, hardening_coefficient=A)
    lam, G, sy, A, n, eL = params(m)
    # 1. one increment of εxy = 5 from zero
    *s, eq, deq, dw = radial_return(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 5.0, 0.0, lam, G, sy, A, n, eL)
    assert np.all(np.isfinite([*s, eq, deq, dw]))
    assert von_mises(*s) == pytest.approx(flow_stress(eq, sy, A, n, eL), rel=1e-10)
    # 2. start on the yield surface exactly at ε̄p = ε_L, tiny and large increments
    for d in (1e-12, 1e-9, 1e-6, 1e-3, 1.0):
        s0 = (0.0, 0.0, 0.0, sy / math.sqrt(3))
        *s, eq, deq, dw = radial_return(*s0, 0.0, 0.0, d, eL, lam, G, sy, A, n, eL)
        assert np.all(np.isfinite([*s, eq, deq, dw]))
        assert eq >= eL
        assert von_mises(*s) == pytest.approx(flow_stress(eq, sy, A, n, eL), rel=1e-10)
        # Residual of the return equation q* − 3GΔε̄p = σ_f(ε̄p). Just past ε_L with n < 1 the
        # exact Δε̄p can be far below one ulp of ε̄p (e.g. 1e-42 for Δεxy = 1e-12), so the
        # residual is bounded by how much σ_f changes over one ulp of ε̄p, not by round-off.
        q_trial = math.sqrt(3) * (s0[3] + 2 * G * d)
        sf = flow_stress(eq, sy, A, n, eL)
        ulp_jump = flow_stress(eq + 2 * np.spacing(eq), sy, A, n, eL) - sf
        assert abs(q_trial - 3 * G * deq - sf) <= 1e-10 * sf + ulp_jump
    # 3. an increment whose plateau solution lands exactly on ε_L
    d = (sy + 3 * G * eL) / (2 * math.sqrt(3) * G)  # q* = σ_y + 3G ε_L from rest
    *s, eq, deq, dw = radial_return(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, d, 0.0, lam, G, sy, A, n, eL)
    assert eq == pytest.approx(eL, rel=1e-12)
    assert von_mises(*s) == pytest.approx(sy, rel=1e-10)


def test_random_path_fuzz_stays_finite_and_consistent():
    """20 000 random increments spanning 1e-9 … 1 in size: never NaN, ε̄p never decreases,
    q ≤ σ_f(ε̄p) after every increment, and q = σ_f on every plastic one (1e-10)."""
    m = AL6061_T6
    lam, G, sy, A, n, eL = params(m)
    rng = np.random.default_rng(7)
    s = (0.0, 0.0, 0.0, 0.0)
    eq = 0.0
    for _ in range(20000):
        de = rng.normal(size=3) * 10.0 ** rng.uniform(-9, 0)
        eq_old = eq
        *s, eq, deq, dw = radial_return(*s, *de, eq, lam, G, sy, A, n, eL)
        s = tuple(s)
        assert np.all(np.isfinite([*s, eq]))
        assert eq >= eq_old
        q, sf = von_mises(*s), flow_stress(eq, sy, A, n, eL)
        assert q <= sf * (1 + 1e-10)
        if deq > 0:
            assert q == pytest.approx(sf, rel=1e-10)
            assert dw == pytest.approx(sf * deq, rel=1e-12)


def test_flow_stress_values():
    """σ_f = σ_y on the plateau and σ_y + A(ε̄p − ε_L)^n beyond, e.g. at ε̄p = 1.015:
    42.4 + 16.6·1^0.215 = 59.0 ksi."""
    m = AL6061_T6
    ksi = 6894.757293168361 * 1000
    assert m.flow_stress(0.0) == pytest.approx(42.4 * ksi)
    assert m.flow_stress(0.015) == pytest.approx(42.4 * ksi)
    assert m.flow_stress(1.015) == pytest.approx(59.0 * ksi)
    assert m.flow_stress(0.115) == pytest.approx((42.4 + 16.6 * 0.1**0.215) * ksi)
