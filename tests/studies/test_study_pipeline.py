"""Studies end to end on a manufactured engine: cases → runner → report folder.

The stand-in engine returns ``Fc(N) = F∞ + C N^-p`` (p = 1.5 SPH, 2 FE), so fig7 must report
those orders and F∞, accuracy_cost a falling error, and a report rebuilt from the cache must
run no simulation.
"""

from pathlib import Path

import pytest

from studies.accuracy_cost import AccuracyCost
from studies.base import report_study, run_study
from studies.effect_cost import EffectCost
from studies.fig7 import Fig7

FAKE = "tests.studies.fake_engine:run_converging"


def n_calls(root: Path) -> int:
    return sum(len(p.read_text().splitlines()) for p in root.rglob("calls.log"))


def test_fig7_and_accuracy_cost_reports(tmp_path):
    root, reports = tmp_path / "cache", tmp_path / "reports"
    head = run_study(Fig7(), "quick", root=root, reports=reports, run_fn=FAKE)
    assert head["sph_Fc"]["p"] == pytest.approx(1.5, rel=1e-6)
    assert head["fem_Fc"]["p"] == pytest.approx(2.0, rel=1e-6)
    assert head["sph_Fc"]["f_ext"] == pytest.approx(100e3, rel=1e-9)
    readme = (reports / "fig7" / "README.md").read_text()
    assert "fig7_convergence.png" in readme and "Provenance" in readme
    assert (reports / "fig7" / "fig7_convergence.png").stat().st_size > 10_000
    assert (reports / "fig7" / "fig7_gci.csv").read_text().count("\n") == 7  # header + 6
    # manufactured SE 200 N^-1.5 N/m vs level gaps 80e3 (N^-1.5 differences): never within 2 SE
    assert "within 2 combined standard errors" in readme and "SE fine" in (
        reports / "fig7" / "fig7_gci.csv").read_text()
    calls = n_calls(root)
    head2 = run_study(AccuracyCost(), "quick", root=root, reports=reports, run_fn=FAKE)
    assert n_calls(root) == calls  # same ladder: all cached
    assert head2["sph_t10"] is not None
    report_study(Fig7(), "quick", root=root, reports=reports)  # from the cache only
    assert n_calls(root) == calls


def test_effect_cost_cases_switch_one_effect_off(tmp_path):
    st = EffectCost()
    cases = st.cases("quick")
    labels = {c.label for c in cases if c.method == "sph"}
    assert {"all on", "no plasticity", "no artificial_viscosity"} <= labels
    noplast = next(c for c in cases if c.method == "sph" and c.label == "no plasticity")
    assert "failure" not in noplast.scene.effects_for("sph")
    # its timing and report: tests/studies/test_effect_timing.py


def test_theory_report_has_the_hardening_table(tmp_path):
    """The theory study's two tables: τ_s = σ_y/√3 and the flow stress at the shear-plane strain
    (baseline Al 6061-T6, +30° rake: σ_f ≈ 398 MPa, between σ_y = 292 MPa and 420 MPa)."""
    import csv

    from studies.theory_study import TheoryStudy

    reports = tmp_path / "reports"
    run_study(TheoryStudy([Fig7()]), "quick", root=tmp_path / "cache", reports=reports,
              run_fn=FAKE)
    with open(reports / "theory" / "theory_hardening.csv") as f:
        rows = list(csv.DictReader(f))
    assert rows and all(292 < float(r["Merchant σ_f MPa"]) < 420 for r in rows)
