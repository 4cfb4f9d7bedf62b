r"""Stop at steady on a real FE cutting run: the rule lives in the shared driver, so the FE
adapter stops exactly as SPH does.

``fig2-death-low`` (+30° rake, t0 = 0.01 in, element death at ε̄p = 0.5) at 4 elements across
t0, mass scaling ×25, travel 6 t0, 400 rows, ``steady_tolerance = 0.1``: at this coarse mesh
the window's batch-means standard error of Fc is 3–5 % (measured 4.0 % over the whole travel),
above the 2 % default, so the test asks for 10 % to reach the stop at all (the option, not a
test tolerance: what is asserted is where and how the run stops). Measured: stops at 4.605 t0
(x_chip = 3.5 t0 / 0.7601), Fc 75.0 ± 2.4 kN/m. Asserted: stopped no earlier than x_chip and
before the end, ``travel_saved`` the rest of the travel, the last frame at the stop time.
"""

import pytest

from cutting import results
from cutting import scene as sc
from cutting.stop import chip_formed_travel

pytestmark = pytest.mark.fem


def test_fem_run_stops_at_steady(tmp_path):
    from fem.run import run

    scene = sc.load("fig2-death-low", ["resolution.cells_across_t0=4",
                                       "effects.mass_scaling={factor = 25}", "outputs.frames=4",
                                       "outputs.stop_at_steady=true",
                                       "outputs.steady_tolerance=0.1"])
    s = run(scene, tmp_path, progress=False)
    assert s["status"] == "complete" and s["stopped_at_steady"]
    assert chip_formed_travel(scene) <= s["travel_done"] < scene.process.travel
    assert s["travel_saved"] == pytest.approx(scene.process.travel - s["travel_done"], rel=1e-12)
    assert s["steady"]["Fc_se"] <= 0.1 * abs(s["steady"]["Fc"])
    frames = results.RunFolder(tmp_path)._read_pvd()
    assert frames[-1][0] == pytest.approx(s["time"], rel=1e-12)
