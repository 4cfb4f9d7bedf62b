"""The FE time-step-collapse guard (:data:`fem.run.DT_COLLAPSE`), triggered on purpose.

Problem: baseline-rigid, 4 cells across t0, 0.004 in of travel. From step 20 on, the model's
stable step is replaced by ``f · DT_COLLAPSE · dt0`` (dt0: the first stable step), as a cell
crushed flat without turning over would make it. The guard ends the run ``distorted`` at the
first step whose stable step is not above ``DT_COLLAPSE · dt0``: with f = 0.5 exactly after
20 steps, with a distortion record whose reason names the collapse, a valid summary and a
closing frame; with f = 2 (just above the threshold) it does not fire (the run goes on until
stopped by ``max_steps``). (``tests/fem/test_cutting.py`` forces the guard differently, raising
the threshold above 1 so that it fires before the first step.)
"""

import pytest

from cutting import results
from cutting import scene as sc

pytestmark = pytest.mark.fem


def _collapse_after(monkeypatch, n, f):
    from fem import run as frun
    from fem.model import ExplicitModel

    real = ExplicitModel.stable_dt
    first = {}

    def stable_dt(self):
        dt = real(self)
        first.setdefault(id(self), dt)
        return f * frun.DT_COLLAPSE * first[id(self)] if self.step_count >= n else dt

    monkeypatch.setattr(ExplicitModel, "stable_dt", stable_dt)
    return frun


def _scene():
    return sc.load("baseline-rigid", ["resolution.cells_across_t0=4", "process.travel=0.004 in",
                                      "outputs.frames=4", "outputs.history_samples=20"])


def test_collapsed_step_ends_the_run_distorted_with_its_reason(tmp_path, monkeypatch):
    frun = _collapse_after(monkeypatch, 20, 0.5)
    summ = frun.run(_scene(), tmp_path, progress=False)
    assert summ["status"] == "distorted" and summ["steps"] == 20
    rec = summ["distortion"]
    assert rec["step"] == 20 and "time step collapsed" in rec["reason"]
    assert f"DT_COLLAPSE {frun.DT_COLLAPSE:g}" in rec["reason"]
    assert not results.validate_summary(summ)
    assert results.read_summary(tmp_path)["distortion"]["reason"] == rec["reason"]
    assert summ["frames"] == 2  # the t = 0 frame and the closing one


def test_a_step_just_above_the_threshold_goes_on(tmp_path, monkeypatch):
    frun = _collapse_after(monkeypatch, 20, 2.0)
    assert frun.run(_scene(), tmp_path, progress=False, max_steps=40) is None
