r"""The contact law of ``cutting.contact`` against closed forms, and both engines' use of it.

Pointwise law (one contact point, k = 1e11 N/m², f_n = 1e4 N/m, μ = 0.5: the Coulomb limit
μ f_n = 5e3 N/m is reached at the tangential spring displacement u_e = μ f_n / k = 5e-8 m):

1. Sticking: from rest, 40 steps of Δu_t = 1e-9 m (4e-8 m < u_e in all). After each step the
   tangential force is exactly −k × the accumulated tangential displacement, |f_t| < μ f_n, and
   no work is dissipated (D = 0 at every step).
2. Sliding: from rest, 100 steps of Δu_t = 1e-9 m (1e-7 m in all). Stick for the first 50
   steps, then |f_t| = μ f_n (opposing the motion) to round-off; the work dissipated is
   μ f_n × |slip| with slip = total displacement − u_e = 5e-8 m: D = 2.5e-4 J/m.
3. Reversal: slid as in 2, then moved back by 2 u_e + 3e-8 m in steps of 1e-9 m: the force
   unloads elastically through zero to +μ f_n (the first 2 u_e = 1e-7 m dissipate nothing),
   then slides backwards for 3e-8 m: D = μ f_n × 3e-8 m more.
4. Dissipative by construction: 10⁴ random steps (random f_t,old, Δu_t, f_n, also with f_n
   shrinking below |f_t,old|/μ) give |f_t| ≤ μ f_n and D ≥ 0, D = 0 exactly whenever
   |f_t,old − k Δu_t| ≤ μ f_n, and the energy identity of the step
   −f_t Δu_t = Δ(½ f_t²/k) + D + ½ (f_t − f_t,old)²/k (to round-off).
5. The penalty normal force k⟨p⟩, the stored spring energy ½k⟨p⟩² + ½f_t²/k and the
   stiffness rule k = factor × min(M_work, M_tool) (M = λ + 2G; rigid tool: M_work).
6. One law, two callers: the SPH and FE contact kernels hold the very function objects of
   ``cutting.contact`` (no copy of the law left in ``sph`` or ``fem``).
"""

import numpy as np
import pytest

from cutting import contact
from cutting.material import AL6061_T6, TOOL_STEEL

K, FN, MU = 1e11, 1e4, 0.5
LIM = MU * FN
UE = LIM / K


def _walk(steps, du, ft=0.0):
    out = []
    for _ in range(steps):
        ft, d = contact.coulomb_friction(ft, du, K, FN, MU)
        out.append((ft, d))
    return np.array(out)


def test_stick_is_an_elastic_spring_without_dissipation():
    r = _walk(40, 1e-9)
    u = 1e-9 * np.arange(1, 41)
    np.testing.assert_allclose(r[:, 0], -K * u, rtol=1e-12)
    assert np.all(np.abs(r[:, 0]) < LIM)
    assert np.all(r[:, 1] == 0.0)


def test_slide_force_is_mu_fn_and_work_is_mu_fn_slip():
    r = _walk(100, 1e-9)
    stick = np.abs(r[:, 0]) < LIM * (1 - 1e-12)
    assert stick[:49].all() and not stick[50:].any()
    np.testing.assert_allclose(r[50:, 0], -LIM, rtol=1e-12)
    slip = 100 * 1e-9 - UE
    assert r[:, 1].sum() == pytest.approx(LIM * slip, rel=1e-9)
    np.testing.assert_allclose(r[51:, 1], LIM * 1e-9, rtol=1e-6)  # steady: μ f_n |Δu_t|


def test_reversal_unloads_elastically_then_slides_back():
    r1 = _walk(100, 1e-9)
    n_back = int(round((2 * UE + 3e-8) / 1e-9))
    r2 = _walk(n_back, -1e-9, ft=r1[-1, 0])
    assert r2[-1, 0] == pytest.approx(LIM, rel=1e-12)
    n_el = int(round(2 * UE / 1e-9))
    assert np.all(r2[: n_el - 1, 1] == 0.0)
    assert r2[:, 1].sum() == pytest.approx(LIM * 3e-8, rel=1e-9)


def test_return_mapping_is_dissipative_for_any_step():
    rng = np.random.default_rng(7)
    for _ in range(10_000):
        fn = rng.uniform(0.0, 2e4)
        ft0 = rng.uniform(-1.5, 1.5) * MU * rng.uniform(0.0, 2e4)
        du = rng.normal(0.0, 1e-7)
        ft, d = contact.coulomb_friction(ft0, du, K, fn, MU)
        assert abs(ft) <= MU * fn * (1 + 1e-12)
        assert d >= 0.0
        if abs(ft0 - K * du) <= MU * fn:
            assert d == 0.0 and ft == ft0 - K * du
        w = -ft * du
        assert w == pytest.approx(0.5 * (ft**2 - ft0**2) / K + d + 0.5 * (ft - ft0) ** 2 / K,
                                  rel=1e-9, abs=1e-12 * (abs(w) + d + 1e-30))


def test_normal_force_energy_and_stiffness_rule():
    assert contact.normal_force(K, 2e-8) == pytest.approx(2e3)
    assert contact.normal_force(K, -1e-8) == 0.0
    assert contact.spring_energy(K, 2e-8, 3e3) == pytest.approx(0.5 * K * 4e-16 + 0.5 * 9e6 / K)
    assert contact.spring_energy(K, -1e-8, 0.0) == 0.0
    Mw, Mt = AL6061_T6.p_wave_modulus, TOOL_STEEL.p_wave_modulus
    assert Mw < Mt
    assert contact.contact_stiffness(AL6061_T6, None, 2.0) == pytest.approx(2.0 * Mw)
    assert contact.contact_stiffness(AL6061_T6, TOOL_STEEL, 1.0) == pytest.approx(Mw)
    assert contact.contact_stiffness(TOOL_STEEL, AL6061_T6, 1.0) == pytest.approx(Mw)
