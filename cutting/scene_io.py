"""Reading scenes: TOML files, ``base =`` merging, ``--set`` overrides, validation into a Scene.

The steps of :func:`load`, each of which raises one :class:`~cutting.errors.SceneError` naming
the file and the key path:

1. **locate** (:func:`read_raw`): a reference is a path to a ``.toml`` file (relative to the
   file that names it, for a ``base``) or the name of a built-in scene (:func:`builtin_names`,
   the files shipped in ``cutting/scenes``);
2. **merge** the ``base`` chain: ``base = "NAME"`` starts from that scene, and the file's own
   keys override it — tables merge key by key, anything else (arrays of tables included, so
   ``[[resolution.grading]]`` is replaced as a whole) is replaced; a chain that loops is refused;
3. **override** (:func:`from_raw`): each ``--set key.path=value`` (:func:`parse_override`; the
   value read as a TOML value if it is one, else as a string) sets one key of the merged table,
   creating the tables on its path; an error at an overridden key is reported as
   ``FILE (--set KEY)``;
4. **build** the frozen :class:`~cutting.scene.Scene` from the raw tables: unknown top-level
   keys refused, each table read by its dataclass's field specifications (:mod:`cutting.spec`),
   effects by the registry (:mod:`cutting.effects`), materials by :mod:`cutting.material`; the
   dataclasses' own ``__post_init__`` checks the cross-table rules.

:func:`apply_overrides` runs steps 3–4 again from a scene's resolved table
(:meth:`~cutting.scene.Scene.to_dict`), so ``apply_overrides(s, [])`` has ``s.hash``.
"""

from __future__ import annotations

import copy
import tomllib
from importlib import resources
from pathlib import Path

from . import effects as fx
from . import material as mat
from . import spec
from . import tool as tl
from .errors import SceneError
from .scene import FEMSettings, Outputs, Process, Resolution, Scene, SPHSettings, Workpiece, Zone
from .separation import Separation

_TOP_KEYS = ("base", "name", "description", "material", "tool", "workpiece", "process",
             "resolution", "effects", "separation", "sph", "fem", "outputs")

def builtin_names() -> list[str]:
    """Names of the built-in scenes (the TOML files shipped in ``cutting/scenes``)."""
    root = resources.files("cutting.scenes")
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def builtin_path(name: str) -> Path:
    """Path of the built-in scene ``name`` (whether or not it exists)."""
    return Path(str(resources.files("cutting.scenes") / f"{name}.toml"))


def _read_toml(path: Path, label: str) -> dict:
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise SceneError("no such file", file=label) from None
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"not valid TOML: {exc}", file=label) from None
    except UnicodeDecodeError as exc:
        raise SceneError(f"not UTF-8 text (byte {exc.start}): a scene file is TOML, which is "
                         "UTF-8", file=label) from None
    except OSError as exc:
        raise SceneError(f"cannot read: {exc.strerror}", file=label) from None


def _locate(ref: str, relative_to: Path | None = None) -> tuple[Path, str]:
    """A scene reference (built-in name or path) to (path, label for messages)."""
    p = Path(ref)
    if relative_to is not None and not p.is_absolute():
        cand = relative_to.parent / p
        if cand.suffix == ".toml" or cand.exists():
            return cand, str(cand)
    if p.suffix == ".toml" or p.exists():
        return p, str(p)
    if ref in builtin_names():
        return builtin_path(ref), f"{ref} (built-in {builtin_path(ref)})"
    raise SceneError(f"no scene file or built-in scene named {ref!r} "
                     f"(built-ins: {', '.join(builtin_names())})", file=ref)


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def read_raw(ref: str, *, _seen: tuple = ()) -> tuple[dict, str]:
    """The merged raw table of a scene (its ``base`` chain resolved) and its label."""
    path, label = _locate(ref, Path(_seen[-1]) if _seen else None)
    key = str(path.resolve())
    if key in _seen:
        raise SceneError("base chain loops back to this file", file=label, key="base")
    raw = _read_toml(path, label)
    if "base" in raw:
        if not isinstance(raw["base"], str):
            raise SceneError("expected a scene name or path", file=label, key="base")
        try:
            _locate(raw["base"], path)
        except SceneError as exc:
            raise SceneError(exc.message, file=label, key="base") from None
        parent, _ = read_raw(raw["base"], _seen=(*_seen, key))
        raw = _merge(parent, {k: v for k, v in raw.items() if k != "base"})
    return raw, label


def parse_override(item: str) -> tuple[list[str], object]:
    """``"tool.rake=-45 deg"`` → (["tool", "rake"], "-45 deg"); the value is read as a TOML
    value if it is one (numbers, booleans, quoted strings, inline tables), else as a string."""
    if "=" not in item:
        raise SceneError(f"expected key.path=value, got {item!r}", file="--set")
    key, _, text = item.partition("=")
    key = key.strip()
    _check_utf8(key, "key path")
    _check_utf8(text, "value", key=key)
    if not key or any(not part for part in key.split(".")):
        raise SceneError(f"bad key path in {item!r}", file="--set")
    text = text.strip()
    try:
        value = tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        value = text
    return key.split("."), value


def _check_utf8(text: str, what: str, key: str | None = None) -> None:
    """Refuse a ``--set`` key or value that was not UTF-8 on the command line: Python hands
    such argv bytes over as lone surrogates (U+DC80–U+DCFF, PEP 383), which no scene, TOML
    file or result folder can hold."""
    for k, ch in enumerate(text):
        if "\udc80" <= ch <= "\udcff":
            raise SceneError(f"the {what} is not UTF-8 text (byte 0x{ord(ch) - 0xDC00:02x} at "
                             f"character {k}): give it in UTF-8", file="--set", key=key)


def _set_path(raw: dict, path: list[str], value):
    """``raw[path[0]]...[path[-1]] = value``, creating the tables on the way (a ``true`` effect
    becomes a table of parameters)."""
    node = raw
    for part in path[:-1]:
        nxt = node.get(part)
        if nxt is None or nxt is True:
            nxt = node[part] = {}
        if not isinstance(nxt, dict):
            raise SceneError(f"{'.'.join(path)}: {part!r} is not a table", file="--set")
        node = nxt
    node[path[-1]] = value


def from_raw(raw: dict, label: str, overrides=()) -> Scene:
    """Validate a raw (merged) table into a :class:`Scene`; ``overrides`` as for :func:`load`."""
    raw = copy.deepcopy(raw)
    set_keys = set()
    for item in overrides:
        path, value = parse_override(item)
        _set_path(raw, path, value)
        set_keys.add(".".join(path))
    try:
        return _build_scene(raw, label)
    except SceneError as exc:
        if exc.key and any(exc.key == k or exc.key.startswith(k + ".") for k in set_keys):
            raise SceneError(exc.message, file=f"{label} (--set {exc.key})", key=exc.key) from None
        raise


def _section(raw, key, label, required=True):
    if key not in raw:
        if required:
            raise SceneError("missing table", file=label, key=key)
        return {}
    if not isinstance(raw[key], dict):
        raise SceneError(f"expected a table, got {raw[key]!r}", file=label, key=key)
    return raw[key]


def _build_scene(raw: dict, label: str) -> Scene:
    for k in raw:
        if k not in _TOP_KEYS:
            raise SceneError(f"unknown key (known top-level keys: {', '.join(_TOP_KEYS)})",
                             file=label, key=k)

    def part(key, fn):
        try:
            return fn()
        except SceneError as exc:
            raise exc.located(file=label, prefix=key) from None

    for k in ("name", "description"):
        if k in raw and not isinstance(raw[k], str):
            raise SceneError("expected a string", file=label, key=k)
    name = raw.get("name")
    if not name:
        raise SceneError("missing key (the scene's name)", file=label, key="name")

    effects_raw = _section(raw, "effects", label, False)
    sph_raw = dict(_section(raw, "sph", label, False))
    fem_raw = dict(_section(raw, "fem", label, False))
    tool_raw = dict(_section(raw, "tool", label))
    workpiece_raw = _section(raw, "workpiece", label)
    process_raw = _section(raw, "process", label)
    res_raw = dict(_section(raw, "resolution", label))
    outputs_raw = _section(raw, "outputs", label, False)
    sep_raw = _section(raw, "separation", label, False)
    if "material" not in raw:
        raise SceneError("missing table", file=label, key="material")

    shared = part("effects", lambda: fx.parse_table(effects_raw, engine=None, prefix=""))
    sph_fx = part("sph", lambda: fx.parse_table(sph_raw.pop("effects", {}), engine="sph",
                                                prefix="effects"))
    fem_fx = part("fem", lambda: fx.parse_table(fem_raw.pop("effects", {}), engine="fem",
                                                prefix="effects"))
    material = part("material", lambda: mat.from_table(raw["material"]))
    tool_mat = part("tool.material", lambda: mat.from_table(tool_raw.pop("material",
                                                                         "tool-steel")))
    tool = part("tool", lambda: tl.from_table(tool_raw, tool_mat,
                                              elastic="elastic_tool" in shared))
    workpiece = part("workpiece", lambda: spec.build(Workpiece, workpiece_raw))
    process = part("process", lambda: spec.build(Process, process_raw))
    grading_raw = res_raw.pop("grading", [])
    if not isinstance(grading_raw, list):
        raise SceneError("expected an array of tables ([[resolution.grading]])", file=label,
                         key="resolution.grading")
    zones = tuple(part(f"resolution.grading[{k}]", lambda z=z: spec.build(Zone, z))
                  for k, z in enumerate(grading_raw))
    resolution = part("resolution", lambda: spec.build(Resolution, res_raw, grading=zones))
    outputs = part("outputs", lambda: spec.build(Outputs, outputs_raw))
    separation = part("separation", lambda: spec.build(Separation, sep_raw))
    own_sep = {}
    for method, table in (("sph", sph_raw), ("fem", fem_raw)):
        if "separation" in table:
            own = table.pop("separation")
            own_sep[method] = part(f"{method}.separation", lambda own=own: spec.build(Separation,
                                                                                      own))
    sph = part("sph", lambda: spec.build(SPHSettings, sph_raw))
    fem = part("fem", lambda: spec.build(FEMSettings, fem_raw))
    return Scene(name=name, description=raw.get("description", ""), material=material,
                 tool=tool, workpiece=workpiece, process=process, resolution=resolution,
                 effects=shared, sph_effects=sph_fx, fem_effects=fem_fx, sph=sph, fem=fem,
                 outputs=outputs, separation=separation, sph_separation=own_sep.get("sph"),
                 fem_separation=own_sep.get("fem"), source=label)


def load(ref: str | Path, overrides=()) -> Scene:
    """Load a scene from a TOML path or a built-in name, apply ``--set`` style ``overrides``
    (``"key.path=value"``), validate, and return the frozen :class:`Scene`."""
    raw, label = read_raw(str(ref))
    return from_raw(raw, label, overrides)


def apply_overrides(scene: Scene, overrides) -> Scene:
    """``scene`` with ``--set`` style overrides applied (validated anew)."""
    return from_raw(scene.to_dict(), scene.source or scene.name, overrides)
