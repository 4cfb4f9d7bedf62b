r"""The contact law, written once for both engines: penalty normal force, Coulomb friction.

The SPH engine calls it per particle against the tool outline (:mod:`sph.contact`), the FE
model per node against the tool outline or a body's boundary segments (:mod:`fem.contact`):
one law, two callers. Plane strain, per unit width; in 2D the tangential direction at a contact
point is one unit vector ``t = (−n_y, n_x)`` (``n`` the outward normal of the surface that is
hit), so the tangential force and slip are scalars along it.

Normal: penalty on the overlap ``p`` (how far the point lies inside the other body)::

    f_n = k ⟨p⟩,    stored energy ½ k ⟨p⟩²

Tangential: Coulomb friction as a rate-independent elasto-plastic interface (Simo & Laursen,
Comput. Struct. 42, 1992; Wriggers, *Computational Contact Mechanics*, 2nd ed. 2006, ch. 5):
the same penalty ``k`` acts as a tangential spring on the relative tangential displacement, and
the force is returned to the Coulomb cone ``|f_t| ≤ μ f_n`` — the backward-Euler return mapping
of a perfectly plastic slip law, with the friction force as the "stress" and the cone as the
yield surface::

    f*    = f_t,old − k Δu_t                     elastic (stick) predictor
    f_t   = f*                                   |f*| ≤ μ f_n   (stick)
    f_t   = μ f_n f*/|f*|                        |f*| > μ f_n   (slip, return to the cone)
    Δu_s  = (f_t − f*)/k                         slip increment (opposite to f_t)
    D     = −f_t Δu_s = μ f_n (|f*| − μ f_n)/k ≥ 0          work dissipated by friction

``Δu_t`` is the tangential displacement of the point relative to the other surface over the step
(``v_t Δt``), ``f_t`` the tangential force on the point. In stick the force is exactly ``−k``
times the accumulated tangential displacement and nothing is dissipated (the work goes into the
tangential spring, energy ``½ f_t²/k``); in steady sliding ``|f_t| = μ f_n`` and ``D = μ f_n
|Δu_t|``. Unlike a velocity-regularised Coulomb law there is no creep in stick, and ``D ≥ 0``
holds for any step by construction (it is the dissipation of a closest-point projection).

Energy: the work of the step's force on the step's slip, ``−f_t Δu_t``, is exactly
``Δ(½ f_t²/k) + D + ½ (f_t − f_t,old)²/k``. The engines book ``D`` as friction and the spring
energy ``½ f_t²/k`` (with ``½ k p²``) as stored; the last term, O(Δt²) a step, is the residual of
evaluating the force at the end of the step, left unbooked as it is for the normal penalty (it
is also what a spring that lets go on separation loses).

Penalty stiffness (:func:`contact_stiffness`, plain Python, set-up only): ``k`` [N/m per m of
overlap, per unit width] = factor × min over the bodies in contact of the P-wave modulus
``M = λ + 2G = ρc²``.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def normal_force(k, overlap):
    """Penalty normal force ``f_n = k ⟨p⟩`` [N/m] of an overlap ``p`` [m] (0 when apart)."""
    return k * overlap if overlap > 0.0 else 0.0


@njit(cache=True)
def coulomb_friction(ft_old, du_t, k, fn, mu):
    """Tangential force after a step and the frictional work it dissipated.

    Elastic predictor ``f* = f_t,old − k Δu_t`` returned to the Coulomb cone ``|f_t| ≤ μ f_n``
    (see the module docstring). ``ft_old`` [N/m] the tangential force carried from the previous
    step (projected on the current tangent), ``du_t`` [m] the relative tangential displacement
    of the step, ``k`` [N/m²] the tangential penalty, ``fn`` [N/m] the normal force, ``mu``
    Coulomb's coefficient. Returns ``(f_t, D)``, ``D = μ f_n (|f*| − μ f_n)/k ≥ 0`` [J/m]: zero
    in stick, ``μ f_n |Δu_t|`` in steady sliding.
    """
    f = ft_old - k * du_t
    lim = mu * fn
    a = abs(f)
    if a <= lim:
        return f, 0.0
    ft = lim if f > 0.0 else -lim
    return ft, lim * (a - lim) / k


@njit(cache=True)
def spring_energy(k, overlap, ft):
    """Energy [J/m] stored in the contact's penalty springs: ``½ k ⟨p⟩² + ½ f_t²/k``."""
    p = overlap if overlap > 0.0 else 0.0
    return 0.5 * k * p * p + 0.5 * ft * ft / k


def contact_stiffness(work_material, tool_material, factor: float) -> float:
    """The penalty stiffness ``k = factor × min(M_work, M_tool)`` [N/m per m, per unit width].

    ``M = λ + 2G = ρc²`` is the P-wave (constrained) modulus of each body in contact;
    ``tool_material`` None means a rigid tool, and only the workpiece's modulus counts. Why
    this size: a contact point carries the mass ``m ≈ ρ s²`` of its cell or particle (spacing
    ``s``), so its contact spring has the frequency ``ω = √(k/m) = √factor · c/s`` — for
    ``factor`` ≈ 1 that is the frequency of the fastest elastic wave the mesh resolves, which the
    CFL step ``Δt ≈ CFL · s/c`` already covers (central differences are stable for ``ωΔt < 2``).
    The softer body sets it: a stiffer spring would only shrink the step, a much softer one lets
    the bodies interpenetrate by more than the elastic strain of the softer body.
    """
    m = work_material.p_wave_modulus
    if tool_material is not None:
        m = min(m, tool_material.p_wave_modulus)
    return float(factor) * m
