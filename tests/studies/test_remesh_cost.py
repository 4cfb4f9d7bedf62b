r"""The ``remesh_cost`` study (:mod:`studies.remesh_cost`, :mod:`studies.remesh_timing`).

Problems:

1. The ε̄p measures of :func:`studies.remesh_timing.eqps_measures` on two cells of two points,
   ε̄p = (0, 1 | 2, 3) on point areas (1, 1 | 2, 2) mm²: max 3, ∫ε̄p dA = 0·1 + 1·1 + 2·2 +
   3·2 = 11 mm², ‖ε̄p‖₂ = (0 + 1 + 8 + 18)^½ = √27 mm (areas in m²: 1e-6, lengths in m), area
   above 1.5 = 4 mm². Smearing the same integral evenly (ε̄p = 11/6 everywhere) keeps the
   integral and lowers the L2 norm to 11/√6.
2. :func:`studies.remesh_timing.force_jump` on manufactured windows: before = 2w values, the
   first w at 10, the last w at 12; after on the new mesh 15 then 13 (mean 14 for w = 2 when
   the old gives 11, 13 → mean 12): jump 2, first-step difference 4, noise 12 − 10 = 2.
3. :func:`studies.remesh_cost.power_fit` recovers b of y = 3 x^1.7 exactly.
4. The study end to end on stand-ins (:mod:`tests.studies.fake_remesh`): the manufactured
   remesh measurement at 4 / 6 / 9 across t0 (c = 100 N² cells, step 1e-7 c s, gmsh 1e-5 c s,
   transfer 2e-7 c^1.5 s) must give the exponents 1 (step), 1 (gmsh), 1.5 (transfer) and a
   remesh cost of (1e-5 c + 2e-7 c^1.5) / (1e-7 c) = 100 + 2 √c steps; the frequency cases
   (R remeshes: 3 on quality only, 5080 steps // every otherwise) must give
   Fc = 1e5 − 10 R N/m, Σ peak-ε̄p loss 0.4 R and a remesh share of the wall of
   0.01 R / (1 + 0.01 R), and the quality-only run's events table its 3 remeshes at
   −40 % peak; the measurement is stored per resolution and not redone, and a report from
   the cache runs nothing.
"""

import csv
import math

import numpy as np
import pytest

from studies.base import report_study, run_study
from studies.remesh_cost import RemeshCost, power_fit
from studies.remesh_timing import eqps_measures, force_jump
from tests.studies import fake_remesh

FAKE = "tests.studies.fake_remesh:run"


def test_eqps_measures_closed_form():
    e = np.array([[0.0, 1.0], [2.0, 3.0]])
    a = np.array([[1.0, 1.0], [2.0, 2.0]]) * 1e-6
    m = eqps_measures(e, a, 1.5)
    assert m["max"] == 3.0
    assert m["integral"] == pytest.approx(11.0, rel=1e-12)
    assert m["l2"] == pytest.approx(math.sqrt(27.0), rel=1e-12)
    assert m["above"] == pytest.approx(4.0, rel=1e-12)
    smeared = eqps_measures(np.full((2, 2), 11.0 / 6.0), a, 1.5)
    assert smeared["integral"] == pytest.approx(11.0, rel=1e-12)
    assert smeared["l2"] == pytest.approx(11.0 / math.sqrt(6.0), rel=1e-12)
    assert smeared["l2"] < m["l2"]


def test_force_jump_closed_form():
    j = force_jump([10.0, 10.0, 12.0, 12.0], [15.0, 13.0], [11.0, 13.0])
    assert j == {"jump": 2.0, "first": 4.0, "noise": 2.0, "mean_before": 12.0,
                 "mean_new": 14.0, "mean_old": 12.0, "window": 2}
    short = force_jump([10.0, 10.0, 12.0, 12.0], [15.0, 13.0], [11.0])  # old mesh inverted
    assert short["window"] == 1 and short["jump"] == 4.0


def test_power_fit_exact():
    x = np.array([100.0, 300.0, 900.0])
    assert power_fit(x, 3.0 * x ** 1.7) == pytest.approx(1.7, rel=1e-12)
    assert power_fit([1.0], [2.0]) is None


def test_remesh_cost_report_on_stand_ins(tmp_path):
    root, reports = tmp_path / "cache", tmp_path / "reports"
    calls = []

    def counting(scene, **kw):
        calls.append(scene.resolution.cells_across_t0)
        return fake_remesh.measure(scene, **kw)

    st = RemeshCost(measure_fn=counting)
    head = run_study(st, "quick", root=root, reports=reports, run_fn=FAKE)
    assert calls == [4, 6, 9]
    assert head["exponent_step_cpu_s"] == pytest.approx(1.0, rel=1e-9)
    assert head["exponent_gmsh_s"] == pytest.approx(1.0, rel=1e-9)
    assert head["exponent_transfer_s"] == pytest.approx(1.5, rel=1e-9)
    for n in (4, 6, 9):
        c = 100 * n * n
        assert head[f"steps_per_remesh_cpu_r{n}"] == pytest.approx(100 + 2 * math.sqrt(c),
                                                                   rel=1e-9)
        assert head[f"peak_eqps_change_percent_r{n}"] == pytest.approx(-40.0, rel=1e-9)
        assert head[f"l2_eqps_change_percent_r{n}"] == pytest.approx(-10.0, rel=1e-9)
    for label, r in (("quality only", 3), ("every 1000 steps", 5), ("every 300 steps", 16),
                     ("every 100 steps", 50)):
        h = head[label]
        assert h["remeshes"] == r and h["status"] == "complete"
        assert h["Fc"] == pytest.approx(1e5 - 10 * r, rel=1e-12)
        assert h["peak_loss"] == pytest.approx(0.4 * r, rel=1e-9)
        assert h["wall_share"] == pytest.approx(0.01 * r / (1 + 0.01 * r), rel=1e-9)
    folder = reports / "remesh_cost"
    readme = (folder / "README.md").read_text()
    assert "substantial cost" in readme and "remesh_cost.png" in readme
    assert (folder / "remesh_cost.png").stat().st_size > 10_000
    assert (folder / "remesh_frequency.png").stat().st_size > 10_000
    with open(folder / "remesh_frequency.csv") as f:
        rows = {r["case"]: r for r in csv.DictReader(f)}
    assert float(rows["every 100 steps"]["remeshes"]) == 50
    assert float(rows["every 100 steps"]["Fc N/mm"]) == pytest.approx(99.5, rel=1e-9)
    with open(folder / "remesh_events.csv") as f:  # the quality-only run's 3 remeshes
        ev = list(csv.DictReader(f))
    assert len(ev) == 3 and all(float(e["Δ peak %"]) == pytest.approx(-40.0) for e in ev)
    # stored per resolution: a second study run measures nothing, a report runs nothing
    run_study(st, "quick", root=root, reports=reports, run_fn=FAKE)
    report_study(st, "quick", root=root, reports=reports)
    assert calls == [4, 6, 9]
    assert len(list((root / "remesh_timing").glob("quick-r*.json"))) == 3


@pytest.mark.slow
def test_measurement_leaves_the_old_run_intact():
    """Problem: the FE-remesh baseline at 4 across t0 (quick level), stepped to its first
    quality trigger. The measurement remeshes there twice, putting the engine back on the old
    model each time, then continues the old mesh for w = 20 steps with remeshing off. A second,
    untouched engine stepped to the same trigger and then the same 20 steps must give the same
    mean Fc to round-off (the fused FE pass sums in a fixed order: bit for bit), and the old
    model's ε̄p measures must be the same after the remesh calls as before them."""
    from mpi4py import MPI  # noqa: F401

    from fem import remesh as R
    from fem.run import FEEngine
    from studies.fig7 import key_scene
    from studies.remesh_timing import measure

    scene = key_scene("fem-remesh", "quick", 4)
    d = measure(scene, repeats=2, window=20, step_samples=10, eqps_level=0.5, max_steps=5000)
    assert d["status"] == "ok" and d["old_state_kept"]
    eng = FEEngine(scene)
    eng.model.threads = 1
    while not R.needs_remesh(eng.model, threshold=0.2)[0]:
        assert eng.step() is None
    assert eng.steps == d["steps_to_trigger"]
    eng.remeshing = None
    fc = []
    for _ in range(d["Fc"]["window"]):
        assert eng.step() is None
        fc.append(eng.loads()["clamp"][0])
    assert np.mean(fc) == pytest.approx(d["Fc"]["mean_old"], rel=1e-12, abs=1e-9)
    assert d["cells_new"] > 0 and 0.2 <= d["quality_after"] <= 1.0
