"""The study levels (:data:`studies.base.LEVELS`): every study has cases at each, and the
``standard`` level sits where issue 12 puts it."""

import pytest

from studies.base import LEVELS
from studies.registry import studies


@pytest.mark.parametrize("level", LEVELS)
def test_every_study_has_cases_at_every_level(level):
    """Problem: ``Study.cases(level)`` for every registered study and every level returns at
    least one case (no level a study does not know: a KeyError would reach the user)."""
    for name, st in studies().items():
        assert st.cases(level), (name, level)


def test_standard_level_resolutions_and_mass_scaling():
    """Problem: issue 12's standard level — fig7 (and accuracy_cost, the same ladder) at 10 / 20 /
    40 cells across t0 for each method (SPH, FE, FE-remesh), fig3–fig6 at 10–20, mass scaling ×4 in every case
    that the quick level scales (×25); full: no mass scaling."""
    reg = studies()
    from studies.fig7 import method_key

    res = {(method_key(c), c.scene.resolution.cells_across_t0)
           for c in reg["fig7"].cases("standard")}
    assert res == {(m, n) for m in ("sph", "fem", "fem-remesh") for n in (10, 20, 40)}
    for name in ("fig3", "fig4", "fig5", "fig6"):
        ns = {c.scene.resolution.cells_across_t0 for c in reg[name].cases("standard")}
        assert ns and min(ns) >= 10 and max(ns) <= 20, (name, ns)
    for name, st in reg.items():
        quick = {c.scene.effects.get("mass_scaling", {}).get("factor") for c in st.cases("quick")}
        std = {c.scene.effects.get("mass_scaling", {}).get("factor") for c in st.cases("standard")}
        full = {c.scene.effects.get("mass_scaling", {}).get("factor") for c in st.cases("full")}
        assert std <= ({4} | (quick - {25})), (name, quick, std)
        assert 25 not in full, (name, full)


def test_other_levels_report_beside_the_quick_one(tmp_path, monkeypatch):
    """Problem: ``cutbench study fig7 --level standard --report-only`` in an empty folder (no
    cases cached: the report lists them as missing and runs nothing) writes
    ``reports/standard/fig7/README.md``, not over the quick level's ``reports/fig7``."""
    from studies import cli

    monkeypatch.chdir(tmp_path)
    assert cli.main(["study", "fig7", "--level", "standard", "--report-only"]) == 0
    text = (tmp_path / "reports" / "standard" / "fig7" / "README.md").read_text()
    assert "Cases without results" in text
    assert not (tmp_path / "reports" / "fig7").exists()
