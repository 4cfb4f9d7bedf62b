"""``cutbench run --resume`` refuses a checkpoint that is not this run's — another method,
another resolution, another scene, or a damaged file — with one line naming the checkpoint
(exit 2), for both engines: the check is the run driver's (:func:`cutting.driver.read_checkpoint`),
one place for every engine. The refused run writes nothing: the folder keeps its results."""

import pytest

from tests.cli.console import cutbench, one_error_line

SHORT = ("--set", "process.travel=0.004 in", "--set", "outputs.frames=2", "--quiet")


def _run(out, method, res, *extra):
    return cutbench("run", "baseline-rigid", "--method", method, "--resolution", str(res),
                    "--out", str(out), *SHORT, *extra)


def _refusals(out, method, res, other):
    ck = str(out / "checkpoint.npz")
    before = (out / "summary.json").read_bytes()
    line = one_error_line(_run(out, other, res, "--resume"))
    assert line.startswith(f"cutbench: error: {ck}: ") and f"of a {method} run" in line
    line = one_error_line(_run(out, method, res + 1, "--resume"))
    assert ck in line and f"resolution {res} cells across t0, this run {res + 1}" in line
    line = one_error_line(_run(out, method, res, "--resume", "--set", "process.friction=0.3"))
    assert ck in line and "another scene" in line
    assert (out / "summary.json").read_bytes() == before  # nothing computed was lost
    data = (out / "checkpoint.npz").read_bytes()
    (out / "checkpoint.npz").write_bytes(data[: len(data) // 3])
    line = one_error_line(_run(out, method, res, "--resume"))
    assert ck in line and "does not read" in line


def test_sph_resume_refuses_another_runs_checkpoint(tmp_path):
    out = tmp_path / "sph"
    r = _run(out, "sph", 2)
    assert r.returncode == 0, r.stderr
    _refusals(out, "sph", 2, "fem")


@pytest.mark.fem
def test_fem_resume_refuses_another_runs_checkpoint(tmp_path):
    out = tmp_path / "fem"
    r = _run(out, "fem", 3)
    assert r.returncode == 0, r.stderr
    _refusals(out, "fem", 3, "sph")
