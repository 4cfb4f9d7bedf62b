"""The scene: one orthogonal-cutting problem, read by both engines.

A scene is a TOML file (see ``cutting/scenes/baseline.toml``, a commented template) with the
tables ``[material]``, ``[tool]``, ``[workpiece]``, ``[process]``, ``[resolution]``,
``[effects]``, ``[outputs]``, and the per-method numerics ``[sph]`` / ``[fem]`` (each with its own
``effects`` sub-table). Dimensional values are strings with units (``"0.01 in"``); everything is
held in SI. ``base = "NAME"`` (a built-in name or a path relative to the file) starts from
another scene and overrides what the file says (tables merge key by key; arrays are replaced).

:func:`load` reads, merges ``--set`` overrides (``key.path=value``, parsed as a TOML value, else
as a string) and validates: every problem raises one :class:`~cutting.errors.SceneError` that
names the file and the key path. The result is a frozen :class:`Scene` with a stable content
hash (:attr:`Scene.hash`) for caching; :meth:`Scene.to_toml` writes the resolved scene in SI,
which :func:`load` reads back to the same hash.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from . import effects as fx
from . import material as mat
from . import spec
from . import tool as tl
from .errors import SceneError
from .material import Material
from .tool import Tool

HASH_VERSION = "cutbench-scene-1"


@dataclass(frozen=True, kw_only=True)
class Workpiece:
    """The block being cut: ``x ∈ [x_front − length, x_front]``, ``y ∈ [t0 − height, t0]``.

    The layer above the cut line (``0 < y < t0``) becomes the chip.
    """

    length: float = spec.quantity("m", "workpiece length along the cut", gt=0.0)
    height: float = spec.quantity("m", "workpiece height, top surface to the driven bottom edge",
                                  gt=0.0)
    depth_of_cut: float = spec.quantity("m", "depth of cut t0 (uncut chip thickness)", gt=0.0)

    def __post_init__(self):
        spec.check(self)
        if self.height <= self.depth_of_cut:
            raise SceneError("must exceed depth_of_cut (material is needed below the cut line)",
                             key="height")


@dataclass(frozen=True, kw_only=True)
class Process:
    """Kinematics of the cut: the workpiece moves at ``cutting_speed`` in +x for ``travel``."""

    cutting_speed: float = spec.quantity("m/s", "cutting speed V (workpiece relative to tool)",
                                         gt=0.0, le=1000.0)
    travel: float = spec.quantity("m", "tool travel relative to the workpiece", gt=0.0)
    friction: float = spec.number("Coulomb friction coefficient μ on the tool faces (used with "
                                  "the friction effect)", 0.5, ge=0.0, le=2.0)

    @property
    def duration(self) -> float:
        """Simulated time travel / V [s]."""
        return self.travel / self.cutting_speed


@dataclass(frozen=True, kw_only=True)
class Zone:
    """A grading band: below ``depth`` under the cut line, spacing is ``factor`` × the fine one."""

    depth: float = spec.quantity("m", "depth below the cut line where the band starts", gt=0.0)
    factor: int = spec.integer("spacing multiplier of the band relative to the fine zone",
                               ge=2, le=64)

    def __post_init__(self):
        spec.check(self)


@dataclass(frozen=True, kw_only=True)
class Resolution:
    """One resolution for both methods: cells (particles or elements) across t0 in the fine
    zone, and grading bands below the cut line (the report's "mesh transition")."""

    cells_across_t0: int = spec.integer("particles / elements across the depth of cut in the "
                                        "fine zone", ge=1, le=4096)
    grading: tuple[Zone, ...] = spec.nested("grading bands, deepest last", ())

    def __post_init__(self):
        spec.check(self)
        for k in range(1, len(self.grading)):
            a, b = self.grading[k - 1], self.grading[k]
            if not (b.depth > a.depth and b.factor > a.factor):
                raise SceneError("grading bands must go deeper with growing factors",
                                 key=f"grading[{k}]")

    def fine_spacing(self, t0: float) -> float:
        """Fine-zone spacing t0 / cells_across_t0 [m]."""
        return t0 / self.cells_across_t0

    def spacing_at(self, y: float, t0: float) -> float:
        """Target spacing [m] at height ``y`` (cut line at 0): the same for SPH and FE."""
        factor = 1
        for z in self.grading:
            if y < -z.depth:
                factor = z.factor
        return self.fine_spacing(t0) * factor

    def bands(self, t0: float, y_bottom: float) -> list[tuple[float, float, float]]:
        """(y_low, y_high, spacing) from the top surface ``t0`` down to ``y_bottom``."""
        tops = [t0] + [-z.depth for z in self.grading if -z.depth > y_bottom]
        factors = [1] + [z.factor for z in self.grading if -z.depth > y_bottom]
        out = []
        for k, top in enumerate(tops):
            low = tops[k + 1] if k + 1 < len(tops) else y_bottom
            out.append((low, top, self.fine_spacing(t0) * factors[k]))
        return out


@dataclass(frozen=True, kw_only=True)
class Outputs:
    """What a run writes besides summary.json."""

    frames: int = spec.integer("VTK frames over the run (.vtu + .pvd)", 20, ge=1, le=100000)
    history_samples: int = spec.integer("rows of history.csv over the run", 400, ge=10,
                                        le=10_000_000)

    def __post_init__(self):
        spec.check(self)


@dataclass(frozen=True, kw_only=True)
class SPHSettings:
    """Numerics of the SPH engine (its effects are in :attr:`Scene.sph_effects`)."""

    cfl: float = spec.number("Courant number of the time step", 0.3, gt=0.0, le=1.0)
    h_over_dx: float = spec.number("smoothing length over particle spacing", 1.3, ge=1.0, le=2.5)
    contact_penalty: float = spec.number("contact penalty stiffness, as a multiple of the "
                                         "natural one (ρc²/Δx … see the engine)", 1.0, gt=0.0)

    def __post_init__(self):
        spec.check(self)


@dataclass(frozen=True, kw_only=True)
class FEMSettings:
    """Numerics of the FE model (its effects are in :attr:`Scene.fem_effects`)."""

    cfl: float = spec.number("Courant number of the time step", 0.5, gt=0.0, le=1.0)
    contact_penalty: float = spec.number("contact penalty stiffness, as a multiple of the "
                                         "natural one (see the engine)", 1.0, gt=0.0)

    def __post_init__(self):
        spec.check(self)


@dataclass(frozen=True, kw_only=True)
class Scene:
    """A validated orthogonal-cutting problem (SI). Build it with :func:`load` or directly."""

    name: str
    description: str
    material: Material
    tool: Tool
    workpiece: Workpiece
    process: Process
    resolution: Resolution
    effects: dict  # shared effects {name: {param: value}} as given (defaults filled per engine)
    sph_effects: dict
    fem_effects: dict
    sph: SPHSettings = SPHSettings()
    fem: FEMSettings = FEMSettings()
    outputs: Outputs = Outputs()
    source: str | None = dataclasses.field(default=None, compare=False)

    def __post_init__(self):
        src = self.source
        if self.tool.elastic != ("elastic_tool" in self.effects):
            raise SceneError("tool.elastic must agree with the elastic_tool effect",
                             key="effects.elastic_tool", file=src)
        needs_plastic = {"plasticity", "failure", "element_deletion"}
        listed = set(self.effects) | set(self.sph_effects) | set(self.fem_effects)
        if listed & needs_plastic and not self.material.plastic:
            raise SceneError(f"material {self.material.name!r} has no flow law, but the scene "
                             f"asks for {', '.join(sorted(listed & needs_plastic))}",
                             key="material", file=src)
        if "failure" in listed and self.material.critical_tearing is None:
            raise SceneError("the failure effect needs material.critical_tearing",
                             key="material.critical_tearing", file=src)
        margin = 2.0 * self.workpiece.depth_of_cut
        if self.process.travel > self.workpiece.length - margin:
            raise SceneError(f"travel must be shorter than workpiece.length − 2 t0 "
                             f"({self.workpiece.length - margin:.6g} m), got "
                             f"{self.process.travel:.6g} m", key="process.travel", file=src)
        if self.tool.height <= self.workpiece.depth_of_cut:
            raise SceneError("the tool must stand higher than the depth of cut",
                             key="tool.height", file=src)
        deepest = self.workpiece.height - self.workpiece.depth_of_cut
        for k, z in enumerate(self.resolution.grading):
            if z.depth >= deepest:
                raise SceneError(f"band starts below the workpiece bottom ({deepest:.6g} m under "
                                 "the cut line)", key=f"resolution.grading[{k}].depth", file=src)
        for method in fx.ENGINES:
            self.effects_for(method)  # every method's effect set must resolve

    # -- what the engines read ------------------------------------------------------------
    def effects_for(self, method: str) -> dict[str, dict]:
        """``{effect: {param: value}}`` for ``method`` ('sph' or 'fem'), defaults filled in.

        An effect in the shared ``[effects]`` that the method lacks raises SceneError."""
        specific = {"sph": self.sph_effects, "fem": self.fem_effects}.get(method, {})
        return fx.resolve(self.effects, specific, method, file=self.source)

    def check_method(self, method: str) -> None:
        """Raise SceneError unless ``method`` can run this scene."""
        self.effects_for(method)

    @property
    def t0(self) -> float:
        return self.workpiece.depth_of_cut

    @property
    def fine_spacing(self) -> float:
        """Fine-zone cell size [m]."""
        return self.resolution.fine_spacing(self.t0)

    def workpiece_box(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the workpiece at t = 0 [m].

        Its front face stands one fine spacing ahead of the tool's foremost point below the
        top surface, so cutting starts at once without initial overlap.
        """
        poly = self.tool.polygon(64)
        low = poly[poly[:, 1] <= self.t0 + 1e-15]
        # the rake face may lean forward: its x at y = t0 also counts
        a = self.tool.corners()
        d = a["P2"] - a["t_rake"]
        x_at_t0 = a["t_rake"][0] + d[0] * (self.t0 - a["t_rake"][1]) / d[1]
        front = min(float(low[:, 0].min()) if len(low) else 0.0, x_at_t0, 0.0)
        x_max = front - self.fine_spacing
        return (x_max - self.workpiece.length, x_max, self.t0 - self.workpiece.height, self.t0)

    def estimated_cells(self) -> int:
        """Cells of the graded workpiece (area / spacing² per band): a size estimate."""
        x0, x1, y0, y1 = self.workpiece_box()
        n = 0.0
        for lo, hi, h in self.resolution.bands(self.t0, y0):
            n += (x1 - x0) * (hi - lo) / (h * h)
        return int(round(n))

    def with_resolution(self, cells_across_t0: int) -> Scene:
        """The same scene at another resolution (validated)."""
        return apply_overrides(self, [f"resolution.cells_across_t0={int(cells_across_t0)}"])

    # -- identity ---------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The resolved scene as a TOML-ready dict in SI (quantities as '<value> <SI unit>')."""
        tool = spec.dump(self.tool)
        tool.pop("elastic", None)
        tool["material"] = spec.dump(self.tool.material)
        return {
            "name": self.name,
            "description": self.description,
            "material": spec.dump(self.material),
            "tool": tool,
            "workpiece": spec.dump(self.workpiece),
            "process": spec.dump(self.process),
            "resolution": {**spec.dump(self.resolution),
                           "grading": [spec.dump(z) for z in self.resolution.grading]},
            "effects": _effects_dump(self.effects),
            "sph": {**spec.dump(self.sph), "effects": _effects_dump(self.sph_effects)},
            "fem": {**spec.dump(self.fem), "effects": _effects_dump(self.fem_effects)},
            "outputs": spec.dump(self.outputs),
        }

    def __hash__(self) -> int:
        return hash(self.hash)

    @functools.cached_property
    def hash(self) -> str:
        """Stable content hash (16 hex digits) of everything that changes a result: not the
        name, description or source file."""
        d = self.to_dict()
        d.pop("name")
        d.pop("description")
        blob = json.dumps([HASH_VERSION, _canonical(d)], sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    def to_toml(self) -> str:
        """The resolved scene as TOML (SI); :func:`load` reads it back to the same hash."""
        return dumps_toml(self.to_dict())


def _canonical(x):
    """Values rounded to 12 significant digits, so that '0.01 in' and '0.254 mm' (equal in SI
    up to the last bit) hash alike."""
    if isinstance(x, dict):
        return {k: _canonical(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_canonical(v) for v in x]
    if isinstance(x, float):
        return f"{x:.12g}"
    if isinstance(x, str):
        num, _, unit = x.partition(" ")
        if unit:
            try:
                return f"{float(num):.12g} {unit}"
            except ValueError:
                pass
    return x


def _effects_dump(table: dict) -> dict:
    return {name: (dict(params) if params else True) for name, params in table.items()}


# --------------------------------------------------------------------------------------------
# Reading

_TOP_KEYS = ("base", "name", "description", "material", "tool", "workpiece", "process",
             "resolution", "effects", "sph", "fem", "outputs")


def builtin_names() -> list[str]:
    """Names of the built-in scenes (the TOML files shipped in ``cutting/scenes``)."""
    root = resources.files("cutting.scenes")
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def builtin_path(name: str) -> Path:
    return Path(str(resources.files("cutting.scenes") / f"{name}.toml"))


def _read_toml(path: Path, label: str) -> dict:
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise SceneError("no such file", file=label) from None
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"not valid TOML: {exc}", file=label) from None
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
    if not key or any(not part for part in key.split(".")):
        raise SceneError(f"bad key path in {item!r}", file="--set")
    text = text.strip()
    try:
        value = tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        value = text
    return key.split("."), value


def _set_path(raw: dict, path: list[str], value, item: str):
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
        _set_path(raw, path, value, item)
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
    sph = part("sph", lambda: spec.build(SPHSettings, sph_raw))
    fem = part("fem", lambda: spec.build(FEMSettings, fem_raw))
    return Scene(name=name, description=raw.get("description", ""), material=material,
                 tool=tool, workpiece=workpiece, process=process, resolution=resolution,
                 effects=shared, sph_effects=sph_fx, fem_effects=fem_fx, sph=sph, fem=fem,
                 outputs=outputs, source=label)


def load(ref: str | Path, overrides=()) -> Scene:
    """Load a scene from a TOML path or a built-in name, apply ``--set`` style ``overrides``
    (``"key.path=value"``), validate, and return the frozen :class:`Scene`."""
    raw, label = read_raw(str(ref))
    return from_raw(raw, label, overrides)


def apply_overrides(scene: Scene, overrides) -> Scene:
    """``scene`` with ``--set`` style overrides applied (validated anew)."""
    return from_raw(scene.to_dict(), scene.source or scene.name, overrides)


# --------------------------------------------------------------------------------------------
# Writing TOML (the subset the resolved scene uses: tables, arrays of tables, scalars)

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


def _is_table_array(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)
