r"""Geometric similarity: the SPH cutting model has no length of its own.

Problem: the ``baseline`` scene (+30° rake, sharp elastic tool, μ = 0.5, Al 6061-T6,
rate-independent and isothermal, separation ``cut_line``) at 3 particles across t0, mass
scaling 25, 1.5 t0 of travel, and the same scene with every length doubled (t0, workpiece,
tool body, travel, grading depths). With the cutting speed V unchanged, a solution of the first
gives one of the second by x → 2x, t → 2t: stresses, velocities and the particle count are the
same, forces per unit width double and moments per unit width quadruple. The engine's
numerics share the scaling (spacing, smoothing length and CFL step ∝ length; artificial
viscosity, smoothing and the penalty contact dimensionless), and multiplying by 2 is exact
in floating point, so the histories must agree **bit for bit**: Fc(2x, 2t) = 2 Fc(x, t),
Ft likewise, M = 4 M, the same steps.

This is why the force_model study finds no edge force for a sharp tool (Kte = Kfe = 0 by
dimensional analysis) and why its chip thicknesses avoid power-of-two ratios.
"""

import numpy as np

import cutting
from cutting import results
from sph.run import run


def _scene(f):
    b = cutting.load("baseline")
    g = ", ".join(f'{{depth = "{z.depth * f!r} m", factor = {z.factor}}}'
                  for z in b.resolution.grading)
    return cutting.load("baseline", [
        "resolution.cells_across_t0=3", "effects.mass_scaling={factor = 25}", "outputs.frames=1",
        "outputs.history_samples=40",
        f"workpiece.depth_of_cut={b.t0 * f!r} m", f"workpiece.length={b.workpiece.length * f!r} m",
        f"workpiece.height={b.workpiece.height * f!r} m", f"tool.height={b.tool.height * f!r} m",
        f"tool.length={b.tool.length * f!r} m", f"process.travel={1.5 * b.t0 * f!r} m",
        f"resolution.grading=[{g}]"])


def test_doubling_every_length_doubles_the_forces_bit_for_bit(tmp_path):
    h = {}
    for f in (1.0, 2.0):
        s = run(_scene(f), tmp_path / f"x{f:g}", progress=False)
        assert s["status"] == "complete", s.get("error")
        h[f] = (s, results.read_history(tmp_path / f"x{f:g}" / "history.csv"))
    (s1, h1), (s2, h2) = h[1.0], h[2.0]
    assert s1["steps"] == s2["steps"] and s1["n_particles"] == s2["n_particles"]
    assert len(h1["time"]) == len(h2["time"]) > 10
    np.testing.assert_array_equal(h2["time"], 2 * h1["time"])
    np.testing.assert_array_equal(h2["Fc"], 2 * h1["Fc"])
    np.testing.assert_array_equal(h2["Ft"], 2 * h1["Ft"])
    np.testing.assert_array_equal(h2["M"], 4 * h1["M"])
    assert np.abs(h1["Fc"]).max() > 0
