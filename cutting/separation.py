r"""Separation models: how the chip leaves the workpiece (one registry, both methods).

A scene names its model in ``[separation]`` (shared) and may override it per method in
``[sph.separation]`` / ``[fem.separation]``; every summary and report names the model a run used.

* ``material`` — the failure criterion acts everywhere (the report's SPH wording: the tearing
  parameter of SAND97-1961 §2; FE element death everywhere is *erosion*: it deletes chip
  material as well as the parting layer). Kept for the report's Figs. 4 and 6.
* ``cut_line`` — the criterion acts only on a prescribed locus about the cut line ``y = 0`` (the
  report's "special layer" of the FE example): the particles or cells whose initial extent
  reaches the cut line — centre height |y| ≤ half its height — widened by ``band`` − 1 fine
  spacings s. With the default band = 1, SPH: the particles at ±s/2 (one spacing either side
  of the cut line; their squares of side s touch it); FE: the parting row of cells centred on
  the cut line (the rows beside it do not reach it, whatever their height).
* ``crack`` — the criterion on the same locus as ``cut_line``, but what it does there is open a
  crack rather than weaken the material. SPH: a torn locus particle keeps its stress and
  strength, and its pairs with the particles across y = 0 part (the crack faces then touch
  through compressive pressure only, frictionless); it parts only within ``zone`` fine
  spacings of the tool, so the crack tip stays at the cutting edge (:mod:`sph.tearing`). FE: a
  Q1 mesh cannot open between cells without node splitting or remeshing, so the parting row's
  cells die as with ``cut_line`` — that row is the FE crack; the cells above and below keep
  their strength either way. The built-in SPH default: against ``cut_line`` (whose SPH torn
  rows become the chip's underside, layers without shear on which the chip slides, the force
  switching between two states: ``notes/issue10_window.md``) it gives one chip, no switching,
  and the force of FE-remesh within 3 % at 6, 9 and 12 across t0; both fall ~20 % from 9 to 12
  and the SPH force depends on ``zone`` (``notes/crack_model.md``).
* ``none`` — kinematic separation: no failure criterion at all. SPH: particles the tool wedges
  apart beyond the kernel support simply stop interacting (the ETH IWF SPH cutting codes work
  so). FE only with the ``remeshing`` effect (FE-remesh): the material flows around the cutting
  edge and the remesher follows it, as in the commercial Lagrangian cutting codes (AdvantEdge,
  DEFORM); a fixed FE mesh cannot part without deleting cells, so plain FE refuses it with a
  message naming the key. Needs an edge radius the mesh resolves: on a sharp edge the lattice
  itself rounds the tip to about one spacing, and the force follows the spacing
  (``notes/edge_radius.md``).

The *criterion* is an effect (SPH/FE ``failure``: the tearing parameter; FE
``element_deletion``); the model says where it may act. ``none`` with a criterion effect switched
on is a contradiction and is refused (switch the effect off). :func:`locus` is the one rule for
both engines (particles and cell centroids).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import spec
from .errors import SceneError


@dataclass(frozen=True)
class SeparationModel:
    """A named separation model: its meaning, where the criterion acts, the methods with it."""

    name: str
    meaning: str
    locus: str          # everywhere | cut_line | nowhere
    engines: tuple[str, ...]
    #: per engine, the effect the model needs there, and why (the refusal says it)
    needs: tuple[tuple[str, str, str], ...] = ()

    def missing(self, method: str, effects: dict) -> tuple[str, str] | None:
        """(effect, why) the model needs in ``method`` and ``effects`` lack, else None."""
        for eng, effect, why in self.needs:
            if eng == method and effect not in effects:
                return effect, why
        return None


MODELS: dict[str, SeparationModel] = {m.name: m for m in (
    SeparationModel("material", "the failure criterion everywhere (SPH tearing; FE element death "
                    "everywhere is erosion)", "everywhere", ("sph", "fem")),
    SeparationModel("cut_line", "the failure criterion only on the cut-line locus (SPH: within "
                    "band spacings of y = 0; FE: the parting row)", "cut_line", ("sph", "fem")),
    SeparationModel("crack", "the failure criterion on the cut-line locus opens a crack (SPH: "
                    "a torn particle keeps its strength, its pairs across y = 0 part, within "
                    "zone spacings of the tool; FE: the parting row dies, as cut_line)",
                    "cut_line", ("sph", "fem")),
    SeparationModel("none", "kinematic separation, no failure criterion (SPH; FE only with "
                    "remeshing: the material flows around the edge)", "nowhere", ("sph", "fem"),
                    needs=(("fem", "remeshing", "an FE mesh cannot part without deleting cells "
                            "or remeshing"),)),
)}

#: effects that are a failure criterion (the separation model says where they act)
CRITERIA = ("failure", "element_deletion")


@dataclass(frozen=True, kw_only=True)
class Separation:
    """The separation model of a scene (``[separation]``, or a method's own table)."""

    model: str = spec.choice("separation model (cutting.separation.MODELS)", tuple(MODELS),
                             "material")
    band: float = spec.number("half-width of the cut_line / crack locus, in fine spacings", 1.0,
                              gt=0.0, le=10.0)
    zone: float = spec.number("crack, SPH: a torn particle parts only within this distance of "
                              "the tool, in fine spacings (without it the crack runs ahead of "
                              "the tool: sph/tearing.py)", 1.0, gt=0.0, le=10.0)

    def __post_init__(self):
        spec.check(self)

    @property
    def info(self) -> SeparationModel:
        return MODELS[self.model]

    def describe(self) -> str:
        """One line for summaries and reports, e.g. ``cut_line (band 1 spacing)``."""
        if self.model == "cut_line":
            return f"cut_line (band {self.band:g} spacing)"
        if self.model == "crack":
            return f"crack (band {self.band:g}, zone {self.zone:g} spacing)"
        return self.model


def available(sep: Separation, method: str, effects: dict) -> bool:
    """Whether ``method`` has the model with these effects (:attr:`SeparationModel.needs`); a
    scene may name a model one method lacks, refused when that method runs."""
    return method in sep.info.engines and sep.info.missing(method, effects) is None


def check(sep: Separation, method: str, effects: dict, *, key: str, file=None) -> None:
    """Refuse a model the method lacks, and ``none`` with a failure criterion switched on."""
    m = sep.info
    lack = m.missing(method, effects)
    if lack is not None:
        raise SceneError(f"the {method} method has separation model {sep.model!r} only with "
                         f"{lack[0]} ({lack[1]}): switch {method}.effects.{lack[0]} on, or use "
                         "'material' or 'cut_line'", key=f"{key}.model", file=file)
    if method not in m.engines:
        raise SceneError(f"the {method} method has no separation model {sep.model!r} (it has "
                         f"{', '.join(n for n, x in MODELS.items() if method in x.engines)})",
                         key=f"{key}.model", file=file)
    on = [c for c in CRITERIA if c in effects]
    if sep.model == "crack" and method == "sph":
        # particle shifting reads the step's pair geometry, which leaves the pairs across the
        # open crack out (sph.physics.velocity_gradient, sph.shifting)
        if (effects.get("failure") or {}).get("stress") == "kernel_average":
            raise SceneError("'crack' reads the torn particle's own stress: the failure "
                             "effect's stress = 'kernel_average' would average across the "
                             "crack; leave it out or choose 'cut_line'", key=f"{key}.model",
                             file=file)
    if m.locus == "nowhere" and on:
        raise SceneError(f"'none' is kinematic separation, but the {method} method has the "
                         f"failure criterion {', '.join(on)} switched on: switch it off "
                         f"({', '.join(f'{c} = false' for c in on)}) or choose 'material' or "
                         "'cut_line'", key=f"{key}.model", file=file)


def locus(y0, spacing: float, sep: Separation, half_height=None) -> np.ndarray | None:
    """Where the criterion may act: None for everywhere, else a bool mask (all False for
    ``none``). ``y0`` (n,) initial centre heights [m] (cut line y = 0), ``half_height`` (n,)
    half the initial height of each particle or cell [m] (default: half the fine ``spacing``,
    a particle of the fine lattice); on the locus: ``|y0| ≤ half_height + (band − 1) spacing``
    (to 1e-9 spacing)."""
    where = sep.info.locus
    y0 = np.asarray(y0, dtype=float)
    if where == "everywhere":
        return None
    if where == "nowhere":
        return np.zeros(y0.shape, dtype=bool)
    half = 0.5 * spacing if half_height is None else np.asarray(half_height, dtype=float)
    return np.abs(y0) <= half + (sep.band - 1.0) * spacing + 1e-9 * spacing
