r"""The FE model's stable-step rule, written once: the model steps with it and the run-size
estimate (:mod:`cutting.estimate`, through :func:`estimated_dt`) applies it to the scene.

- element limit of one cell (PRONTO's critical step with bulk viscosity, Taylor & Flanagan
  1989): ``Δt_e = ℓ/c · (√(1+ξ²) − ξ)``, ``ξ = b₁ + b₂² ℓ max(−θ̇, 0)/c`` — ``ℓ = A / max
  diagonal`` the cell's characteristic length (:func:`fem.kernels.inspect_cells`), ``c`` its
  wave speed, ``θ̇`` its volumetric strain rate; the model takes ``cfl · min Δt_e`` over the live
  cells (:func:`critical_step`, called by :func:`fem.kernels.update_stress`);
- contact limit: a penalty spring ``k`` on the lightest contact node ``m``,
  ``Δt_c = cfl · 2√(m/k)`` (:func:`contact_step`);
- combined: ``1/Δt² = 1/Δt_e² + 1/Δt_c²`` (:func:`combine_steps`).
"""

from __future__ import annotations

import math

from numba import njit

from cutting.contact import contact_stiffness


@njit(cache=True)
def critical_step(ell, c, b1, b2, theta_dot):
    """``ℓ/c · (√(1+ξ²) − ξ)``, ``ξ = b₁ + b₂² ℓ max(−θ̇, 0)/c`` [s]: one cell's critical step
    without the CFL factor (``b₁ = b₂ = 0``: plain ``ℓ/c``)."""
    dtc = ell / c
    if b1 > 0.0 or b2 > 0.0:
        xi = b1 + b2 * b2 * ell * max(-theta_dot, 0.0) / c
        dtc *= math.sqrt(1.0 + xi * xi) - xi
    return dtc


def contact_step(cfl: float, m: float, k: float) -> float:
    """``cfl · 2√(m/k)`` [s]: the step limit of a contact spring ``k`` [N/m per m] on a node of
    mass ``m`` [kg/m]; ∞ without a spring."""
    return cfl * 2.0 * math.sqrt(m / k) if k > 0.0 and m > 0.0 else math.inf


def combine_steps(dt_e: float, dt_c: float) -> float:
    """``1/√(1/Δt_e² + 1/Δt_c²)``: the element and contact limits together."""
    if dt_c == math.inf:
        return dt_e
    return 1.0 / math.sqrt(1.0 / dt_e ** 2 + 1.0 / dt_c ** 2)


def estimated_dt(scene) -> float:
    """The first stable step [s] of an FE run of ``scene`` by the rule above on the ideal cell
    of the fine zone: a square of side ``s`` (``ℓ = s²/(√2 s)``, at rest: ``θ̇ = 0``), the tool's
    cells no smaller (the mesh gives them 1.5 s and more), the contact node a corner of one
    fine cell (row-sum lumped mass ``ρ s²/4``); mass scaling ``f`` multiplies ρ and divides c
    by √f (:mod:`fem.effects`). Real meshes have smaller cells than the ideal one (unstructured
    bands, the tool tip): :data:`cutting.estimate.DT_FACTOR` is the measured ratio."""
    eff = scene.effects_for("fem")
    f = float(eff["mass_scaling"]["factor"]) if "mass_scaling" in eff else 1.0
    visc = eff.get("artificial_viscosity")
    b1, b2 = (float(visc["linear"]), float(visc["quadratic"])) if visc is not None else (0.0, 0.0)
    s = scene.fine_spacing
    ell = s * s / math.hypot(s, s)
    work = scene.material
    tool = scene.tool.material if "elastic_tool" in eff else None
    c = work.wave_speed / math.sqrt(f)
    if tool is not None:
        c = max(c, tool.wave_speed / math.sqrt(f) / 1.5)  # tool cells ≥ 1.5 s
    dt_e = scene.fem.cfl * critical_step(ell, c, b1, b2, 0.0)
    k = contact_stiffness(work, tool, scene.fem.contact_penalty)
    return combine_steps(dt_e, contact_step(scene.fem.cfl, f * work.density * s * s / 4.0, k))
