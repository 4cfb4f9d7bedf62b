"""The study runner: cases cached by scene hash and code version, resumed after a kill, run in
parallel behind a ``concurrent.futures`` executor.

A *case* is one scene and one method. Its result folder is
``<root>/<method>/<scene>-r<N>-<scene hash>-<code version>``; the case is **done** when that
folder's ``summary.json`` says ``complete`` or ``distorted`` and its files read (a ``failed``
case is run again; a **damaged** one is moved aside and run again). A case that was
interrupted — the study killed, even by SIGKILL — is resumed from the engine's checkpoint in
its folder. Each case is computed holding an ``flock`` on ``<folder>.lock`` (released by the
kernel when its process dies), so two studies on one cache, or a restarted study, never run a
case twice: the second waits and reads the result. The states, the lock and what a damaged case
means: :mod:`studies.cache`.

A case whose memory estimate (:mod:`cutting.estimate`) exceeds its share of the available
memory (one ``jobs``-th) is not run: its summary is ``{"status": "refused", "error": ...}``.

A case may ask for MPI ranks (``Case(..., ranks=2)``, FE only): it is then run by ``mpiexec -n
ranks`` from its worker (:func:`_worker`), taking that many cores (set ``jobs`` with it in
mind). Its folder is the same as the serial case's: the result equals the serial one to
round-off (``tests/fem/test_mpi.py``), so either is the cached result.

The executor is injectable (``executor=`` any ``concurrent.futures.Executor`` factory), so a
cluster executor (``mpi4py.futures.MPIPoolExecutor``, Dask's ``Client.get_executor()``) can
replace the default local process pool.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import importlib
import multiprocessing
import os
import sys
import time
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from cutting import scene as sc
from cutting.driver import ResumeError
from studies import cache as case_cache


@cache
def code_version(method: str) -> str:
    """8 hex digits over the sources a result of ``method`` depends on (``cutting`` and the
    engine package): editing either invalidates the cache for that method."""
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for pkg in ("cutting", method):
        for p in sorted((root / pkg).rglob("*.py")):
            h.update(p.relative_to(root).as_posix().encode())
            h.update(p.read_bytes())
    return h.hexdigest()[:8]


@dataclass(frozen=True)
class Case:
    """One simulation of a study: a scene run with a method."""

    scene: sc.Scene
    method: str
    label: str = ""
    ranks: int = 1  # > 1: run under ``mpiexec -n ranks`` (FE only; see :func:`_worker`)

    def folder(self, root: Path) -> Path:
        s = self.scene
        return (Path(root) / self.method /
                f"{s.name}-r{s.resolution.cells_across_t0}-{s.hash}-{code_version(self.method)}")


def case_status(folder: Path) -> str:
    """'done', 'damaged', 'partial' (a started run to resume) or 'new'
    (:func:`studies.cache.inspect`)."""
    return case_cache.inspect(folder)[0]


def _load_fn(path: str):
    mod, _, name = path.partition(":")
    return getattr(importlib.import_module(mod), name)


def _worker(scene_toml: str, method: str, folder: str, run_fn: str, threads: int,
            ranks: int = 1) -> dict:
    """Run one case in a worker process (arguments are plain strings: picklable anywhere).
    ``ranks`` > 1: the case runs as ``mpiexec -n ranks python -m studies.mpi_case`` (the
    ``mpiexec`` beside ``sys.executable``), afresh (resume under MPI is refused), its summary
    read from its folder; a run that fails says why in one line (its stderr's last)."""
    import tempfile

    if threads:
        # cap the engine's threads (cutting.threads.thread_cap reads CUTBENCH_THREADS); numba's own
        # NUMBA_NUM_THREADS must not change once its thread pool exists in this process
        os.environ["CUTBENCH_THREADS"] = str(threads)
    out = Path(folder)
    with case_cache.case_lock(out):  # waits for another process computing this case
        state, summ, damage = case_cache.inspect(out)
        if state == "done":
            return summ  # finished by the other process meanwhile
        if state == "damaged":
            _set_aside(out, damage)
        with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
            f.write(scene_toml)
        try:
            scene = sc.load(f.name)
        finally:
            os.unlink(f.name)
        out.mkdir(parents=True, exist_ok=True)
        if ranks > 1:
            return _mpi_case(scene_toml, method, out, run_fn, ranks)
        fn = _load_fn(run_fn)
        try:
            return fn(scene, method, out, resume=state == "partial", progress=False)
        except ResumeError as exc:  # a checkpoint that does not read: start the case afresh
            _set_aside(out, exc)
            out.mkdir(parents=True)
            return fn(scene, method, out, resume=False, progress=False)


def _mpi_case(scene_toml: str, method: str, out: Path, run_fn: str, ranks: int) -> dict:
    import json
    import subprocess

    toml = out / "case-scene.toml"
    toml.write_text(scene_toml)
    mpiexec = Path(sys.executable).parent / "mpiexec"
    root = Path(__file__).resolve().parent.parent
    env = dict(os.environ, PYTHONPATH=str(root) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    r = subprocess.run([str(mpiexec), "-n", str(ranks), sys.executable, "-m", "studies.mpi_case",
                        run_fn, str(toml), method, str(out)], env=env, capture_output=True,
                       text=True)
    toml.unlink(missing_ok=True)
    if r.returncode != 0:
        lines = [ln for ln in r.stderr.splitlines() if ln.strip()] or [f"exit {r.returncode}"]
        raise RuntimeError(f"the {ranks}-rank run failed: {lines[-1]}")
    return json.loads((out / "summary.json").read_text())


def _set_aside(folder: Path, why) -> None:
    """Move a damaged case aside (:func:`studies.cache.move_aside`), saying so on stderr."""
    dest = case_cache.move_aside(folder)
    sys.stderr.write(case_cache.set_aside_line(folder, dest, why) + "\n")
    sys.stderr.flush()


class StudyProgress:
    """One line per change: cases done / running / left and an ETA from finished wall times."""

    def __init__(self, name: str, total: int, stream=None):
        self.name, self.total = name, total
        self.stream = stream or sys.stderr
        self.t0 = time.perf_counter()
        self.done = self.cached = 0
        self.running = 0

    def show(self, msg: str = ""):
        wall = time.perf_counter() - self.t0
        ran = self.done - self.cached
        left = self.total - self.done
        eta = wall / ran * left / max(self.running, 1) if ran else float("nan")
        eta_s = f"{eta:,.0f} s" if eta == eta else "--"
        self.stream.write(f"[{self.name}] {self.done}/{self.total} done ({self.cached} cached), "
                          f"{self.running} running, {left} left, elapsed {wall:,.0f} s, "
                          f"ETA {eta_s}  {msg}\n")
        self.stream.flush()


def run_cases(cases: list[Case], root, *, jobs: int = 1, executor=None, name: str = "study",
              run_fn: str = "studies.runner:run_one", stream=None) -> dict[Case, dict]:
    """Run the cases that are not done (in parallel, ``jobs`` at a time) and return
    ``{case: summary}`` for all of them. Finished cases are read, never recomputed."""
    root = Path(root)
    out: dict[Case, dict] = {}
    todo: list[Case] = []
    prog = StudyProgress(name, len(cases), stream)
    for c in cases:
        folder = c.folder(root)
        state, summ, _ = case_cache.inspect(folder)
        if state == "done":
            out[c] = summ
            prog.done += 1
            prog.cached += 1
        else:
            todo.append(c)
    todo = _refuse_unfitting(todo, out, jobs, prog)
    prog.show("starting" if todo else "all cached")
    if not todo:
        return out
    threads = max(1, (os.cpu_count() or 1) // max(jobs, 1))
    if executor is None:
        ctx = multiprocessing.get_context("spawn")
        # one fresh process per case: its peak memory (ru_maxrss) is the case's own, and each
        # case starts its numba thread pool with the thread cap it is given
        executor = lambda: cf.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx,  # noqa: E731
                                                  max_tasks_per_child=1)
    with executor() as ex:
        futs = {}
        for c in todo:
            f = ex.submit(_worker, c.scene.to_toml(), c.method, str(c.folder(root)), run_fn,
                          threads, c.ranks)
            futs[f] = c
        prog.running = min(jobs, len(todo))
        for f in cf.as_completed(futs):
            c = futs[f]
            try:
                summ = f.result()
            except Exception as exc:  # a crashed case: record it, keep the study going
                summ = {"status": "failed", "error": f"{type(exc).__name__}: {exc}"}
            out[c] = summ
            prog.done += 1
            prog.running = min(jobs, prog.total - prog.done)
            prog.show(f"{c.scene.name} ({c.method}{', ' + c.label if c.label else ''}): "
                      f"{summ.get('status')}"
                      + (f" in {summ['wall_time_s']:.0f} s" if "wall_time_s" in summ else "")
                      + (f" — {summ['error']}" if summ.get("error") else ""))
    return out


def _refuse_unfitting(todo: list[Case], out: dict, jobs: int, prog: StudyProgress) -> list[Case]:
    """The cases of ``todo`` whose memory estimate fits one ``jobs``-th of the available
    memory (:func:`cutting.estimate.check`, the check of ``cutbench run``), longest estimated
    wall time first; each other case gets the summary ``{"status": "refused", "error": <the
    reason>}`` in ``out`` and is not run."""
    from cutting import estimate as fit
    from cutting.errors import SceneError
    from studies.run import estimate

    avail = fit.available_memory() / max(jobs, 1)
    share = f" to each of {jobs} parallel cases" if jobs > 1 else ""
    keep = []
    for c in todo:
        try:
            e = estimate(c.scene, c.method)
            fit.check(c.scene, c.method, e, available=avail,
                      share=share, override="`cutbench run --force` runs it outside the study")
            keep.append((e.wall_s, c))
        except SceneError as exc:
            out[c] = {"status": "refused", "error": str(exc)}
            prog.done += 1
            prog.show(f"{c.scene.name} ({c.method}): refused — {exc}")
    # longest estimated case first (LPT scheduling: with `jobs` workers the last case to start
    # is a short one, so the workers finish close together); stable for equal estimates
    keep.sort(key=lambda wc: -wc[0])
    return [c for _, c in keep]


def run_one(scene, method, out, *, resume=False, progress=False) -> dict:
    """Default case function: the engine of ``method`` (see :mod:`studies.run`)."""
    from studies.run import run_scene

    return run_scene(scene, method, out, resume=resume, progress=progress)
