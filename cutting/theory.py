r"""Closed-form orthogonal-cutting theories, per unit width, for comparison with simulations.

Merchant (1944): minimum-energy shear plane, ``φ = 45° − (β − α)/2``.
Lee & Shaffer (1951): slip-line field, ``φ = 45° − β + α`` (no solution when α < β − 45°).
β = atan μ is the friction angle, α the rake, τ_s the shear flow stress on the shear plane::

    Fc = τ_s t0 cos(β − α) / (sin φ cos(φ + β − α))
    Ft = τ_s t0 sin(β − α) / (sin φ cos(φ + β − α))
    r  = t0 / t_c = sin φ / cos(φ − α)        (chip thickness ratio)

Ft follows the sign convention of DESIGN.md (positive pushing the tool away): with β > α it is
positive. Both ignore hardening: τ_s = σ_y/√3 (:func:`for_scene`) is a lower bound for a
hardening material.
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


def for_scene(scene) -> dict:
    """Both theories for a scene, with τ_s = σ_y/√3 of its material and μ of its process."""
    tau = scene.material.shear_yield
    mu = scene.process.friction if "friction" in scene.effects else 0.0
    args = (scene.tool.rake, mu, scene.t0, tau)
    return {"tau_s": tau, "merchant": merchant(*args), "lee_shaffer": lee_shaffer(*args)}
