r"""The separation model's locus as each engine builds it from a scene (``cut_line``, band 1).

Problems, on the ``baseline`` scene at 4 cells across t0 (fine spacing s = t0/4):

1. SPH (:func:`sph.builder.tear_active`): the criterion may act exactly on the workpiece
   particles of the two lattice rows at y = ±s/2 (one spacing either side of the cut line), on
   none of the elastic tool's particles; ``material`` gives None (everywhere). The row count is
   the workpiece length over s, twice.
2. FE (:func:`fem.run.build`): the criterion may act exactly on the parting row — workpiece
   cells whose centroid lies on y = 0 (to 1e-9 s) — and on no tool cell; ``material`` marks
   every cell. The parting row has one cell per fine spacing along the workpiece length.
"""

import numpy as np
import pytest

from cutting import scene as sc


def _scene(model):
    return sc.load("baseline", ["resolution.cells_across_t0=4", f'separation.model="{model}"',
                                f'fem.separation.model="{model}"'])


def test_sph_locus_is_the_two_rows_beside_the_cut_line():
    from sph.builder import tear_active, workpiece_layout

    s = _scene("cut_line")
    x, _ = workpiece_layout(s)
    on = tear_active(s, x, len(x) + 100)  # 100 tool particles after the workpiece
    sp = s.fine_spacing
    assert not on[len(x):].any()
    ys = np.unique(np.round(x[on[: len(x)], 1] / sp, 9))
    np.testing.assert_allclose(ys, [-0.5, 0.5])
    nx = round(s.workpiece.length / sp)
    assert on.sum() == 2 * nx
    assert tear_active(_scene("material"), x, len(x)) is None


@pytest.mark.parametrize("model", ["cut_line", "material"])
def test_fem_locus_is_the_parting_row(model):
    from fem import mesh as fmesh
    from fem import run as frun

    s = _scene(model)
    m, info = frun.build(s)
    body = info["body"]
    if model == "material":
        assert m.crit.all()
        return
    yc = m.x[m.cells][:, :, 1].mean(axis=1)
    sp = s.fine_spacing
    assert not m.crit[body == fmesh.TOOL].any()
    assert np.all(np.abs(yc[m.crit]) < 1e-9 * sp)
    row = (body == fmesh.WORKPIECE) & (np.abs(yc) < 1e-9 * sp)
    np.testing.assert_array_equal(m.crit, row)
    assert m.crit.sum() == round(s.workpiece.length / sp)
