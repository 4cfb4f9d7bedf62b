"""The result folder: scene.toml, history.csv, VTK frames + .pvd, summary.json last and atomic."""

import json
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

from cutting import results
from cutting import scene as sc


def _summary(**kw):
    base = dict(status="complete", method="sph", scene="baseline", scene_hash="x", steps=10,
                wall_time_s=1.0, n_particles=4, steady=None,
                energy={"kinetic": 1.0, "balance_error": 0.0}, mass_lost_fraction=0.0,
                versions=results.versions(), peak_rss_mb=1.0, git_commit="x")
    base.update(kw)
    return base


def test_run_folder_layout_and_readback(tmp_path):
    s = sc.load("baseline")
    run = results.RunFolder(tmp_path / "run").start(s, "sph")
    pts = np.array([[0.0, 0.0], [1e-4, 0.0], [0.0, 1e-4], [1e-4, 1e-4]])
    for k in range(3):
        run.history_row({"time": k * 1e-6, "Fc": 10.0 * k, "Ft": 1.0, "M": 0.1,
                         "external_work": 2.0 * k, "kinetic": 1.0 * k, "plastic": 1.0 * k})
        run.frame(k * 1e-6, pts + k * 1e-6, point_data={
            "eqps": np.full(4, 0.1 * k), "velocity": np.ones((4, 2)),
            "stress": np.tile([1.0, 2.0, 3.0, 4.0], (4, 1))})
    assert not (tmp_path / "run" / "summary.json").exists()  # not finished yet
    run.finish(_summary())
    folder = tmp_path / "run"
    assert sc.load(folder / "scene.toml").hash == s.hash
    h = results.read_history(folder / "history.csv")
    np.testing.assert_allclose(h["Fc"], [0, 10, 20])
    np.testing.assert_allclose(h["balance_error"], [0.0, 0.0, 0.0])  # 2k − (k + k) = 0
    header = (folder / "history.csv").read_text().splitlines()[0]
    assert "Fc [N/m]" in header and "time [s]" in header and "M [N]" in header
    pvd = ET.parse(folder / "frames.pvd").getroot()
    files = [d.get("file") for d in pvd.iter("DataSet")]
    assert len(files) == 3
    m = meshio.read(folder / files[-1])
    assert m.points.shape == (4, 3)
    np.testing.assert_allclose(m.point_data["eqps"], 0.2)
    assert m.point_data["stress"].shape == (4, 9)  # symmetric 3×3 for ParaView
    np.testing.assert_allclose(m.point_data["stress"][0], [1, 4, 0, 4, 2, 0, 0, 0, 3])
    summ = json.loads((folder / "summary.json").read_text())
    assert summ["status"] == "complete" and summ["peak_rss_mb"] > 0 and "git_commit" in summ
    assert results.read_summary(folder)["steps"] == 10


def test_resume_truncates_history_and_frames(tmp_path):
    s = sc.load("baseline")
    run = results.RunFolder(tmp_path).start(s, "sph")
    pts = np.zeros((2, 2))
    for k in range(5):
        run.history_row({"time": float(k), "Fc": float(k)})
        run.frame(float(k), pts)
    # simulate a kill mid-row
    with open(tmp_path / "history.csv", "a") as f:
        f.write("5.0,1.0,2")
    run2 = results.RunFolder(tmp_path).start(s, "sph", resume_time=2.0)
    run2.history_row({"time": 3.0, "Fc": 30.0})
    run2.frame(3.0, pts)
    h = results.read_history(tmp_path / "history.csv")
    np.testing.assert_allclose(h["time"], [0, 1, 2, 3])
    np.testing.assert_allclose(h["Fc"], [0, 1, 2, 30])
    times = [float(d.get("timestep")) for d in ET.parse(tmp_path / "frames.pvd").iter("DataSet")]
    assert times == [0.0, 1.0, 2.0, 3.0]


def test_summary_validation_and_nan_free_json(tmp_path):
    assert results.validate_summary(_summary()) == []
    assert "status" in " ".join(results.validate_summary(_summary(status="done")))
    assert results.validate_summary(_summary(status="distorted"))  # needs its record
    bad = _summary()
    del bad["n_particles"]
    assert results.validate_summary(bad)
    p = tmp_path / "s.json"
    results.write_json_atomic(p, {"x": float("nan"), "y": np.float64(2.0), "z": np.arange(2)})
    assert json.loads(p.read_text()) == {"x": None, "y": 2.0, "z": [0, 1]}
    with pytest.raises(ValueError):
        results.RunFolder(tmp_path / "r").start(sc.load("baseline"), "sph").finish(
            _summary(status="unknown"))


def test_balance_error_is_fraction_of_external_work():
    """W_ext = 10, stored + dissipated = 9.5 → balance error 0.05."""
    assert results.balance_error(10.0, {"kinetic": 2.0, "plastic": 7.5}) == pytest.approx(0.05)
    assert results.balance_error(0.0, {"kinetic": 0.0}) == 0.0


def test_tool_loads_convention():
    """A unit push in +x on the tool at (0, 1e-3) gives Fc = 1, Ft = 0 and M = −1e-3 (a push
    in +x above the tip turns the tool clockwise); a push in +y at x = 2e-3 gives Ft = 1 and
    M = +2e-3."""
    assert results.tool_loads([[0.0, 1e-3]], [[1.0, 0.0]]) == (1.0, 0.0, -1e-3)
    assert results.tool_loads([[2e-3, 0.0]], [[0.0, 1.0]]) == (0.0, 1.0, 2e-3)
