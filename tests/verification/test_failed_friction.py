r"""The failed-point law with a frictional residual shear (:func:`cutting.laws.failed_stress`).

Material: Al6061-T6 (G = 25.9 GPa, K = 67.5 GPa, σ_y = 292 MPa) with ``failed_friction`` μ_f;
one failed point driven through :func:`cutting.laws.material_update` (``failed=True``).

(a) Simple shear under pressure: start σ = −p I (p = 100 MPa), increments Δεxy = Δγ/2 with
    Δγ = 2e-4, no volume change, no spin, μ_f = 0.5. Closed form: τ = σxy = G γ while
    G γ ≤ μ_f p, then τ = μ_f p; σ stays −p on the diagonal; the dissipated work density
    (returned as Δw_p) sums to D = μ_f p (γ − μ_f p/G) once γ ≥ μ_f p/G, 0 before — exactly,
    also across the increment that reaches the cap (the return of a trial τ* = Gγ to μ_f p
    dissipates μ_f p (τ* − μ_f p)/G).
(b) Tension carries nothing: from σ = −p I with a shear stress at the cap, a volumetric
    extension tr Δε = 2p/K takes σm past 0: σ = 0 (no pressure, so no shear), Δw_p = 0.
(c) μ_f = 0 is the old law bit for bit: for random stress states and increments the failed
    branch gives exactly :func:`cutting.laws.failed_update` and Δw_p = 0; so does failing
    (:func:`cutting.laws.fail_if_torn`, with the same released energy).
(d) The moment of failure (μ_f = 0.5): a stress with σm = −p, p = 200 MPa and √J2 = 150 MPa
    fails into σm = −p, deviator in the same direction with √J2 = μ_f p = 100 MPa; released
    energy e(σ) − e(σ_f) = (J2 − (μ_f p)²)/(2G) (the pressure energy p²/(2K) stays).
(e) The intact bound: at p = 1 GPa, μ_f = 0.5, μ_f p = 500 MPa exceeds the intact shear flow
    stress σ_f(ε̄p)/√3 (ε̄p = 0.5): simple shear then saturates at τ = σ_f(ε̄p)/√3.
(f) Energy balance along a mixed path (compression, extension and shear; μ_f = 0.5): internal
    work Σ ½(σ_n + σ_{n+1}):Δε equals the stored elastic energy change plus Σ Δw_p up to the
    time-discretisation error of the return, which falls with the step (first order in total:
    4× more steps, ≤ 0.3× the error) and is below 1e-3 of the work at 4000 steps.
"""

import math

import numpy as np
import pytest

from cutting import laws
from cutting.material import AL6061_T6

MAT = AL6061_T6
G = MAT.shear_modulus
K = MAT.bulk_modulus
LAM = MAT.lame_lambda


def _mats(mu):
    return laws.material_row(MAT.replace(failed_friction=mu))[None, :]


def _step(s, de, mats, eqps=0.1, wdt=0.0):
    r = laws.material_update(*s, *de, wdt, eqps, 1.0, True, mats, 0, True, True, True)
    assert r[8] is True or r[8] == 1  # stays failed
    assert r[5] == 0.0 and r[4] == eqps  # no plastic strain on a failed point
    return r[:4], r[6]


def test_simple_shear_under_pressure_caps_at_mu_p_with_exact_dissipation():
    mu, p, dg = 0.5, 100e6, 2e-4
    mats = _mats(mu)
    s = (-p, -p, -p, 0.0)
    D = 0.0
    g_cap = mu * p / G
    for k in range(1, 201):
        s, dw = _step(s, (0.0, 0.0, 0.5 * dg), mats)
        D += dw
        g = k * dg
        assert s[:3] == (-p, -p, -p)
        assert s[3] == pytest.approx(min(G * g, mu * p), rel=1e-12)
        assert D == pytest.approx(max(mu * p * (g - g_cap), 0.0), rel=1e-10, abs=1e-9)
    assert g > 2 * g_cap  # the path went well past the cap


def test_tension_carries_neither_pressure_nor_shear():
    mats = _mats(0.5)
    p = 100e6
    s = (-p, -p, -p, 0.5 * p)
    e = p / K  # tr Δε = 2p/K in total: σm = −p + K tr Δε = +p → clipped to 0
    s, dw = _step(s, (e, e, 0.0), mats)
    assert s == (0.0, 0.0, 0.0, 0.0) and dw == 0.0
    s, dw = _step(s, (1e-3, 0.0, 1e-3), mats)  # further extension and shear: still nothing
    assert s == (0.0, 0.0, 0.0, 0.0) and dw == 0.0


def test_zero_friction_is_the_old_law_bit_for_bit():
    rng = np.random.default_rng(7)
    mats = _mats(0.0)
    for _ in range(200):
        s = tuple(float(v) for v in rng.normal(0.0, 300e6, 4))
        de = tuple(float(v) for v in rng.normal(0.0, 1e-3, 3))
        wdt = float(rng.normal(0.0, 1e-2))
        r = laws.material_update(*s, *de, wdt, 0.3, 1.0, True, mats, 0, True, True, True)
        rs = laws.rotate_stress(*s, wdt)
        assert r[:4] == laws.failed_update(*rs, *de, LAM, G) and r[6] == 0.0
        f = laws.fail_if_torn(*s, 1.0, mats, 0, 0.3)
        old = laws.failed_update(*s, 0.0, 0.0, 0.0, LAM, G)
        e_old = (laws.elastic_energy_density(*s, LAM, G)
                 - laws.elastic_energy_density(*old, LAM, G))
        assert f[:4] == old and f[4] and f[5] == e_old


def _j2(s):
    m = (s[0] + s[1] + s[2]) / 3.0
    return 0.5 * sum((c - m) ** 2 for c in s[:3]) + s[3] ** 2


def test_failure_caps_the_deviator_and_releases_its_excess():
    mu, p = 0.5, 200e6
    mats = _mats(mu)
    # deviator (a, −a, 0, b) with J2 = a² + b² = (150 MPa)²
    a, b = 90e6, 120e6
    s = (-p + a, -p - a, -p, b)
    assert math.sqrt(_j2(s)) == pytest.approx(150e6)
    fxx, fyy, fzz, fxy, failed, rel = laws.fail_if_torn(*s, 0.5, mats, 0, 0.1)
    assert failed
    beta = mu * p / 150e6
    assert (fxx + fyy + fzz) / 3 == pytest.approx(-p, rel=1e-14)
    assert (fxx + p, fyy + p, fzz + p, fxy) == pytest.approx((beta * a, -beta * a, 0.0, beta * b),
                                                             rel=1e-9, abs=1e-3)
    assert math.sqrt(_j2((fxx, fyy, fzz, fxy))) == pytest.approx(mu * p, rel=1e-12)
    assert rel == pytest.approx((150e6 ** 2 - (mu * p) ** 2) / (2 * G), rel=1e-9)
    # below T_crit nothing happens
    assert laws.fail_if_torn(*s, 0.4, mats, 0, 0.1) == (*s, False, 0.0)


def test_failed_point_is_never_stronger_than_the_intact_material():
    mu, p, eqps = 0.5, 1e9, 0.5
    mats = _mats(mu)
    tau_f = MAT.flow_stress(eqps) / math.sqrt(3.0)
    assert mu * p > 1.5 * tau_f
    s = (-p, -p, -p, 0.0)
    for _ in range(200):
        s, _ = _step(s, (0.0, 0.0, 1e-4), mats, eqps=eqps)
    assert s[3] == pytest.approx(tau_f, rel=1e-12)


def _balance_error(n):
    """|W_int − ΔE_el − ΣΔw_p| / W_int for the mixed path of (f) in ``n`` steps."""
    mats = _mats(0.5)
    p0 = 150e6
    s = (-p0, -p0, -p0, 0.0)
    e0 = laws.elastic_energy_density(*s, LAM, G)
    total = np.array([-2e-3, 1.2e-3, 8e-3])  # net compression, then the cap is crossed in shear
    work = dwp = 0.0
    for k in range(n):
        # a non-proportional path: the volumetric part oscillates while shear grows
        ph = 2 * math.pi * (k + 0.5) / n
        de = total / n * np.array([1 + math.sin(ph), 1 - math.sin(ph), 1.0])
        new, dw = _step(s, tuple(float(v) for v in de), mats)
        work += 0.5 * ((s[0] + new[0]) * de[0] + (s[1] + new[1]) * de[1]
                       + 2 * (s[3] + new[3]) * de[2])
        dwp += dw
        s = new
    assert dwp > 0.5 * work  # the path dissipates most of its work in friction
    return abs(work - (laws.elastic_energy_density(*s, LAM, G) - e0) - dwp) / abs(work)


def test_energy_balance_of_the_frictional_return_converges():
    e1, e4 = _balance_error(1000), _balance_error(4000)
    assert e4 <= 0.3 * e1
    assert e4 < 1e-3


def test_failed_friction_is_read_from_the_scene_and_validated(tmp_path):
    """``material.failed_friction`` is a scene key (default 0, the pressure-only law) and the
    material table carries it; a negative value is one clear error naming the key, and the CLI
    exits with status 2 and no traceback."""
    import subprocess
    import sys

    from cutting import scene as sc
    from cutting.errors import SceneError

    assert sc.load("baseline").material.failed_friction == 0.0
    s = sc.load("baseline", ["material.failed_friction=0.5"])
    assert laws.material_row(s.material)[laws.M_FFRIC] == 0.5
    p = tmp_path / "s.toml"
    p.write_text('base = "baseline"\nname = "s"\n[material]\nfailed_friction = -0.1\n')
    with pytest.raises(SceneError) as e:
        sc.load(p)
    assert "failed_friction" in str(e.value)
    r = subprocess.run([sys.executable, "-m", "studies.cli", "run", str(p), "--method", "sph",
                        "--resolution", "2", "--out", str(tmp_path / "o")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "failed_friction" in r.stderr and "Traceback" not in r.stderr
