"""Scenes: built-ins load, round-trip through the resolved TOML, hash stably, merge `base`,
take `--set` overrides through the same validation, and give effects per method."""

import math
import subprocess
import sys

import pytest

from cutting import scene as sc
from cutting.errors import SceneError

REQUIRED = ["baseline", "rake0", "rake-30", "rake-45", "rake30-round", "fig2-death-low",
            "fig2-death-high"]


def test_required_builtins_exist_and_load():
    names = sc.builtin_names()
    for n in REQUIRED:
        assert n in names
    grid = [n for n in names if n.startswith("fig3-")]
    assert len(grid) >= 9
    for n in names:
        s = sc.load(n)
        assert s.name == n
        for m in ("sph", "fem"):
            s.check_method(m)


def test_baseline_values():
    """The baseline is the report's: +30° rake, t0 = 0.01 in, sharp elastic tool, μ = 0.5."""
    s = sc.load("baseline")
    assert s.tool.rake == pytest.approx(math.radians(30))
    assert s.t0 == pytest.approx(0.000254)
    assert s.tool.edge_radius == 0.0
    assert s.tool.elastic and "elastic_tool" in s.effects
    assert s.process.friction == 0.5
    assert s.tool.material.youngs_modulus == pytest.approx(30e6 * 6894.757293168361)
    assert sc.load("rake-45").tool.rake == pytest.approx(math.radians(-45))
    assert sc.load("rake30-round").tool.edge_radius > 0
    lo, hi = sc.load("fig2-death-low"), sc.load("fig2-death-high")
    crit = [x.effects_for("fem")["element_deletion"]["critical"] for x in (lo, hi)]
    assert crit[0] < crit[1]
    assert all(x.effects_for("fem")["element_deletion"]["criterion"] == "eqps" for x in (lo, hi))


@pytest.mark.parametrize("name", sc.builtin_names())
def test_round_trip_keeps_hash(name, tmp_path):
    s = sc.load(name)
    p = tmp_path / "resolved.toml"
    p.write_text(s.to_toml())
    r = sc.load(p)
    assert r.hash == s.hash
    assert r == s  # frozen dataclasses compare by value (source excluded)


def test_hash_stable_across_processes_and_insensitive_to_spelling(tmp_path):
    """Same content → same hash in a fresh interpreter; '0.254 mm' hashes like '0.01 in';
    name/description do not count; a physical change does."""
    base = sc.load("baseline")
    code = "import cutting.scene as s; print(s.load('baseline').hash)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == base.hash
    p = tmp_path / "x.toml"
    p.write_text('base = "baseline"\nname = "other"\ndescription = "words"\n'
                 '[workpiece]\ndepth_of_cut = "0.254 mm"\n')
    assert sc.load(p).hash == base.hash
    assert sc.load("baseline", ["process.friction=0.4"]).hash != base.hash
    assert len(base.hash) == 16


def test_base_merge_relative_path_and_overrides(tmp_path):
    (tmp_path / "parent.toml").write_text('base = "baseline"\nname = "parent"\n'
                                          '[tool]\nrake = "10 deg"\n')
    (tmp_path / "child.toml").write_text('base = "parent.toml"\nname = "child"\n'
                                         '[process]\nfriction = 0.3\n')
    c = sc.load(tmp_path / "child.toml", ["tool.edge_radius=0.001 in", "outputs.frames=3",
                                          "effects.friction=false"])
    assert c.tool.rake == pytest.approx(math.radians(10))
    assert c.process.friction == 0.3
    assert c.tool.edge_radius == pytest.approx(0.0000254)
    assert c.outputs.frames == 3
    assert "friction" not in c.effects
    assert c.tool.clearance == pytest.approx(math.radians(5))  # from baseline


def test_effects_per_method():
    s = sc.load("baseline")
    sph, fem = s.effects_for("sph"), s.effects_for("fem")
    assert {"plasticity", "failure", "friction", "elastic_tool"} <= set(sph) & set(fem)
    assert sph["artificial_viscosity"] == {"alpha": 1.0, "beta": 2.0}
    assert fem["artificial_viscosity"] == {"linear": 0.06, "quadratic": 1.2}
    assert "conservative_smoothing" in sph and "conservative_smoothing" not in fem
    assert fem["element_deletion"] == {"criterion": "eqps", "critical": 0.5}
    elastic_only = sc.load("baseline", ["effects.plasticity=false", "effects.failure=false",
                                        "fem.effects.element_deletion=false"])
    assert "plasticity" not in elastic_only.effects_for("sph")


def test_engine_lacking_a_shared_effect_is_a_clear_error(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text('base = "baseline"\nname = "s"\n[effects]\nkernel_correction = true\n')
    with pytest.raises(SceneError) as e:
        sc.load(p)
    msg = str(e.value)
    assert ": effects.kernel_correction: " in msg and "fem" in msg and str(p) in msg


def test_grading_and_spacing():
    s = sc.load("baseline")
    h = s.fine_spacing
    assert h == pytest.approx(0.000254 / 8)
    assert s.resolution.spacing_at(0.0001, s.t0) == h
    assert s.resolution.spacing_at(-0.0003, s.t0) == 2 * h
    assert s.resolution.spacing_at(-0.0006, s.t0) == 4 * h
    x0, x1, y0, y1 = s.workpiece_box()
    bands = s.resolution.bands(s.t0, y0)
    assert bands[0][1] == y1 and bands[-1][0] == y0
    assert [b[2] / h for b in bands] == [1, 2, 4]
    assert x1 < 0 and x1 - x0 == pytest.approx(s.workpiece.length)
    assert s.with_resolution(16).fine_spacing == pytest.approx(h / 2)


def test_workpiece_front_clears_a_forward_leaning_rake_face():
    """At −45° the rake face leans over the cut (x = −t0 at y = t0): the workpiece starts
    in front of it."""
    s = sc.load("rake-45")
    x0, x1, y0, y1 = s.workpiece_box()
    assert x1 < -s.t0
    d, _ = s.tool.sdf([[x1, 0.0], [x1, s.t0], [x1, 0.5 * s.t0]])
    assert (d > 0).all()
