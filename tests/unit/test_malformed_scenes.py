"""Malformed scenes: each gives one SceneError whose message names the file and the key path.

Each case edits the baseline's raw table (base chain resolved), writes it as a standalone
file, and loads it.
"""

import copy

import pytest

from cutting import scene as sc
from cutting.errors import SceneError


def _set(d, path, value):
    keys = path.split(".")
    for k in keys[:-1]:
        d = d.setdefault(k, {})
    if value is _DEL:
        del d[keys[-1]]
    else:
        d[keys[-1]] = value


_DEL = object()

CASES = [
    # (edits {key.path: value}, key expected in the message, words expected)
    ({"colour": "red"}, "colour", "unknown key"),
    ({"tool.rak": "30 deg"}, "tool.rak", "unknown key"),
    ({"tool.rake": _DEL}, "tool.rake", "missing key"),
    ({"workpiece": _DEL}, "workpiece", "missing table"),
    ({"resolution.cells_across_t0": "eight"}, "resolution.cells_across_t0", "integer"),
    ({"workpiece.depth_of_cut": "0.01 kg"}, "workpiece.depth_of_cut", "dimension"),
    ({"workpiece.depth_of_cut": 0.01}, "workpiece.depth_of_cut", "no unit"),
    ({"workpiece.depth_of_cut": "-0.01 in"}, "workpiece.depth_of_cut", "must be >"),
    ({"tool.rake": "95 deg"}, "tool.rake", "must be <"),
    ({"tool.rake": "88 deg"}, "tool.rake", "rake + clearance"),
    ({"tool.rake": "30"}, "tool.rake", "no unit"),
    ({"material.poisson_ratio": 0.5}, "material.poisson_ratio", "must be <"),
    ({"resolution.cells_across_t0": 0}, "resolution.cells_across_t0", "must be >= 1"),
    ({"effects.teleport": True}, "effects.teleport", "unknown effect"),
    ({"effects.plasticity": "yes"}, "effects.plasticity", "true, false or a table"),
    ({"sph.effects.artificial_viscosity": {"gamma": 1.0}},
     "sph.effects.artificial_viscosity.gamma", "unknown parameter"),
    ({"sph.effects.artificial_viscosity": {"alpha": -1.0}},
     "sph.effects.artificial_viscosity.alpha", "must be >= 0"),
    ({"fem.effects.conservative_smoothing": True}, "fem.effects.conservative_smoothing",
     "no effect"),
    ({"fem.effects.element_deletion": {"criterion": "stress"}},
     "fem.effects.element_deletion.criterion", "must be one of"),
    ({"effects.plasticity": False}, "effects.failure", "needs the effect 'plasticity'"),
    ({"material": {"name": "unobtainium"}}, "material.density", "missing key"),
    ({"material": "tool-steel"}, "material", "no flow law"),
    ({"process.travel": "1 in"}, "process.travel", "shorter than"),
    ({"process.friction": -0.1}, "process.friction", "must be >="),
    ({"process.cutting_speed": "10 m"}, "process.cutting_speed", "dimension"),
    ({"tool.elastic": True}, "tool.elastic", "derived"),
    ({"resolution.grading": [{"depth": "0.02 in", "factor": 2},
                             {"depth": "0.01 in", "factor": 4}]},
     "resolution.grading[1]", "deeper"),
    ({"resolution.grading": [{"depth": "0.01 in", "factor": 2, "size": 3}]},
     "resolution.grading[0].size", "unknown key"),
    ({"tool.edge_radius": "0.04 in"}, "tool.edge_radius", "too large"),
    ({"outputs.frames": 2.5}, "outputs.frames", "integer"),
    ({"sph.cfl": 0.0}, "sph.cfl", "must be >"),
    ({"base": "no-such-scene"}, "base", "no scene file or built-in"),
]


@pytest.mark.parametrize("edits, key, words", CASES, ids=[c[1] + ":" + c[2] for c in CASES])
def test_malformed_scene_message(edits, key, words, tmp_path):
    raw, _ = sc.read_raw("baseline")
    raw = copy.deepcopy(raw)
    for path, value in edits.items():
        _set(raw, path, value)
    p = tmp_path / "bad.toml"
    p.write_text(sc.dumps_toml(raw))
    with pytest.raises(SceneError) as e:
        sc.load(p)
    msg = str(e.value)
    assert "\n" not in msg
    assert str(p) in msg, msg
    assert f": {key}: " in msg, msg
    assert words in msg, msg


def test_invalid_toml_names_the_file(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text('name = "x"\n[tool\n')
    with pytest.raises(SceneError) as e:
        sc.load(p)
    assert str(p) in str(e.value) and "not valid TOML" in str(e.value)


def test_base_loop_is_an_error(tmp_path):
    (tmp_path / "a.toml").write_text('base = "b.toml"\nname = "a"\n')
    (tmp_path / "b.toml").write_text('base = "a.toml"\nname = "b"\n')
    with pytest.raises(SceneError) as e:
        sc.load(tmp_path / "a.toml")
    assert "loops" in str(e.value)


@pytest.mark.parametrize("item, key, words", [
    ("tool.rake=95 deg", "tool.rake", "must be <"),
    ("tool.colour=red", "tool.colour", "unknown key"),
    ("resolution.cells_across_t0=-3", "resolution.cells_across_t0", "must be >= 1"),
    ("effects.mass_scaling.factor=0.5", "effects.mass_scaling.factor", "must be >= 1"),
])
def test_overrides_go_through_validation(item, key, words):
    with pytest.raises(SceneError) as e:
        sc.load("baseline", [item])
    msg = str(e.value)
    assert "--set" in msg and key in msg and words in msg, msg


def test_override_syntax_error():
    with pytest.raises(SceneError) as e:
        sc.load("baseline", ["tool.rake"])
    assert "key.path=value" in str(e.value)
