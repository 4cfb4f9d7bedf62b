"""Where and with what a result was computed: peak memory, git commit, package versions,
machine (for ``summary.json`` and the reports' provenance; re-exported by
:mod:`cutting.results`)."""

from __future__ import annotations

import os
import platform
import resource
import subprocess
import sys
from pathlib import Path


def peak_rss_mb() -> float:
    """Peak resident set size of this process [MiB]: ``VmHWM`` of /proc/self/status, the
    high-water mark of this program's own memory. Not ``ru_maxrss`` where that can be had:
    Linux carries ``ru_maxrss`` across ``exec``, so a run started by a larger process (a study
    runner, pytest) would report its parent's size (fallback elsewhere, in KiB)."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except (OSError, ValueError, IndexError):
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def git_commit() -> str:
    """HEAD of the checkout holding this package, with '+dirty' if it has changes."""
    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True,
                              text=True, timeout=10)
        if head.returncode != 0:
            return "unknown"
        dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--",
                                "cutting", "sph", "fem", "studies"], capture_output=True,
                               text=True, timeout=10, cwd=here.parent)
        return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def versions(extra: tuple[str, ...] = ()) -> dict[str, str]:
    """Versions of the packages a result depends on."""
    from importlib import metadata

    out = {"python": platform.python_version()}
    for name in ("cutbench", "numpy", "numba", *extra):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def environment() -> dict:
    """Where a result was computed (for provenance in reports)."""
    return {"machine": platform.machine(), "system": platform.system(),
            "cpus": os.cpu_count(), "python": sys.version.split()[0]}
