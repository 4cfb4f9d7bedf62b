r"""Closed-form orthogonal-cutting theories, per unit width, for comparison with simulations.

Merchant (1944): minimum-energy shear plane, ``φ = 45° − (β − α)/2``.
Lee & Shaffer (1951): slip-line field, ``φ = 45° − β + α`` (no solution when α < β − 45°).
β = atan μ is the friction angle, α the rake, τ_s the shear flow stress on the shear plane::

    Fc = τ_s t0 cos(β − α) / (sin φ cos(φ + β − α))
    Ft = τ_s t0 sin(β − α) / (sin φ cos(φ + β − α))
    r  = t0 / t_c = sin φ / cos(φ − α)        (chip thickness ratio)

Ft follows the sign convention of DESIGN.md (positive pushing the tool away): with β > α it is
positive. Without hardening τ_s = σ_y/√3 (:func:`for_scene`), a lower bound for a hardening
material.

With hardening (:func:`merchant_hardening`, :func:`lee_shaffer_hardening`): the shear strain
a chip element takes crossing the shear plane (Merchant 1945; e.g. Shaw, *Metal Cutting
Principles*, 2nd ed., §3) and its von Mises equivalent are ::

    γ = cot φ + tan(φ − α),      ε̄ = γ/√3,      τ_s = σ_f(ε̄)/√3

with σ_f the material's flow law (:meth:`cutting.material.Material.flow_stress`, which calls
:func:`cutting.laws.flow_stress`: the one law of both engines), the elastic part of the
strain neglected (ε̄p ≈ ε̄). φ is the theory's own shear angle (hardening leaves it unchanged
in these models), so the chip ratio r is that of the non-hardening form and Fc, Ft scale by
σ_f(ε̄)/σ_y.
"""

from __future__ import annotations

import math


def _forces(phi, alpha, beta, t0, tau_s):
    d = math.sin(phi) * math.cos(phi + beta - alpha)
    return {
        "phi": phi,
        "Fc": tau_s * t0 * math.cos(beta - alpha) / d,
        "Ft": tau_s * t0 * math.sin(beta - alpha) / d,
        "r": math.sin(phi) / math.cos(phi - alpha),
    }


def merchant(alpha: float, mu: float, t0: float, tau_s: float) -> dict:
    """Merchant's shear angle φ [rad], Fc, Ft [N/m] and chip ratio r for rake α [rad]."""
    beta = math.atan(mu)
    phi = math.pi / 4 - (beta - alpha) / 2
    return _forces(phi, alpha, beta, t0, tau_s)


def lee_shaffer(alpha: float, mu: float, t0: float, tau_s: float) -> dict | None:
    """Lee–Shaffer's φ, Fc, Ft and r, or None where the theory has no solution (φ ≤ 0)."""
    beta = math.atan(mu)
    phi = math.pi / 4 - beta + alpha
    if phi <= 0.0:
        return None
    return _forces(phi, alpha, beta, t0, tau_s)


def shear_strain(phi: float, alpha: float) -> float:
    """Shear strain across the shear plane ``γ = cot φ + tan(φ − α)`` (φ, α [rad])."""
    return 1.0 / math.tan(phi) + math.tan(phi - alpha)


def shear_plane_stress(material, phi: float, alpha: float) -> dict:
    """``{"gamma", "eqps", "flow_stress", "tau_s"}``: γ, ε̄ = γ/√3, σ_f(ε̄) [Pa] of the
    material's flow law and τ_s = σ_f/√3 [Pa] at the shear plane of angle φ."""
    gamma = shear_strain(phi, alpha)
    eqps = gamma / math.sqrt(3.0)
    sf = float(material.flow_stress(eqps))
    return {"gamma": gamma, "eqps": eqps, "flow_stress": sf, "tau_s": sf / math.sqrt(3.0)}


def _hardening(theory, alpha, mu, t0, material):
    phi = theory(alpha, mu, t0, 1.0)
    if phi is None:
        return None
    sp = shear_plane_stress(material, phi["phi"], alpha)
    return {**theory(alpha, mu, t0, sp["tau_s"]), **sp}


def merchant_hardening(alpha: float, mu: float, t0: float, material) -> dict:
    """Merchant's φ, Fc, Ft, r with τ_s = σ_f(ε̄)/√3 at the shear-plane strain, and γ, ε̄,
    σ_f, τ_s (:func:`shear_plane_stress`)."""
    return _hardening(merchant, alpha, mu, t0, material)


def lee_shaffer_hardening(alpha: float, mu: float, t0: float, material) -> dict | None:
    """Lee–Shaffer's φ, Fc, Ft, r with the shear-plane flow stress (None without a solution)."""
    return _hardening(lee_shaffer, alpha, mu, t0, material)


def for_scene(scene) -> dict:
    """Both theories for a scene, with μ of its process: τ_s = σ_y/√3 of its material
    (``merchant``, ``lee_shaffer``) and with hardening at the shear-plane strain
    (``merchant_hardening``, ``lee_shaffer_hardening``)."""
    mat = scene.material
    tau = mat.shear_yield
    mu = scene.process.friction if "friction" in scene.effects else 0.0
    args = (scene.tool.rake, mu, scene.t0)
    return {"tau_s": tau, "merchant": merchant(*args, tau), "lee_shaffer": lee_shaffer(*args, tau),
            "merchant_hardening": merchant_hardening(*args, mat),
            "lee_shaffer_hardening": lee_shaffer_hardening(*args, mat)}
