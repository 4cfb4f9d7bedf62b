r"""Forces do not depend on the mass-scaling factor (the viscosity is neutral to it).

Problem: the ``baseline`` scene (+30° rake, t0 = 0.01 in, elastic tool, μ = 0.5, separation
``cut_line``) with SPH at 6 particles across t0 to its full travel (0.06 in), mass scaling off
(f = 1), f = 4 and f = 25 (the quick level's). Under mass scaling the inertial mass is f·m and
the wave speed c/√f; the Monaghan viscosity is written with the true masses, density and wave
speed, and the conservative-smoothing velocity blend carries 1/√f, so their stresses do not
grow with f (:mod:`sph.physics`, :mod:`sph.smoothing`); inertia itself is small at every f
(ρ f V²/σ_y ≤ 0.023). Asserted: each steady Fc (drift test, :mod:`cutting.steady`) within 5 %
of the f = 1 value, and f = 25 within 5 % of f = 1 (the separation issue's acceptance figure;
measured 96.9 / 96.0 / 95.4 N/mm). Before the fix the same comparison was 88.9 vs 104.6 N/mm.
The separation model is set to ``cut_line`` here, the model this problem was written for; the
built-in default is now ``crack``, for which the acceptance figure is not met: over three
realisations each at 6 across t0, f = 25 gives 139.4 ± 2.1 N/mm and f = 1 126.2 ± 3.3,
+10.5 % ± 3.2 % (``notes/edge_radius.md``, section 3), so this test keeps to ``cut_line``.
Particle shifting is off, as when the figures above were measured. With the baseline's
default since then (``crack`` with particle shifting) the figure is met over three
realisations each: f = 25 118.9 ± 2.9, f = 1 119.8 ± 3.8 N/mm, −0.8 % ± 4.0 %
(``notes/issue10_artificial_stress.md``); single realisations scatter by ±5 % at this
resolution, too much for a one-run test.
"""

import pytest

import cutting
from sph.run import run

FACTORS = (1, 4, 25)


def _fc(f, tmp_path):
    ms = "effects.mass_scaling=false" if f == 1 else f"effects.mass_scaling={{factor = {f}}}"
    scene = cutting.load("baseline", ["resolution.cells_across_t0=6", ms, "outputs.frames=2",
                                      'separation.model="cut_line"',
                                      "sph.effects.particle_shifting=false"])
    s = run(scene, tmp_path / f"f{f}", progress=False)
    assert s["status"] == "complete", s.get("error")
    assert s["steady"] is not None, "no steady window"
    return s["steady"]["Fc"]


def test_cutting_force_independent_of_mass_scaling(tmp_path):
    fc = {f: _fc(f, tmp_path) for f in FACTORS}
    for f in FACTORS[1:]:
        assert fc[f] == pytest.approx(fc[1], rel=0.05), fc
