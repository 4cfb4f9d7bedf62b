"""No silent gaps (:mod:`cutting.gaps`): every null of a run's ``summary.json`` has its
``<name>_reason`` — on the walker itself, then on real short runs of both engines read back
from disk (baseline-rigid, 0.2 t0 of travel: no chip has formed yet, so the chip measures —
thickness, ratio, shear angle, continuity, failed layers, and FE's deleted share — are null and
must say why)."""

import json
import math

import pytest

from cutting import gaps
from cutting import scene as sc


def test_unexplained_walks_objects_and_lists():
    s = {"a": None, "a_reason": "why", "b": None, "c": {"d": math.nan, "e": 1.0},
         "f": [1.0, None], "g": [{"h": None}]}
    assert gaps.unexplained(s) == ["b", "c.d", "f[1]", "g[0].h"]


def test_explain_gives_non_finite_values_their_reason_and_never_leaves_a_null_silent():
    s = {"x": math.inf, "y": {"z": math.nan, "w": 2.0}, "v": [1.0, -math.inf], "u": None,
         "t": None, "t_reason": "given"}
    gaps.explain(s)
    assert s["x"] is None and s["x_reason"] == "not finite (inf) when the run ended"
    assert s["y"]["z"] is None and "not finite" in s["y"]["z_reason"]
    assert s["v"] == [1.0, None] and "[1]" in s["v_reason"]
    assert s["u_reason"] == gaps.NO_REASON and s["t_reason"] == "given"
    assert gaps.unexplained(s) == []
    assert json.dumps(s, allow_nan=False)  # writable as strict JSON


def _short(name="baseline-rigid", res=2):
    return sc.load(name, [f"resolution.cells_across_t0={res}", "process.travel=0.002 in",
                          "outputs.frames=2", "outputs.history_samples=20"])


def _assert_no_silent_null(out):
    summary = json.loads((out / "summary.json").read_text())
    assert gaps.unexplained(summary) == []
    text = json.dumps(summary)
    assert gaps.NO_REASON not in text  # every null's reason came from where it arose
    return summary


def test_sph_short_run_every_null_has_a_reason(tmp_path):
    from sph.run import run

    summary = _assert_no_silent_null(run(_short(), tmp_path, progress=False) and tmp_path)
    assert summary["chip_thickness"] is None and "rake face" in summary["chip_thickness_reason"]
    assert summary["chip_components"] is None and summary["chip_components_reason"]


@pytest.mark.fem
def test_fem_short_run_every_null_has_a_reason(tmp_path):
    from fem.run import run

    summary = _assert_no_silent_null(run(_short(res=4), tmp_path, progress=False) and tmp_path)
    assert summary["chip_thickness"] is None and "rake face" in summary["chip_thickness_reason"]
    assert summary["chip_deleted_share"] is None and summary["chip_deleted_share_reason"]
