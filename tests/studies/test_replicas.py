"""The replicas study: ensemble statistics of R runs of one problem, and its cases.

Closed forms: for values 1, 2, 3, 4 the mean is 2.5, the sample standard deviation
√(Σ(x − x̄)²/(R − 1)) = √(5/3), the standard error of the mean √(5/3)/2; with within-run
standard errors all 0.5 the ratio is 2√(5/3).
"""

import math

import pytest

from studies.base import run_study
from studies.replicas import FACTORS, RESOLUTIONS, Replicas, ensemble


def test_ensemble_closed_form():
    e = ensemble([1.0, 2.0, 3.0, 4.0, None], [0.5, 0.5, 0.5, 0.5, 9.0])
    assert e["R"] == 4 and e["mean"] == pytest.approx(2.5)
    assert e["sd"] == pytest.approx(math.sqrt(5 / 3))
    assert e["se_mean"] == pytest.approx(math.sqrt(5 / 3) / 2)
    assert e["ratio"] == pytest.approx(2 * math.sqrt(5 / 3))
    assert ensemble([1.0], [0.1])["sd"] is None


def test_replicas_are_the_scaled_baseline_and_the_report_is_written(tmp_path):
    """λ = 1 is the fig7 case itself; λ ≠ 1 scales t0 and the workpiece by λ at the same
    resolution; the study writes its tables on manufactured forces."""
    st = Replicas()
    cases = st.cases("quick")
    assert len(cases) == len(FACTORS) * len(RESOLUTIONS["quick"])
    one = [c for c in cases if c.label.endswith("λ=1")][0].scene
    for c in cases:
        lam = float(c.label.split("λ=")[1])
        assert c.scene.t0 == pytest.approx(lam * one.t0, rel=1e-12)
        assert c.scene.workpiece.length == pytest.approx(lam * one.workpiece.length, rel=1e-12)
        assert c.scene.tool.rake == pytest.approx(one.tool.rake, rel=1e-12)
    head = run_study(st, "quick", root=tmp_path / "c", reports=tmp_path / "r",
                     run_fn="tests.studies.fake_engine:run_converging")
    text = (tmp_path / "r" / "replicas" / "README.md").read_text()
    assert "ensemble mean Fc changes by" in text and head["change"] is not None
    assert (tmp_path / "r" / "replicas" / "replicas_ensemble.csv").read_text().count("\n") == 4
