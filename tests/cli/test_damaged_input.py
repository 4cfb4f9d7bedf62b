"""Damaged and mis-encoded input as a user meets it, through the installed console script:
each gives one line naming the file (or ``--set`` and the key), exit status 2, no traceback.

Scene files (300 random bytes, a binary file with NULs, Latin-1 text), ``--set`` keys and values
whose argv bytes are not UTF-8 (Python hands them over as lone surrogates, PEP 383), a file name
that is not UTF-8, and the files of a result folder given to ``cutbench plot`` (binary or
truncated ``summary.json``, ``history.csv``, ``frames.pvd``, the last ``.vtu`` frame).
"""

import shutil

import numpy as np
import pytest

from tests.cli.console import cutbench, one_error_line


@pytest.mark.parametrize("name, data, says", [
    ("noise.toml", np.random.default_rng(7).integers(0, 256, 300, np.uint8).tobytes(), "UTF-8"),
    ("binary.toml", bytes(range(256)) * 4, "not UTF-8 text (byte 128)"),
    ("controls.toml", bytes(range(32)) * 8, "not valid TOML"),  # NUL and control bytes: ASCII
    ("latin1.toml", 'name = "Ölfräse"\n'.encode("latin-1"), "not UTF-8 text (byte 8)"),
])
def test_scene_file_not_utf8_text(tmp_path, name, data, says):
    p = tmp_path / name
    p.write_bytes(data)
    for args in (("validate", str(p)), ("show", str(p)),
                 ("run", str(p), "--method", "sph", "--quiet", "--out", str(tmp_path / "r"))):
        line = one_error_line(cutbench(*args))
        assert f"cutbench: error: {p}: " in line and says in line
    assert not (tmp_path / "r").exists()  # nothing started


def test_set_key_or_value_not_utf8_is_refused_before_anything_runs(tmp_path):
    line = one_error_line(cutbench("validate", "baseline", "--set", b"name=caf\xe9"))
    assert line == ("cutbench: error: --set: name: the value is not UTF-8 text (byte 0xe9 at "
                    "character 3): give it in UTF-8")
    line = one_error_line(cutbench("validate", "baseline", "--set", b"tool.r\xffke=30 deg"))
    assert line.startswith("cutbench: error: --set: the key path is not UTF-8 text (byte 0xff")
    out = tmp_path / "r"
    line = one_error_line(cutbench("run", "baseline", "--method", "sph", "--out", str(out),
                                   "--set", b"description=\xff\xfe", "--quiet"))
    assert "--set: description: the value is not UTF-8" in line and not out.exists()


def test_file_name_not_utf8_is_shown_with_its_bytes(tmp_path):
    line = one_error_line(cutbench("validate", bytes(tmp_path) + b"/caf\xe9.toml"))
    assert line == f"cutbench: error: {tmp_path}/caf\\xe9.toml: no such file"


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("plot") / "run"
    r = cutbench("run", "baseline-rigid", "--method", "sph", "--resolution", "2", "--out",
                 str(out), "--quiet", "--set", "process.travel=0.005 in",
                 "--set", "outputs.frames=2")
    assert r.returncode == 0, r.stderr
    return out


def _binary(p):
    p.write_bytes(bytes(range(128, 256)) * 3)


def _truncated(p):
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])


@pytest.mark.parametrize("damage", [_binary, _truncated])
@pytest.mark.parametrize("name", ["summary.json", "history.csv", "frames.pvd",
                                  "frames/frame_00002.vtu"])
def test_plot_of_a_damaged_result_folder(tmp_path, run_folder, name, damage):
    run = tmp_path / "run"
    shutil.copytree(run_folder, run)
    damage(run / name)
    line = one_error_line(cutbench("plot", str(run)))
    assert line.startswith(f"cutbench: error: {run / name}: damaged result file: ")
    assert not (run / "final.png").exists()
