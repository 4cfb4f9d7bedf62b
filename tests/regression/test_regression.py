"""Regression on small quick-level cases: a few scalar summaries per method, pinned.

Each case is a study case in miniature (quick-level mass scaling, 4 cells across t0, a third of
the baseline's travel). The pinned values in ``expected.json`` were produced by this code
(``python -m tests.regression.make_expected``); a change beyond the tolerances is a real change
of the physics or numerics and must be explained (and the file regenerated) in the same commit.

Re-pinned with issue 9 (one contact law, one run driver): SPH baseline Fc 90.76 → 92.73 kN/m
(+2.2 %, Ft −4.54 → −3.63 kN/m) because SPH friction became the elastic-predictor Coulomb law
that sticks (the rate-regularised law crept in stick); FE Fc 78.92 → 79.06 kN/m (+0.19 %)
because the history gained its t = 0 row, which moves where the steady window may start.

Re-pinned with issue 10's ``crack`` default: the SPH ``baseline`` case runs ``crack`` at 6 across
t0 over the scene's whole travel (at 4 across its force still rises at 5 t0, and at 2 t0 at 6:
a third of the travel has no steady window); the former
``cut_line`` case stays as ``sph-baseline-cut_line``, its pin unchanged (the ``cut_line`` path is
bit for bit what it was).

Re-pinned when the baseline gained particle shifting (A = 1, with ``crack``;
notes/issue10_artificial_stress.md): ``sph-baseline`` Fc 137.49 → 121.45 kN/m (Ft 14.31 →
6.54), inside the spread of the 6-across realisations with shifting (113.1–121.9 kN/m over
three workpiece lengths); ``sph-baseline-cut_line`` 100.53 → 100.74 kN/m (its locus
particles are not shifted).

Re-pinned when the baseline's shifting went to every 2 steps (issue 12): ``sph-baseline`` Fc
121.45 → 120.92 kN/m (Ft 6.54 → 5.10), ``sph-baseline-cut_line`` 100.74 → 104.05 kN/m (+3.3 %,
Ft −6.07 → −6.11); single runs scatter by ±5 % between realisations, and at 16 across the
ensemble of three workpiece lengths moved by −1.6 ± 2.2 % (notes/issue12_speed.md).

Tolerances: steady Fc and Ft within 3 % of the pinned Fc (the drift-test window mean of a
noisy signal moves by about 1 % between thread counts), mass lost and particle/cell counts
exact, status exact.
"""

import json
from pathlib import Path

import pytest

from cutting import scene as sc
from studies.base import LEVEL_OVERRIDES

EXPECTED = Path(__file__).parent / "expected.json"
CASES = {
    "sph-baseline": ("sph", "baseline", ("resolution.cells_across_t0=6",
                                         "process.travel=0.06 in")),
    "sph-baseline-cut_line": ("sph", "baseline", ('separation.model="cut_line"',)),
    "fem-fig2-low": ("fem", "fig2-death-low", ()),
}


def run_case(name, out: Path) -> dict:
    from studies.run import run_scene

    method, scene, extra = CASES[name]
    s = sc.load(scene, [*LEVEL_OVERRIDES["quick"], "resolution.cells_across_t0=4",
                        "process.travel=0.03 in", "outputs.frames=2", *extra])
    summ = run_scene(s, method, out, progress=False)
    st = summ.get("steady") or {}
    return {"status": summ["status"], "Fc": st.get("Fc"), "Ft": st.get("Ft"),
            "mass_lost_fraction": round(summ["mass_lost_fraction"], 6),
            "n": summ.get("n_particles", summ.get("n_cells"))}


@pytest.mark.parametrize("name", list(CASES))
def test_quick_case_matches_pinned_summary(name, tmp_path):
    expected = json.loads(EXPECTED.read_text())[name]
    got = run_case(name, tmp_path / name)
    assert got["status"] == expected["status"]
    assert got["n"] == expected["n"]
    assert got["mass_lost_fraction"] == pytest.approx(expected["mass_lost_fraction"], abs=0.005)
    scale = abs(expected["Fc"])
    assert got["Fc"] == pytest.approx(expected["Fc"], abs=0.03 * scale)
    assert got["Ft"] == pytest.approx(expected["Ft"], abs=0.03 * scale)
