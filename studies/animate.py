"""Movies of chip formation: several runs side by side on one time axis, forces underneath.

``cutbench animate RUN [RUN ...]`` (and :func:`animate`) writes an MP4 (H.264 through
imageio-ffmpeg) or a GIF. Each movie frame shows every run at the same simulated time, coloured
by one field (ε̄p by default) on one colour scale with its colour bar, and under the runs one
panel of the force histories of all of them (Fc solid, Ft dashed, N/mm against tool travel / t0)
with a marker at the time shown.

The time axis (:func:`schedule`): the movie's times are the frame times of the run whose frames
are closest together, continued by the later frames of the other runs until the longest run
ends. At movie time T
each run shows its nearest earlier frame — the last one written at or before T. The engines
write a frame at the first step past each nominal time (``cutting.driver``), so two runs'
frames of one nominal time differ by up to a time step; a frame up to :data:`TOL` of a movie
interval after T counts as at T. A run that ended earlier (distorted, or shorter) holds its
last frame, and its title says so.

Frames are drawn by :func:`studies.frames.draw` (matplotlib) or, with ``renderer="pyvista"``,
rendered off-screen by VTK (:mod:`studies.render_pv`) into the same axes.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cutting.errors import SceneError

#: a frame this fraction of a movie interval after the movie time still counts as at it
TOL = 0.05
SUFFIXES = (".mp4", ".gif")
RENDERERS = ("matplotlib", "pyvista")
#: colour of each run in the force panel (and the frame of its panel), in order
RUN_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")


@dataclass
class Run:
    """One run folder, read for a movie."""

    folder: Path
    scene: object  # cutting.Scene
    frames: list[tuple[float, Path]]
    history: dict
    summary: dict | None  # None while the run is unfinished
    label: str

    @property
    def times(self) -> np.ndarray:
        return np.array([t for t, _ in self.frames])


def run_label(scene, summary: dict | None, method: str) -> str:
    """``scene · SPH · cut_line (band 1 spacing)``; FE names its element death, FE-remesh (the
    ``remeshing`` effect) is labelled so."""
    if method == "fem" and "remeshing" in scene.effects_for("fem"):
        return f"{scene.name} · FE-remesh · {scene.separation_for('fem').describe()}"
    if method == "fem":
        death = scene.effects_for("fem").get("element_deletion")
        crit = {"eqps": "ε̄p", "tearing": "T"}.get(death.get("criterion"), "") if death else ""
        sep = (f"death at {crit} {death['critical']:g}" if death
               and death.get("critical") is not None else "no element death")
        sep += f", {scene.separation_for('fem').describe()}"
    else:
        sep = scene.separation_for("sph").describe()
    return f"{scene.name} · {method.upper().replace('FEM', 'FE')} · {sep}"


def load_run(folder, label: str | None = None) -> Run:
    """Read the run folder ``folder``; bad input is one :class:`SceneError` naming the file."""
    from cutting import scene as sc
    from studies.frames import run_files

    folder = Path(folder)
    if not (folder / "scene.toml").is_file():
        raise SceneError("not a run folder (no scene.toml)", file=str(folder))
    scene = sc.load(folder / "scene.toml")
    frames, hist, summ = run_files(folder)
    if not frames:
        raise SceneError("the run has no frames (frames.pvd missing or empty)", file=str(folder))
    method = (summ or {}).get("method")
    if method is None:  # an unfinished run: FE frames are meshes, SPH frames particles
        method = "sph" if _read(*frames[0]).triangles is None else "fem"
    return Run(folder, scene, frames, hist, summ, label or run_label(scene, summ, method))


def _read(t: float, path: Path):
    """One frame (studies.frames.read_frame); a file that cannot be read is a SceneError."""
    from studies.frames import read_frame

    try:
        return read_frame(t, path)
    except FileNotFoundError:
        raise SceneError("missing (listed in frames.pvd)", file=str(path)) from None
    except (ValueError, KeyError, IndexError, UnicodeDecodeError, OSError) as exc:
        raise SceneError(f"cannot be read as a VTK frame ({type(exc).__name__})",
                         file=str(path)) from None


def schedule(times: list[np.ndarray], tol: float = TOL) -> tuple[np.ndarray, np.ndarray]:
    """(T, pick): the movie times T (k,) and, for each movie time and run, the index of the
    run's frame shown, pick (k, runs) — the last frame written at or before T + tol·ΔT.

    ``times`` are the frame times of each run, increasing. The runs are taken from the one whose
    frames are closest together (smallest median interval ΔT) to the coarsest: T is the first
    run's frame times, then the frame times of each next run that come later than
    T[-1] + tol·ΔT — so every movie time is a frame time of some run, and the movie goes on
    until the last frame of every run is shown.
    """
    times = [np.asarray(t, float) for t in times]
    gap = [float(np.median(np.diff(t))) if len(t) > 1 else np.inf for t in times]
    dT = min(gap)
    if not np.isfinite(dT) or dT <= 0:
        return np.zeros(1), np.zeros((1, len(times)), int)
    T = np.array([], float)
    for j in np.argsort(gap, kind="stable"):
        later = times[j] if not len(T) else times[j][times[j] > T[-1] + tol * dT]
        T = np.concatenate([T, later])
    pick = np.stack([np.clip(np.searchsorted(t, T + tol * dT, side="right") - 1, 0, None)
                     for t in times], axis=1)
    return T, pick


@dataclass
class Movie:
    """What :func:`animate` wrote."""

    path: Path
    n_frames: int
    size: tuple[int, int]  # (width, height) in pixels
    times: np.ndarray  # movie times [s]
    shown: np.ndarray  # (n_frames, runs): simulated time of the frame each run shows [s]
    seconds: float  # wall time of writing it
    note: str = ""  # e.g. the GIF fallback


def check_out(out) -> Path:
    """The movie path: ``.mp4`` or ``.gif`` in an existing writable folder (else SceneError)."""
    out = Path(out)
    if out.suffix.lower() not in SUFFIXES:
        raise SceneError(f"movie must end in {' or '.join(SUFFIXES)}, not {out.suffix or '(none)'!r}",
                         key="--out", file=str(out))
    parent = out.parent if str(out.parent) else Path(".")
    if out.is_dir() or not parent.is_dir() or not os.access(parent, os.W_OK):
        raise SceneError("cannot write the movie there (no such folder, or not writable)",
                         key="--out", file=str(out))
    return out


def ffmpeg_available() -> bool:
    try:
        import imageio_ffmpeg

        imageio_ffmpeg.get_ffmpeg_exe()
        return True
    except (ImportError, RuntimeError):
        return False


def _writer(path: Path, fps: float):
    import imageio.v2 as iio

    if path.suffix.lower() == ".mp4":
        return iio.get_writer(path, format="FFMPEG", fps=fps, codec="libx264", quality=5,
                              macro_block_size=16, pixelformat="yuv420p")
    return iio.get_writer(path, format="GIF", mode="I", duration=1000.0 / fps, loop=0)


def animate(folders, out, *, field: str = "eqps", fps: float = 6.0, vmax: float | None = None,
            labels=None, renderer: str = "matplotlib", width_px: int = 420) -> Movie:
    """Write the movie of the runs ``folders`` to ``out`` (see the module docstring).

    ``labels``: one title line per run (default :func:`run_label`); ``vmax``: top of the colour
    scale (default the largest 99th percentile of the field over the runs' last frames);
    ``width_px``: width of one run's panel. The movie is written to a temporary file beside
    ``out`` and renamed, so a failed write leaves no half movie (and an older one in place).
    """
    from studies.animate_fig import MovieFigure

    t_start = time.perf_counter()
    if not folders:
        raise SceneError("give at least one run folder", file="animate")
    if renderer not in RENDERERS:
        raise SceneError(f"unknown renderer (renderers: {', '.join(RENDERERS)})",
                         key="--renderer", file="animate")
    if not fps > 0:
        raise SceneError("frames per second must be > 0", key="--fps", file="animate")
    out = check_out(out)
    note = ""
    if out.suffix.lower() == ".mp4" and not ffmpeg_available():
        out = out.with_suffix(".gif")
        note = f"no ffmpeg (imageio-ffmpeg): wrote a GIF instead, {out}"
    labels = list(labels) if labels is not None else [None] * len(folders)
    runs = [load_run(f, lab) for f, lab in zip(folders, labels, strict=True)]
    T, pick = schedule([r.times for r in runs])
    dT = float(np.median(np.diff(T))) if len(T) > 1 else None
    mf = MovieFigure(runs, field, vmax=vmax, renderer=renderer, width_px=width_px, dT=dT)
    # beside the movie (same file system, for the rename), created by the writer so that it
    # gets the user's usual permissions (mkstemp would make it private)
    tmp = str(out.parent / f".{out.stem}.{os.getpid()}.part{out.suffix}")
    try:
        with _writer(Path(tmp), fps) as w:
            for k, Tk in enumerate(T):
                w.append_data(mf.render(Tk, pick[k]))
        os.replace(tmp, out)
    except (OSError, RuntimeError) as exc:  # full disk, or ffmpeg stopping (imageio-ffmpeg)
        msg = getattr(exc, "strerror", None) or str(exc).strip().splitlines()[-1:] or [""]
        raise SceneError(f"cannot write the movie ({msg if isinstance(msg, str) else msg[0]})",
                         key="--out", file=str(out)) from None
    finally:
        mf.close()
        if os.path.exists(tmp):
            os.unlink(tmp)
    shown = np.array([[runs[j].times[pick[k, j]] for j in range(len(runs))]
                      for k in range(len(T))])
    return Movie(out, len(T), mf.size, T, shown, time.perf_counter() - t_start, note)


def cmd_animate(args) -> int:
    """The ``cutbench animate`` command (its parser is in :mod:`studies.cli`)."""
    runs = args.run
    out = args.out or (str(Path(runs[0]) / "movie.mp4") if len(runs) == 1 else "movie.mp4")
    mv = animate(runs, out, field=args.field, fps=args.fps, vmax=args.vmax,
                 renderer=args.renderer)
    if mv.note:
        print(f"cutbench: {mv.note}")
    print(f"{mv.path}  ({mv.n_frames} frames, {mv.size[0]}×{mv.size[1]} px, "
          f"t = 0–{mv.times[-1] * 1e6:.1f} µs, written in {mv.seconds:.1f} s)")
    return 0


def add_parser(sub) -> None:
    """The ``animate`` subcommand on the CLI's subparsers ``sub``."""
    q = sub.add_parser("animate", help="MP4/GIF of chip formation: runs side by side, forces below")
    q.add_argument("run", nargs="+", help="result folders of `cutbench run` (shown side by side)")
    q.add_argument("--out", metavar="FILE.mp4|.gif",
                   help="movie path (default RUN/movie.mp4 for one run, ./movie.mp4 for several); "
                        "a GIF when it ends in .gif or when ffmpeg is absent")
    q.add_argument("--field", default="eqps", help="frame field to colour by (default eqps)")
    q.add_argument("--fps", type=float, default=6.0, help="movie frames per second (default 6)")
    q.add_argument("--vmax", type=float, help="top of the common colour scale (default: the "
                                              "largest 99th percentile over the last frames)")
    q.add_argument("--renderer", choices=RENDERERS, default="matplotlib",
                   help="draw the frames with matplotlib (default) or render them off-screen "
                        "with pyvista/VTK")
    q.set_defaults(fn=cmd_animate)
