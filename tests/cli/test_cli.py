"""The command line as a user meets it: listings, validation messages, exit codes."""

import subprocess
import sys

import pytest

from cutting import scene as sc


def cutbench(*args):
    return subprocess.run([sys.executable, "-m", "studies.cli", *args], capture_output=True,
                          text=True)


def test_scenes_lists_every_builtin_with_description():
    r = cutbench("scenes")
    assert r.returncode == 0
    lines = r.stdout.strip().splitlines()
    assert [ln.split()[0] for ln in lines] == sc.builtin_names()
    assert all(len(ln.split(maxsplit=1)) == 2 for ln in lines)


def test_validate_good_and_all():
    r = cutbench("validate", "baseline", "rake-45")
    assert r.returncode == 0 and r.stdout.count("ok ") == 2
    r = cutbench("validate", "--all")
    assert r.returncode == 0 and r.stdout.count("ok ") == len(sc.builtin_names())


@pytest.mark.parametrize("content, key", [
    ('base = "baseline"\nname = "x"\n[tool]\nrake = "95 deg"\n', "tool.rake"),
    ('base = "baseline"\nname = "x"\n[workpiece]\ndepth_of_cut = "-1 in"\n',
     "workpiece.depth_of_cut"),
    ('base = "baseline"\nname = "x"\n[effects]\nkernel_correction = true\n',
     "effects.kernel_correction"),
])
def test_validate_bad_file_exit_2_one_line_no_traceback(tmp_path, content, key):
    p = tmp_path / "bad.toml"
    p.write_text(content)
    r = cutbench("validate", str(p))
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and str(p) in lines[0] and key in lines[0]


def test_set_override_errors_and_values():
    r = cutbench("validate", "baseline", "--set", "tool.rake=95 deg")
    assert r.returncode == 2 and "--set" in r.stderr and "tool.rake" in r.stderr
    r = cutbench("show", "baseline", "--set", "tool.rake=-45 deg")
    assert r.returncode == 0 and "rake = \"-0.785398" in r.stdout


def test_show_prints_resolved_si_and_derived():
    r = cutbench("show", "baseline")
    assert r.returncode == 0
    assert 'depth_of_cut = "0.000254' in r.stdout
    assert "merchant" in r.stdout and "N/mm" in r.stdout and "lbf/in" in r.stdout


def test_missing_scene_and_demo():
    r = cutbench("show", "nope")
    assert r.returncode == 2 and "nope" in r.stderr and "Traceback" not in r.stderr
    r = cutbench("demo")
    assert r.returncode == 0
    for name in sc.builtin_names():
        assert name in r.stdout


def test_run_then_plot_as_a_user(tmp_path):
    """`cutbench run` a tiny scene, then `cutbench plot` it: a PNG appears; a missing folder is
    one clear error with exit 2."""
    out = tmp_path / "run"
    r = cutbench("run", "baseline-rigid", "--method", "sph", "--resolution", "2", "--out",
                 str(out), "--quiet", "--set", "process.travel=0.005 in",
                 "--set", "outputs.frames=2")
    assert r.returncode == 0, r.stderr
    assert "complete" in r.stdout or "distorted" in r.stdout
    r = cutbench("plot", str(out))
    assert r.returncode == 0, r.stderr
    assert (out / "final.png").stat().st_size > 10_000
    r = cutbench("plot", str(tmp_path / "nothing"))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    # a result file that is not what it should be: one line naming it, exit 2
    (out / "history.csv").write_bytes(bytes(range(256)) * 2)
    r = cutbench("plot", str(out))
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(lines) == 1 and "history.csv" in lines[0]


def test_binary_scene_file_exit_2_one_line(tmp_path):
    """A scene file that is not UTF-8 (here 300 random bytes): one line naming the file, exit
    2, no traceback — for ``validate`` and for ``run``."""
    import numpy as np

    p = tmp_path / "noise.toml"
    p.write_bytes(np.random.default_rng(1).integers(0, 256, 300, dtype=np.uint8).tobytes())
    for args in (("validate", str(p)), ("run", str(p), "--method", "sph", "--quiet")):
        r = cutbench(*args)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
        assert len(lines) == 1 and str(p) in lines[0] and "UTF-8" in lines[0]
