r"""Mass-conserving density transfer (:mod:`fem.remap`): exact overlaps of convex quads."""

import math

import numpy as np
import pytest

from tests.fem.helpers import al, block_model

pytestmark = pytest.mark.fem

H = 1e-3


def test_overlap_area_closed_forms():
    """Exact problems: the unit square with (i) itself shifted by (½, ½): ¼; (ii) the square
    of side 1 turned 45° about the same centre (a diamond of half-diagonal √2/2): the
    regular octagon, 1 − 4 · ½ (1 − √2/2)² = 2(√2 − 1); (iii) a square of side 0.3 inside it:
    0.09; (iv) a square beside it (touching no point): 0."""
    from fem.remap import overlap_area

    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    r = math.sqrt(2) / 2
    dia = np.array([[0.5 + r, 0.5], [0.5, 0.5 + r], [0.5 - r, 0.5], [0.5, 0.5 - r]])
    assert overlap_area(sq, sq + 0.5) == pytest.approx(0.25, rel=1e-14)
    assert overlap_area(sq, dia) == pytest.approx(2 * (math.sqrt(2) - 1), rel=1e-14)
    assert overlap_area(0.3 * sq + 0.2, sq) == pytest.approx(0.09, rel=1e-14)
    assert overlap_area(sq + 2.0, sq) == 0.0


def test_overlap_masses_conserve_a_jumping_density_cell_by_cell():
    """Exact problem: old mesh the 8×8 structured block [0, 1 mm]², density 1 kg/m³ left of
    x = ½ mm and 10 right of it (a jump on a cell line, as between a stretched parting-row
    cell and its neighbour); new mesh the 7×5 structured block (its cells straddle the jump).
    Each new cell [x_i, x_i+1] × [y_j, y_j+1] must get 1 · (its area left of ½ mm) + 10 ·
    (its area right of it), to round-off; the total is the old mass 5.5e-6 kg/m."""
    from fem.mesh import block_mesh
    from fem.remap import overlap_masses

    old, new = block_mesh(8, 8, H, H), block_mesh(7, 5, H, H)
    xo, co = old.geometry.x, np.asarray(old.geometry.dofmaps[0])
    xn, cn = new.geometry.x, np.asarray(new.geometry.dofmaps[0])
    rho = np.where(xo[co, 0].mean(axis=1) < 0.5 * H, 1.0, 10.0)
    m = overlap_masses(xo, co, rho, xn, cn)
    lo, hi = xn[cn, 0].min(axis=1), xn[cn, 0].max(axis=1)
    dy = xn[cn, 1].max(axis=1) - xn[cn, 1].min(axis=1)
    left = np.clip(np.minimum(hi, 0.5 * H) - lo, 0.0, None)
    right = np.clip(hi - np.maximum(lo, 0.5 * H), 0.0, None)
    assert m == pytest.approx((1.0 * left + 10.0 * right) * dy, rel=1e-12)
    assert m.sum() == pytest.approx(5.5 * H * H, rel=1e-13)


def test_restart_conserves_mass_of_a_jumping_density_before_the_correction():
    """Exact problem: the 8×8 block of 1 mm (interior nodes moved by up to 0.3 spacing), the
    cells right of x = ½ mm given 10 × their mass (a density jump), remeshed at 0.09 mm with
    its boundary kept and restarted (:func:`fem.restart.restart`): the mass of the new cells
    before the per-body correction (:attr:`fem.restart.Report.mass_change`) is the old mass
    to round-off (< 1e-12 relative), and the new mass lies where the old was: the new cells
    right of ½ mm (centroids) hold 10/11 of it to within the straddling cells' share (the
    cells whose x-range contains ½ mm)."""
    from cutting.laws import material_row
    from fem import remesh as R
    from fem import restart as RS

    mat = al()
    m = block_model(8, 8, H, H, mat, perturb=0.3, seed=5)
    right = m.x[m.cells, 0].mean(axis=1) > 0.5 * H
    m.cell_mass[right] *= 10.0
    b = R.remesh(m.x, m.cells, m.sign0, {1: np.arange(m.nc)}, lambda x, y: 0.09 * H)
    new, _, rep = RS.restart(m, b, [material_row(mat, plastic=True)])
    assert abs(rep.mass_change) < 1e-12
    cm = new.cell_mass.sum(axis=1)
    xs = new.x[new.cells, 0]
    straddle = (xs.min(axis=1) < 0.5 * H) & (xs.max(axis=1) > 0.5 * H)
    share = cm[xs.mean(axis=1) > 0.5 * H].sum() / cm.sum()
    assert abs(share - 10.0 / 11.0) <= cm[straddle].sum() / cm.sum()
