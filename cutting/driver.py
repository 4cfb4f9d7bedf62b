r"""The one run driver: any engine, one scene, one result folder (:mod:`cutting.results`).

``drive(scene, out, make_engine, *, resume=False, progress=True, max_steps=None)`` builds the
engine (``make_engine(scene)``, an :class:`Engine`) and steps it until
``scene.process.duration``; each engine's ``run.py`` is an adapter around this. The driver owns
everything that is not physics:

- **history** — ``scene.outputs.history_samples`` rows after a row at t = 0, row k due at the
  first step with ``t ≥ k · duration / n_rows``. A row holds the loads averaged over its
  interval — both readings of :meth:`Engine.loads`: the clamp reading (Fc, Ft, M, the
  headline) and the contact reading (Fc_contact, Ft_contact, M_contact) — the energies at its
  end and the engine's extra columns; the t = 0 row holds the loads at t = 0.
- **load averaging** (one rule for every engine) — the time-weighted mean of the loads over the
  row's interval, ``F̄ = Σ F(t_i) (t_i − t_{i−1}) / Σ (t_i − t_{i−1})``, the same for the six
  components of both readings (:func:`load_vector`): the loads are sampled
  every ``k`` steps and at the step that closes a row, each sample weighted by the time since the
  previous one. ``k = max(1, ⌊steps per row / SAMPLES_PER_ROW⌋)``, the steps per row estimated
  once from the engine's first step (``duration / n_rows / dt``), so reading the loads costs at
  most about :data:`SAMPLES_PER_ROW` reads a row (k = 1, every step, when rows are short).
- **frames** — ``scene.outputs.frames`` VTK frames after one at t = 0, and a closing frame when
  the engine stops early with a finite state (status ``distorted``).
- **checkpoint** — ``checkpoint.npz`` written (atomically) with every frame after the first: the
  engine's :meth:`Engine.state_dict` under ``engine.*`` and the driver's section under
  ``driver.*`` (:class:`DriverState`: row and frame counters, load accumulators, sampling
  interval, wall time so far, the scene hash, the method and the resolution). ``resume=True``
  continues from it, after the history and frames are cut back to its time. Refused with
  :class:`ResumeError` (the CLI's one-line exit-2 message), the one check for every engine
  (:func:`read_checkpoint`): a checkpoint of another method, of another resolution, of another
  scene (other hash), without a driver section, one that does not read (truncated, not a
  ``.npz``), or whose engine state does not fit the engine built from the scene. No
  checkpoint: the run starts afresh.
- **checks** — the engine's :meth:`Engine.check` at every history row, non-finite loads at every
  sample; a ``FloatingPointError`` ends the run with status ``failed`` and its message in
  ``error``; a status string from :meth:`Engine.step` (``distorted``) ends it with that status.
- **stop at steady** — with ``scene.outputs.stop_at_steady`` the run ends (status
  ``complete``, a closing frame) at the first history row at which the rule of
  :mod:`cutting.stop` holds (chip formed, forces steady over the window, standard errors below
  tolerance); every summary says ``stopped_at_steady``, ``travel_done``, ``travel_saved`` (m)
  and ``travel_saved_fraction`` (of the scene's travel). A resumed run books the rows of the
  history cut back to its checkpoint, so it stops at the row the uninterrupted run would.
- **steady state** — :func:`cutting.steady.steady_forces` on the history (one threshold:
  :data:`cutting.steady.MIN_ROWS` rows; none for a ``failed`` run); without one,
  ``steady_reason`` and the marked ``last_window`` means
  (:func:`cutting.steady.no_steady_reason`).
- **summary** — the common fields (status, method, scene, separation (the model the method
  ran, :mod:`cutting.separation`), scene_hash, steps, time, wall_time_s
  summed over the segments of a resumed run, peak_rss_mb, steady, energy, max_balance_error
  (largest |balance_error| of the rows after t = 0), versions, error), then
  :meth:`Engine.summary_fields`, and ``work_shares`` (:func:`work_shares`: each energy term and
  each numerical dissipation the engine itemises under ``dissipation`` over the external
  work). Every null in it has its ``<name>_reason`` (:mod:`cutting.gaps`, :func:`explain`).
- **progress** — :class:`cutting.progress.Progress`, showing the extra columns of the last row.

``max_steps`` stops the run after that many steps as if killed (history closed, no summary,
returns None): tests of ``resume`` use it. Under MPI (an engine with ``comm``, e.g. FE) every
rank steps; rank 0 writes the folder and prints, each rank its own checkpoint
(:mod:`cutting.ranks`), all return rank 0's summary; ``resume`` is refused.
"""

from __future__ import annotations

import os
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from .errors import SceneError
from .gaps import explain
from .progress import Progress
from .ranks import MPI_RESUME, Elsewhere, engine_comm, world
from .results import LOAD_NAMES, RunFolder, peak_rss_mb, read_history, versions
from .steady import no_steady_reason, steady_forces
from .stop import StopAtSteady

CHECKPOINT = "checkpoint.npz"
#: load samples aimed at per history row (sets the sampling interval k, see the module doc)
SAMPLES_PER_ROW = 20
_DUE = 1.0 - 1e-9   # a row / frame is due when t ≥ t_due · _DUE
_END = 1.0 - 1e-12  # the run ends when t ≥ duration · _END


class Engine(Protocol):
    """What the driver needs of an engine; built from the scene by its constructor
    ``Engine(scene)`` (``make_engine`` of :func:`drive`).

    ``method`` — ``'sph'`` or ``'fem'``: the summary's method and the progress label.
    ``EXTRA_COLUMNS`` — names of the engine's own history.csv columns, after the common ones.
    ``t``, ``steps`` — simulated time [s] and steps taken (properties).
    ``dt`` — the step [s] the next :meth:`step` is expected to take (sets the load sampling).
    """

    method: str
    EXTRA_COLUMNS: tuple[str, ...]

    @property
    def t(self) -> float: ...

    @property
    def steps(self) -> int: ...

    @property
    def dt(self) -> float: ...

    def step(self) -> str | None:
        """Advance one step. None when it went well; a status (``'distorted'``) when the engine
        cannot go on, its diagnostics kept by the engine for :meth:`summary_fields`. Raises
        ``FloatingPointError`` when the state is not finite."""

    def loads(self) -> dict:
        """Both readings of the loads on the tool now, per unit width, each (Fc, Ft, M) by
        :func:`cutting.results.tool_loads`: ``{"clamp": minus the clamp reactions (rigid tool:
        the contact reading), "contact": the contact forces of the workpiece on the tool}``
        (:data:`cutting.results.LOAD_READINGS`). A plain (Fc, Ft, M) is taken as both."""

    def energies(self) -> dict[str, float]:
        """The energy terms of :data:`cutting.results.HISTORY_COLUMNS` now [J/m] and
        ``balance_error``; further terms are kept in the summary, not in history.csv."""

    def history_extras(self) -> dict[str, float]:
        """Values of :attr:`EXTRA_COLUMNS` now."""

    def check(self) -> None:
        """Stability checks at a history row: raise ``FloatingPointError`` to fail the run."""

    def write_frame(self, folder: RunFolder) -> None:
        """One VTK frame of the current state (:meth:`RunFolder.frame`)."""

    def state_dict(self) -> dict:
        """Everything a resumed run needs to continue bit for bit: numpy arrays and scalars."""

    def load_state(self, d: dict) -> None:
        """Restore :meth:`state_dict` into an engine freshly built from the same scene."""

    def summary_fields(self, wall_time_s: float) -> dict:
        """The engine's own summary.json entries (counts, diagnostics, ...); a ``versions``
        entry adds package versions to the common ones."""


class ResumeError(SceneError):
    """A checkpoint that this run must not continue (another scene, or an older format)."""


@dataclass
class DriverState:
    """The driver's section of a checkpoint (``driver.<name>`` in checkpoint.npz).

    ``scene_hash`` the scene the run belongs to; ``method`` its engine (``''`` in a checkpoint
    written before the method was recorded); ``resolution`` its cells across t0 (0: not
    recorded); ``row`` history rows written after the t = 0
    row; ``frame`` frames written; ``every`` the load sampling interval k [steps];
    ``t_sample`` [s] time of the last load sample; ``load_sum`` (6,) Σ F Δt over the open
    history interval of the clamp then the contact reading (:func:`load_vector`) [N/m·s,
    N·s]; ``load_span`` [s] Σ Δt over it; ``wall`` [s] wall time of the run up to the
    checkpoint (all segments).
    """

    scene_hash: str
    every: int
    method: str = ""
    resolution: int = 0
    t_sample: float = 0.0
    row: int = 0
    frame: int = 0
    load_sum: np.ndarray = field(default_factory=lambda: np.zeros(6))
    load_span: float = 0.0
    wall: float = 0.0

    def sample(self, t: float, loads) -> None:
        """Book the loads at time ``t``, weighted by the time since the previous sample."""
        f = load_vector(loads)
        if not np.all(np.isfinite(f)):
            raise FloatingPointError(f"non-finite tool loads at t = {t:.6g} s")
        self.load_sum += f * (t - self.t_sample)
        self.load_span += t - self.t_sample
        self.t_sample = t

    def take_mean(self) -> np.ndarray:
        """The time-weighted mean over the open interval, which is then closed."""
        mean = self.load_sum / self.load_span if self.load_span > 0 else self.load_sum.copy()
        self.load_sum = np.zeros(6)
        self.load_span = 0.0
        return mean

    def arrays(self) -> dict:
        return {f"driver.{k}": np.asarray(v) for k, v in self.__dict__.items()}

    @classmethod
    def from_arrays(cls, d) -> DriverState:
        kw = {k: d[f"driver.{k}"] for k in cls.__dataclass_fields__ if f"driver.{k}" in d}
        load_sum = np.array(kw.pop("load_sum"), dtype=float).ravel()
        if load_sum.size == 3:  # a checkpoint of one reading: taken as both
            load_sum = np.tile(load_sum, 2)
        text = {k: str(kw.pop(k)) for k in ("scene_hash", "method") if k in kw}
        return cls(load_sum=load_sum, **text, **{k: v.item() for k, v in kw.items()})


def load_vector(loads) -> np.ndarray:
    """(6,) clamp (Fc, Ft, M) then contact (Fc, Ft, M) of :meth:`Engine.loads` (a dict of the
    two readings, or one (Fc, Ft, M) taken as both)."""
    if isinstance(loads, dict):
        return np.concatenate([np.asarray(loads["clamp"], dtype=float),
                               np.asarray(loads["contact"], dtype=float)])
    return np.tile(np.asarray(loads, dtype=float), 2)


def sampling_interval(row_time: float, dt: float) -> int:
    """Load sampling interval k [steps] for history rows ``row_time`` [s] apart and steps of
    ``dt`` [s]: about :data:`SAMPLES_PER_ROW` samples a row, at least one every step."""
    return max(1, int(row_time / dt / SAMPLES_PER_ROW)) if dt > 0 else 1


_AFRESH = "resume refused; run without resume to start afresh, or choose another output folder"


def read_checkpoint(path: Path, scene, method: str | None = None) -> tuple[DriverState, dict]:
    """(driver section, engine state) of ``path``; :class:`ResumeError` unless the checkpoint
    reads and belongs to ``scene`` run with ``method`` (None: not checked here)."""
    try:
        with np.load(path) as d:
            if "driver.scene_hash" not in d.files:
                raise ResumeError("the checkpoint has no driver section (written by an older "
                                  "cutbench): run without resume to start afresh",
                                  file=str(path))
            st = DriverState.from_arrays(d)
            state = {k[len("engine."):]: d[k] for k in d.files if k.startswith("engine.")}
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as exc:
        raise ResumeError(f"the checkpoint does not read ({type(exc).__name__}: it is damaged "
                          "or not a checkpoint): run without resume to start afresh",
                          file=str(path)) from None
    check_belongs(st, scene, method, path)
    return st, state


def check_belongs(st: DriverState, scene, method: str | None, path) -> None:
    """:class:`ResumeError` unless the checkpoint section ``st`` is of ``method`` (when both
    are known), of the scene's resolution (when recorded) and of ``scene`` (its hash)."""
    if method and st.method and st.method != method:
        raise ResumeError(f"the checkpoint is of a {st.method} run, this run is {method}: "
                          + _AFRESH, file=str(path))
    res = scene.resolution.cells_across_t0
    if st.resolution and st.resolution != res:
        raise ResumeError(f"the checkpoint is of resolution {st.resolution} cells across t0, "
                          f"this run {res}: " + _AFRESH, file=str(path))
    if st.scene_hash != scene.hash:
        raise ResumeError(f"the checkpoint belongs to another scene (hash {st.scene_hash}, "
                          f"this scene {scene.hash}): " + _AFRESH, file=str(path))


def write_checkpoint(path: Path, engine: Engine, st: DriverState) -> None:
    """The engine's state and the driver's section, through a temporary file and a rename."""
    tmp = path.with_suffix(".tmp.npz")
    data = {f"engine.{k}": np.asarray(v) for k, v in engine.state_dict().items()}
    np.savez(tmp, **data, **st.arrays())
    os.replace(tmp, path)


def _row(folder: RunFolder, engine: Engine, loads: np.ndarray) -> dict:
    """One history row; ``loads`` the (6,) vector of both readings (:func:`load_vector`)."""
    extras = engine.history_extras()
    folder.history_row({"time": engine.t, **dict(zip(LOAD_NAMES, loads, strict=True)),
                        **engine.energies(), **extras})
    return extras


def _note(extras: dict) -> str:
    return "  ".join(f"{k} {v:.4g}" for k, v in extras.items())


def drive(scene, out, make_engine, *, resume: bool = False, progress: bool = True,
          max_steps: int | None = None) -> dict | None:
    """Run ``make_engine(scene)`` into the result folder ``out`` (see the module doc);
    returns the summary written to summary.json (None when stopped by ``max_steps``)."""
    wall0 = time.perf_counter()
    out = Path(out)
    ckpt = out / CHECKPOINT
    rank, size = world()
    if resume and size > 1:
        raise ResumeError(MPI_RESUME, file=str(ckpt))
    saved = (read_checkpoint(ckpt, scene, getattr(make_engine, "method", None))
             if resume and ckpt.exists() else None)
    engine = make_engine(scene)
    comm, root = engine_comm(engine, size), rank == 0
    if comm is not None:  # one checkpoint per rank; resume is refused above
        ckpt = out / f"checkpoint.rank{rank}of{size}.npz"
    duration = scene.process.duration
    n_rows, n_frames = scene.outputs.history_samples, scene.outputs.frames
    if saved is not None:
        st, state = saved
        check_belongs(st, scene, engine.method, ckpt)
        try:
            engine.load_state(state)
        except (KeyError, ValueError, IndexError, TypeError) as exc:
            raise ResumeError(f"the checkpoint's engine state does not fit this {engine.method} "
                              f"engine ({type(exc).__name__}: {exc}): " + _AFRESH,
                              file=str(ckpt)) from None
    else:
        st = DriverState(scene_hash=scene.hash, method=engine.method,
                         resolution=scene.resolution.cells_across_t0, t_sample=engine.t,
                         every=sampling_interval(duration / n_rows, engine.dt))
    wall_before = st.wall
    folder = (RunFolder(out).start(scene, engine.method, extra_columns=engine.EXTRA_COLUMNS,
                                   resume_time=engine.t if saved is not None else None)
              if root else Elsewhere())
    if comm is not None:
        comm.barrier()  # the folder exists before any rank writes its checkpoint
    bar = Progress(duration, label=f"{scene.name} {engine.method}", enabled=progress and root,
                   t_start=engine.t, steps_start=engine.steps)
    status, error, note, stopped = "complete", None, "", False
    stop = StopAtSteady(scene)
    if saved is not None:
        stop.prime(read_history(out / "history.csv"))
    try:
        if saved is None:
            first = load_vector(engine.loads())
            note = _note(_row(folder, engine, first))
            stop.add(engine.t, first[0], first[1])
            engine.write_frame(folder)
            st.frame = 1
        while engine.t < duration * _END:
            flag = engine.step()
            if flag is not None:
                status = flag
                break
            row_due = engine.t >= duration * (st.row + 1) / n_rows * _DUE
            if row_due or engine.steps % st.every == 0:
                st.sample(engine.t, engine.loads())
            if row_due:
                engine.check()
                mean = st.take_mean()
                note = _note(_row(folder, engine, mean))
                st.row += 1
                if stop.add(engine.t, mean[0], mean[1]):
                    stopped = True
                    break
            if engine.t >= duration * st.frame / n_frames * _DUE:
                engine.write_frame(folder)
                st.frame += 1
                st.wall = wall_before + time.perf_counter() - wall0
                write_checkpoint(ckpt, engine, st)
            bar.update(engine.t, engine.steps, note)
            if max_steps is not None and engine.steps >= max_steps:
                bar.close("stopped")
                return None
    except FloatingPointError as exc:
        status, error = "failed", str(exc)
    finally:
        folder.close()
    bar.close("stopped at steady" if stopped else status)
    if status == "distorted" or stopped:
        engine.write_frame(folder)
    wall = wall_before + time.perf_counter() - wall0
    fields = engine.summary_fields(wall)  # every rank (MPI: it gathers)
    if not root:
        return comm.bcast(None, root=0)
    hist = read_history(out / "history.csv")
    summary = {
        "status": status, "method": engine.method, "scene": scene.name,
        "separation": scene.separation_for(engine.method).describe(), "scene_hash": scene.hash,
        "steps": engine.steps, "time": engine.t,
        "wall_time_s": wall, "peak_rss_mb": peak_rss_mb(),
        "steady": steady_forces(hist) if status != "failed" else None,
        "energy": engine.energies(),
        "max_balance_error": float(np.max(np.abs(hist["balance_error"][1:])))
        if len(hist["time"]) > 1 else 0.0,
        "versions": {**versions(), **fields.pop("versions", {})},
    }
    summary.update(fields)
    summary.update(stop.summary(stopped, engine.t))
    if summary["steady"] is None:
        summary["steady_reason"], summary["last_window"] = no_steady_reason(hist)
        if status == "failed":  # forces up to a blow-up are not a steady state
            summary["steady_reason"] = (f"the run failed ({error}); its forces before the "
                                        "failure are not a steady state")
        if summary["last_window"] is None:
            summary["last_window_reason"] = summary["steady_reason"]
    summary["work_shares"] = work_shares(summary["energy"], summary.get("dissipation"))
    if error:
        summary["error"] = error
    summary = folder.finish(explain(summary))
    return comm.bcast(summary, root=0) if comm is not None else summary



def work_shares(energy: dict, dissipation: dict | None = None) -> dict:
    """Each energy term (and each numerical dissipation of ``dissipation``, J/m by name) as a
    share of the external work: where the input work went (e.g. plastic 0.6, friction 0.3,
    viscous 0.05). Empty without external work."""
    ext = float(energy.get("external_work", 0.0))
    if not ext:
        return {}
    out = {k: float(v) / ext for k, v in energy.items()
           if k not in ("external_work", "balance_error") and v is not None}
    for k, v in (dissipation or {}).items():
        out[f"dissipation.{k}"] = float(v) / ext
    return out
