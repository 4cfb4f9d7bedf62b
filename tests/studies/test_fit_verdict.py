r"""Which resolution ladders fig7 and accuracy_cost extrapolate (:func:`studies.fig7.fit_verdict`).

Problems (three steady runs at 6 / 9 / 12 cells across t0, h = 1/N):

1. SPH (separation cut_line), Fc = 100 + 2000 h² N/mm: monotone, observed order 2 → fitted, the
   extrapolated value is 100 N/mm to 1e-9 and it is accuracy_cost's common reference.
2. The same with the medium value moved above both others (oscillatory) → not fitted, and with
   no fittable ladder accuracy_cost has no reference.
3. FE element death everywhere (erosion) with a clean second-order ladder but a deleted chip
   share of 50 / 62 / 70 % → not fitted (erosion outside the asymptotic range); with the share
   constant (60 %) and the ladder exactly second order → fitted.
"""

import pytest

from studies.accuracy_cost import reference
from studies.base import level_scene
from studies.fig7 import convergence_table, erosion, fit_verdict
from studies.runner import Case

NS = (6, 9, 12)


def _done(method, values, shares=None):
    ref = {"sph": "baseline", "fem": "fig2-death-low"}[method]
    out = {}
    for k, (n, v) in enumerate(zip(NS, values, strict=True)):
        s = {"status": "complete", "steady": {"Fc": v * 1e3, "Fc_se": 1.0}}
        if shares is not None:
            s["chip_deleted_share"] = shares[k]
        out[Case(level_scene(ref, "quick", n), method, f"{method} {n}")] = s
    return out


def _second_order(f_ext=100.0, c=2000.0):
    return [f_ext + c / n**2 for n in NS]


def test_monotone_second_order_ladder_is_fitted_and_is_the_reference():
    done = _done("sph", _second_order())
    _, _, res, _ = convergence_table(done, "sph", "Fc")
    fit, why = fit_verdict(done, "sph", res)
    assert fit, why
    assert res["p"] == pytest.approx(2.0, rel=1e-6)
    ref, how = reference(done)
    assert ref == pytest.approx(100e3, rel=1e-9) and "SPH" in how


def test_oscillatory_ladder_is_not_fitted_and_gives_no_reference():
    v = _second_order()
    v[1] = max(v) + 5.0
    done = _done("sph", v)
    _, _, res, _ = convergence_table(done, "sph", "Fc")
    fit, why = fit_verdict(done, "sph", res)
    assert not fit and "oscillatory" in why
    assert reference(done)[0] is None


def test_erosion_is_fitted_only_with_a_steady_deleted_share():
    moving = _done("fem", _second_order(), shares=(0.50, 0.62, 0.70))
    assert all(erosion(c) for c in moving)
    _, _, res, _ = convergence_table(moving, "fem", "Fc")
    fit, why = fit_verdict(moving, "fem", res)
    assert not fit and "deleted chip share" in why
    steady = _done("fem", _second_order(), shares=(0.60, 0.60, 0.60))
    _, _, res, _ = convergence_table(steady, "fem", "Fc")
    fit, why = fit_verdict(steady, "fem", res)
    assert fit, why
