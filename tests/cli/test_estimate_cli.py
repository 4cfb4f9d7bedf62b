"""`cutbench run` before it allocates: the estimate printed at the start, the refusal of a run
that cannot fit (exit 2, one line, nothing written), --force."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from cutting import estimate as est
from cutting import scene as sc
from studies import cli
from studies.run import estimate

#: a short cut: 0.002 in of travel at 4 across t0 (about 1300 SPH steps)
SHORT = ["--resolution", "4", "--set", "process.travel=0.002 in", "--set", "outputs.frames=2",
         "--set", "outputs.history_samples=10"]


def console(*args, cwd, env=None):
    """The installed console script `cutbench` (``python -m studies.cli`` where the venv has
    none)."""
    exe = Path(sys.executable).with_name("cutbench")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "studies.cli"]
    return subprocess.run([*cmd, *args], capture_output=True, text=True, cwd=cwd, env=env)


@pytest.mark.parametrize("method", ["sph", "fem"])
def test_run_that_cannot_fit_is_refused_in_one_line(tmp_path, method):
    r = console("run", "baseline", "--method", method, "--resolution", "4096", cwd=tmp_path)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1
    assert "resolution.cells_across_t0" in lines[0] and "baseline" in lines[0]
    best = est.largest_fitting(sc.load("baseline"), method, est.available_memory())
    assert "the largest resolution that fits is" in lines[0] and "--force" in lines[0]
    assert best is not None and best < 4096
    assert r.stdout.startswith("estimate: ") and "GiB" in r.stdout and "steps" in r.stdout
    assert list(tmp_path.iterdir()) == []  # no result folder, nothing written


def test_force_runs_what_the_check_refuses(tmp_path, monkeypatch, capsys):
    """With the available memory taken as 1 MiB even the smallest run is refused; --force runs
    it (a small real run, so nothing large is allocated)."""
    monkeypatch.setattr(est, "available_memory", lambda: 1024 ** 2)
    out = tmp_path / "run"
    args = ["run", "baseline", "--method", "sph", *SHORT, "--out", str(out), "--quiet"]
    assert cli.main(args) == 2
    err = capsys.readouterr().err
    assert "1.0 MiB is available" in err
    assert "no resolution of this scene fits" in err
    assert not out.exists()
    assert cli.main([*args, "--force"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("estimate: ") and "complete" in text
    assert json.loads((out / "summary.json").read_text())["status"] == "complete"


def test_memory_estimate_brackets_real_runs(tmp_path):
    """Small real runs through the console script (each its own process): one that compiles
    every kernel (an empty ``NUMBA_CACHE_DIR``: LLVM's memory on top) and one that reads numba's
    cache. The estimate's memory for the scene must lie within 20 % of the range the two peaks
    span. The fixed part (interpreter, numba, dolfinx imports) depends on the machine and the
    cache state, so a tighter bracket is not a property of the estimate: seen on the development
    machine 166 warm / 282 cold MiB, on CI 210.6 MiB warm, against an estimate of 209 MiB; the
    per-particle part is what a refusal of a large run rests on, measured in
    ``benchmarks/memory_bench.py``."""
    import os

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"))
    peaks = []
    for k in range(2):  # first compiles into the empty cache, second reads it
        r = console("run", "baseline", "--method", "sph", *SHORT, "--out", f"run{k}", "--quiet",
                    cwd=tmp_path, env=env)
        assert r.returncode == 0, r.stderr
        peaks.append(json.loads((tmp_path / f"run{k}" / "summary.json").read_text())
                     ["peak_rss_mb"])
    s = sc.load("baseline", ["resolution.cells_across_t0=4", "process.travel=0.002 in"])
    mib = estimate(s, "sph").memory / 1024 ** 2
    assert 0.8 * min(peaks) <= mib <= 1.2 * max(peaks), (peaks, mib)
