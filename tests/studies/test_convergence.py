r"""Richardson extrapolation and GCI on manufactured convergence data.

``f(h) = f∞ + C h^p`` exactly: the observed order must be p and the extrapolated value f∞ to
round-off, for constant (r = 2) and non-constant (r21 = 1.5, r32 = 2) refinement ratios; for
exact data the asymptotic ratio GCI_medium / (r21^p GCI_fine) is 1 (Celik et al. 2008).
"""

import math

import pytest

from studies.convergence import asymptotic_ratio, observed_order, richardson


@pytest.mark.parametrize("p", [1.0, 1.5, 2.0])
@pytest.mark.parametrize("hs", [(1.0, 2.0, 4.0), (1.0, 1.5, 3.0)])
def test_recovers_order_and_limit(p, hs):
    f_inf, C = 100.0, -7.0
    f = [f_inf + C * h**p for h in hs]
    assert observed_order(hs, f) == pytest.approx(p, rel=1e-9)
    r = richardson(hs, f)
    assert r["f_ext"] == pytest.approx(f_inf, rel=1e-10)
    assert not r["oscillatory"]
    # GCI_fine bounds the true error of the fine solution (Fs = 1.25 > 1)
    true_err = abs(f[0] - f_inf) / abs(f[0])
    assert r["gci_fine"] == pytest.approx(1.25 * abs(f[0] - f[1]) / abs(f[0]) /
                                          ((hs[1] / hs[0]) ** p - 1), rel=1e-9)
    assert r["gci_fine"] >= true_err * abs(f[0]) / abs(f_inf) * 0.99
    if hs == (1.0, 2.0, 4.0):
        assert asymptotic_ratio(r) == pytest.approx(1.0, rel=1e-6)


def test_oscillatory_is_flagged_and_order_input_order_free():
    r = richardson([4.0, 1.0, 2.0], [10.0, 10.5, 11.0])  # coarse, fine, medium: 10.5, 11, 10
    assert r["oscillatory"]
    assert r["h"] == [1.0, 2.0, 4.0]
    assert math.isnan(observed_order([1, 2, 4], [1.0, 1.0, 2.0]))


def test_within_noise_rule():
    """|fa − fb| ≤ 2 √(se_a² + se_b²): 3-4 gives |1| ≤ 2·5 → within; 0 and 100 with se 3, 4 →
    |100| > 10 → not; an unknown standard error → None."""
    from studies.convergence import noise_pairs, within_noise

    assert within_noise(3.0, 3.0, 4.0, 4.0) is True
    assert within_noise(0.0, 3.0, 100.0, 4.0) is False
    assert within_noise(0.0, None, 1.0, 1.0) is None
    assert noise_pairs([0.0, 100.0, 101.0], [3.0, 4.0, 1.0]) == [False, True]
