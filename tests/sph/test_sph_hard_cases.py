r"""Hard cases that must stay numerically stable (CI-sized: coarse resolution, mass scaling ×16).

Each case runs the built-in scene to its full tool travel through ``sph.run.run`` with all
stabilisation effects on (Monaghan viscosity, conservative smoothing, Monaghan artificial stress,
kernel correction) and with each one switched off in turn, and must end with

* status ``complete`` and no NaN or inf in positions, velocities or stresses;
* no particle faster than 5 × the cutting speed (the chip leaves at about V; a particle shot
  off by an instability moves far faster);
* |energy balance error| < 5 % of the external work, at the end and at every history sample
  after the first 10 % of the travel.

Cases: −45° rake (``rake-45``, elastic tool, report Fig. 4) at 2 particles across t0; +30° rake
with rounded edge (``rake30-round``, r = t0/4) at 4 across t0, the finest test resolution (one
particle spacing per edge radius); the elastic tool at the report's stiffness (``baseline``:
tool E = 30e6 psi vs Al 68.9 GPa) at 2 across t0.
"""

import json

import numpy as np
import pytest

import cutting
from cutting.results import read_history
from sph.run import run

STAB = ("artificial_viscosity", "conservative_smoothing", "artificial_stress", "kernel_correction")
CASES = {"rake-45": 2, "rake30-round": 4, "baseline": 2}
SPEED_MULTIPLE = 5.0


def scene_for(name, off):
    sets = [f"resolution.cells_across_t0={CASES[name]}", "outputs.frames=2",
            "outputs.history_samples=50", "sph.effects.mass_scaling={factor = 16.0}",
            "sph.effects.artificial_stress=true", "sph.effects.kernel_correction=true"]
    if off:
        sets.append(f"sph.effects.{off}=false")
    return cutting.load(name, sets)


@pytest.mark.parametrize("off", (None, *STAB), ids=lambda o: f"without-{o}" if o else "all-on")
@pytest.mark.parametrize("name", list(CASES))
def test_hard_case_stays_stable(name, off, tmp_path):
    scene = scene_for(name, off)
    s = run(scene, tmp_path, progress=False)
    assert s["status"] == "complete", s.get("error")
    assert s["max_speed_over_V"] < SPEED_MULTIPLE
    assert abs(s["energy"]["balance_error"]) < 0.05, json.dumps(s["energy"])
    h = read_history(tmp_path / "history.csv")
    late = h["time"] > 0.1 * h["time"][-1]
    assert np.all(np.abs(h["balance_error"][late]) < 0.05)
    for k in ("Fc", "Ft", "M", "kinetic", "elastic", "plastic"):
        assert np.all(np.isfinite(h[k]))
    assert s["energy"]["plastic"] > 0.3 * s["energy"]["external_work"]  # it did cut
