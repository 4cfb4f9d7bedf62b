"""FE model on the cutting scenes: element deletion, the result folder, resume, hard cases.

Hard cases (CI-sized, a shortened travel): the report's Fig. 2 set-up with the high critical
strain (``fig2-death-high``, 8 elements across t0, the scene's default fine mesh) and the −45°
rake (``rake-45``, 4 across t0), both with the elastic tool. Each must end ``complete`` or
``distorted`` (then with its diagnostic record), with no NaN or inf anywhere in its output and
an energy balance error below 5 % at every history row.
"""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from cutting import results
from cutting import scene as sc

pytestmark = pytest.mark.fem

QUICK = ["resolution.cells_across_t0=4", "outputs.frames=5", "outputs.history_samples=50"]


def _scene(name, travel="0.02 in", extra=()):
    return sc.load(name, [*QUICK, f"process.travel={travel}", *extra])


def test_import_wall():
    """``import fem`` (and ``fem.kernels``, ``fem.mesh``) does not import dolfinx."""
    code = ("import sys, fem, fem.kernels, fem.mesh; "
            "print('dolfinx' in sys.modules, 'ufl' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "False"]


def test_mesh_zones_and_tags():
    """The gmsh mesh of the baseline: all quads, workpiece + tool, exactly the fine spacing t0/N
    along the tool path (the structured top band) and coarser below, the tagged driven and
    clamped boundaries."""
    from fem import mesh as fmesh

    scene = _scene("baseline")
    b = fmesh.scene_mesh(scene)
    tags = dict(zip(*np.unique(b.cell_tags.values, return_counts=True), strict=True))
    assert set(tags) == {fmesh.WORKPIECE, fmesh.TOOL}
    facets = set(np.unique(b.facet_tags.values))
    assert {fmesh.BOTTOM, fmesh.UPSTREAM, fmesh.CLAMP} <= facets
    x = b.mesh.geometry.x
    cells = b.mesh.geometry.dofmaps[0]
    work = b.cell_tags.indices[b.cell_tags.values == fmesh.WORKPIECE]
    cy = x[cells[work], 1].mean(axis=1)
    top = work[cy > 0]
    h = scene.fine_spacing
    edge = np.linalg.norm(x[cells[top, 1], :2] - x[cells[top, 0], :2], axis=1)
    assert np.allclose(edge, h, rtol=1e-6)
    deep = work[cy < -scene.resolution.grading[-1].depth]
    edge_deep = np.linalg.norm(x[cells[deep, 1], :2] - x[cells[deep, 0], :2], axis=1)
    # the 4× band is coarser (here only 0.01 in thick: meshed at twice its spacing and split,
    # a band thinner than two of its cells ends with half-size cells)
    assert np.median(edge_deep) >= 1.99 * h


def test_element_deletion_mass_and_contact_follow():
    """fig2-death-low (element death at ε̄p = 0.5, rigid tool here): after cells have died the
    nodal mass total has dropped by exactly the corner masses of the dead cells, dead cells
    carry no stress, orphaned nodes have no mass and are no contact candidates, and the model
    reports them."""
    from fem import run as frun

    scene = _scene("fig2-death-low", extra=["effects.elastic_tool=false"])
    model, info = frun.build(scene)
    m0 = model.total_mass()
    while model.dead_cells() < 3 and model.time < scene.process.duration:
        assert model.step()
    dead = ~model.alive
    assert dead.sum() >= 3
    assert m0 - model.total_mass() == pytest.approx(model.cell_mass[dead].sum(), rel=1e-9)
    assert np.all(model.sig[dead] == 0.0) and np.all(model.sig_force[dead] == 0.0)
    cand = model.contact.candidates
    assert np.all(model.mass[cand] > 0.0)
    orphans = np.flatnonzero(model.mass == 0.0)
    assert model.orphan_nodes() == len(orphans)
    assert not np.intersect1d(orphans, cand).size
    assert model.energy.mass_lost > 0.0


def strict_json(path) -> str:
    """The text of the JSON file ``path`` after parsing it with NaN / Infinity refused (a
    reason may say "NaN" in words; a value may not)."""
    def no_constant(name):  # json.loads calls this for NaN, Infinity, -Infinity only
        raise AssertionError(f"{path} holds {name}")

    text = path.read_text()
    json.loads(text, parse_constant=no_constant)
    return text


def _check_run(out, summary):
    assert summary["status"] in ("complete", "distorted")
    assert not results.validate_summary(summary)
    text = strict_json(out / "summary.json")
    assert "null" not in text.split('"steady"')[0]
    if summary["status"] == "distorted":
        d = summary["distortion"]
        assert {"step", "time", "cell", "centroid", "jacobian", "det_J"} <= set(d)
        assert d["det_J"] <= 0.0 and d["step"] == summary["steps"]
    h = results.read_history(out / "history.csv")
    assert len(h["time"]) >= 5
    for k, v in h.items():
        assert np.all(np.isfinite(v)), k
    assert np.max(np.abs(h["balance_error"])) < 0.05
    assert abs(summary["energy"]["balance_error"]) < 0.05
    # the tool is pushed along the cut: on average over the second half (single samples can
    # swing below zero as deleted cells release the elastic tool)
    assert np.mean(h["Fc"][len(h["Fc"]) // 2:]) > 0
    import meshio

    frames = sorted((out / "frames").glob("*.vtu"))
    assert frames
    last = meshio.read(frames[-1])
    assert np.all(np.isfinite(last.points))
    for name, data in last.cell_data_dict.items():
        assert np.all(np.isfinite(data["triangle"])), name
    assert {"eqps", "T", "stress", "alive"} <= set(last.cell_data_dict)


@pytest.mark.parametrize("name,travel,cells", [("fig2-death-high", "0.01 in", 8),
                                               ("rake-45", "0.012 in", 4)])
def test_hard_cases(tmp_path, name, travel, cells):
    """See the module docstring."""
    from fem import run as frun

    scene = _scene(name, travel, [f"resolution.cells_across_t0={cells}"])
    out = tmp_path / name
    summary = frun.run(scene, out, progress=False)
    _check_run(out, summary)
    assert summary["n_cells_tool"] > 0  # elastic tool: a second body in the same mesh
    assert json.loads((out / "summary.json").read_text())["status"] == summary["status"]


@pytest.mark.parametrize("off", [("plasticity", "element_deletion"), ("element_deletion",)])
def test_a_scene_without_an_effects_state_runs_and_writes_frames(tmp_path, off):
    """Effects that are off allocate no state (empty ε̄p / T arrays): a cut with plasticity off
    (elastic workpiece) or with element deletion off (no tearing integrated) still completes,
    and its frames carry ε̄p and T as zeros where the effect is off (the study cases of
    effect_cost and theory switch effects off this way)."""
    import meshio

    from fem import run as frun

    scene = _scene("fig2-death-low", "0.004 in", ["resolution.cells_across_t0=4"])
    for name in off:
        scene = scene.without_effect("fem", name)
    out = tmp_path / "run"
    summary = frun.run(scene, out, progress=False)
    assert summary["status"] == "complete"
    frame = meshio.read(sorted((out / "frames").glob("*.vtu"))[-1])
    eq = frame.cell_data["eqps"][0]
    assert len(eq) == 2 * summary["n_cells"]
    assert (np.all(eq == 0.0) if "plasticity" in off else eq.max() > 0.0)
    assert np.all(frame.cell_data["T"][0] == 0.0)


def test_resume_matches_a_straight_run(tmp_path):
    """A run stopped after 1500 steps (as if killed: no summary) and resumed from its last
    checkpoint ends in the same state as an uninterrupted run: same steps, time and energies
    to round-off (rigid tool, baseline-rigid, travel 0.004 in)."""
    from fem import run as frun

    scene = _scene("baseline-rigid", "0.004 in")
    a = frun.run(scene, tmp_path / "a", progress=False)
    assert frun.run(scene, tmp_path / "b", progress=False, max_steps=1500) is None
    assert not (tmp_path / "b" / "summary.json").exists()
    b = frun.run(scene, tmp_path / "b", progress=False, resume=True)
    assert a["status"] == b["status"] == "complete"
    assert a["steps"] == b["steps"]
    assert b["time"] == pytest.approx(a["time"], rel=1e-12)
    for k in ("external_work", "kinetic", "plastic", "friction"):
        assert b["energy"][k] == pytest.approx(a["energy"][k], rel=1e-9, abs=1e-12)
    ha = results.read_history(tmp_path / "a" / "history.csv")
    hb = results.read_history(tmp_path / "b" / "history.csv")
    assert len(ha["time"]) == len(hb["time"])
    assert math.isclose(ha["Fc"][-1], hb["Fc"][-1], rel_tol=1e-9)


def test_effects_select_what_is_assembled():
    """The scene's effects drive the model: the baseline asks for bulk viscosity, friction,
    element death at ε̄p = 0.5 and an elastic tool; tearing deletion without ``critical`` uses
    the material's T_crit;
    ``mass_scaling`` (factor 16) multiplies every density by 16, which lengthens the stable
    step by exactly √16 = 4 (element and contact limits alike)."""
    from fem import kernels as K
    from fem import run as frun

    m, _ = frun.build(_scene("baseline"))
    p = m.par
    assert (p.b1, p.b2, m.mu) == (0.06, 1.2, 0.5)
    assert (p.delete, p.critical) == (K.DELETE_EQPS, 0.5) and p.failure and p.tearing
    assert {"bulk_viscosity", "coulomb_friction", "element_deletion", "tearing_failure",
            "radial_return", "deformable_contact"} <= set(m.kernels)
    tear, _ = frun.build(_scene("baseline",
                                extra=['fem.effects.element_deletion={criterion="tearing"}']))
    assert (tear.par.delete, tear.par.critical) == (K.DELETE_TEARING, -1.0)
    assert tear.par.tearing and not tear.par.failure
    high, _ = frun.build(_scene("fig2-death-high"))
    assert (high.par.delete, high.par.critical) == (K.DELETE_EQPS, 1.5)
    plain = _scene("baseline", extra=["effects.friction=false", "fem.effects.artificial_viscosity=false"])
    m1, _ = frun.build(plain)
    assert (m1.par.b1, m1.par.b2, m1.mu) == (0.0, 0.0, 0.0)
    assert "bulk_viscosity" not in m1.kernels and "coulomb_friction" not in m1.kernels
    m16, _ = frun.build(_scene("baseline", extra=["effects.friction=false",
                                                  "fem.effects.artificial_viscosity=false",
                                                  "fem.effects.mass_scaling={factor=16}"]))
    assert m16.total_mass() == pytest.approx(16 * m1.total_mass(), rel=1e-12)
    assert m16.stable_dt() == pytest.approx(4 * m1.stable_dt(), rel=1e-9)


def test_time_step_collapse_ends_the_run_distorted(tmp_path, monkeypatch):
    """The guard against a collapsing step (a cell crushed flat without turning over, or a
    NaN): once the stable step falls below ``DT_COLLAPSE`` × the first one the run ends
    ``distorted`` with the step-limiting live cell recorded, its Jacobian finite and not
    inverted, and a finite summary. Forced here by raising the threshold above 1 (the step
    is then "collapsed" before the first step is taken)."""
    from fem import run as frun

    scene = _scene("fig2-death-low", "0.004 in", ["resolution.cells_across_t0=4"])
    monkeypatch.setattr(frun, "DT_COLLAPSE", 1.001)
    out = tmp_path / "run"
    summary = frun.run(scene, out, progress=False)
    assert summary["status"] == "distorted"
    d = summary["distortion"]
    assert d["det_J"] > 0.0 and d["step"] == summary["steps"]  # crushed, not inverted
    assert all(map(math.isfinite, [*d["centroid"], *sum(d["jacobian"], [])]))
    assert summary["time"] < scene.process.duration
    strict_json(out / "summary.json")
