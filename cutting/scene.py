"""The scene: one orthogonal-cutting problem, read by both engines (the model).

A scene is a TOML file (see ``cutting/scenes/baseline.toml``, a commented template) with the
tables ``[material]``, ``[tool]``, ``[workpiece]``, ``[process]``, ``[resolution]``,
``[effects]``, ``[separation]`` (:mod:`cutting.separation`), ``[outputs]``, and the per-method
numerics ``[sph]`` / ``[fem]`` (each with its own ``effects`` and optional ``separation``
sub-table). Dimensional values are strings with units (``"0.01 in"``); everything is
held in SI. ``base = "NAME"`` (a built-in name or a path relative to the file) starts from
another scene and overrides what the file says (tables merge key by key; arrays are replaced).

This module holds the frozen dataclasses — :class:`Workpiece`, :class:`Process`, :class:`Zone`,
:class:`Resolution`, :class:`Outputs`, :class:`SPHSettings`, :class:`FEMSettings` and
:class:`Scene` — which validate themselves in ``__post_init__``, so a scene built in Python is
checked exactly like one read from a file. Reading, ``base`` merging and ``--set`` overrides are
in :mod:`cutting.scene_io`, writing TOML in :mod:`cutting.scene_toml`; their public functions
(:func:`~cutting.scene_io.load`, :func:`~cutting.scene_io.read_raw`,
:func:`~cutting.scene_io.from_raw`, :func:`~cutting.scene_io.apply_overrides`,
:func:`~cutting.scene_io.parse_override`, :func:`~cutting.scene_io.builtin_names`,
:func:`~cutting.scene_io.builtin_path`, :func:`~cutting.scene_toml.dumps_toml`) are reachable
from here too (``from cutting import scene as sc; sc.load("baseline")``).

:func:`~cutting.scene_io.load` reads, merges ``--set`` overrides (``key.path=value``, parsed as
a TOML value, else as a string) and validates: every problem raises one
:class:`~cutting.errors.SceneError` that names the file and the key path. The result is a frozen
:class:`Scene` with a stable content hash (:attr:`Scene.hash`) for caching; :meth:`Scene.to_toml`
writes the resolved scene in SI, which :func:`~cutting.scene_io.load` reads back to the same
hash.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
from dataclasses import dataclass

from . import effects as fx
from . import separation as sepm
from . import spec
from .errors import SceneError
from .material import Material
from .scene_toml import dumps_toml
from .separation import Separation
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
    """What a run writes besides summary.json, and whether it may stop at steady
    (:mod:`cutting.stop`: the rule, its defaults and their reasons)."""

    frames: int = spec.integer("VTK frames over the run (.vtu + .pvd)", 20, ge=1, le=100000)
    history_samples: int = spec.integer("rows of history.csv over the run", 400, ge=10,
                                        le=10_000_000)
    stop_at_steady: bool = spec.flag("end the run once the chip has formed and its forces are "
                                     "steady (cutting.stop); off: the whole travel", False)
    steady_travel_t0: float = spec.number("least travel the steady window spans, in t0 "
                                          "(with stop_at_steady)", 2.0, gt=0.0)
    steady_tolerance: float = spec.number("largest batch-means standard error of the steady "
                                          "forces, a fraction of the force (with "
                                          "stop_at_steady)", 0.02, gt=0.0, lt=1.0)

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
    separation: Separation = Separation()
    sph_separation: Separation | None = None  # [sph.separation]: the SPH method's own model
    fem_separation: Separation | None = None  # [fem.separation]
    source: str | None = dataclasses.field(default=None, compare=False)

    def __post_init__(self):
        src = self.source
        if self.tool.elastic != ("elastic_tool" in self.effects):
            raise SceneError("tool.elastic must agree with the elastic_tool effect",
                             key="effects.elastic_tool", file=src)
        listed = set(self.effects) | set(self.sph_effects) | set(self.fem_effects)
        needs_plastic = {n for n in listed if n == "plasticity" or "plasticity" in fx.requires_all(n)}
        if needs_plastic and not self.material.plastic:
            raise SceneError(f"material {self.material.name!r} has no flow law, but the scene "
                             f"asks for {', '.join(sorted(needs_plastic))}",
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
            eff = self.effects_for(method)  # every method's effect set must resolve
            if sepm.available(self.separation_for(method), method, eff):  # else refused at run
                self.check_separation(method)

    def separation_for(self, method: str) -> Separation:
        """The separation model ``method`` runs (its own table, else the shared one)."""
        own = {"sph": self.sph_separation, "fem": self.fem_separation}.get(method)
        return own if own is not None else self.separation

    def check_separation(self, method: str) -> None:
        """Raise SceneError unless ``method`` can run its separation model with its effects
        (:func:`cutting.separation.check`)."""
        own = {"sph": self.sph_separation, "fem": self.fem_separation}.get(method)
        key = f"{method}.separation" if own is not None else "separation"
        sepm.check(self.separation_for(method), method, self.effects_for(method), key=key,
                   file=self.source)

    # -- what the engines read ------------------------------------------------------------
    def effects_for(self, method: str) -> dict[str, dict]:
        """``{effect: {param: value}}`` for ``method`` ('sph' or 'fem'), defaults filled in.

        An effect in the shared ``[effects]`` that the method lacks raises SceneError."""
        specific = {"sph": self.sph_effects, "fem": self.fem_effects}.get(method, {})
        return fx.resolve(self.effects, specific, method, file=self.source)

    def check_method(self, method: str) -> None:
        """Raise SceneError unless ``method`` can run this scene (effects and separation)."""
        self.effects_for(method)
        self.check_separation(method)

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
        top surface (:meth:`cutting.tool.Tool.foremost_x_below` at y = t0), so cutting starts at
        once without initial overlap.
        """
        x_max = self.tool.foremost_x_below(self.t0) - self.fine_spacing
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
        from .scene_io import apply_overrides

        return apply_overrides(self, [f"resolution.cells_across_t0={int(cells_across_t0)}"])

    def without_effect(self, method: str, name: str) -> Scene:
        """The scene with effect ``name`` off for ``method``, and every effect that needs it
        (:func:`cutting.effects.requires_all`) off wherever it is listed, so the scene stays
        valid for both methods: a shared effect (in ``[effects]``) goes off for every method, its dependents
        in every table; a method's own effect goes off in ``[method.effects]`` only."""
        from .scene_io import apply_overrides

        tables = {"effects": self.effects, "sph.effects": self.sph_effects,
                  "fem.effects": self.fem_effects}
        where = "effects" if name in self.effects else f"{method}.effects"
        sets = [f"{where}.{name}=false"]
        for tname in (tables if where == "effects" else (where,)):
            sets += [f"{tname}.{n}=false" for n in tables[tname] if name in fx.requires_all(n)]
        return apply_overrides(self, sets)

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
            "separation": spec.dump(self.separation),
            "sph": {**spec.dump(self.sph), "effects": _effects_dump(self.sph_effects),
                    **_own_separation(self.sph_separation)},
            "fem": {**spec.dump(self.fem), "effects": _effects_dump(self.fem_effects),
                    **_own_separation(self.fem_separation)},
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
        """The resolved scene as TOML (SI); :func:`~cutting.scene_io.load` reads it back to the
        same hash."""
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


def _own_separation(sep: Separation | None) -> dict:
    return {} if sep is None else {"separation": spec.dump(sep)}


def _effects_dump(table: dict) -> dict:
    return {name: (dict(params) if params else True) for name, params in table.items()}


_IO_NAMES = ("load", "read_raw", "from_raw", "apply_overrides", "parse_override", "builtin_names",
             "builtin_path")


def __getattr__(name: str):
    """``sc.load`` and the other readers of :mod:`cutting.scene_io`, imported on first use
    (scene_io builds Scenes, so it imports this module, not the other way round)."""
    if name in _IO_NAMES:
        from . import scene_io

        return getattr(scene_io, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
