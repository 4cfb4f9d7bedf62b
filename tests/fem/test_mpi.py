r"""The FE model on 2 MPI ranks equals the serial model (:mod:`fem.parallel`).

Each test starts ``mpiexec -n 2`` (the one beside ``sys.executable``) as a subprocess, with
``PYTHONPATH`` the repository root, so ``make test`` runs them in the normal suite.

The comparison rule (:func:`_compare`): for each recorded quantity q — the clamp and contact
readings Fc [N/m], Ft [N/m], M [N] (:func:`cutting.results.tool_loads` via
:meth:`fem.run.FEEngine.loads`), every energy term of :meth:`fem.run.FEEngine.energies`
[J/m] and the step dt [s] — at every step k (k = 0 after the set-up) of the serial run (s)
and the 2-rank run (p):

    max_k |q_p(k) − q_s(k)| ≤ 1e-9 · max_k |q_s(k)|,

and where the serial scale ``max_k |q_s(k)|`` is 0 the 2-rank values are exactly 0 too. Not
compared: ``balance_error``, a ratio of the terms' round-off over the external work (near 0
at the start); the terms themselves are. The number of dead cells must be equal at every step.

Partition (dolfinx's, checked in the tests): baseline at 4 cells across t0 has 672 cells,
58 of them the elastic tool; one rank holds 339 cells with the whole tool, the other 333
workpiece cells and no tool facet (its workpiece boundary still takes part in the contact).
baseline-rigid at 4: 614 workpiece cells, 305 + 309. Not covered: a tool split over ranks
(handled — the loop is in global node numbers — but dolfinx kept the tool, a body sharing no
node with the workpiece, on one rank with 2 and 3 ranks).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.fem

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(sys.executable).parent
MPIEXEC = BIN / "mpiexec"
TOL = 1e-9

needs_mpi = pytest.mark.skipif(not MPIEXEC.exists(), reason=f"no mpiexec at {MPIEXEC}")


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _run(args, ranks=None, timeout=300):
    cmd = ([str(MPIEXEC), "-n", str(ranks)] if ranks else []) + [sys.executable, *args]
    return subprocess.run(cmd, cwd=ROOT, env=_env(), capture_output=True, text=True,
                          timeout=timeout)


def _steps(tmp_path, steps, *overrides, ranks=None, scene="baseline"):
    out = tmp_path / f"steps-{ranks or 1}.npz"
    r = _run(["-m", "tests.fem.mpi_steps", scene, "4", str(steps), str(out), *overrides],
             ranks)
    assert r.returncode == 0, r.stderr[-3000:]
    return np.load(out)


def _compare(s, p):
    """The rule of the module doc; returns the largest relative difference of each group."""
    worst = {}
    for key in ("loads", "energy", "dt"):
        a = s[key].reshape(len(s[key]), -1)
        b = p[key].reshape(len(p[key]), -1)
        assert a.shape == b.shape, (key, a.shape, b.shape)
        names = (list(s["terms"]) if key == "energy" else
                 ["Fc", "Ft", "M", "Fc_contact", "Ft_contact", "M_contact"] if key == "loads"
                 else ["dt"])
        for j, name in enumerate(names):
            if name == "balance_error":
                continue
            scale = np.max(np.abs(a[:, j]))
            diff = np.max(np.abs(a[:, j] - b[:, j]))
            if scale == 0.0:
                assert diff == 0.0, f"{name}: serial 0, 2 ranks differ by {diff}"
                continue
            assert diff <= TOL * scale, f"{name}: {diff / scale:.3g} of its scale {scale:.4g}"
            worst[name] = diff / scale
    assert np.array_equal(s["dead"], p["dead"])
    return worst


def _check_partition(p, cells=672, tool=58):
    part = p["partition"]  # (cells, tool cells, owned nodes, contact rows held) per rank
    assert int(p["ranks"]) == 2 and len(part) == 2
    assert part[:, 0].sum() == cells and part[:, 1].sum() == tool
    assert (part[:, 0] > 0).all()
    assert (part[:, 1] == 0).any(), "the test must cover a rank that holds no tool facet"


@needs_mpi
def test_first_1000_steps_of_baseline(tmp_path):
    """Baseline (+30° rake, elastic tool, μ = 0.5, element deletion at ε̄p = 0.5) at 4 cells
    across t0, its first 1000 steps (t ≈ 1.4 µs), on 1 and 2 ranks: equal by the rule of the
    module doc. The workpiece starts one fine spacing (63.5 µm, 4650 steps at 10 m/s) from
    the tool, so in these steps the loads are 0 on both (compared exactly) and the energies
    are the elastic wave of the driven edges; contact is the next test."""
    s = _steps(tmp_path, 1000)
    p = _steps(tmp_path, 1000, ranks=2)
    _check_partition(p)
    assert len(s["dt"]) == 1001
    worst = _compare(s, p)
    # _compare asserted the rule; these terms had a non-zero serial scale, so they were compared
    # (a term that is 0 on both is only checked for equality)
    assert {"kinetic", "external_work"} <= set(worst), sorted(worst)


@needs_mpi
@pytest.mark.parametrize("scene, cells, tool, deletes", [
    ("baseline", 672, 58, True), ("baseline-rigid", 614, 0, False)])
def test_contact_and_deletion_match_serial(tmp_path, scene, cells, tool, deletes):
    """The scene at 4 cells across t0 with the cutting speed raised to 100 m/s, 1000 steps on
    1 and 2 ranks, equal by the rule of the module doc. ``baseline`` (contact from step 473,
    the first cell deleted at step 804): penalty contact and friction on both passes
    (workpiece nodes against the elastic tool's loop, tool nodes against the workpiece's
    live facets), the clamp and contact readings, element deletion (mass lost, contact
    candidates and facets following it) and the step. ``baseline-rigid`` (contact from step
    599, no cell deleted yet): the workpiece nodes against the rigid tool's signed distance,
    the nodes of the partition interface on both ranks."""
    speed = "process.cutting_speed=100 m/s"
    s = _steps(tmp_path, 1000, speed, scene=scene)
    p = _steps(tmp_path, 1000, speed, ranks=2, scene=scene)
    _check_partition(p, cells, tool)
    assert np.max(np.abs(s["loads"][:, 0])) > 0.0, "no contact in the window"
    assert (s["dead"][-1] > 0) == deletes
    _compare(s, p)


def _cli(args, ranks=2):
    return _run(["-m", "studies.cli", *args], ranks)


@needs_mpi
def test_cli_run_writes_one_result_folder(tmp_path):
    """``mpiexec -n 2 cutbench run baseline --method fem`` (2 cells across t0, a travel of
    2 µm, 10 history rows, 2 frames): one history.csv (the t = 0 row and 10 more), one
    summary.json (status complete, 2 ranks, the serial cell count), the frames, one
    checkpoint per rank (no checkpoint.npz), and the closing line printed once."""
    out = tmp_path / "run"
    sets = ["--set", "process.travel=2e-6 m", "--set", "outputs.history_samples=10",
            "--set", "outputs.frames=2"]
    r = _cli(["run", "baseline", "--method", "fem", "--resolution", "2", "--quiet",
              "--out", str(out), *sets])
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.count("complete: baseline (fem)") == 1, r.stdout
    assert r.stdout.count("estimate:") == 1
    summ = json.loads((out / "summary.json").read_text())
    assert summ["status"] == "complete" and summ["ranks"] == 2
    lines = (out / "history.csv").read_text().splitlines()
    assert len(lines) == 1 + 1 + 10
    assert summ["frames"] == len(list((out / "frames").glob("*.vtu"))) >= 2
    assert sorted(p.name for p in out.glob("checkpoint*")) == [
        "checkpoint.rank0of2.npz", "checkpoint.rank1of2.npz"]
    s = _cli(["run", "baseline", "--method", "fem", "--resolution", "2", "--quiet",
              "--out", str(tmp_path / "serial"), *sets], ranks=None)
    assert s.returncode == 0, s.stderr[-3000:]
    serial = json.loads((tmp_path / "serial" / "summary.json").read_text())
    assert serial["n_cells"] == summ["n_cells"] and serial["steps"] == summ["steps"]
    assert serial["ranks"] == 1


@needs_mpi
@pytest.mark.parametrize("args, key", [
    (["--method", "sph"], "numba threads"),
    (["--method", "fem", "--set", "fem.effects.remeshing=true", "--set",
      "fem.effects.element_deletion=false"], "remeshing runs serially only"),
    (["--method", "fem", "--resume"], "resume under MPI is not supported"),
])
def test_refusals_under_mpi(tmp_path, args, key):
    """What stays serial is refused under ``mpiexec -n 2`` before anything runs: SPH (shared
    memory), FE-remesh (serial gmsh) and ``--resume`` — exit 2, one line on stderr (rank 0's),
    no traceback, no result folder."""
    out = tmp_path / "run"
    r = _cli(["run", "baseline", "--resolution", "2", "--out", str(out), *args])
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and key in lines[0] and lines[0].startswith("cutbench: error:"), lines
    assert "Traceback" not in r.stderr and not out.exists()


@needs_mpi
def test_study_case_requests_ranks(tmp_path):
    """A study case with ``ranks=2`` (:class:`studies.runner.Case`) runs under ``mpiexec -n 2``
    from the runner's worker: FE baseline at 2 cells across t0 over 2 µm of travel finishes
    (summary status complete, ``ranks`` 2, in the case's cache folder, found cached by a second
    run); the same case with SPH is refused in one line (status failed, the SPH message)."""
    from cutting import scene as sc
    from studies.runner import Case, run_cases

    scene = sc.load("baseline", ["resolution.cells_across_t0=2", "process.travel=2e-6 m",
                                 "outputs.history_samples=10", "outputs.frames=2"])
    fe, sph = Case(scene, "fem", ranks=2), Case(scene, "sph", ranks=2)
    out = run_cases([fe, sph], tmp_path, jobs=1)
    assert out[fe]["status"] == "complete" and out[fe]["ranks"] == 2
    assert json.loads((fe.folder(tmp_path) / "summary.json").read_text())["ranks"] == 2
    assert out[sph]["status"] == "failed" and "numba threads" in out[sph]["error"]
    stamp = (fe.folder(tmp_path) / "summary.json").stat().st_mtime_ns
    again = run_cases([fe], tmp_path, jobs=1)
    assert again[fe]["steps"] == out[fe]["steps"]
    assert (fe.folder(tmp_path) / "summary.json").stat().st_mtime_ns == stamp  # not rerun
