"""The result format shared by both engines: one folder a run.

::

    RUN/
      scene.toml        the resolved scene (SI), re-loadable: ``cutbench validate RUN/scene.toml``
      history.csv       one row per output sample, columns and units below; appended and flushed
                        as the run goes, so a killed run keeps what it computed
      frames/           VTK frames frame_00000.vtu … and RUN/frames.pvd, the time series for
                        ParaView (open frames.pvd)
      summary.json      written last and atomically (temp file + rename): a run is finished only
                        when this file exists and its ``status`` says so

Conventions (DESIGN.md, "Force convention"), per unit width of the plane-strain problem:
``Fc`` [N/m] on the tool along the cutting velocity, positive resisting the motion; ``Ft`` [N/m]
on the tool normal to the machined surface, positive pushing the tool away from the workpiece;
``M`` [N·m/m = N] moment on the tool about the tool tip, positive counter-clockwise. Energies are
per unit width [J/m].

Two readings of the tool loads (:data:`LOAD_READINGS`), both through :func:`tool_loads`:
the **clamp** reading — minus the reactions at the tool's clamped edges, where the boundary
conditions act (DESIGN.md) — is the headline ``Fc, Ft, M``; the **contact** reading — the sum
of the contact forces the workpiece puts on the tool, moment about the tool tip —
is ``Fc_contact, Ft_contact, M_contact``. An elastic tool's two readings differ by the rate of
change of the tool body's momentum (and its angular momentum, for M): their time means agree
as the run gets long. A rigid tool has no body between contact and clamp: the clamp reading is
the contact reading, exactly (``summary.json``'s ``load_readings`` says which case a run is).
"""

from __future__ import annotations

import csv
import json
import math
import os
import tempfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from .provenance import environment, git_commit, peak_rss_mb, versions  # noqa: F401

#: history.csv columns: (name, unit, meaning). Engines write these first, in this order;
#: energy terms they do not have are written as 0.
HISTORY_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("time", "s", "simulated time"),
    ("Fc", "N/m", "cutting force on the tool per unit width, positive resisting the motion"),
    ("Ft", "N/m", "thrust force on the tool per unit width, positive pushing the tool away"),
    ("M", "N", "moment on the tool about its tip per unit width, positive counter-clockwise"),
    ("Fc_contact", "N/m", "Fc of the contact forces of the workpiece on the tool"),
    ("Ft_contact", "N/m", "Ft of the contact forces of the workpiece on the tool"),
    ("M_contact", "N", "M of the contact forces on the tool, about its tip"),
    ("external_work", "J/m", "work done by the driven boundaries"),
    ("kinetic", "J/m", "kinetic energy"),
    ("elastic", "J/m", "stored elastic strain energy"),
    ("plastic", "J/m", "plastic dissipation"),
    ("friction", "J/m", "frictional dissipation on the tool contact"),
    ("viscous", "J/m", "artificial / bulk viscosity dissipation"),
    ("other", "J/m", "other numerical terms (contact penalty, hourglass, mass lost)"),
    ("balance_error", "1", "(W_ext − ΣE) / max(|W_ext|, ε): fraction of external work"),
)

#: the readings of :meth:`cutting.driver.Engine.loads`: name → meaning
LOAD_READINGS = {
    "clamp": "minus the reactions at the tool's clamped edges (rigid tool: the contact reading)",
    "contact": "the contact forces of the workpiece on the tool",
}
#: history columns of the clamp (headline) then the contact reading
LOAD_NAMES = ("Fc", "Ft", "M", "Fc_contact", "Ft_contact", "M_contact")

ENERGY_TERMS = ("kinetic", "elastic", "plastic", "friction", "viscous", "other")

STATUSES = ("complete", "distorted", "failed")

#: summary.json fields: name → (unit, meaning). ``validate_summary`` checks the required ones.
SUMMARY_FIELDS: dict[str, tuple[str, str]] = {
    "status": ("", "'complete', 'distorted' (FE mesh turned inside out; diagnostics in "
                   "'distortion') or 'failed' (an error; message in 'error')"),
    "method": ("", "'sph' or 'fem'"),
    "scene": ("", "name of the scene"),
    "scene_hash": ("", "content hash of the resolved scene (cutting.Scene.hash)"),
    "steps": ("", "time steps taken"),
    "time": ("s", "simulated time reached"),
    "wall_time_s": ("s", "wall-clock time of the run"),
    "peak_rss_mb": ("MiB", "peak resident memory of the process"),
    "n_particles": ("", "SPH: particles (workpiece + tool)"),
    "n_cells": ("", "FE: cells (workpiece + tool)"),
    "steady": ("N/m, N", "steady-state Fc, Ft [N/m], M [N] (clamp reading) and Fc_contact, "
                          "Ft_contact, M_contact (contact reading), each with its spread "
                          "(name_spread: std over the steady window) and batch-means "
                          "standard error of the window mean (name_se), beside the "
                          "integrated autocorrelation time (name_tau_s [s], "
                          "name_tau_converged) and the se σ√(τ/n) (name_se_acf), from the "
                          "drift test of cutting.steady; null when no steady window was "
                          "found"),
    "stopped_at_steady": ("", "whether the run ended at steady before its travel "
                              "(outputs.stop_at_steady, the rule of cutting.stop)"),
    "travel_done": ("m", "tool travel of the run (cutting speed × time reached)"),
    "travel_saved": ("m", "the scene's travel not run because the run stopped at steady "
                          "(0 otherwise); travel_saved_fraction: the same over the travel"),
    "stop_rule": ("", "the stop-at-steady options in force and the rule's last verdict"),
    "chip_formed_travel": ("m", "the travel before which the run never stops at steady (the "
                                "chip-formed rule of cutting.stop)"),
    "threads": ("", "numba threads of the steps (the count chosen, cutting.threads)"),
    "thread_choice": ("", "how the thread count was chosen: 'fixed', or 'measured' with the "
                          "median ms per step of each candidate"),
    "load_readings": ("", "what the two readings of the tool loads are for this run "
                          "(clamp: the headline Fc, Ft, M; contact: the _contact columns)"),
    "energy": ("J/m", "final value of each energy term and 'balance_error' (fraction of "
                      "external work)"),
    "mass_lost_fraction": ("1", "mass removed from the calculation / initial mass (SPH: 0)"),
    "versions": ("", "versions of cutbench, python, numpy, numba (and dolfinx for FE)"),
    "git_commit": ("", "commit of the cutbench checkout, or 'unknown'"),
}
REQUIRED_SUMMARY = ("status", "method", "scene", "scene_hash", "steps", "wall_time_s",
                    "peak_rss_mb", "steady", "energy", "mass_lost_fraction", "versions",
                    "git_commit")


def tool_loads(points, forces) -> tuple[float, float, float]:
    """(Fc, Ft, M) per unit width from forces ``forces`` (n, 2) [N/m] exerted **on the tool**
    at ``points`` (n, 2) [m] — by the workpiece through contact, or, read at the clamp, minus
    the clamp reactions.

    Frame: the workpiece moves in +x towards the tool, so the tool's cutting velocity relative
    to the work is −x and a force on the tool in +x resists it: ``Fc = Σ F_x``. The machined
    surface's outward normal is +y: ``Ft = Σ F_y``. ``M = Σ (x F_y − y F_x)`` about the tool
    tip at the origin, counter-clockwise positive. Both engines report through this function.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    f = np.asarray(forces, dtype=float).reshape(-1, 2)
    return (float(f[:, 0].sum()), float(f[:, 1].sum()),
            float(np.sum(p[:, 0] * f[:, 1] - p[:, 1] * f[:, 0])))


def load_readings(elastic_tool: bool) -> dict[str, str]:
    """summary.json's ``load_readings``: what the clamp (headline) and contact readings are."""
    clamp = ("minus the reactions at the elastic tool's clamped edges (differs from the contact "
             "reading by the tool body's rate of change of momentum)" if elastic_tool else
             "the contact reading: a rigid tool has no body between contact and clamp")
    return {"clamp": clamp, "contact": LOAD_READINGS["contact"]}


def balance_error(external_work: float, energies: dict[str, float]) -> float:
    """(W_ext − Σ terms) / max(|W_ext|, tiny): the energy balance error as a fraction of the
    external work (0 when nothing was done yet)."""
    total = sum(energies.get(k, 0.0) for k in ENERGY_TERMS)
    scale = max(abs(external_work), 1e-300)
    return (external_work - total) / scale if abs(external_work) > 0 else 0.0


def write_json_atomic(path: Path, data: dict) -> None:
    """Write JSON to ``path`` through a temporary file in the same folder and a rename."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(_jsonable(data), f, indent=2, sort_keys=False, allow_nan=False)
            f.write("\n")
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None  # JSON has no NaN/inf: write null
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def validate_summary(data: dict) -> list[str]:
    """Problems with a summary dict (empty when it follows the format)."""
    problems = [f"missing {k!r}" for k in REQUIRED_SUMMARY if k not in data]
    if data.get("status") not in STATUSES:
        problems.append(f"status {data.get('status')!r} not in {STATUSES}")
    if data.get("method") not in ("sph", "fem"):
        problems.append(f"method {data.get('method')!r} not 'sph' or 'fem'")
    if "n_particles" not in data and "n_cells" not in data:
        problems.append("needs n_particles (SPH) or n_cells (FE)")
    if data.get("status") == "distorted" and "distortion" not in data:
        problems.append("status 'distorted' needs the 'distortion' record")
    energy = data.get("energy")
    if isinstance(energy, dict) and "balance_error" not in energy:
        problems.append("energy needs 'balance_error'")
    return problems


class RunFolder:
    """Writer of one run's result folder (see the module docstring for the layout).

    ``RunFolder(path).start(scene, method)`` writes ``scene.toml`` and opens ``history.csv``;
    engines then call :meth:`history_row` and :meth:`frame` as they go and :meth:`finish` once
    (or :meth:`close` when a run stops without a summary).
    ``resume_time`` truncates the history and frames to a checkpoint time before appending.
    """

    def __init__(self, path):
        self.path = Path(path)
        self._hist = None
        self._writer = None
        self._frames: list[tuple[float, str]] = []
        self._extra_columns: tuple[str, ...] = ()

    # -- lifecycle -----------------------------------------------------------------------------
    def start(self, scene, method: str, *, extra_columns: tuple[str, ...] = (),
              resume_time: float | None = None) -> RunFolder:
        self.path.mkdir(parents=True, exist_ok=True)
        (self.path / "frames").mkdir(exist_ok=True)
        summary = self.path / "summary.json"
        if summary.exists():
            summary.unlink()  # a new or resumed run is not finished
        (self.path / "scene.toml").write_text(
            f"# resolved scene (SI) for a {method} run; hash {scene.hash}\n" + scene.to_toml())
        self._extra_columns = tuple(extra_columns)
        header = [f"{n} [{u}]" for n, u, _ in HISTORY_COLUMNS] + list(self._extra_columns)
        hist = self.path / "history.csv"
        if resume_time is not None and hist.exists():
            self._truncate_history(hist, resume_time)
            self._frames = [(t, f) for t, f in self._read_pvd() if t <= resume_time + 1e-300]
            self._hist = open(hist, "a", newline="")
            self._writer = csv.writer(self._hist)
        else:
            self._frames = []
            self._hist = open(hist, "w", newline="")
            self._writer = csv.writer(self._hist)
            self._writer.writerow(header)
        self._hist.flush()
        self._write_pvd()
        return self

    def history_row(self, values: dict[str, float]) -> None:
        """Append one row: keys are the names of :data:`HISTORY_COLUMNS` (energy terms missing
        are 0; ``balance_error`` is computed when absent) plus the extra columns."""
        row = dict(values)
        if "balance_error" not in row:
            row["balance_error"] = balance_error(row.get("external_work", 0.0), row)
        out = [repr(float(row.get(n, 0.0))) for n, _, _ in HISTORY_COLUMNS]
        out += [repr(float(row.get(n, 0.0))) for n in self._extra_columns]
        self._writer.writerow(out)
        self._hist.flush()

    def frame(self, time: float, points, *, cells=None, point_data=None, cell_data=None) -> Path:
        """Write one VTK frame (``.vtu``) and update ``frames.pvd``.

        ``points`` (n, 2) [m]; ``cells`` (m, 3) triangle connectivity for FE, or ``None`` for
        particles (written as VTK vertices). Data arrays: scalars (n,), vectors (n, 2) (padded
        to 3D) or tensors (n, 4) as (σxx, σyy, σzz, σxy) (written as 3×3 symmetric).
        Names both engines use: ``eqps``, ``T``, ``stress``, ``velocity``, ``body`` (0 workpiece,
        1 tool), SPH ``failed``, FE ``alive``.
        """
        import meshio

        pts = np.asarray(points, dtype=float)
        pts3 = np.column_stack([pts, np.zeros(len(pts))])
        if cells is None:
            cell_blocks = [("vertex", np.arange(len(pts), dtype=np.int64)[:, None])]
        else:
            cell_blocks = [("triangle", np.asarray(cells, dtype=np.int64))]
        pdata = {k: _vtk_array(v) for k, v in (point_data or {}).items()}
        cdata = {k: [_vtk_array(v)] for k, v in (cell_data or {}).items()}
        index = len(self._frames)
        name = f"frames/frame_{index:05d}.vtu"
        meshio.write_points_cells(self.path / name, pts3, cell_blocks, point_data=pdata,
                                  cell_data=cdata, binary=True)
        self._frames.append((float(time), name))
        self._write_pvd()
        return self.path / name

    def close(self) -> None:
        """Close ``history.csv`` (what was written stays; the run is unfinished until
        :meth:`finish`). Safe to call more than once."""
        if self._hist is not None:
            self._hist.close()
            self._hist = None
            self._writer = None

    def finish(self, summary: dict) -> dict:
        """Close the history and write ``summary.json`` last, atomically. Returns the summary."""
        self.close()
        summary = dict(summary)
        summary.setdefault("peak_rss_mb", peak_rss_mb())
        summary.setdefault("git_commit", git_commit())
        summary.setdefault("frames", len(self._frames))
        problems = validate_summary(summary)
        if problems:
            raise ValueError("summary does not follow the result format: " + "; ".join(problems))
        write_json_atomic(self.path / "summary.json", summary)
        return summary

    # -- helpers -------------------------------------------------------------------------------
    def _write_pvd(self):
        lines = ['<?xml version="1.0"?>',
                 '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
                 "  <Collection>"]
        for t, name in self._frames:
            lines.append(f'    <DataSet timestep={quoteattr(repr(t))} group="" part="0" '
                         f'file={quoteattr(name)}/>')
        lines += ["  </Collection>", "</VTKFile>", ""]
        tmp = self.path / ".frames.pvd.tmp"
        tmp.write_text("\n".join(lines))
        os.replace(tmp, self.path / "frames.pvd")

    def _read_pvd(self) -> list[tuple[float, str]]:
        import xml.etree.ElementTree as ET

        pvd = self.path / "frames.pvd"
        if not pvd.exists():
            return []
        root = ET.parse(pvd).getroot()
        return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]

    @staticmethod
    def _truncate_history(hist: Path, t_max: float):
        rows = hist.read_text().splitlines(keepends=True)
        keep = rows[:1]
        for r in rows[1:]:
            try:
                t = float(r.split(",", 1)[0])
            except ValueError:
                break  # a torn last line from a kill
            if t > t_max or not r.endswith("\n"):
                break
            keep.append(r)
        hist.write_text("".join(keep))


def _vtk_array(v):
    a = np.asarray(v, dtype=float)
    if a.ndim == 2 and a.shape[1] == 2:
        return np.column_stack([a, np.zeros(len(a))])
    if a.ndim == 2 and a.shape[1] == 4:  # (σxx, σyy, σzz, σxy) → 3×3 symmetric, row-major
        z = np.zeros(len(a))
        return np.column_stack([a[:, 0], a[:, 3], z, a[:, 3], a[:, 1], z, z, z, a[:, 2]])
    return a


def read_history(path) -> dict[str, np.ndarray]:
    """history.csv as {column name (unit stripped): array}."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    names = [h.split(" [")[0] for h in rows[0]]
    data = np.array([[float(x) for x in r] for r in rows[1:] if len(r) == len(names)], dtype=float)
    data = data.reshape(-1, len(names))
    return {n: data[:, k] for k, n in enumerate(names)}


def read_summary(path) -> dict | None:
    """summary.json of a run folder (or the file itself), or None when the run is unfinished."""
    p = Path(path)
    if p.is_dir():
        p = p / "summary.json"
    if not p.exists():
        return None
    with open(p) as f:
        return json.load(f)
