r"""The two readings of the tool loads (clamp and contact) on short SPH cutting runs.

Rigid tool (``baseline-rigid``, 2 cells across t0, travel 0.015 in): no body between contact and
clamp — every history row has ``Fc = Fc_contact``, ``Ft = Ft_contact``, ``M = M_contact``
exactly, and so have the steady values.

Elastic tool (``baseline``, 4 cells across t0, mass scaling 16, travel 0.02 in, 40 rows): the
tool body obeys ``dP/dt = F_contact − F_clamp`` (P the tool's momentum with its inertial masses;
internal SPH forces cancel in pairs and nothing else acts on it), so over the run the time
means differ by the impulse ``P(T)/T`` (the tool starts at rest). Measured: ΔFc = 130 N/m vs
P_x/T = 86 N/m, ΔFt = −268 N/m vs P_y/T = −274 N/m, on a mean Fc of 73.6 kN/m; the remainder
is the driver's rectangle rule (loads sampled every k steps). Test: |Δ − P/T| ≤ 0.3 % of the
mean Fc for Fc and Ft. The moments differ more (measured 8 %): the contact reading takes each
force at its contact point, the tool carries it at its particles within the kernel support, and
the tool's angular momentum changes — test: within 15 % of the mean |M|.
"""

import numpy as np
import pytest

import cutting
from cutting import driver
from cutting.results import read_history
from sph.run import SPHEngine


def _run(name, cells, travel, out):
    scene = cutting.load(name, [f"resolution.cells_across_t0={cells}", f"process.travel={travel}",
                                "outputs.frames=2", "outputs.history_samples=40",
                                "sph.effects.mass_scaling={factor = 16.0}"])
    keep = {}

    def make(s):
        keep["e"] = SPHEngine(s)
        return keep["e"]

    summ = driver.drive(scene, out, make, progress=False)
    return summ, read_history(out / "history.csv"), keep["e"].sim


def test_rigid_tool_clamp_reading_is_the_contact_reading(tmp_path):
    summ, h, _ = _run("baseline-rigid", 2, "0.015 in", tmp_path)
    assert summ["status"] == "complete" and "rigid" in summ["load_readings"]["clamp"]
    for q in ("Fc", "Ft", "M"):
        np.testing.assert_array_equal(h[q], h[q + "_contact"])
        if summ["steady"]:
            assert summ["steady"][q] == summ["steady"][q + "_contact"]
    assert np.abs(h["Fc"]).max() > 0


def test_elastic_tool_readings_differ_by_the_tool_momentum(tmp_path):
    summ, h, sim = _run("baseline", 4, "0.02 in", tmp_path)
    assert summ["status"] == "complete"
    T = h["time"][-1]
    dt = np.diff(h["time"])
    mean = {k: float(np.sum(h[k][1:] * dt) / T) for k in h}
    m = sim.body == sim.tool
    P = (sim.minert[m, None] * sim.v[m]).sum(axis=0)
    scale = abs(mean["Fc"])
    assert scale > 1e4
    for k, q in enumerate(("Fc", "Ft")):
        assert mean[q + "_contact"] - mean[q] == pytest.approx(P[k] / T, abs=0.003 * scale)
    assert mean["M_contact"] == pytest.approx(mean["M"], rel=0.15)
    assert summ["steady"] is None or "Fc_contact_se" in summ["steady"]
    assert summ["chip_components"] >= 1 and summ["failed_layers"] >= 0
