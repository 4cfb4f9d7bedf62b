"""Strict reads of a finished run folder (:mod:`cutting.integrity`): what counts as damage."""

import pytest

from cutting import integrity
from cutting.errors import SceneError

HEADER = "time [s],Fc [N/m]\n"


@pytest.mark.parametrize("text, says", [
    (HEADER + "0.0,1.0\n1e-6,2.0", "is cut short"),            # torn last row
    (HEADER + "0.0,1.0\n1e-6\n", "line 3 has 1 values, the header 2"),
    (HEADER + "0.0,abc\n", "line 2 holds a value that is not a number"),
    ("Fc [N/m],time [s]\n1,0\n", "no history header"),
])
def test_history_damage(tmp_path, text, says):
    p = tmp_path / "history.csv"
    p.write_text(text)
    with pytest.raises(integrity.DamagedResult, match=says) as err:
        integrity.check_history(p)
    assert isinstance(err.value, SceneError) and str(err.value).startswith(f"{p}: ")


def test_good_history_and_summary(tmp_path):
    (tmp_path / "history.csv").write_text(HEADER + "0.0,1.0\n1e-6,2.0\n")
    assert integrity.check_history(tmp_path / "history.csv") == 2
    assert integrity.check_run(tmp_path) is None  # no summary: unfinished, not damaged
    (tmp_path / "summary.json").write_text('{"status": "complete", "time": 1e-6}')
    with pytest.raises(integrity.DamagedResult, match="scene.toml: damaged result file: missing"):
        integrity.check_run(tmp_path)  # a finished run folder has all its files
    (tmp_path / "scene.toml").write_text('name = "x"\n')
    (tmp_path / "frames.pvd").write_text("<VTKFile><Collection/></VTKFile>")
    assert integrity.check_run(tmp_path)["status"] == "complete"


@pytest.mark.parametrize("text, says", [('{"status": "compl', "not JSON"),
                                        ("[1, 2]", "no 'status'"),
                                        ('{"steps": 3}', "no 'status'")])
def test_summary_damage(tmp_path, text, says):
    (tmp_path / "summary.json").write_text(text)
    with pytest.raises(integrity.DamagedResult, match=says):
        integrity.check_run(tmp_path)


def test_frames_naming_a_missing_file(tmp_path):
    (tmp_path / "frames.pvd").write_text(
        '<VTKFile><Collection><DataSet timestep="0.0" file="frames/frame_00000.vtu"/>'
        "</Collection></VTKFile>")
    with pytest.raises(integrity.DamagedResult, match="missing: frames/frame_00000.vtu"):
        integrity.check_frames(tmp_path)
