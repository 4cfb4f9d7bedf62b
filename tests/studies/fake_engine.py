"""A stand-in engine for runner tests: ``outputs.frames`` steps of ``STEP_S`` seconds each,
a checkpoint after every step, a line in ``calls.log`` per call, a valid summary at the end; a
checkpoint that does not read is refused with :class:`cutting.driver.ResumeError`, as the
real driver refuses one."""

import json
import os
import time
from pathlib import Path

from cutting import results
from cutting.driver import ResumeError

STEP_S = 0.05


def _folder(out, scene, method):
    """The files every finished run folder has (:data:`cutting.integrity.FINISHED_FILES`):
    scene.toml, a history with its t = 0 row, an empty frame series."""
    folder = results.RunFolder(out).start(scene, method)
    folder.history_row({"time": 0.0})
    folder.close()


def run(scene, method, out, *, resume=False, progress=False):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ck = out / "checkpoint.json"
    try:
        start = json.loads(ck.read_text())["step"] if (resume and ck.exists()) else 0
    except (UnicodeDecodeError, ValueError, KeyError):  # as the driver refuses a damaged one
        raise ResumeError("the checkpoint does not read", file=str(ck)) from None
    with open(out / "calls.log", "a") as f:
        f.write(f"start resume={resume} from={start}\n")
    (out / "pid").write_text(str(os.getpid()))  # the process running it (worker-kill tests)
    n = scene.outputs.frames
    _folder(out, scene, method)
    for k in range(start, n):
        time.sleep(STEP_S)
        results.write_json_atomic(ck, {"step": k + 1})
    summary = dict(status="complete", method=method, scene=scene.name, scene_hash=scene.hash,
                   steps=n, wall_time_s=n * STEP_S, n_particles=1, steady=None,
                   energy={"balance_error": 0.0}, mass_lost_fraction=0.0,
                   versions=results.versions(), peak_rss_mb=1.0, git_commit="test")
    results.write_json_atomic(out / "summary.json", summary)
    return summary


def run_remesh_distorted(scene, method, out, *, resume=False, progress=False):
    """:func:`run_converging` with the FE-remesh run at 9 cells across t0 ``distorted``."""
    return run_converging(scene, method, out, resume=resume, progress=progress, distorted_at=9)


def run_converging(scene, method, out, *, resume=False, progress=False, distorted_at=None):
    """Manufactured steady forces ``F(N) = F∞ + C N^-p`` (N cells across t0, p = 1.5 for SPH,
    2 for FE, 1 for FE-remesh — FE with the ``remeshing`` effect, which also gets a
    ``remeshing`` summary entry of N remeshes), wall time ∝ N³; counts its calls in
    ``calls.log``. An FE-remesh run at ``distorted_at`` cells across t0 ends ``distorted`` at
    half its travel (its steady value still written, as a real one may be: it must not be
    fitted)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "calls.log", "a") as f:
        f.write("run\n")
    _folder(out, scene, method)
    n = scene.resolution.cells_across_t0
    remesh = method == "fem" and "remeshing" in scene.effects_for("fem")
    p = 1.5 if method == "sph" else 1.0 if remesh else 2.0
    fc = 100e3 + 80e3 * n**-p
    steady = {"Fc": fc, "Ft": 0.3 * fc, "M": 0.01 * fc * 1e-3, "Fc_spread": 1.0,
              "Ft_spread": 1.0, "M_spread": 0.0, "Fc_se": 200.0 * n**-1.5, "Ft_se": 0.0,
              "M_se": None}
    eff = scene.effects_for(method)
    summary = dict(status="complete", method=method, scene=scene.name, scene_hash=scene.hash,
                   steps=100 * n, wall_time_s=1e-3 * n**3 * (1 + 0.1 * len(eff)),
                   n_particles=n * n, steady=steady, energy={"balance_error": 0.0},
                   mass_lost_fraction=0.0, versions=results.versions(), peak_rss_mb=50 + n,
                   git_commit="test")
    if remesh:
        summary["remeshing"] = {"remeshes": n, "wall_s": 0.01 * n, "gmsh_s": 0.005 * n,
                                "transfer_energy": -0.01, "transfer_energy_share": -1e-4,
                                "mass_change_max": 1e-4, "mass_change_sum": 1e-4,
                                "threshold": 0.2, "every": 0, "events": []}
        if n == distorted_at:
            summary.update(status="distorted", travel_done=0.5 * scene.process.travel,
                           distortion={"reason": "manufactured: remesh could not restore "
                                                 "the quality"})
    results.write_json_atomic(out / "summary.json", summary)
    return summary
