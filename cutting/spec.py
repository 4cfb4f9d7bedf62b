"""Field specifications shared by the frozen configuration dataclasses and the TOML loader.

Each configuration field is declared once, with its unit, range and one-line meaning
(:func:`quantity`, :func:`number`, :func:`integer`, :func:`text`, :func:`choice`,
:func:`flag`, and
:func:`nested` for a sub-table its owner reads). The same
declaration drives

* validation in ``__post_init__`` (:func:`check`), so a dataclass built in Python is checked
  exactly like one read from a file;
* reading a TOML table (:func:`build`): unknown keys, missing keys, wrong types and bad units each
  raise one :class:`~cutting.errors.SceneError` naming the key path;
* writing the resolved scene back in SI (:func:`dump`), which :func:`build` reads back unchanged.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from . import units
from .errors import SceneError

_MISSING = dataclasses.MISSING


def _field(kind: str, doc: str, default, **meta):
    meta.update(kind=kind, doc=doc)
    if default is _MISSING:
        return dataclasses.field(metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def quantity(unit: str, doc: str, default=_MISSING, **bounds):
    """A dimensional float stored in the SI ``unit`` (a key of :data:`cutting.units.SI`).
    ``bounds``: any of ``gt, ge, lt, le`` in SI."""
    return _field("quantity", doc, default, unit=unit, **bounds)


def number(doc: str, default=_MISSING, **bounds):
    """A dimensionless float (an int in the file is accepted)."""
    return _field("number", doc, default, **bounds)


def integer(doc: str, default=_MISSING, **bounds):
    """An integer."""
    return _field("integer", doc, default, **bounds)


def text(doc: str, default=_MISSING):
    """Free text (names, descriptions)."""
    return _field("text", doc, default)


def choice(doc: str, options: tuple, default=_MISSING):
    """One of ``options`` (strings)."""
    return _field("choice", doc, default, options=tuple(options))


def flag(doc: str, default=_MISSING):
    """A boolean."""
    return _field("flag", doc, default)


def nested(doc: str, default=_MISSING):
    """A sub-table (another dataclass); read by the owner's builder, not by :func:`build`."""
    return _field("nested", doc, default)


def _fmt(value: float, meta: dict) -> str:
    if meta["kind"] == "quantity" and meta["unit"] == "rad":
        return f"{math.degrees(value):.6g} deg"
    if meta["kind"] == "quantity":
        return f"{value:.6g} {meta['unit']}"
    return f"{value:.6g}"


def check_value(name: str, value, meta: dict):
    """Check one value against its declaration; raise ``SceneError(key=name)`` if it fails."""
    kind = meta["kind"]
    if kind in ("quantity", "number", "integer"):
        if kind == "integer" and (isinstance(value, bool) or not isinstance(value, int)):
            raise SceneError(f"expected an integer, got {value!r}", key=name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SceneError(f"expected a number, got {value!r}", key=name)
        if not math.isfinite(value):
            raise SceneError(f"must be finite, got {value!r}", key=name)
        for op, test, word in (("gt", lambda a, b: a > b, ">"), ("ge", lambda a, b: a >= b, ">="),
                               ("lt", lambda a, b: a < b, "<"), ("le", lambda a, b: a <= b, "<=")):
            if op in meta and not test(value, meta[op]):
                raise SceneError(f"must be {word} {_fmt(meta[op], meta)}, got {_fmt(value, meta)}",
                                 key=name)
    elif kind == "choice":
        if value not in meta["options"]:
            raise SceneError(f"must be one of {', '.join(map(repr, meta['options']))}, "
                             f"got {value!r}", key=name)
    elif kind == "text":
        if not isinstance(value, str):
            raise SceneError(f"expected a string, got {value!r}", key=name)
    elif kind == "flag":
        if not isinstance(value, bool):
            raise SceneError(f"expected true or false, got {value!r}", key=name)


def check(obj) -> None:
    """Validate every declared field of the dataclass instance ``obj`` (call in ``__post_init__``)."""
    for f in dataclasses.fields(obj):
        if "kind" in f.metadata and f.metadata["kind"] != "nested":
            value = getattr(obj, f.name)
            if value is None and f.default is None:
                continue  # optional and not given
            check_value(f.name, value, f.metadata)


def parse_value(name: str, raw, meta: dict):
    """A raw TOML value to the stored value of a field (units parsed to SI), then checked."""
    kind = meta["kind"]
    if kind == "quantity":
        value = units.parse(raw, meta["unit"], key=name)
    elif kind == "number":
        if isinstance(raw, bool) or not isinstance(raw, (int, float)):
            raise SceneError(f"expected a plain number, got {raw!r}", key=name)
        value = float(raw)
    else:
        value = raw
    check_value(name, value, meta)
    return value


def build(cls, table, *, exclude: tuple[str, ...] = (), **given):
    """Build dataclass ``cls`` from the TOML ``table``.

    Fields in ``given`` are supplied by the caller (nested tables it built itself); fields in
    ``exclude`` must not appear in the table (they are derived elsewhere). Errors carry the bare
    field name as key; the caller prefixes the table's path.
    """
    if not isinstance(table, dict):
        raise SceneError(f"expected a table, got {table!r}")
    fields = {f.name: f for f in dataclasses.fields(cls) if "kind" in f.metadata}
    for key in table:
        if key in exclude:
            raise SceneError(f"is derived, not set here ({fields[key].metadata['doc']})", key=key)
        if key not in fields:
            known = sorted(k for k in fields if k not in exclude)
            raise SceneError(f"unknown key (known keys: {', '.join(known)})", key=key)
    kwargs = dict(given)
    for name, f in fields.items():
        if name in given or name in exclude or f.metadata["kind"] == "nested":
            continue
        if name in table:
            kwargs[name] = parse_value(name, table[name], f.metadata)
        elif f.default is _MISSING:
            raise SceneError(f"missing key ({f.metadata['doc']})", key=name)
    try:
        return cls(**kwargs)
    except SceneError:
        raise
    except (TypeError, ValueError) as exc:
        raise SceneError(str(exc)) from None


def dump(obj) -> dict[str, Any]:
    """The declared fields of ``obj`` as a TOML-ready dict in SI (quantities as strings with
    their SI unit); nested dataclasses are left to the caller."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        meta = f.metadata
        if "kind" not in meta or meta["kind"] == "nested":
            continue
        value = getattr(obj, f.name)
        if value is None:
            continue
        out[f.name] = units.format_si(value, meta["unit"]) if meta["kind"] == "quantity" else value
    return out

