"""The registry of effects: the physics and numerics a scene can ask for.

A scene lists effects by name; an engine builds only the kernels (SPH) or force contributions
(FE) of the effects listed, and allocates only their arrays. Effects in a scene's ``[effects]``
table apply to every method; those in ``[sph.effects]`` / ``[fem.effects]`` to one method only,
so one scene file runs with either engine. Asking an engine for an effect it lacks is an error
naming the key (:func:`resolve`).

``hourglass_control`` (in DESIGN.md's list) is not registered: the FE element (B-bar Q1 with
full 2×2 deviatoric integration) has no hourglass modes, so there is nothing for it to do.

In a scene file an effect is ``name = true`` (on, default parameters), ``name = false`` (off:
useful to switch off an inherited effect) or ``name = { param = value, ... }`` (on, with
parameters).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType

from . import spec
from .errors import SceneError

ENGINES = ("sph", "fem")


@dataclass(frozen=True)
class Param:
    """One parameter of an effect: default, meaning and admissible values."""

    default: object
    doc: str
    kind: str = "number"  # number | integer | choice
    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    options: tuple = ()

    def parse(self, value, key: str):
        """The checked value (numbers as float): one message naming ``key`` if it fails
        (:func:`cutting.spec.check_value`, the check every scene field goes through)."""
        meta = {"kind": self.kind, "options": self.options}
        meta.update({op: b for op, b in (("ge", self.ge), ("gt", self.gt), ("le", self.le))
                     if b is not None})
        spec.check_value(key, value, meta)
        return float(value) if self.kind == "number" else value


@dataclass(frozen=True)
class Effect:
    """A named effect: what it means, which engines have it, and their parameters."""

    name: str
    meaning: str
    params: dict = field(default_factory=dict)  # engine -> {param name: Param}
    requires: tuple[str, ...] = ()

    @property
    def engines(self) -> tuple[str, ...]:
        return tuple(e for e in ENGINES if e in self.params)


def _e(name, meaning, sph=None, fem=None, requires=()):
    params = {}
    if sph is not None:
        params["sph"] = MappingProxyType(sph)
    if fem is not None:
        params["fem"] = MappingProxyType(fem)
    return Effect(name, meaning, MappingProxyType(params), tuple(requires))


REGISTRY: dict[str, Effect] = {e.name: e for e in (
    _e("plasticity", "J2 plasticity, power-law hardening with Lüders strain (radial return)",
       sph={}, fem={}),
    _e("failure", "tearing-parameter failure: at T >= T_crit the material keeps only "
                  "compressive pressure (and a frictional shear sqrt(J2) <= mu_f p with "
                  "material.failed_friction mu_f > 0)",
       sph={"stress": Param(None, "the stress the criterion reads: 'kernel_average' (Shepard "
                            "mean over same-body neighbours: blind to the particle pressure "
                            "noise) or 'particle' (the particle's own); not given: "
                            "kernel_average with separation 'material', particle on the "
                            "'cut_line' locus (sph/tearing.py says why)",
                            kind="choice", options=("kernel_average", "particle"))},
       fem={}, requires=("plasticity",)),
    _e("friction", "Coulomb friction on the tool contact, μ from [process].friction",
       sph={}, fem={}),
    _e("elastic_tool", "the tool is a deformable elastic body of its material "
                       "(otherwise rigid, from its signed-distance function)", sph={}, fem={}),
    _e("mass_scaling", "density multiplied by a factor to lengthen the stable time step "
                       "(quasi-static measure ρV²/σ_y and kinetic-energy share reported)",
       sph={"factor": Param(16.0, "density multiplier f (time step grows by √f)", ge=1.0)},
       fem={"factor": Param(16.0, "density multiplier f (time step grows by √f)", ge=1.0)}),
    _e("artificial_viscosity", "shock viscosity: Monaghan (SPH), bulk viscosity (FE)",
       sph={"alpha": Param(1.0, "Monaghan linear coefficient α (Monaghan 1992)", ge=0.0),
            "beta": Param(2.0, "Monaghan quadratic coefficient β (Monaghan 1992)", ge=0.0)},
       fem={"linear": Param(0.06, "linear bulk-viscosity coefficient (PRONTO/DYNA default)",
                            ge=0.0),
            "quadratic": Param(1.2, "quadratic bulk-viscosity coefficient (PRONTO/DYNA default)",
                               ge=0.0)}),
    _e("conservative_smoothing", "Wen–Hicks–Swegle conservative smoothing of velocity and "
                                 "stress, pairwise so momentum is conserved",
       sph={"coefficient": Param(0.05, "blend fraction towards the kernel average per step",
                                 ge=0.0, le=1.0)}),
    _e("artificial_stress", "Monaghan (2000) artificial stress against tensile instability, "
                            "on the workpiece (the elastic tool is left out); needs "
                            "artificial_viscosity: alone it pumps energy into "
                            "grid-scale noise (not a conservative force)",
       sph={"epsilon": Param(0.3, "ε of Monaghan 2000 / Gray, Monaghan & Swift 2001", ge=0.0),
            "exponent": Param(4.0, "n in (W(r)/W(Δp))^n", gt=0.0)}),
    _e("kernel_correction", "kernel-gradient correction (Bonet–Lok): exact gradients of "
                            "linear fields", sph={}),
    _e("particle_shifting", "particle shifting against the tensile instability (δ⁺-SPH: "
                            "Lind et al. 2012; Sun et al. 2017): each particle moves down the "
                            "concentration gradient, tangentially at free surfaces, and its "
                            "state is carried by a first-order Taylor step",
       sph={"coefficient": Param(1.0, "A in δr = −A h U Δt ∇C̃, U the RMS particle speed "
                                      "(A = 4 is Sun et al. 2017's CFL·Ma·(2h)²; 1 chosen on "
                                      "the baseline, sph/shifting.py says why)", ge=0.0),
            "max_shift": Param(0.1, "largest shift per application, in particle spacings",
                               gt=0.0, le=0.5),
            "every": Param(1, "shift every this many steps, by the time since the last shift "
                              "(the shift per unit time is the same; sph/shifting.py gives "
                              "the measured effect of 2 and 4)", kind="integer", ge=1),
            "repulsion": Param(0.2, "R of the short-range term R (W/W(Δp))⁴ in ∇C̃ (Lind et "
                                    "al. 2012, Sun et al. 2017)", ge=0.0),
            "surface": Param(0.95, "Shepard sum below which a particle is on a free surface "
                                   "(0.76 on a lattice face, 0.99 one row in, at h = 1.3 Δx)",
                             gt=0.0, le=1.0)}),
    _e("element_deletion", "element death (report Fig. 2): a cell whose criterion reaches its "
                           "critical value stops carrying stress",
       fem={"criterion": Param("eqps", "'eqps' (critical ε̄p) or 'tearing' (tearing parameter)",
                               kind="choice", options=("eqps", "tearing")),
            "critical": Param(None, "critical value of the criterion (not given: 1.0 for eqps, "
                                    "the material's critical_tearing for tearing)", gt=0.0)},
       requires=("plasticity",)),
    _e("remeshing", "Lagrangian FE with adaptive remeshing and state transfer (FE-remesh, "
                    "issue 11): both bodies meshed again by gmsh from their current "
                    "boundaries when the element quality drops, the state transferred "
                    "(fem/transfer.py), the transfer's energy change booked; no element "
                    "deletion",
       fem={"threshold": Param(0.2, "remesh when the smallest scaled Jacobian of a live cell "
                                    "falls below this (fem/remesh.py says why 0.2)",
                               gt=0.0, le=1.0),
            "every": Param(None, "also remesh every this many steps (not given: on quality "
                                 "only)", kind="integer", ge=1),
            "boundary": Param("resample", "'resample': the workpiece's boundary re-sampled "
                                          "to the size field at each remesh, sharp corners "
                                          "cut off (fem/resample.py); 'keep': every boundary "
                                          "node kept", kind="choice",
                              options=("resample", "keep"))}),
)}


def register(effect: Effect) -> Effect:
    """Add an effect to the registry (a plug-in or a test; built-ins are listed above). Each
    engine that has it also needs a row in its effect table (CONTRIBUTING.md)."""
    if effect.name in REGISTRY:
        raise ValueError(f"effect {effect.name!r} is already registered")
    for req in effect.requires:
        if req not in REGISTRY:
            raise ValueError(f"effect {effect.name!r} requires unknown effect {req!r}")
    REGISTRY[effect.name] = effect
    return effect


def unregister(name: str) -> None:
    """Remove an effect added by :func:`register`."""
    REGISTRY.pop(name, None)


def effect(name, meaning, *, sph=None, fem=None, requires=()) -> Effect:
    """An :class:`Effect` from per-engine parameter tables (``None``: the engine lacks it)."""
    return _e(name, meaning, sph=sph, fem=fem, requires=requires)


def requires_all(name: str) -> frozenset[str]:
    """Every effect that effect ``name`` needs, directly or through the effects it needs (the
    transitive closure of ``requires`` in :data:`REGISTRY`); empty for a name
    the registry lacks. A scene listing an effect that needs ``plasticity`` (``failure``,
    ``element_deletion``) needs a material with a flow law."""
    seen: set[str] = set()
    todo = list(REGISTRY[name].requires) if name in REGISTRY else []
    while todo:
        req = todo.pop()
        if req not in seen:
            seen.add(req)
            todo += REGISTRY[req].requires if req in REGISTRY else ()
    return frozenset(seen)


def describe() -> list[tuple[str, str, str]]:
    """(name, engines, meaning) for every registered effect."""
    return [(e.name, "+".join(e.engines), e.meaning) for e in REGISTRY.values()]


def parse_table(table, *, engine: str | None, prefix: str) -> dict[str, dict]:
    """Read an effects table into ``{name: {param: value}}`` (effects switched off dropped).

    ``engine`` is the method of a ``[sph.effects]``/``[fem.effects]`` table (its effects must
    exist there and take that engine's parameters) or ``None`` for the shared ``[effects]``.
    """
    if not isinstance(table, dict):
        raise SceneError(f"expected a table of effects, got {table!r}", key=prefix)
    out: dict[str, dict] = {}
    for name, value in table.items():
        key = f"{prefix}.{name}" if prefix else name
        if name not in REGISTRY:
            raise SceneError(f"unknown effect (known: {', '.join(REGISTRY)})", key=key)
        eff = REGISTRY[name]
        if engine is not None and engine not in eff.params:
            raise SceneError(f"the {engine} engine has no effect {name!r} "
                             f"(engines with it: {', '.join(eff.engines)})", key=key)
        if value is False:
            continue
        if value is True:
            value = {}
        if not isinstance(value, dict):
            raise SceneError(f"expected true, false or a table of parameters, got {value!r}",
                             key=key)
        engines = [engine] if engine else list(eff.engines)
        known = {p for e in engines for p in eff.params[e]}
        for p in value:
            if p not in known:
                raise SceneError(f"unknown parameter (known: {', '.join(sorted(known)) or 'none'})",
                                 key=f"{key}.{p}")
        for e in engines:  # check against every engine whose parameters it names
            params = eff.params[e]
            for p, v in value.items():
                if p in params:
                    params[p].parse(v, f"{key}.{p}")
        out[name] = dict(value)
    return out


def resolve(common: dict, specific: dict, engine: str, *, file: str | None = None
            ) -> dict[str, dict]:
    """The effects one engine runs: shared + engine-specific, each with every parameter filled
    in (defaults first), checked against the engine and the ``requires`` of each effect. A
    shared effect may carry a parameter only one engine has (``failure = { stress = ... }`` is
    SPH's): the other engine ignores it."""
    if engine not in ENGINES:
        raise SceneError(f"unknown method {engine!r} (methods: {', '.join(ENGINES)})",
                         key="method", file=file)
    out: dict[str, dict] = {}
    for source, table in (("effects", common), (f"{engine}.effects", specific)):
        for name, given in table.items():
            eff = REGISTRY[name]
            key = f"{source}.{name}"
            if engine not in eff.params:
                raise SceneError(
                    f"the {engine} engine has no effect {name!r} (engines with it: "
                    f"{', '.join(eff.engines)}); list it under [{eff.engines[0]}.effects]",
                    key=key, file=file)
            if name in out:
                raise SceneError("listed both in [effects] and in the method's table: list it "
                                 "once", key=key, file=file)
            params = {p: spec.default for p, spec in eff.params[engine].items()}
            for p, v in given.items():
                if p not in eff.params[engine]:
                    if source == "effects" and any(p in ps for ps in eff.params.values()):
                        continue  # a shared effect's parameter of another engine only
                    raise SceneError(f"the {engine} engine's {name!r} has no parameter {p!r}",
                                     key=f"{key}.{p}", file=file)
                params[p] = eff.params[engine][p].parse(v, f"{key}.{p}")
            out[name] = params
    for name in out:
        for req in REGISTRY[name].requires:
            if req not in out:
                raise SceneError(f"needs the effect {req!r}, which the scene does not list",
                                 key=f"effects.{name}", file=file)
    return out
