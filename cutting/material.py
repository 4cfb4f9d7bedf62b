"""Materials: elastic constants, the power-law/Lüders flow law and tearing failure.

Built-ins (SI; sources in :data:`SOURCES`):

``Al6061-T6``
    ρ = 2700 kg/m³, E = 68.9 GPa, ν = 0.33 (MatWeb / Aluminum Association typical values);
    σ_y = 42.4 ksi, A = 16.6 ksi, n = 0.215, ε_L = 0.015 (Sandia MatCal 6061-T6 example
    calibration of the power law with Lüders strain, compression fit); tearing exponent m = 4
    (Stone, Wellman & Krieg, SAND90-0153).

    Critical tearing parameter T_crit = 0.47 — *our choice*. In uniaxial tension the tearing
    integrand is exactly 1, so T_crit equals the true fracture strain of a smooth tensile bar.
    Johnson & Cook's 1985 fracture fit for 6061-T6 (D1 = −0.77, D2 = 1.45, D3 = −0.47) gives at
    the uniaxial triaxiality 1/3: ε_f = −0.77 + 1.45 exp(−0.47/3) = 0.47. In the shear of the
    primary zone (integrand (2/3)^4 ≈ 0.198) this allows ε̄p ≈ 2.4 before separation, in line
    with chip strains of 2–3 at these rake angles. The report gives no value.

    Failed-material friction ``failed_friction`` μ_f = 0 (pressure only, the report's loss of
    cohesion); μ_f > 0 gives failed points the shear √J2 ≤ min(μ_f p, σ_f/√3) of
    :func:`cutting.laws.failed_stress` — off by default (evidence: ``notes/failed_law.md``).

``tool-steel``
    E = 30e6 psi, ν = 0.3 (SAND97-1961), ρ = 7850 kg/m³ (carbon/tool steel typical); elastic.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from . import spec
from .errors import SceneError
from .units import PSI

KSI = 1000.0 * PSI


@dataclass(frozen=True, kw_only=True)
class Material:
    """An isotropic material, elastic or J2 elastic–plastic with tearing failure (SI).

    Plastic and failure constants are optional (``None``): a material without them is elastic
    only and cannot be used with the ``plasticity`` / ``failure`` effects.
    """

    name: str = spec.text("name of the material (a built-in name, or your own)")
    density: float = spec.quantity("kg/m^3", "mass density ρ", gt=0.0)
    youngs_modulus: float = spec.quantity("Pa", "Young's modulus E", gt=0.0)
    poisson_ratio: float = spec.number("Poisson's ratio ν", gt=-1.0, lt=0.5)
    yield_stress: float | None = spec.quantity("Pa", "initial yield stress σ_y", None, gt=0.0)
    hardening_coefficient: float | None = spec.quantity(
        "Pa", "power-law hardening coefficient A", None, ge=0.0)
    hardening_exponent: float | None = spec.number("power-law hardening exponent n", None, gt=0.0,
                                                   le=1.0)
    luders_strain: float | None = spec.number("Lüders strain ε_L (plateau length)", None, ge=0.0,
                                              lt=1.0)
    tearing_exponent: float = spec.number("tearing-parameter exponent m", 4.0, gt=0.0)
    critical_tearing: float | None = spec.number("critical tearing parameter T_crit", None,
                                                 gt=0.0)
    failed_friction: float = spec.number(
        "friction coefficient μ_f of failed material: its residual shear √J2 ≤ μ_f p "
        "(cohesionless; 0 = pressure only)", 0.0, ge=0.0)

    def __post_init__(self):
        spec.check(self)
        plastic = (self.yield_stress, self.hardening_coefficient, self.hardening_exponent,
                   self.luders_strain)
        if any(v is not None for v in plastic) and any(v is None for v in plastic):
            missing = [f for f, v in zip(("yield_stress", "hardening_coefficient",
                                          "hardening_exponent", "luders_strain"), plastic,
                                         strict=True) if v is None]
            raise SceneError("a plastic material needs all of yield_stress, "
                             "hardening_coefficient, hardening_exponent, luders_strain",
                             key=missing[0])

    # -- derived constants -------------------------------------------------------------------
    @property
    def plastic(self) -> bool:
        """True when the flow law is defined."""
        return self.yield_stress is not None

    @property
    def shear_modulus(self) -> float:
        """G = E / (2(1 + ν)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def bulk_modulus(self) -> float:
        """K = E / (3(1 − 2ν)) [Pa]."""
        return self.youngs_modulus / (3.0 * (1.0 - 2.0 * self.poisson_ratio))

    @property
    def lame_lambda(self) -> float:
        """λ = Eν / ((1 + ν)(1 − 2ν)) [Pa]."""
        nu = self.poisson_ratio
        return self.youngs_modulus * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))

    @property
    def p_wave_modulus(self) -> float:
        """M = λ + 2G = K + 4G/3 [Pa] (plane-strain / constrained modulus)."""
        return self.lame_lambda + 2.0 * self.shear_modulus

    @property
    def wave_speed(self) -> float:
        """Dilatational (P) wave speed c = √(M/ρ) [m/s]: the speed that limits the explicit step."""
        return math.sqrt(self.p_wave_modulus / self.density)

    @property
    def shear_yield(self) -> float:
        """τ_y = σ_y / √3 [Pa] (von Mises)."""
        self._need_plastic("shear_yield")
        return self.yield_stress / math.sqrt(3.0)

    def flow_params(self) -> tuple[float, float, float, float]:
        """(σ_y, A, n, ε_L) for :func:`cutting.laws.flow_stress` / ``radial_return``."""
        self._need_plastic("flow_params")
        return (self.yield_stress, self.hardening_coefficient, self.hardening_exponent,
                self.luders_strain)

    def flow_stress(self, eqps: float) -> float:
        """σ_f(ε̄p) [Pa]."""
        from .laws import flow_stress

        return float(flow_stress(float(eqps), *self.flow_params()))

    def _need_plastic(self, what):
        if not self.plastic:
            raise SceneError(f"material {self.name!r} is elastic only: no {what}")

    def replace(self, **changes) -> Material:
        return dataclasses.replace(self, **changes)


AL6061_T6 = Material(
    name="Al6061-T6",
    density=2700.0,
    youngs_modulus=68.9e9,
    poisson_ratio=0.33,
    yield_stress=42.4 * KSI,
    hardening_coefficient=16.6 * KSI,
    hardening_exponent=0.215,
    luders_strain=0.015,
    tearing_exponent=4.0,
    critical_tearing=0.47,
)

TOOL_STEEL = Material(
    name="tool-steel",
    density=7850.0,
    youngs_modulus=30.0e6 * PSI,
    poisson_ratio=0.3,
)

BUILTIN: dict[str, Material] = {m.name: m for m in (AL6061_T6, TOOL_STEEL)}

SOURCES = {
    "Al6061-T6": {
        "density, youngs_modulus, poisson_ratio": "MatWeb / Aluminum Association typical values",
        "yield_stress, hardening_coefficient, hardening_exponent, luders_strain":
            "Sandia MatCal 6061-T6 example calibration (power law with Lüders, compression fit)",
        "tearing_exponent": "Stone, Wellman & Krieg, SAND90-0153 (m = 4)",
        "critical_tearing": "cutbench choice: Johnson–Cook 1985 6061-T6 fracture strain at "
                            "triaxiality 1/3 (0.47), where the tearing integrand is 1",
        "failed_friction": "cutbench choice: 0, the report's loss of cohesion (pressure only); "
                           "see notes/failed_law.md for μ_f = 0.5 and 1",
    },
    "tool-steel": {
        "youngs_modulus, poisson_ratio": "SAND97-1961 (E = 30e6 psi, ν = 0.3)",
        "density": "typical tool/carbon steel, 7850 kg/m³",
    },
}


def from_table(table, *, default: str | None = None) -> Material:
    """A material from a scene entry: a built-in name (``"Al6061-T6"``), or a table whose
    ``name`` is a built-in with some values overridden, or a full table for a new material."""
    if isinstance(table, str):
        table = {"name": table}
    if not isinstance(table, dict):
        raise SceneError(f"expected a material name or table, got {table!r}")
    name = table.get("name", default)
    if name is None:
        raise SceneError("missing key (name of the material)", key="name")
    if name in BUILTIN:
        base = spec.dump(BUILTIN[name])
        merged = {**base, **table, "name": name}
        return spec.build(Material, merged)
    return spec.build(Material, {**table, "name": name})
