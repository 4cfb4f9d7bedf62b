"""Studies on Dask distributed (``--executor dask``): same results as the local pool, and a
worker killed mid-case costs nothing already done.

Stand-in engines from tests/studies/fake_engine.py: ``run`` checkpoints after every step and
logs each call (so recomputation is counted exactly), ``run_converging`` returns manufactured
forces ``Fc(N) = F∞ + C N^-p`` (so two reports can be compared number for number).
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cutting.errors import SceneError
from studies.base import run_study
from studies.executors import check_shared_cache, executor
from studies.fig7 import Fig7
from studies.runner import case_status, run_cases
from tests.studies.test_runner import FAKE, calls, cases

pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[2]


def test_fig7_on_dask_equals_local(tmp_path):
    """fig7's quick ladder (9 cases: SPH, FE, FE-remesh) through a 2-worker LocalCluster writes
    the same table, to the byte, as the local process pool (header + 3 methods × 3
    quantities)."""
    conv = "tests.studies.fake_engine:run_converging"
    run_study(Fig7(), "quick", root=tmp_path / "c1", reports=tmp_path / "r1", run_fn=conv,
              jobs=2)
    with executor("dask", jobs=2) as factory:
        run_study(Fig7(), "quick", root=tmp_path / "c2", reports=tmp_path / "r2", run_fn=conv,
                  jobs=2, executor=factory)
    a = (tmp_path / "r1" / "fig7" / "fig7_gci.csv").read_text()
    b = (tmp_path / "r2" / "fig7" / "fig7_gci.csv").read_text()
    assert a == b and a.count("\n") == 10


def test_killed_worker_recomputes_nothing_done(tmp_path):
    """Three 30-step cases on two Dask workers; SIGKILL the worker process running the first
    case to reach step 5. The nanny restarts it, the scheduler hands the case out again, and it
    resumes from its checkpoint (step ≥ 5); every other case ran exactly once."""
    steps = 30
    cs = cases(steps)
    killed = {}

    def killer():
        deadline = time.time() + 120
        while time.time() < deadline and not killed:
            for c in cs:
                f = c.folder(tmp_path)
                ck, pid = f / "checkpoint.json", f / "pid"
                try:
                    if '"step": 5' in ck.read_text() and pid.exists():
                        os.kill(int(pid.read_text()), signal.SIGKILL)
                        killed[c] = int(pid.read_text())
                        return
                except (OSError, ValueError):
                    pass
            time.sleep(0.01)

    import threading

    th = threading.Thread(target=killer, daemon=True)
    with executor("dask", jobs=2) as factory:
        th.start()
        out = run_cases(cs, tmp_path, jobs=2, run_fn=FAKE, executor=factory)
    th.join(5)
    assert killed, "no case reached step 5"
    (victim,) = killed
    assert all(out[c]["status"] == "complete" for c in cs)
    assert all(case_status(c.folder(tmp_path)) == "done" for c in cs)
    for c in cs:
        log = calls(c.folder(tmp_path))
        if c is victim:
            assert len(log) == 2 and log[0] == "start resume=False from=0"
            assert log[1].startswith("start resume=True from=")
            assert int(log[1].split("from=")[1]) >= 5
        else:
            assert log == ["start resume=False from=0"]


class _Client:
    """A stand-in Dask client whose workers read back the token, or not."""

    def __init__(self, blind=()):
        self.blind = set(blind)

    def run(self, fn, path):
        return {w: (None if w in self.blind else fn(path))
                for w in ("tcp://a:1", "tcp://b:2")}


def test_shared_cache_check(tmp_path):
    check_shared_cache(_Client(), tmp_path / "cache")  # both see it: passes
    assert not list((tmp_path / "cache").glob(".cutbench-share-*"))  # probe removed
    with pytest.raises(SceneError, match="not visible to Dask worker.*tcp://b:2"):
        check_shared_cache(_Client(blind={"tcp://b:2"}), tmp_path / "cache")


def test_cli_refuses_scheduler_without_dask(tmp_path):
    """`--scheduler` with the local executor: one line naming the key, exit 2."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-m", "studies.cli", "study", "fig7", "--scheduler",
                        "tcp://127.0.0.1:1", "--cache", str(tmp_path)], cwd=ROOT, env=env,
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "cutbench: error: study: --scheduler: needs --executor dask"]
