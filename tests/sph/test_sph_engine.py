"""Composition of the SPH step from the scene's effects, neighbour-buffer overflow, the result
folder and resume."""

import numpy as np
import pytest

import cutting
from cutting.results import read_history, read_summary, validate_summary
from sph import engine
from sph.builder import build
from sph.neighbors import NeighbourList
from sph.run import run

QUICK = ["resolution.cells_across_t0=2", "process.travel=0.01 in", "outputs.frames=4",
         "outputs.history_samples=20", "sph.effects.mass_scaling={factor = 16.0}"]

STAB = ("artificial_viscosity", "conservative_smoothing", "artificial_stress", "kernel_correction")


def elastic_only():
    return cutting.load("baseline", QUICK[:2] + [
        "effects.plasticity=false", "effects.failure=false", "effects.friction=false",
        "effects.elastic_tool=false", "sph.effects.artificial_viscosity=false",
        "sph.effects.conservative_smoothing=false", "sph.effects.particle_shifting=false",
        "sph.effects.mass_scaling=false",
        "fem.effects.element_deletion=false"])


def test_elastic_only_scene_builds_only_elastic_kernels():
    sim = build(elastic_only())
    assert sim.kernels == ["neighbour_search", "velocity_gradient", "continuity",
                           "jaumann_rotation", "hooke_update", "internal_force", "rigid_contact",
                           "kick", "drift"]
    # and allocates no array of an effect that is off
    for name in ("eqps", "wp", "T", "failed", "C", "S", "R", "visc_w", "av", "wsum"):
        assert getattr(sim, name) is None, name


@pytest.mark.parametrize("effect, kernel", [
    ("plasticity", "radial_return"), ("artificial_viscosity", "monaghan_viscosity"),
    ("conservative_smoothing", "conservative_smoothing"),
    ("artificial_stress", "monaghan_artificial_stress"),
    ("kernel_correction", "kernel_correction"), ("mass_scaling", "mass_scaling")])
def test_each_effect_adds_its_kernel(effect, kernel):
    base = elastic_only()
    table = "effects" if effect == "plasticity" else "sph.effects"
    sim = build(cutting.scene.apply_overrides(base, [f"{table}.{effect}=true"]))
    assert kernel in sim.kernels
    assert kernel not in build(base).kernels


def test_baseline_kernels_elastic_tool_with_friction_and_failure():
    k = build(cutting.load("baseline", QUICK[:2])).kernels
    for name in ("radial_return", "hooke_update", "tearing_failure", "body_contact",
                 "coulomb_friction", "monaghan_viscosity", "conservative_smoothing"):
        assert name in k


def test_unknown_effect_is_an_error():
    with pytest.raises(ValueError, match="no effect"):
        engine.Simulation([], {"element_deletion": {}})


def test_neighbour_buffers_grow_on_overflow():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 1e-3, (400, 2))
    h = np.full(400, 0.08e-3)
    body = np.zeros(400, np.int32)
    body[::3] = 1
    nl = NeighbourList(400, cap=2, xcap=1, skin=0.0)
    nl.build(x, h, body)
    assert nl.reallocations >= 1
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    for i in range(400):
        same = set(nl.nbr[i, :nl.nn[i]])
        cross = set(nl.xnbr[i, :nl.xnn[i]])
        near = set(np.flatnonzero((d[i] < 2 * h[0]) & (np.arange(400) != i)))
        assert same == {j for j in near if body[j] == body[i]}
        assert cross == {j for j in near if body[j] != body[i]}


def test_result_folder_and_resume(tmp_path, monkeypatch):
    scene = cutting.load("baseline", QUICK)
    ref = run(scene, tmp_path / "ref", progress=False)
    assert ref["status"] == "complete" and not validate_summary(ref)
    assert (tmp_path / "ref" / "frames.pvd").exists()
    # kill a second run half-way (an exception out of the step), then resume it
    real_step = engine.Simulation.step
    calls = {"n": 0}

    def dying_step(self):
        calls["n"] += 1
        if calls["n"] > ref["steps"] * 0.6:
            raise KeyboardInterrupt
        real_step(self)

    monkeypatch.setattr(engine.Simulation, "step", dying_step)
    with pytest.raises(KeyboardInterrupt):
        run(scene, tmp_path / "cut", progress=False)
    monkeypatch.setattr(engine.Simulation, "step", real_step)
    assert read_summary(tmp_path / "cut") is None
    res = run(scene, tmp_path / "cut", resume=True, progress=False)
    assert res["status"] == "complete"
    assert res["steps"] == ref["steps"]
    h_ref = read_history(tmp_path / "ref" / "history.csv")
    h = read_history(tmp_path / "cut" / "history.csv")
    assert len(h["time"]) == len(h_ref["time"])
    np.testing.assert_allclose(h["time"], h_ref["time"], rtol=1e-12)
    np.testing.assert_allclose(h["external_work"], h_ref["external_work"], rtol=1e-6, atol=1e-9)
