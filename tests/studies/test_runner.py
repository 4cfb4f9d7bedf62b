"""The study runner: cache by scene hash and code version, parallel cases, resume after SIGKILL.

Uses a stand-in engine (tests/studies/fake_engine.py) that checkpoints after every step and
logs each call, so what the runner recomputes can be counted exactly.
"""

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

from cutting import scene as sc
from studies.runner import Case, case_status, run_cases

FAKE = "tests.studies.fake_engine:run"
ROOT = Path(__file__).resolve().parents[2]


def cases(steps=4):
    return [Case(sc.load("baseline", [f"outputs.frames={steps}", f"process.friction={mu}"]),
                 "sph") for mu in (0.1, 0.2, 0.3)]


def calls(folder):
    p = folder / "calls.log"
    return p.read_text().splitlines() if p.exists() else []


def test_cache_parallel_and_no_recompute(tmp_path):
    cs = cases()
    out = run_cases(cs, tmp_path, jobs=2, run_fn=FAKE)
    assert all(out[c]["status"] == "complete" for c in cs)
    assert all(len(calls(c.folder(tmp_path))) == 1 for c in cs)
    out2 = run_cases(cs, tmp_path, jobs=2, run_fn=FAKE)  # all cached: the engine is not called
    assert all(len(calls(c.folder(tmp_path))) == 1 for c in cs)
    assert [out2[c]["scene_hash"] for c in cs] == [c.scene.hash for c in cs]
    # a changed scene is a new case
    other = Case(sc.load("baseline", ["outputs.frames=4", "process.friction=0.4"]), "sph")
    assert case_status(other.folder(tmp_path)) == "new"


def test_sigkill_then_restart_recomputes_nothing_finished(tmp_path):
    """Kill the whole study (process group, SIGKILL) while its second case runs; the restart
    reads case 1, resumes case 2 from its checkpoint, and runs case 3."""
    steps = 30
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(ROOT)!r})
        from tests.studies.test_runner import cases, FAKE
        from studies.runner import run_cases
        run_cases(cases({steps}), {str(tmp_path)!r}, jobs=1, run_fn=FAKE)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], cwd=ROOT, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    cs = cases(steps)
    f1, f2, f3 = (c.folder(tmp_path) for c in cs)
    ck = f2 / "checkpoint.json"
    deadline = time.time() + 120
    while time.time() < deadline:
        if ck.exists() and '"step": 5' in ck.read_text():
            break
        time.sleep(0.01)
    else:
        os.killpg(proc.pid, signal.SIGKILL)
        raise AssertionError("case 2 never reached step 5")
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert case_status(f1) == "done" and case_status(f2) == "partial"
    assert case_status(f3) == "new"
    out = run_cases(cs, tmp_path, jobs=1, run_fn=FAKE)
    assert all(out[c]["status"] == "complete" for c in cs)
    assert calls(f1) == ["start resume=False from=0"]
    c2 = calls(f2)
    assert len(c2) == 2 and c2[1].startswith("start resume=True from=") and int(
        c2[1].split("from=")[1]) >= 5
    assert calls(f3) == ["start resume=False from=0"]


def test_cases_start_longest_estimate_first(tmp_path):
    """LPT scheduling: run_cases submits the cases that are not done in decreasing order of
    their estimated wall time (:func:`studies.run.estimate`). The baseline at 3, 5 and 4 cells
    across t0 (given in that order) must be submitted 5, 4, 3: the estimate grows with the
    resolution (particles ∝ N², steps ∝ N). The executor records what is submitted and runs
    nothing."""
    import concurrent.futures as cf

    from studies.run import estimate

    submitted = []

    class Recorder(cf.Executor):
        def submit(self, fn, scene_toml, method, folder, *args):
            submitted.append(Path(folder))
            f = cf.Future()
            f.set_result({"status": "complete"})
            return f

    cs = [Case(sc.load("baseline", [f"resolution.cells_across_t0={n}"]), "sph") for n in (3, 5, 4)]
    walls = {c.folder(tmp_path): estimate(c.scene, c.method).wall_s for c in cs}
    run_cases(cs, tmp_path, jobs=2, executor=Recorder)
    assert submitted == sorted(walls, key=lambda f: -walls[f])
    assert [f.name.split("-")[1] for f in submitted] == ["r5", "r4", "r3"]
