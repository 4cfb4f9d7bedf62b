"""The installed console script ``cutbench`` run as a user runs it (a subprocess, this checkout
first on the path), for the CLI tests that need real argv bytes or real processes."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = Path(sys.executable).with_name("cutbench")


def cutbench(*args, cwd=None):
    """``cutbench ARGS`` (``str`` or ``bytes`` each: bytes reach argv as they are) →
    CompletedProcess with text stdout/stderr (undecodable bytes escaped)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    return subprocess.run([str(SCRIPT), *args], capture_output=True, text=True,
                          errors="backslashreplace", env=env, cwd=cwd)


def one_error_line(r) -> str:
    """The single stderr line of a refused command (exit status 2, no traceback)."""
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr and len(lines) == 1, r.stderr
    return lines[0]
