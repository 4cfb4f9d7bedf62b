"""Units: SI inside, quantities with units in scene files, parsed once with pint.

Scene files give dimensional values as strings, ``"0.01 in"``, ``"30e6 psi"``, ``"25 m/s"``,
``"30 deg"``. :func:`parse` turns one into a float in the SI unit of the field, after checking its
dimension. Angles are stored in radians and must carry an angle unit (a bare number is refused,
since ``30`` would silently mean 30 rad).
"""

from __future__ import annotations

from functools import lru_cache

from .errors import SceneError

#: SI unit (as written in resolved scenes) for each dimension used by the scene schema.
SI = {
    "m": "[length]",
    "m/s": "[length] / [time]",
    "Pa": "[mass] / [length] / [time] ** 2",
    "kg/m^3": "[mass] / [length] ** 3",
    "s": "[time]",
    "rad": "",
}

#: Conversion factors to the report's inch–pound units, for display.
INCH = 0.0254  # m
LBF = 4.4482216152605  # N
PSI = LBF / INCH**2  # Pa
LBF_PER_IN = LBF / INCH  # N/m, force per unit width


@lru_cache(maxsize=1)
def registry():
    """The process-wide pint registry (created on first use: pint takes ~0.2 s to start)."""
    import pint

    return pint.UnitRegistry()


def parse(text, unit: str, *, key: str | None = None, file: str | None = None) -> float:
    """Parse ``text`` (e.g. ``"0.01 in"``) and return its magnitude in the SI ``unit``.

    ``unit`` is one of the keys of :data:`SI`. Raises :class:`SceneError` naming ``key`` and
    ``file`` when the text is not a quantity, has no unit, or has the wrong dimension.
    """
    if isinstance(text, bool) or not isinstance(text, (str, int, float)):
        raise SceneError(f"expected a quantity string such as '1 {unit}', got {text!r}",
                         key=key, file=file)
    if not isinstance(text, str):
        raise SceneError(f"{text!r} has no unit: write it as a string with one, e.g. '{text} {unit}'",
                         key=key, file=file)
    ureg = registry()
    try:
        q = ureg.Quantity(text.strip())
    except Exception as exc:  # pint raises several kinds; all mean 'not a quantity'
        raise SceneError(f"cannot read {text!r} as a quantity ({type(exc).__name__}: {exc})",
                         key=key, file=file) from None
    if not hasattr(q, "units") or q.unitless:
        raise SceneError(f"{text!r} has no unit: write e.g. '{text.strip()} {unit}'",
                         key=key, file=file)
    target = ureg.Quantity(1.0, ureg.parse_units(unit.replace("^", "**")))
    if q.dimensionality != target.dimensionality:
        want = SI[unit] or "an angle"
        raise SceneError(f"{text!r} has dimension {q.dimensionality or 'none'}, expected {want} "
                         f"(e.g. '1 {unit}')", key=key, file=file)
    value = float(q.to(target.units).magnitude)
    if value != value or value in (float("inf"), float("-inf")):
        raise SceneError(f"{text!r} is not a finite number", key=key, file=file)
    return value


def format_si(value: float, unit: str) -> str:
    """The inverse of :func:`parse` for resolved scenes: ``repr`` of the float and the SI unit,
    so that parsing the result gives back exactly ``value``."""
    return f"{float(value)!r} {unit}"
