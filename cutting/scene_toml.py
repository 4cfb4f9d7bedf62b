"""Writing TOML: the subset a resolved scene uses (tables, arrays of tables, scalars).

``tomllib`` only reads, so :meth:`cutting.scene.Scene.to_toml` writes with :func:`dumps_toml`.
The output is what :func:`cutting.scene_io.load` reads back to the same scene hash:

* scalars as ``key = value`` — booleans ``true``/``false``, integers as written, floats as their
  ``repr`` (shortest round-tripping form, so a value in SI comes back bit for bit; NaN and
  infinities are refused), strings as JSON strings (for the text a scene holds, valid TOML
  basic strings);
* a nested dict as a ``[section]``, its sub-dicts as dotted ``[a.b]`` sections after it (a
  table holding only sub-tables gets no header of its own); a non-empty list of dicts as an
  array of tables ``[[a.b]]``; any other list, and a dict inside a list, inline (``[1, 2]``,
  ``{ k = v }``);
* bare keys where they are ASCII letters, digits, ``_`` and ``-``; quoted otherwise.
"""

from __future__ import annotations

import json
import math


def dumps_toml(d: dict) -> str:
    """Serialise a nested dict to TOML (tables and arrays of tables as sections)."""
    lines: list[str] = []

    def emit(table: dict, path: list[str]):
        scalars = {k: v for k, v in table.items()
                   if not isinstance(v, dict) and not _is_table_array(v)}
        subs = {k: v for k, v in table.items() if isinstance(v, dict)}
        arrays = {k: v for k, v in table.items() if _is_table_array(v)}
        if path and (scalars or not (subs or arrays)):
            lines.append("")
            lines.append(f"[{'.'.join(map(_toml_key, path))}]")
        for k, v in scalars.items():
            lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
        for k, v in arrays.items():
            for item in v:
                lines.append("")
                lines.append(f"[[{'.'.join(map(_toml_key, [*path, k]))}]]")
                for ik, iv in item.items():
                    lines.append(f"{_toml_key(ik)} = {_toml_value(iv)}")
        for k, v in subs.items():
            emit(v, [*path, k])

    emit(d, [])
    return "\n".join(lines).lstrip("\n") + "\n"


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write {v!r} to TOML")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _toml_key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() and k.isascii() else json.dumps(k)


def _is_table_array(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)
