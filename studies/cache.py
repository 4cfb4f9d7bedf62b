"""The study cache's case folders: their state, the per-case lock, damaged cases moved aside.

**State** of a case folder (:func:`inspect`): ``done`` — its ``summary.json`` says
``complete`` or ``distorted`` and its files read strictly (:func:`cutting.integrity.check_run`);
``damaged`` — a file of a finished run does not read as its format (truncated, binary, not
JSON, ...); ``partial`` — a started run with a checkpoint, to resume; ``new`` — anything else
(a ``failed`` case is run again).

**What a damaged case means.** It is *not done*. A study that runs cases (``cutbench study``,
``cutbench report``) moves it aside — renamed ``<folder>.damaged-<UTC time>``, never deleted,
so what it held can still be looked at — prints one line saying so, and computes the case
again. A report from the cache only (``--report-only``) stops with one line naming the damaged
file (exit status 2): it runs nothing, so it cannot repair, and a report silently missing a
case would look complete. A checkpoint that does not read (a partial case that cannot resume,
:class:`cutting.driver.ResumeError`) is treated the same way by the runner: moved aside, the
case computed afresh.

**Two studies on one cache at once** (two terminals, or a restart while the first still runs):
every case is computed under an exclusive ``flock`` on ``<folder>.lock`` beside its folder
(:func:`case_lock`). A second process that reaches a case the first is computing waits for the
lock (printing one line), then reads the finished result instead of computing it again. The
kernel releases an ``flock`` when its process dies — even by SIGKILL — so a lock is never
stale; the lock file itself stays (removing it would race with a process about to take it). A
case's result is finished only when its ``summary.json`` is, and that file is written to a
temporary name and renamed (:func:`cutting.results.write_json_atomic`), so a reader never sees
half of it. ``flock`` is local to one machine (on NFS it depends on the mount): the cache is
not meant to be shared between machines.
"""

from __future__ import annotations

import datetime
import fcntl
import os
import sys
from contextlib import contextmanager
from pathlib import Path

from cutting import integrity

DONE = ("complete", "distorted")


def lock_path(folder) -> Path:
    """``<folder>.lock``, beside the case folder (so the folder can be moved aside under it)."""
    folder = Path(folder)
    return folder.with_name(folder.name + ".lock")


@contextmanager
def case_lock(folder, stream=None):
    """Hold the exclusive lock of the case ``folder`` (module doc); when another process holds
    it, write one line to ``stream`` (default stderr) and wait for it."""
    path = lock_path(folder)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            stream = stream or sys.stderr
            stream.write(f"waiting for {folder}: another process is computing this case\n")
            stream.flush()
            fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def inspect(folder) -> tuple[str, dict | None, integrity.DamagedResult | None]:
    """(state, summary of a done case, the damage of a damaged one); states in the module doc."""
    folder = Path(folder)
    try:
        summ = integrity.check_run(folder) if folder.is_dir() else None
    except integrity.DamagedResult as exc:
        return "damaged", None, exc
    if summ is not None and summ.get("status") in DONE:
        return "done", summ, None
    if folder.is_dir() and any(folder.glob("checkpoint*")):
        return "partial", None, None
    return "new", None, None


def move_aside(folder) -> Path:
    """Rename the case ``folder`` to ``<folder>.damaged-<UTC time>`` (``-2``, ``-3``, ... when
    taken) and return the new path; nothing is deleted. Call it holding :func:`case_lock`."""
    folder = Path(folder)
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y%m%dT%H%M%SZ")
    dest = folder.with_name(f"{folder.name}.damaged-{stamp}")
    k = 1
    while dest.exists():
        k += 1
        dest = folder.with_name(f"{folder.name}.damaged-{stamp}-{k}")
    os.rename(folder, dest)
    return dest


def set_aside_line(folder, dest, why) -> str:
    """The one line a study prints for a case it moved aside."""
    return f"{folder}: damaged ({why}); moved aside to {Path(dest).name}, computing it again"
