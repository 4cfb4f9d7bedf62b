"""Units: quantity strings parse to SI once; wrong dimensions and missing units are errors."""

import math

import pytest

from cutting import units
from cutting.errors import SceneError


@pytest.mark.parametrize("text, unit, si", [
    ("0.01 in", "m", 0.000254),
    ("30e6 psi", "Pa", 30e6 * 6894.757293168361),
    ("42.4 ksi", "Pa", 42.4e3 * 6894.757293168361),
    ("25 m/s", "m/s", 25.0),
    ("1500 m/min", "m/s", 25.0),
    ("30 deg", "rad", math.radians(30)),
    ("-45 degree", "rad", math.radians(-45)),
    ("2.7 g/cm^3", "kg/m^3", 2700.0),
    ("68.9 GPa", "Pa", 68.9e9),
])
def test_parse_to_si(text, unit, si):
    assert units.parse(text, unit) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("text, unit, words", [
    ("0.01 s", "m", "dimension"),
    ("30", "rad", "no unit"),
    (30.0, "rad", "no unit"),
    (0.01, "m", "no unit"),
    ("twelve", "m", "cannot read"),
    ("5 kg", "Pa", "dimension"),
    (True, "m", "expected a quantity"),
])
def test_parse_errors_name_the_key(text, unit, words):
    with pytest.raises(SceneError) as e:
        units.parse(text, unit, key="tool.rake", file="f.toml")
    assert words in str(e.value)
    assert str(e.value).startswith("f.toml: tool.rake: ")


def test_format_si_round_trips():
    for v, u in ((0.000254, "m"), (math.radians(30), "rad"), (2.068e11, "Pa")):
        assert units.parse(units.format_si(v, u), u) == v
