r"""The ``edge_radius`` study (:mod:`studies.edge_radius`).

Problems:

1. :func:`studies.edge_radius.change` of independent runs: from (100, 1) to (90, 0.9) the
   change is 90/100 − 1 = −10 % with standard error (90/100)·√((1/100)² + (0.9/90)²)
   = 0.9·√2·0.01 = 1.273 %; a missing value gives None.
2. The study end to end on stand-ins (:func:`run`): every case reports a steady Fc that depends
   only on its variant and resolution N — sharp edge Fc = 1e5 (1 + 3/N), rounded edge
   Fc = 1.5e5 N/m, SE 1 % of Fc (batch means; the σ√(τ/n) estimate 0.5 %). So on the quick
   ladder 6 / 9 / 12 a sharp variant changes by (1 + 3/12)/(1 + 3/9) − 1 = −6.25 % from 9 to 12
   (not < 5 %), a rounded one by 0 (< 5 %, within 2 SE); the report's tables hold those figures,
   its figure is written, and a report from the cache runs nothing.
"""

import csv
import math
from pathlib import Path

import pytest

from cutting import results
from studies.base import report_study, run_study
from studies.edge_radius import LADDERS, VARIANTS, EdgeRadius, change

FAKE = "tests.studies.test_edge_radius:run"


def fc_of(scene) -> float:
    n = scene.resolution.cells_across_t0
    return 1.5e5 if scene.tool.edge_radius > 0 else 1e5 * (1 + 3 / n)


def run(scene, method, out, *, resume=False, progress=False):
    out = Path(out)
    folder = results.RunFolder(out).start(scene, method)
    fc = fc_of(scene)
    for k in range(10):
        folder.history_row({"time": scene.process.duration * k / 9, "Fc": fc, "Ft": 0.3 * fc})
    folder.close()
    summary = dict(status="complete", method=method, scene=scene.name, scene_hash=scene.hash,
                   steps=10, wall_time_s=1.0, steady={"Fc": fc, "Fc_se": 0.01 * fc,
                                                      "Fc_se_acf": 0.005 * fc},
                   energy={"balance_error": 0.0}, versions=results.versions(),
                   peak_rss_mb=1.0, git_commit="test", travel_done=scene.process.travel,
                   chip_components=1, failed_in_chip_share=0.0, chip_thickness_ratio=0.6,
                   shear_angle_deg=38.0)
    results.write_json_atomic(out / "summary.json", summary)
    return summary


def test_change_of_independent_runs():
    d, se = change((100.0, 1.0), (90.0, 0.9))
    assert d == pytest.approx(-0.10, abs=1e-15)
    assert se == pytest.approx(0.9 * math.sqrt(2.0) * 0.01, rel=1e-12)
    assert change((None, None), (90.0, 0.9)) is None


def test_study_end_to_end_on_stand_ins(tmp_path):
    root, reports = tmp_path / "cache", tmp_path / "reports"
    st = EdgeRadius()
    assert len(st.cases("quick")) == len(VARIANTS) * len(LADDERS["quick"])
    head = run_study(st, "quick", root=root, reports=reports, run_fn=FAKE)
    fin = head["finest_change"]
    for v in VARIANTS:
        want = (1 + 3 / 12) / (1 + 3 / 9) - 1 if v[0] == "sharp" else 0.0
        assert fin[f"{v[0]} {v[3]}"] == pytest.approx(want, abs=1e-12)
    with open(reports / "edge_radius" / "edge_radius_changes.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(VARIANTS)
    for r in rows:
        sharp = r["edge"] == "sharp"
        assert r["finest change < 5 %"] == ("no" if sharp else "yes")
        assert r["9 → 12 %"].startswith("-6.2" if sharp else "+0.0")
    assert (reports / "edge_radius" / "edge_radius.png").stat().st_size > 0
    again = report_study(st, "quick", root=root, reports=tmp_path / "r2")  # cache only
    assert again == head
