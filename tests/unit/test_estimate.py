"""The run-size estimate (cutting.estimate): counts against the engines' real counts, the step
against the engines' own first step, the largest resolution that fits, the refusal."""

import io
import math

import pytest

from cutting import estimate as est
from cutting import scene as sc
from cutting.errors import SceneError
from studies.run import estimate

GIB = 1024 ** 3


def _sph_counts(scene):
    from sph.builder import tool_layout, workpiece_layout

    return len(workpiece_layout(scene)[0]), len(tool_layout(scene.tool, scene.fine_spacing))


@pytest.mark.parametrize("res", [4, 8, 16])
def test_sph_counts_match_the_lattices(res):
    """SPH fills the workpiece bands and the tool outline with square lattices of the band's
    spacing, so the estimate (area / spacing² per band; tool area / s²) is the count to the
    rounding of the lattice rows: within 1 % for each body."""
    s = sc.load("baseline").with_resolution(res)
    work, tool = _sph_counts(s)
    c = est.counts(s, "sph")
    assert c["workpiece"] == pytest.approx(work, rel=0.01)
    assert c["tool"] == pytest.approx(tool, rel=0.01)
    assert est.counts(sc.load("baseline-rigid").with_resolution(res), "sph")["tool"] == 0


@pytest.mark.fem
@pytest.mark.parametrize("res", [8, 16, 24])
def test_fem_counts_match_the_mesh(res):
    """The gmsh mesh of the scene: total cells within 10 % of the estimate."""
    from mpi4py import MPI  # noqa: F401

    from fem import mesh as fmesh

    s = sc.load("baseline").with_resolution(res)
    n = len(fmesh.scene_mesh(s).cell_tags.values)
    assert sum(est.counts(s, "fem").values()) == pytest.approx(n, rel=0.10)


@pytest.mark.parametrize("name", ["baseline", "baseline-rigid"])
def test_sph_step_is_the_engines_first_step(name):
    """The estimate's step is the engine's rule (sph.engine.cfl_step) on the fine spacing:
    CFL · h_over_dx · s / (c + V) — the step of the built simulation (its lattice spacing is
    √(sx sy), within 1e-3 of s)."""
    from sph.builder import build
    from sph.run import estimated_dt

    s = sc.load(name).with_resolution(4)
    dt = estimated_dt(s)
    assert build(s).dt == pytest.approx(dt, rel=1e-3)
    m = s.material
    assert dt == pytest.approx(s.sph.cfl * s.sph.h_over_dx * s.fine_spacing
                               / (max(m.wave_speed, s.tool.material.wave_speed if name ==
                                      "baseline" else 0) + s.process.cutting_speed))


@pytest.mark.fem
@pytest.mark.parametrize("res", [8, 16])
def test_fem_step_within_30_percent_of_the_models_first_step(res):
    """fem.timestep.estimated_dt (the model's rule on the ideal fine cell) times the measured
    DT_FACTOR against the first stable step of the built model."""
    from mpi4py import MPI  # noqa: F401

    from fem.run import FEEngine

    s = sc.load("baseline").with_resolution(res)
    e = estimate(s, "fem")
    assert e.dt == pytest.approx(FEEngine(s).dt, rel=0.30)


def test_steps_and_wall_time_follow_the_step_and_rate():
    """steps = ⌈duration / Δt⌉, wall = steps × count / rate; halving the spacing doubles the
    steps (Δt ∝ s) and quadruples the count."""
    a = estimate(sc.load("baseline").with_resolution(8), "sph")
    b = estimate(sc.load("baseline").with_resolution(16), "sph")
    s = sc.load("baseline")
    assert a.steps == math.ceil(s.process.duration / a.dt)
    assert a.wall_s == pytest.approx(a.steps * a.n / est.RATE["sph"])
    assert b.steps == pytest.approx(2 * a.steps, rel=0.01)
    assert b.n == pytest.approx(4 * a.n, rel=0.01)
    assert all(w in a.describe() for w in (f"{a.n:,} particles", "MiB", f"{a.steps:,} steps"))


@pytest.mark.parametrize("method", ["sph", "fem"])
@pytest.mark.parametrize("avail_gib", [0.5, 2.0, 16.0])
def test_largest_fitting_resolution_brackets_the_available_memory(method, avail_gib):
    """memory(r_max) ≤ available < memory(r_max + 1)."""
    s = sc.load("baseline")
    avail = avail_gib * GIB
    r = est.largest_fitting(s, method, avail)
    assert est.memory_bytes(s.with_resolution(r), method) <= avail
    assert est.memory_bytes(s.with_resolution(r + 1), method) > avail


def test_nothing_fits_below_the_floor():
    s = sc.load("baseline")
    assert est.largest_fitting(s, "sph", 0.5 * est.MEMORY["sph"][0]) is None


def test_check_refuses_names_the_largest_and_force_overrides():
    s = sc.load("baseline").with_resolution(400)
    e = estimate(s, "sph")
    avail = 2.0 * GIB
    with pytest.raises(SceneError) as err:
        est.check(s, "sph", e, available=avail)
    best = est.largest_fitting(s, "sph", avail)
    assert err.value.key == "resolution.cells_across_t0"
    assert f"the largest resolution that fits is {best}" in str(err.value)
    assert f"{e.memory / GIB:.2f} GiB" in str(err.value) and "--force" in str(err.value)
    est.check(s, "sph", e, available=avail, force=True)  # no error
    est.check(s, "sph", e, available=e.memory)           # exactly fits


def test_available_memory_reads_meminfo_or_falls_back(monkeypatch):
    with open("/proc/meminfo") as f:
        total = int(next(ln for ln in f if ln.startswith("MemTotal:")).split()[1]) * 1024
    assert 0 < est.available_memory() <= total

    def no_meminfo(*a, **k):
        raise OSError("no /proc")

    monkeypatch.setattr("builtins.open", no_meminfo)
    assert 0 < est.available_memory() <= total


def test_study_cases_that_cannot_fit_are_refused_not_run(tmp_path):
    from studies.runner import Case, run_cases

    case = Case(sc.load("baseline").with_resolution(4096), "sph")
    out = run_cases([case], tmp_path, stream=io.StringIO())
    assert out[case]["status"] == "refused"
    assert "largest resolution that fits" in out[case]["error"]
    assert "cutbench run --force" in out[case]["error"]
    assert not case.folder(tmp_path).exists()


def test_parallel_study_cases_share_the_memory(tmp_path, monkeypatch):
    """With --jobs 2 each case may use half the available memory: a case needing m with 1.5 m
    available is refused, its message naming the share."""
    from studies.runner import Case, run_cases

    case = Case(sc.load("baseline").with_resolution(4), "sph")
    m = estimate(case.scene, "sph").memory
    monkeypatch.setattr(est, "available_memory", lambda: 1.5 * m)
    out = run_cases([case], tmp_path, jobs=2, stream=io.StringIO())
    assert out[case]["status"] == "refused"
    assert "to each of 2 parallel cases" in out[case]["error"]
