"""Is a result folder what it says it is? Strict reads of a finished run's files.

A run folder (:mod:`cutting.results`) is written so that a kill never leaves a finished run
half-written: ``summary.json`` goes last, through a temporary file and a rename. A folder can
still be **damaged** afterwards — a disk that filled up, a copy cut short, a file overwritten
by hand, bytes that are not text. :func:`check_run` reads a finished folder strictly and raises
:class:`DamagedResult` naming the first file that is not what the format says:

- ``summary.json`` — UTF-8 JSON whose top level is an object with a ``status``;
- ``scene.toml``, ``history.csv`` and ``frames.pvd`` present (:data:`FINISHED_FILES`; the
  scene file is read where it is used, by :func:`cutting.scene.load`, whose errors name it);
- ``history.csv`` — UTF-8 CSV, a header with ``time [s]`` first, then rows of
  as many numbers as the header has columns, the last one ending in a newline (a torn last row
  is a killed run's history: acceptable while a run is unfinished, damage once it finished);
- ``frames.pvd`` — XML whose data sets name files that exist, the last of which
  reads as VTK (:func:`read_vtu`, also the reader of :func:`studies.frames.read_frame`).

The reads that tolerate an unfinished run (:func:`cutting.results.read_history` drops a torn
last row) stay as they are; this module is for a folder whose summary says it is finished (the
study cache, ``cutbench plot`` of a finished run).
"""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

from .errors import SceneError

#: the files :meth:`cutting.results.RunFolder.start` writes: a finished folder has each of them
FINISHED_FILES = ("scene.toml", "history.csv", "frames.pvd")


class DamagedResult(SceneError):
    """A file of a result folder that cannot be read as its format says (the CLI's one-line
    message naming the file, exit status 2)."""


def _damaged(path: Path, what: str) -> DamagedResult:
    return DamagedResult(f"damaged result file: {what}", file=str(path))


def _text(path: Path) -> str:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise _damaged(path, f"cannot be read ({exc.strerror})") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _damaged(path, f"not UTF-8 text (byte {exc.start} of {len(raw)})") from None


def read_summary(folder) -> dict | None:
    """``summary.json`` of the run folder ``folder``; None when there is none (an unfinished
    run); :class:`DamagedResult` when it is not a JSON object with a ``status``."""
    path = Path(folder) / "summary.json"
    if not path.exists():
        return None
    text = _text(path)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _damaged(path, f"not JSON ({exc.msg} at line {exc.lineno}, column "
                             f"{exc.colno}; {len(text)} characters)") from None
    if not isinstance(data, dict) or "status" not in data:
        raise _damaged(path, "not a run summary (no 'status')")
    return data


def check_history(path) -> int:
    """Number of data rows of a finished run's ``history.csv``; :class:`DamagedResult` when it
    is not the format (see the module doc)."""
    path = Path(path)
    text = _text(path)
    lines = text.split("\n")
    if not lines[0].startswith("time [s],"):
        raise _damaged(path, "no history header (the first column must be 'time [s]')")
    width = lines[0].count(",") + 1
    if lines[-1] != "":
        raise _damaged(path, f"the last row (line {len(lines)}) is cut short")
    rows = lines[1:-1]
    for k, row in enumerate(rows, start=2):
        cells = row.rstrip("\r").split(",")
        if len(cells) != width:
            raise _damaged(path, f"line {k} has {len(cells)} values, the header {width}")
        try:
            [float(c) for c in cells]
        except ValueError:
            raise _damaged(path, f"line {k} holds a value that is not a number") from None
    return len(rows)


def check_frames(folder) -> int:
    """Number of frames listed in ``frames.pvd``; :class:`DamagedResult` when it is not XML,
    names a file that is missing, or its last frame does not read as VTK."""
    folder = Path(folder)
    path = folder / "frames.pvd"
    text = _text(path)
    try:
        root = ET.fromstring(text)
        sets = [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]
    except (ET.ParseError, TypeError, ValueError) as exc:
        raise _damaged(path, f"not a ParaView collection ({exc})") from None
    for _, name in sets:
        if not name or not (folder / name).is_file():
            raise _damaged(path, f"names a frame that is missing: {name}")
    if sets:
        read_vtu(folder / sets[-1][1])
    return len(sets)


def read_vtu(path):
    """The ``meshio.Mesh`` of a ``.vtu`` frame; :class:`DamagedResult` naming it when it does
    not read (``meshio.read`` would print and call ``sys.exit`` there: its VTU reader is
    called directly)."""
    import meshio

    try:
        return meshio.vtu.read(str(path))
    except Exception as exc:  # meshio's ReadError, or what its XML/zlib/base64 parsers raised
        raise _damaged(Path(path), f"not a VTK frame ({type(exc).__name__})") from None


def check_run(folder) -> dict | None:
    """The summary of the finished run in ``folder`` after reading its files strictly (module
    doc); None when it has no summary (unfinished); :class:`DamagedResult` naming the first
    damaged file."""
    folder = Path(folder)
    summ = read_summary(folder)
    if summ is None:
        return None
    for name in FINISHED_FILES:
        if not (folder / name).is_file():
            raise _damaged(folder / name, "missing (a finished run folder has scene.toml, "
                                          "history.csv and frames.pvd)")
    rows = check_history(folder / "history.csv")
    t = summ.get("time")
    if rows == 0 and isinstance(t, float) and math.isfinite(t) and t > 0:
        raise _damaged(folder / "history.csv", "no rows, but the summary says the run "
                                               f"reached t = {t:.6g} s")
    check_frames(folder)
    return summ
