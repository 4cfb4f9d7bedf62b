r"""Stop at steady on a real SPH cutting run (:mod:`cutting.stop` through the run driver).

``baseline-rigid`` (+30° rake, t0 = 0.01 in, rigid tool, μ = 0.5) at 3 particles across t0,
mass scaling ×25 (the quick studies' setting), travel 6 t0, 400 history rows. The chip-formed
travel is x_chip = 3.5 t0 / r_Merchant = 3.5 / 0.7601 = 4.605 t0. Run once with
``stop_at_steady`` and once without. Measured: the stopped run ends at the first row past
x_chip (4.605 t0: 23 % of the travel saved), Fc 98.5 ± 1.9 kN/m against 97.2 ± 2.1 kN/m over
the whole travel (0.7 standard errors apart). Asserted: it stops no earlier than x_chip and
before the end; ``travel_saved`` is the travel it did not run; its history is the first rows
of the full run's, bit for bit (the rule only ends the run; the steps are the same); its steady
Fc lies within two combined standard errors √(se_stop² + se_full²) of the full run's.
The separation model is set to ``cut_line``, the model this run was measured with: with the
built-in ``crack`` this run does not stop within its 6 t0 (the rule is never met; at 4 across
the crack force still rises at 5 t0, ``tests/regression``). Particle shifting is off, as in
the measured run (the baseline has it since notes/issue10_artificial_stress.md; the test is of
the stop rule).
"""

import numpy as np
import pytest

from cutting import results
from cutting import scene as sc
from cutting.stop import chip_formed_travel


def _scene(on: bool):
    return sc.load("baseline-rigid", ["resolution.cells_across_t0=3",
                                      "effects.mass_scaling={factor = 25}", "outputs.frames=4",
                                      'separation.model="cut_line"',
                                      "sph.effects.particle_shifting=false",
                                      f"outputs.stop_at_steady={'true' if on else 'false'}"])


def test_sph_run_stops_at_steady_and_reports_the_travel_saved(tmp_path):
    from sph.run import run

    on, off = _scene(True), _scene(False)
    s = run(on, tmp_path / "on", progress=False)
    full = run(off, tmp_path / "off", progress=False)
    travel = on.process.travel
    assert s["status"] == "complete" and s["stopped_at_steady"]
    assert chip_formed_travel(on) <= s["travel_done"] < travel
    assert s["travel_saved"] == pytest.approx(travel - s["travel_done"], rel=1e-12)
    assert s["travel_saved_fraction"] > 0.1
    assert not full["stopped_at_steady"] and full["travel_saved"] == 0.0
    h = results.read_history(tmp_path / "on" / "history.csv")
    hf = results.read_history(tmp_path / "off" / "history.csv")
    n = len(h["time"])
    assert n < len(hf["time"])
    for k in ("time", "Fc", "Ft", "M"):
        np.testing.assert_array_equal(h[k], hf[k][:n])
    a, b = s["steady"], full["steady"]
    assert abs(a["Fc"] - b["Fc"]) <= 2 * np.hypot(a["Fc_se"], b["Fc_se"])
    assert a["Fc_se"] <= on.outputs.steady_tolerance * abs(a["Fc"])
