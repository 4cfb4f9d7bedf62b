r"""Separation models (:mod:`cutting.separation`): the scene table, the locus rule, and the FE
stress update acting only on the locus.

Problems:

1. Locus on the SPH lattice of spacing s (rows at y = ±s/2, ±3s/2, …): with band 1 the rows at
   ±s/2 (their squares touch the cut line) are in, ±3s/2 out, band 2 takes ±3s/2 too; FE: the
   parting row (centroid 0, height s) in, the rows beside it (centroid 0.9375 s, height
   0.875 s; centroid −s, height s) out with band 1 and in with band 2. ``material`` → None
   (everywhere); ``none`` → empty.
2. Scene: the model of a scene without the table is ``material``; ``[fem.separation]``
   overrides for FE only; ``none``
   with a failure criterion on is one SceneError naming ``separation.model``; plain FE refuses
   ``none`` (FE-remesh takes it); the resolved scene's TOML reads back to the same hash.
3. FE stress update on one cell of four points in simple shear, ``L = [[0, γ̇], [0, 0]]``,
   γ̇ = 1e5 1/s, Δt = 1e-8 s, 3000 steps (ε̄p ≈ 1.7 > 0.5) with element death at ε̄p = 0.5: the
   cell dies when its ``crit`` flag is set and survives, with T = 0 and no failed point, when
   it is not (the same ε̄p either way: plasticity is not the criterion).
"""

import tomllib

import numpy as np
import pytest

from cutting import scene as sc
from cutting.errors import SceneError
from cutting.material import AL6061_T6
from cutting.separation import MODELS, Separation, locus


def test_locus_rows():
    s = 1e-5
    y = np.array([0.5, -0.5, 1.5, -1.5, 2.5]) * s
    assert locus(y, s, Separation(model="material")) is None
    np.testing.assert_array_equal(locus(y, s, Separation(model="cut_line")),
                                  [True, True, False, False, False])
    np.testing.assert_array_equal(locus(y, s, Separation(model="cut_line", band=2.0)),
                                  [True, True, True, True, False])
    # FE: the parting row (height s, centroid 0) and its neighbours, of height 0.875 s above
    # (centroid 0.9375 s: inside one spacing, but it does not reach the cut line) and s below
    yc = np.array([0.0, 0.9375, -1.0]) * s
    half = np.array([0.5, 0.4375, 0.5]) * s
    np.testing.assert_array_equal(locus(yc, s, Separation(model="cut_line"), half),
                                  [True, False, False])
    np.testing.assert_array_equal(locus(yc, s, Separation(model="cut_line", band=2.0), half),
                                  [True, True, True])
    assert not locus(y, s, Separation(model="none")).any()
    # crack: the same locus as cut_line (what the criterion does there differs)
    np.testing.assert_array_equal(locus(yc, s, Separation(model="crack"), half),
                                  [True, False, False])
    assert set(MODELS) == {"material", "cut_line", "crack", "none"}
    assert Separation().model == "material"  # a scene without [separation]


def test_scene_separation_table():
    s = sc.load("baseline", ['separation={model = "cut_line", band = 1.5}',
                             'fem.separation={model = "material"}'])
    assert s.separation_for("sph") == Separation(model="cut_line", band=1.5)
    assert s.separation_for("fem").model == "material"
    assert sc.from_raw(tomllib.loads(s.to_toml()), "x").hash == s.hash
    with pytest.raises(SceneError, match="kinematic separation") as e:
        sc.load("baseline", ['separation.model="none"', 'fem.separation={model="material"}'])
    assert e.value.key == "separation.model"
    ok = sc.load("baseline", ['separation.model="none"', 'fem.separation.model="none"',
                              "effects.failure=false"])
    ok.check_method("sph")
    with pytest.raises(SceneError, match="fem method has separation model 'none' only with "
                       "remeshing") as e:
        ok.check_method("fem")
    assert e.value.key == "fem.separation.model"
    fer = sc.load("baseline", ['separation.model="none"', "effects.failure=false",
                               "fem.effects.remeshing=true", "fem.effects.element_deletion=false"])
    fer.check_method("fem")  # FE-remesh: the material flows around the edge
    with pytest.raises(SceneError, match="must be one of"):
        sc.load("baseline", ['separation.model="erosion"'])


@pytest.mark.parametrize("on", [True, False])
def test_fem_criterion_only_on_the_locus(on):
    from cutting import laws
    from fem import kernels as K

    m = AL6061_T6
    nq, dt, gdot, steps = 4, 1e-8, 1e5, 3000
    Lq = np.zeros((1, nq, 5))
    Lq[0, :, 1] = gdot
    Lq[0, :, 4] = 1.0
    mats = laws.material_row(m)[None, :]
    alive = np.ones(1, dtype=np.bool_)
    cells = K.Cells(Lq, np.full(nq, 0.25), np.zeros(1, dtype=np.int64), mats, alive,
                    np.ones(1), np.zeros(1, dtype=np.bool_), np.array([on]))
    pts = K.Points(np.zeros((1, nq, 4)), np.zeros((1, nq)), np.zeros((1, nq)),
                   np.zeros((1, nq), dtype=np.bool_), np.zeros((1, 4 * nq)))
    par = K.record(K.STRESS_PARAMS)
    par.dt, par.bbar, par.plastic, par.tearing, par.failure = dt, True, True, True, True
    par.delete, par.critical = K.DELETE_EQPS, 0.5
    acc = K.record(K.ACCUMULATORS, 1)
    died = False
    for _ in range(steps):
        K.update_stress(cells, pts, par, acc)
        died |= bool(cells.dead_now[0])
    assert died == on
    assert alive[0] == (not on)
    if not on:
        assert pts.eqps[0, 0] > 1.0
        assert (pts.T == 0).all() and not pts.failed.any()
