r"""The two readings of the tool loads (clamp and contact) on short FE cutting runs.

Rigid tool (``baseline-rigid``, 4 cells across t0, travel 0.004 in, 40 rows): the clamp
reading is the contact reading — every history row equal, exactly.

Elastic tool (``fig2-death-low``, 4 cells across t0, travel 0.02 in, 40 rows): the tool's
nodes obey ``dP/dt = F_contact − F_clamp`` (lumped masses; the clamp nodes are at rest), so the
run's time means differ by ``P(T)/T``. Measured: ΔFc = −15 N/m vs P_x/T = 23 N/m, ΔFt = 579 N/m
vs P_y/T = 297 N/m on a mean Fc of 63.2 kN/m. The remainder is the driver's rectangle rule: the
loads are sampled every k ≈ 46 steps while the elastic tool rings (the two readings differ by up
to 16 kN/m at an instant), so the sampled impulse is off by a fraction of a percent. Test:
|Δ − P/T| ≤ 1 % of the mean Fc for Fc and Ft; M within 15 % (contact forces taken at the contact
points vs the tool's angular momentum; measured 7 %).
"""

import numpy as np
import pytest

import cutting
from cutting import driver
from cutting.results import read_history

pytestmark = pytest.mark.fem


def _run(name, travel, out):
    from fem.run import FEEngine

    scene = cutting.load(name, ["resolution.cells_across_t0=4", f"process.travel={travel}",
                                "outputs.frames=2", "outputs.history_samples=40"])
    keep = {}

    def make(s):
        keep["e"] = FEEngine(s)
        return keep["e"]

    summ = driver.drive(scene, out, make, progress=False)
    return summ, read_history(out / "history.csv"), keep["e"]


def test_rigid_tool_clamp_reading_is_the_contact_reading(tmp_path):
    summ, h, _ = _run("baseline-rigid", "0.004 in", tmp_path)
    assert summ["status"] == "complete" and "rigid" in summ["load_readings"]["clamp"]
    for q in ("Fc", "Ft", "M"):
        np.testing.assert_array_equal(h[q], h[q + "_contact"])
    assert np.abs(h["Fc"]).max() > 0


def test_elastic_tool_readings_differ_by_the_tool_momentum(tmp_path):
    summ, h, eng = _run("fig2-death-low", "0.02 in", tmp_path)
    assert summ["status"] == "complete"
    T = h["time"][-1]
    dt = np.diff(h["time"])
    mean = {k: float(np.sum(h[k][1:] * dt) / T) for k in h}
    t = eng.info["tool_nodes"]
    P = (eng.model.mass[t, None] * eng.model.v[t]).sum(axis=0)
    scale = abs(mean["Fc"])
    assert scale > 1e4
    for k, q in enumerate(("Fc", "Ft")):
        assert mean[q + "_contact"] - mean[q] == pytest.approx(P[k] / T, abs=0.01 * scale)
    assert mean["M_contact"] == pytest.approx(mean["M"], rel=0.15)
    # the chip measures of the FE summary (their rules are tested on synthetic lattices)
    assert summ["chip_components"] >= 1 and 0 < summ["chip_largest_share"] <= 1
    assert 0.0 <= summ["chip_deleted_share"] <= 1.0
