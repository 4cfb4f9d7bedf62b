"""Studies end to end on a manufactured engine: cases → runner → report folder.

The stand-in engine returns ``Fc(N) = F∞ + C N^-p`` (p = 1.5 SPH, 2 FE, 1 FE-remesh), so fig7
must report those orders and F∞ for each of the three methods, accuracy_cost a falling error,
and a report rebuilt from the cache must run no simulation. A distorted FE-remesh run must be
listed with its status and left out of the fits.
"""

from pathlib import Path

import pytest

from studies.accuracy_cost import AccuracyCost
from studies.base import report_study, run_study
from studies.effect_cost import EffectCost
from studies.fig7 import Fig7, ended_values
from studies.runner import run_cases

FAKE = "tests.studies.fake_engine:run_converging"
FAKE_DISTORTED = "tests.studies.fake_engine:run_remesh_distorted"


def n_calls(root: Path) -> int:
    return sum(len(p.read_text().splitlines()) for p in root.rglob("calls.log"))


def test_fig7_and_accuracy_cost_reports(tmp_path):
    root, reports = tmp_path / "cache", tmp_path / "reports"
    head = run_study(Fig7(), "quick", root=root, reports=reports, run_fn=FAKE)
    assert head["sph_Fc"]["p"] == pytest.approx(1.5, rel=1e-6)
    assert head["fem_Fc"]["p"] == pytest.approx(2.0, rel=1e-6)
    assert head["fem-remesh_Fc"]["p"] == pytest.approx(1.0, rel=1e-6)
    assert head["sph_Fc"]["f_ext"] == pytest.approx(100e3, rel=1e-9)
    assert head["fem-remesh_Fc"]["f_ext"] == pytest.approx(100e3, rel=1e-9)
    readme = (reports / "fig7" / "README.md").read_text()
    assert "fig7_convergence.png" in readme and "Provenance" in readme
    assert "FE-remesh — FE-remesh separation cut_line" in readme
    assert (reports / "fig7" / "fig7_convergence.png").stat().st_size > 10_000
    # header + 3 methods × 3 quantities
    assert (reports / "fig7" / "fig7_gci.csv").read_text().count("\n") == 10
    runs = (reports / "fig7" / "fig7_runs.csv").read_text().splitlines()
    assert sum(r.startswith("fem-remesh,") for r in runs) == 3
    # manufactured SE 200 N^-1.5 N/m vs level gaps 80e3 (N^-1.5 differences): never within 2 SE
    assert "within 2 combined standard errors" in readme and "SE fine" in (
        reports / "fig7" / "fig7_gci.csv").read_text()
    calls = n_calls(root)
    head2 = run_study(AccuracyCost(), "quick", root=root, reports=reports, run_fn=FAKE)
    assert n_calls(root) == calls  # same ladder: all cached
    assert head2["sph_t10"] is not None
    acc = (reports / "accuracy_cost" / "accuracy_cost_runs.csv").read_text().splitlines()
    assert sum(r.startswith("fem-remesh,") for r in acc) == 3
    assert "fem-remesh" in (reports / "accuracy_cost" / "time_to_error.csv").read_text()
    report_study(Fig7(), "quick", root=root, reports=reports)  # from the cache only
    assert n_calls(root) == calls


def test_distorted_remesh_run_is_listed_and_not_fitted(tmp_path):
    """Problem: the FE-remesh ladder 4 / 6 / 9 where the run at 9 ends ``distorted`` at half
    its travel (its summary still has a steady entry). fig7 keeps it in the runs table with
    status 'distorted', names it in the 'ended before the end of travel' line with its reason,
    and fits nothing for FE-remesh (two complete runs: no Richardson fit, no GCI row), but
    draws it (hollow) at its Fc before it stopped;
    accuracy_cost lists it with its status and no error; SPH and FE are fitted as before."""
    import csv

    root, reports = tmp_path / "cache", tmp_path / "reports"
    head = run_study(Fig7(), "quick", root=root, reports=reports, run_fn=FAKE_DISTORTED)
    assert "fem-remesh_Fc" not in head and head["fem_Fc"]["p"] == pytest.approx(2.0, rel=1e-6)
    readme = (reports / "fig7" / "README.md").read_text()
    assert "Ended before the end of travel" in readme
    assert "FE-remesh N = 9: distorted at 3 t0 of 6 (manufactured: remesh" in readme
    with open(reports / "fig7" / "fig7_runs.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["method"] == "fem-remesh"]
    assert [(r["cells across t0"], r["status"]) for r in rows] == [
        ("4", "complete"), ("6", "complete"), ("9", "distorted")]
    assert "fem-remesh" not in (reports / "fig7" / "fig7_gci.csv").read_text()
    # drawn hollow at its value before it stopped (manufactured Fc = 1e5 + 8e4 / 9 N/m)
    done = run_cases(Fig7().cases("quick"), root, run_fn=FAKE_DISTORTED)
    assert ended_values(done, "fem-remesh", "Fc") == [(9, pytest.approx(1e5 + 8e4 / 9),
                                                       "distorted")]
    assert ended_values(done, "fem", "Fc") == []
    run_study(AccuracyCost(), "quick", root=root, reports=reports, run_fn=FAKE_DISTORTED)
    with open(reports / "accuracy_cost" / "accuracy_cost_runs.csv") as f:
        acc = [r for r in csv.DictReader(f) if r["method"] == "fem-remesh"]
    assert len(acc) == 3
    nine = next(r for r in acc if r["cells across t0"] == "9")
    assert nine["status"].startswith("distorted") and nine["error %"] == ""


def test_fig2_has_an_fe_remesh_case(tmp_path):
    """Problem: fig2 at the quick level on the manufactured engine. Its cases hold one
    FE-remesh case — FE on the baseline with ``remeshing`` on, no ``element_deletion``,
    separation ``cut_line`` — which is fig7's FE-remesh case at 6 across t0 (the same scene
    hash: one cached run for both); its row in fig2.csv carries its status, and the README
    gives its remesh count (manufactured: N = 6 remeshes)."""
    import csv

    from studies.fig2 import Fig2

    cases = Fig2().cases("quick")
    rem = [c for c in cases if c.method == "fem" and "remeshing" in c.scene.effects_for("fem")]
    assert len(rem) == 1
    fx = rem[0].scene.effects_for("fem")
    assert "element_deletion" not in fx and rem[0].scene.separation_for("fem").model == "cut_line"
    assert rem[0].scene.hash in {c.scene.hash for c in Fig7().cases("quick")}
    reports = tmp_path / "reports"
    run_study(Fig2(), "quick", root=tmp_path / "cache", reports=reports, run_fn=FAKE)
    with open(reports / "fig2" / "fig2.csv") as f:
        row = next(r for r in csv.DictReader(f) if r["case"] == rem[0].label)
    assert row["status"] == "complete"
    assert f"{rem[0].label}: 6 remeshes" in (reports / "fig2" / "README.md").read_text()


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
