"""The study cache under stress (:mod:`studies.cache`): two studies on one cache at once, and
damaged cached cases.

Uses the stand-in engine of ``tests/studies/fake_engine.py`` (a line in ``calls.log`` per
call), so how often each case ran is counted exactly.
"""

import subprocess
import sys
import textwrap
import time

from studies.runner import case_status, run_cases
from tests.cli.console import cutbench, one_error_line
from tests.studies.test_runner import FAKE, ROOT, calls, cases


def _study_process(root, steps):
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(ROOT)!r})
        from tests.studies.test_runner import cases, FAKE
        from studies.runner import run_cases
        out = run_cases(cases({steps}), {str(root)!r}, jobs=1, run_fn=FAKE)
        assert all(s["status"] == "complete" for s in out.values())
    """)
    return subprocess.Popen([sys.executable, "-c", script], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def test_two_studies_on_one_cache_compute_each_case_once(tmp_path):
    """Study B starts while study A computes its first case: whichever reaches a case the
    other holds waits for it and reads its result (under load B may start late and take a
    case before A, so either may be the one that waits); every case runs exactly once,
    nothing is set aside."""
    steps = 60  # 3 s a case: B starts (imports) well within A's run even on a loaded machine
    cs = cases(steps)
    a = _study_process(tmp_path, steps)
    first = cs[0].folder(tmp_path) / "checkpoint.json"
    deadline = time.time() + 120
    while not first.exists() and time.time() < deadline:
        time.sleep(0.01)
    b = _study_process(tmp_path, steps)
    out_a, out_b = a.communicate(timeout=300), b.communicate(timeout=300)
    assert a.returncode == 0 and b.returncode == 0, (out_a[1], out_b[1])
    for c in cs:
        assert calls(c.folder(tmp_path)) == ["start resume=False from=0"]
        assert case_status(c.folder(tmp_path)) == "done"
    assert "another process is computing this case" in out_a[1] + out_b[1]
    assert not list(tmp_path.rglob("*.damaged-*"))
    assert all(c.folder(tmp_path).with_name(c.folder(tmp_path).name + ".lock").exists()
               for c in cs)


def test_damaged_cases_are_moved_aside_and_computed_again(tmp_path, capfd):
    """Case 2's summary.json truncated, case 3's history.csv binary, case 1 intact: a study
    run reads case 1, moves cases 2 and 3 aside (renamed, their bytes kept) with one line
    each, and computes them once more."""
    cs = cases()
    run_cases(cs, tmp_path, jobs=1, run_fn=FAKE)
    f1, f2, f3 = (c.folder(tmp_path) for c in cs)
    bad_summary = (f2 / "summary.json").read_bytes()[:40]
    (f2 / "summary.json").write_bytes(bad_summary)
    (f3 / "history.csv").write_bytes(bytes(range(256)))
    assert [case_status(f) for f in (f1, f2, f3)] == ["done", "damaged", "damaged"]
    capfd.readouterr()
    out = run_cases(cs, tmp_path, jobs=1, run_fn=FAKE)
    err = capfd.readouterr().err
    assert all(out[c]["status"] == "complete" for c in cs)
    assert [len(calls(f)) for f in (f1, f2, f3)] == [1, 1, 1]  # 2, 3: in their new folders
    for f, name in ((f2, "summary.json"), (f3, "history.csv")):
        aside = list(f.parent.glob(f.name + ".damaged-*"))
        assert len(aside) == 1 and len(calls(aside[0])) == 1
        lines = [ln for ln in err.splitlines() if aside[0].name in ln]
        assert len(lines) == 1 and f"{f / name}: damaged result file" in lines[0]
    assert (f2.parent / aside_name(f2) / "summary.json").read_bytes() == bad_summary


def aside_name(folder):
    return next(folder.parent.glob(folder.name + ".damaged-*")).name


def test_a_partial_case_whose_checkpoint_does_not_read_starts_afresh(tmp_path, capfd):
    c = cases()[0]
    f = c.folder(tmp_path)
    f.mkdir(parents=True)
    (f / "checkpoint.json").write_bytes(b"\xff\xfe not a checkpoint")
    assert case_status(f) == "partial"
    out = run_cases([c], tmp_path, jobs=1, run_fn=FAKE)
    assert out[c]["status"] == "complete" and calls(f) == ["start resume=False from=0"]
    assert "checkpoint does not read" in capfd.readouterr().err
    assert (f.parent / aside_name(f) / "checkpoint.json").read_bytes().startswith(b"\xff\xfe")


def test_report_only_over_a_damaged_cache_stops_with_one_line(tmp_path):
    """``cutbench study fig7 --report-only`` (the console script) on a cache whose one case has
    a binary summary.json: exit 2, one line naming that file; the case is left where it is."""
    from studies.fig7 import Fig7

    root, reports = tmp_path / "cache", tmp_path / "reports"
    run_cases(Fig7().cases("quick"), root, jobs=2,
              run_fn="tests.studies.fake_engine:run_converging")
    victim = Fig7().cases("quick")[2].folder(root) / "summary.json"
    victim.write_bytes(bytes(range(200, 256)) * 4)
    r = cutbench("study", "fig7", "--report-only", "--cache", str(root), "--reports",
                 str(reports), cwd=tmp_path)
    line = one_error_line(r)
    assert f"{victim}: damaged result file: not UTF-8" in line and "--report-only" not in line
    assert "moves the case aside" in line
    assert victim.exists() and not list(root.rglob("*.damaged-*"))
