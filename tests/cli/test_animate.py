"""`cutbench animate`: movies of two short real runs on one time axis, and its bad input.

The runs are made once for the module, as a user makes them: the baseline scene at 4 cells
across t0 with the travel cut to 2 t0 (a chip has formed by then), SPH writing 6 frames after
the first and FE 4, so the two runs' frames are not at the same times and the movie's common
time axis has work to do.
"""

import shutil
import subprocess
import sys
from pathlib import Path

import imageio.v2 as iio
import numpy as np
import pytest

from studies import animate as an
from studies.frames import frame_files, read_frame

pytestmark = pytest.mark.fem

CUTBENCH = Path(sys.executable).with_name("cutbench")  # the console script of this venv
TRAVEL = "process.travel=0.02 in"


def cutbench(*args):
    cmd = [str(CUTBENCH)] if CUTBENCH.exists() else [sys.executable, "-m", "studies.cli"]
    return subprocess.run([*cmd, *args], capture_output=True, text=True)


def _read_movie(path) -> list[np.ndarray]:
    """Every frame of a movie file, read back with imageio (its ffmpeg reader reports an
    infinite length, so iterate rather than list())."""
    with iio.get_reader(path) as r:
        return [f for f in r]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("animate")
    out = {}
    for method, frames in (("sph", 6), ("fem", 4)):
        out[method] = root / method
        r = cutbench("run", "baseline", "--method", method, "--resolution", "4", "--quiet",
                     "--out", str(out[method]), "--set", TRAVEL, "--set", f"outputs.frames={frames}")
        assert r.returncode == 0, r.stderr
    return out


@pytest.fixture(scope="module")
def movie(runs, tmp_path_factory):
    """The two runs' movie (MP4, matplotlib renderer, 5 fps)."""
    return an.animate([runs["sph"], runs["fem"]], tmp_path_factory.mktemp("movie") / "two.mp4",
                      fps=5)


def test_schedule_nearest_earlier_frame_on_one_axis():
    """Three runs' frame times: A every 1.0 (the finest, with a write lag of 1e-4 after each
    nominal time, as the driver writes at the first step past it), B every 2.0 with a lag of
    3e-4 (later than A's), C every 1.0 but ending at 3.0. The movie times are A's frames; at
    each, a run shows its last frame written at or before T + TOL·ΔT (ΔT = 1.0): B's frame of
    nominal time 2 counts at A's T = 2.0001 although written 2e-4 later; C holds its last."""
    a = np.arange(7) + np.r_[0, np.full(6, 1e-4)]
    b = np.arange(4) * 2.0 + np.r_[0, np.full(3, 3e-4)]
    c = np.arange(4.0)
    T, pick = an.schedule([a, b, c])
    assert np.array_equal(T, a)
    assert pick[:, 0].tolist() == list(range(7))
    assert pick[:, 1].tolist() == [0, 0, 1, 1, 2, 2, 3]
    assert pick[:, 2].tolist() == [0, 1, 2, 3, 3, 3, 3]


def test_schedule_continues_past_the_finest_run():
    """A (every 1.0) ends at 2.0 (distorted); B (every 2.0) runs to 6.0: past A's end the movie
    goes on at B's later frames 4.0 and 6.0 (every movie time is some run's frame time), A
    holding its last frame."""
    T, pick = an.schedule([np.arange(3.0), np.arange(4) * 2.0])
    assert np.array_equal(T, [0.0, 1.0, 2.0, 4.0, 6.0])
    assert pick[:, 0].tolist() == [0, 1, 2, 2, 2]
    assert pick[:, 1].tolist() == [0, 0, 1, 2, 3]


def test_movie_of_two_runs_frames_size_and_common_time(runs, movie):
    """The MP4 read back has one frame per movie time — the SPH run's 7 frame times, its
    frames being the closer ones — at the size reported; at every movie time each run shows its
    last frame at or before it (within the write-lag tolerance) and the next one is later; the
    picture changes as the chip forms."""
    mv, out = movie, movie.path
    sph_t = np.array([t for t, _ in frame_files(runs["sph"])])
    fem_t = np.array([t for t, _ in frame_files(runs["fem"])])
    assert (len(sph_t), len(fem_t)) == (7, 5)
    assert out.suffix == ".mp4" and mv.n_frames == 7
    assert np.array_equal(mv.times, sph_t)
    frames = _read_movie(out)
    assert len(frames) == 7
    assert all(f.shape == (mv.size[1], mv.size[0], 3) for f in frames)
    dT = np.median(np.diff(mv.times))
    for k, T in enumerate(mv.times):
        for j, t in enumerate((sph_t, fem_t)):
            i = int(np.flatnonzero(t == mv.shown[k, j])[0])
            assert t[i] <= T + an.TOL * dT
            assert i == len(t) - 1 or t[i + 1] > T + an.TOL * dT
    assert np.abs(frames[-1].astype(float) - frames[0]).mean() > 1.0


def test_gif_by_extension_and_when_ffmpeg_is_absent(runs, tmp_path, monkeypatch):
    """A .gif path gives a GIF at the frame rate asked (4 fps: 250 ms a frame); an .mp4 path
    without ffmpeg falls back to a GIF of the same stem, and says so."""
    mv = an.animate([runs["fem"]], tmp_path / "fe.gif", fps=4)
    r = iio.get_reader(mv.path)
    assert len(_read_movie(mv.path)) == mv.n_frames == 5
    assert r.get_meta_data()["duration"] == 250
    monkeypatch.setattr(an, "ffmpeg_available", lambda: False)
    mv = an.animate([runs["fem"]], tmp_path / "fe2.mp4")
    assert mv.path == tmp_path / "fe2.gif" and mv.path.exists() and "GIF" in mv.note
    assert not (tmp_path / "fe2.mp4").exists()


def test_pyvista_renderer_same_frames_and_size(runs, movie, tmp_path):
    """The off-screen VTK renderer gives a movie of the same frames and size."""
    b = an.animate([runs["sph"], runs["fem"]], tmp_path / "pv.mp4", renderer="pyvista")
    assert (b.n_frames, b.size) == (movie.n_frames, movie.size)
    assert len(_read_movie(b.path)) == b.n_frames


def _window(scene, w):
    """The zoom window (x0, x1, y0, y1) [mm] of studies.frames.draw and a pixel mapper."""
    t0 = scene.t0 * 1e3
    x0, x1, y0, y1 = -5 * t0, 3 * t0, -3 * t0, 6 * t0
    h = int(round(w * (y1 - y0) / (x1 - x0)))
    return (x0, x1, y0, y1), lambda x, y: (((y1 - y) / (y1 - y0) * h).astype(int),
                                           ((x - x0) / (x1 - x0) * w).astype(int))


def test_pyvista_panel_cells_show_their_value_where_they_are(runs):
    """FE frame rendered by PanelRenderer at 800 px: at the centroid pixel of every live
    workpiece cell inside the window whose inscribed circle is over 4 px across, the colour is
    viridis(ε̄p / vmax) to 2/255 — the camera shows exactly the zoom window, the cells are
    flat-shaded with their own value. SPH frame: every workpiece particle inside the window
    covers its centre pixel (not the white background)."""
    import matplotlib

    from cutting import scene as sc
    from studies.render_pv import PanelRenderer

    vmax = 0.6
    r = PanelRenderer(vmin=0.0, vmax=vmax)
    cm = matplotlib.colormaps["viridis"]
    try:
        s = sc.load(runs["fem"] / "scene.toml")
        fr = read_frame(*frame_files(runs["fem"])[-1])
        img = r.image(fr, s, width_px=800).astype(int)
        (x0, x1, y0, y1), pix = _window(s, img.shape[1])
        assert img.shape[0] == int(round(800 * (y1 - y0) / (x1 - x0)))
        p = fr.points * 1e3
        a, b, c = (p[fr.triangles[:, k]] for k in range(3))
        area = 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
                            - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
        per = sum(np.linalg.norm(u - v, axis=1) for u, v in ((b, a), (c, b), (a, c)))
        cen = (a + b + c) / 3
        wp = (fr.cell_data["alive"] > 0.5) & (fr.cell_data["body"] == 0)
        inside = (cen[:, 0] > x0) & (cen[:, 0] < x1) & (cen[:, 1] > y0) & (cen[:, 1] < y1)
        sel = np.flatnonzero(wp & inside & (2 * area / per * 800 / (x1 - x0) > 4))
        assert len(sel) > 100 and fr.cell_data["eqps"][sel].max() > 0.2
        rows, cols = pix(cen[sel, 0], cen[sel, 1])
        want = np.array(cm(np.minimum(fr.cell_data["eqps"][sel] / vmax, 1.0)))[:, :3] * 255
        assert np.abs(img[rows, cols] - want).max() <= 2.0

        s = sc.load(runs["sph"] / "scene.toml")
        fr = read_frame(*frame_files(runs["sph"])[-1])
        img = r.image(fr, s, width_px=800, key=1).astype(int)
        (x0, x1, y0, y1), pix = _window(s, img.shape[1])
        q = fr.points[fr.point_data["body"] == 0] * 1e3
        q = q[(q[:, 0] > x0) & (q[:, 0] < x1) & (q[:, 1] > y0) & (q[:, 1] < y1)]
        rows, cols = pix(q[:, 0], q[:, 1])
        assert len(q) > 100 and (img[rows, cols].min(axis=1) < 250).all()
    finally:
        r.close()


def test_pyvista_pvd_reader_reads_our_series_as_we_do(runs):
    """VTK's own PVD reader (pyvista.PVDReader) sees the same frame times as frame_files and,
    frame by frame, the same point and cell arrays as read_frame (meshio)."""
    import pyvista as pv

    for run in runs.values():
        ours = frame_files(run)
        reader = pv.PVDReader(str(run / "frames.pvd"))
        assert np.allclose(reader.time_values, [t for t, _ in ours], rtol=1e-12, atol=0)
        for k, (t, path) in enumerate(ours):
            reader.set_active_time_point(k)
            block = reader.read()[0]
            fr = read_frame(t, path)
            assert np.array_equal(np.asarray(block.points)[:, :2], fr.points)
            for name, v in fr.point_data.items():
                assert np.array_equal(np.asarray(block.point_data[name]), v), name
            for name, v in fr.cell_data.items():
                assert np.array_equal(np.asarray(block.cell_data[name]), v), name


def test_animate_through_the_console_script(runs, tmp_path):
    out = tmp_path / "cli.gif"
    r = cutbench("animate", str(runs["sph"]), str(runs["fem"]), "--out", str(out), "--fps", "5")
    assert r.returncode == 0, r.stderr
    assert out.exists() and "7 frames" in r.stdout


def _broken_copies(runs, tmp_path):
    """Run folders a user may hand over by mistake: (name, folder, text the message names)."""
    empty = tmp_path / "empty"
    empty.mkdir()
    noframes = tmp_path / "noframes"
    shutil.copytree(runs["sph"], noframes)
    (noframes / "frames.pvd").unlink()
    badvtu = tmp_path / "badvtu"
    shutil.copytree(runs["fem"], badvtu)
    last = frame_files(badvtu)[-1][1]
    last.write_bytes(b"\x00\xffnot a vtu" * 10)
    return [("not a run folder", empty, "scene.toml"),
            ("no frames", noframes, "frames"),
            ("unreadable frame", badvtu, last.name)]


@pytest.mark.parametrize("case", range(3))
def test_bad_run_folder_exit_2_one_line(runs, tmp_path, case):
    """A folder that is not a run, a run without frames, a frame that is not VTK: one line
    naming the file, exit 2, no traceback; an existing movie at --out is left as it was."""
    name, folder, named = _broken_copies(runs, tmp_path)[case]
    out = tmp_path / "keep.mp4"
    out.write_bytes(b"an older movie")
    r = cutbench("animate", str(runs["sph"]), str(folder), "--out", str(out))
    assert r.returncode == 2, (name, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert named in lines[0] and str(folder) in lines[0], lines[0]
    assert out.read_bytes() == b"an older movie"


def test_plot_of_a_run_with_a_corrupt_frame_exit_2(runs, tmp_path):
    """`cutbench plot` of a run whose last VTU is garbage: one line, exit 2 (meshio.read would
    have ended the process with status 1; frames.read_frame turns it into an error)."""
    _, folder, _ = _broken_copies(runs, tmp_path)[2]
    r = cutbench("plot", str(folder), "--out", str(tmp_path / "p.png"))
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


@pytest.mark.parametrize("args, named", [
    (["--field", "nope"], "--field"),
    (["--field", "stress"], "--field"),
    (["--out", "/nonexistent-folder/m.mp4"], "--out"),
    (["--out", "movie.avi"], "--out"),
    (["--fps", "0"], "--fps"),
])
def test_bad_options_exit_2_one_line(runs, tmp_path, args, named):
    """Unknown or vector field, an --out that cannot be written or is no movie format, a
    frame rate ≤ 0: one line naming the option, exit 2, no traceback."""
    if "--out" not in args:
        args = [*args, "--out", str(tmp_path / "m.mp4")]
    r = cutbench("animate", str(runs["sph"]), *args)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and named in lines[0] and "Traceback" not in r.stderr, r.stderr


class _Case:
    """What fig2's movie helper reads of a study case: its folder and label."""

    def __init__(self, folder, label):
        self._folder, self.label = folder, label

    def folder(self, root):
        return self._folder


def test_fig2_report_links_its_movie_and_survives_a_bad_case(runs, tmp_path):
    """fig2's report gets fig2_movie.mp4 of its cases, linked from the README text; a case
    folder that cannot be animated gives one 'No movie' line and the report goes on."""
    from studies.base import Report
    from studies.fig2 import _movie

    rep = Report(tmp_path / "fig2", "t")
    _movie(rep, [_Case(runs["fem"], "FE erosion"), _Case(runs["sph"], "SPH cut_line")], None)
    text = "\n".join(rep.lines)
    assert "[fig2_movie.mp4](fig2_movie.mp4)" in text and "7 frames" in text
    assert len(_read_movie(rep.folder / "fig2_movie.mp4")) == 7
    empty = tmp_path / "empty"
    empty.mkdir()
    rep2 = Report(tmp_path / "fig2b", "t")
    _movie(rep2, [_Case(empty, "broken")], None)
    assert any(line.startswith("No movie:") and str(empty) in line for line in rep2.lines)
    assert not (rep2.folder / "fig2_movie.mp4").exists()


def test_writer_failing_mid_movie_keeps_the_older_movie(runs, tmp_path, monkeypatch):
    """ffmpeg stopping (RuntimeError from imageio-ffmpeg) or a full disk (OSError) while frames
    are written: one --out SceneError, the older movie at --out untouched, no part file left."""
    from cutting.errors import SceneError

    class Broken:
        def __init__(self, exc):
            self.exc = exc

        def __enter__(self):
            return self

        def __exit__(self, *a):
            return False

        def append_data(self, img):
            raise self.exc

    out = tmp_path / "keep.mp4"
    for exc in (RuntimeError("ffmpeg stopped\nbroken pipe"), OSError(28, "No space left")):
        out.write_bytes(b"an older movie")
        monkeypatch.setattr(an, "_writer", lambda path, fps, exc=exc: Broken(exc))
        with pytest.raises(SceneError) as err:
            an.animate([runs["sph"]], out)
        assert err.value.key == "--out" and str(out) in str(err.value)
        assert out.read_bytes() == b"an older movie"
        assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.mp4"]
