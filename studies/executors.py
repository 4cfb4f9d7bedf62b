"""Where a study's cases run: ``--executor local`` (a process pool on this machine, the default)
or ``--executor dask`` (Dask distributed: a ``LocalCluster`` here, or a running scheduler
anywhere with ``--scheduler ADDRESS``).

    with executor("dask", jobs=2) as factory:     # factory() -> a concurrent.futures.Executor
        run_cases(cases, root, jobs=2, executor=factory)

The runner's guarantees do not depend on the executor: a case is done when its folder's
``summary.json`` says so, a case holds an ``flock`` while it runs, and a case that was killed
resumes from its checkpoint. With Dask a killed *worker* is replaced by its nanny and the
scheduler gives its case to another worker (up to ``distributed.scheduler.allowed-failures``,
3 by default), which resumes it from the checkpoint in the case folder.

Choices, and why:

* **Processes, one thread each** (``LocalCluster(processes=True, threads_per_worker=1)``): the
  engines are numba-parallel themselves and hold the GIL in Python stretches; one case per
  process, its numba threads capped by the runner (``CUTBENCH_THREADS``).
* **A remote scheduler needs a shared cache.** Workers write the case folders, the client reads
  them. Before anything runs, a token file is written into the cache and every worker must read
  it back; if one cannot, the study stops with one message naming the cache and the worker.
* **Peak memory.** Dask workers are long-lived, so a case's ``peak_rss_mb`` is the worker's peak
  so far, not the case's own (the local pool starts one process per case for that reason).
  Use the local executor for memory figures.

A Slurm/PBS cluster (dask-jobqueue) is a scheduler like any other; see the README recipe.
"""

from __future__ import annotations

import contextlib
import secrets
import sys
from pathlib import Path

from cutting.errors import SceneError

EXECUTORS = ("local", "dask")


def _read_token(path: str) -> str | None:
    """Run on a worker: the token file's text, or None when this worker cannot see it."""
    try:
        return Path(path).read_text()
    except OSError:
        return None


def check_shared_cache(client, cache) -> None:
    """Stop with one message unless every worker of ``client`` sees the folder ``cache``."""
    cache = Path(cache).resolve()
    cache.mkdir(parents=True, exist_ok=True)
    token = secrets.token_hex(8)
    probe = cache / f".cutbench-share-{token}"
    probe.write_text(token)
    try:
        seen = client.run(_read_token, str(probe))
    finally:
        probe.unlink(missing_ok=True)
    if not seen:
        raise SceneError("the Dask scheduler has no workers", key="--scheduler", file="study")
    blind = sorted(w for w, t in seen.items() if t != token)
    if blind:
        raise SceneError(f"the cache folder {cache} is not visible to Dask worker(s) "
                         f"{', '.join(blind)}: put --cache on a filesystem the workers share",
                         key="--cache", file="study")


@contextlib.contextmanager
def executor(kind: str = "local", *, jobs: int = 1, scheduler: str | None = None,
             cache=None, stream=None):
    """Yield an executor factory for :func:`studies.runner.run_cases` (``None`` = the runner's
    own local process pool). A Dask cluster started here is closed on exit."""
    stream = stream or sys.stderr
    if kind not in EXECUTORS:
        raise SceneError(f"unknown executor (executors: {', '.join(EXECUTORS)})", key="--executor",
                         file="study")
    if kind == "local":
        if scheduler:
            raise SceneError("needs --executor dask", key="--scheduler", file="study")
        yield None
        return
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - declared dependency
        raise SceneError("Dask distributed is not installed (pip install 'dask[distributed]')",
                         key="--executor", file="study") from None
    cluster = None
    try:
        if scheduler:
            try:
                client = Client(scheduler, timeout="20s")
            except (OSError, TimeoutError) as exc:
                raise SceneError(f"cannot reach the Dask scheduler ({exc})", key="--scheduler",
                                 file="study") from None
            if cache is not None:
                check_shared_cache(client, cache)
        else:
            cluster = LocalCluster(n_workers=max(1, jobs), threads_per_worker=1, processes=True,
                                   dashboard_address=":0")
            client = Client(cluster)
        n = len(client.scheduler_info().get("workers", {}))
        stream.write(f"dask: scheduler {client.scheduler.address}, {n} worker(s), "
                     f"dashboard {client.dashboard_link}\n")
        stream.flush()
        try:
            yield lambda: client.get_executor(pure=False)
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()
