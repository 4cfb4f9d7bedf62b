"""Which studies' cases stop at steady (:mod:`cutting.stop`), at every level.

On (the default of :func:`studies.base.level_scene`): fig3 (chip pictures of nine different
scenes at the end of each run, which the rule allows only once the chip has formed; a stopped
panel shows its travel), effect_cost (the change in steady Fc per effect; the per-step cost comes
from its own benchmark), force_model (steady forces). Off: the ladders — fig7, accuracy_cost
(the same ladder) and fig5, fig6 (refinement pictures) — whose levels must average and show the
same stretch of the cut, and whose "within 2 SE" verdicts need unbiased standard errors;
replicas (it weighs the batch-means standard error against the run-to-run spread, and stopping
the first time the error falls below a tolerance biases it low), fig2 (mass lost and the deleted
chip share grow with the travel, and its movie and chips compare the methods at one tool
position), fig4 (cleavage lines counted over the substrate the scene's travel has passed) and
remesh_cost (its remesh-frequency runs compare forces, remesh counts and losses over one fixed
stretch of travel) and edge_radius (a resolution ladder, like fig7).
``theory`` reads the other studies' cases. A plain scene as written does not stop.
"""

import pytest

from cutting import scene as sc
from studies.base import LEVELS
from studies.registry import studies

WHOLE_TRAVEL = {"fig2", "fig4", "replicas", "fig5", "fig6", "fig7", "accuracy_cost",
                "remesh_cost", "edge_radius"}


@pytest.mark.parametrize("level", LEVELS)
def test_study_cases_stop_at_steady_except_where_the_figure_needs_the_whole_travel(level):
    for name, study in studies().items():
        if name == "theory":  # its cases are those of the other studies
            continue
        cases = study.cases(level)
        want = name not in WHOLE_TRAVEL
        assert {c.scene.outputs.stop_at_steady for c in cases} == {want}, name


def test_a_scene_as_written_runs_the_whole_travel():
    assert not any(sc.load(n).outputs.stop_at_steady for n in sc.builtin_names())
