"""A stand-in engine for the force_model study: manufactured steady forces of the linear
edge-force model, exact in t0 and linear in the rake α [deg]:

    Fc = (1.0e9 − 1.0e7 α) t0 + 2.0e3,   Ft = (4.0e8 − 1.0e7 α) t0 + 1.0e3   [N/m],

standard errors 1 % of each force; at α = −30° no steady window (the build-up of the real
runs), with a reason and a last-window mean."""

import math
from pathlib import Path

from cutting import results
from tests.studies.fake_engine import _folder


def coefficients(rake_deg):
    return {"Ktc": 1.0e9 - 1.0e7 * rake_deg, "Kte": 2.0e3, "Kfc": 4.0e8 - 1.0e7 * rake_deg,
            "Kfe": 1.0e3}


def run(scene, method, out, *, resume=False, progress=False):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    _folder(out, scene, method)  # the files of a finished run folder
    rake = round(math.degrees(scene.tool.rake), 9)
    c = coefficients(rake)
    t0 = scene.t0
    fc, ft = c["Ktc"] * t0 + c["Kte"], c["Kfc"] * t0 + c["Kfe"]
    summary = dict(status="complete", method=method, scene=scene.name, scene_hash=scene.hash,
                   steps=10, wall_time_s=0.1, n_particles=1, energy={"balance_error": 0.0},
                   mass_lost_fraction=0.0, versions=results.versions(), peak_rss_mb=1.0,
                   git_commit="test")
    if rake == -30:
        summary.update(steady=None, steady_reason="Fc drifts: manufactured build-up",
                       last_window={"Fc": 1.2 * fc, "Ft": 1.2 * ft, "steady": False,
                                    "Fc_drift_percent": 12.0})
    else:
        summary["steady"] = {"Fc": fc, "Fc_se": 0.01 * fc, "Ft": ft, "Ft_se": 0.01 * abs(ft)}
    results.write_json_atomic(out / "summary.json", summary)
    return summary
